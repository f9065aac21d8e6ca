"""The wind profile and its interpolation (docs/model.md section 4).

A profile is a set of spot levels (altitude AMSL, direction the wind blows FROM, speed,
variable flag) in SI. At any altitude:

- between two levels, the speed is linear in altitude and the direction is linear along the
  shorter arc (350 -> 10 passes through 0);
- below the lowest level the lowest level's wind is held (flagged ``held``);
- above the highest level the 2004 paper's extension applies (flagged ``extended``): the
  heading stays at the top level's; the speed continues on the straight line through the two
  highest levels (never below the top level's speed) up to a peak at ``peak_altitude_m_amsl``
  (default 40,000 ft; the peak speed is overridable), then falls linearly to zero at
  ``zero_altitude_m_amsl`` (default 60,000 ft) and is zero above. A top level at or above the
  peak falls straight to zero; a top level at or above the zero altitude, or a disabled
  extension, holds the top level's wind (flagged ``held``).
- a level flagged variable (an F214 ``VRB``) covers a band from halfway to the level below to
  halfway to the level above (the lowest and highest levels' bands reach down to the ground
  and up to the top of the flight); layers in the band get the variability errors of
  docs/model.md section 6.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from app.physics.errors import ModelInputError
from app.units import FT

FloatArray = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]

DEFAULT_PEAK_ALTITUDE_M = 40_000 * FT
DEFAULT_ZERO_ALTITUDE_M = 60_000 * FT


def shorter_arc_deg(from_deg: npt.ArrayLike, to_deg: npt.ArrayLike) -> FloatArray:
    """Signed turn in degrees from ``from_deg`` to ``to_deg`` along the shorter arc.

    The result lies in [-180, 180); a turn of exactly 180 degrees is taken as -180
    (anticlockwise), so the choice is deterministic.
    """
    diff = np.asarray(to_deg, dtype=np.float64) - np.asarray(from_deg, dtype=np.float64)
    result: FloatArray = (diff + 180.0) % 360.0 - 180.0
    return result


@dataclass(frozen=True)
class WindLevel:
    """One spot level in SI: altitude AMSL, direction FROM (degrees true), speed."""

    altitude_m_amsl: float
    direction_from_deg: float
    speed_ms: float
    variable: bool = False
    sigma_speed_ms: float | None = None

    def __post_init__(self) -> None:
        values = {
            "altitude_m_amsl": self.altitude_m_amsl,
            "direction_from_deg": self.direction_from_deg,
            "speed_ms": self.speed_ms,
        }
        for name, value in values.items():
            if not np.isfinite(value):
                raise ModelInputError(name, f"must be a finite number, got {value!r}")
        if not 0.0 <= self.direction_from_deg <= 360.0:
            raise ModelInputError("direction_from_deg", "must be between 0 and 360 degrees")
        if self.speed_ms < 0:
            raise ModelInputError("speed_ms", "must be >= 0 (give the direction instead)")
        if self.sigma_speed_ms is not None and not (
            np.isfinite(self.sigma_speed_ms) and self.sigma_speed_ms >= 0
        ):
            raise ModelInputError("sigma_speed_ms", "must be a finite number >= 0")


@dataclass(frozen=True)
class WindExtension:
    """The extension above the data top (docs/model.md section 4); altitudes in m AMSL."""

    enabled: bool = True
    peak_altitude_m_amsl: float = DEFAULT_PEAK_ALTITUDE_M
    peak_speed_ms: float | None = None
    zero_altitude_m_amsl: float = DEFAULT_ZERO_ALTITUDE_M

    def __post_init__(self) -> None:
        if not (np.isfinite(self.peak_altitude_m_amsl) and self.peak_altitude_m_amsl > 0):
            raise ModelInputError("peak_altitude_m_amsl", "must be a finite number > 0")
        if not (
            np.isfinite(self.zero_altitude_m_amsl)
            and self.zero_altitude_m_amsl > self.peak_altitude_m_amsl
        ):
            raise ModelInputError("zero_altitude_m_amsl", "must be above peak_altitude_m_amsl")
        if self.peak_speed_ms is not None and not (
            np.isfinite(self.peak_speed_ms) and self.peak_speed_ms >= 0
        ):
            raise ModelInputError("peak_speed_ms", "must be a finite number >= 0")


class AirMotion:
    """The air's motion of winds given by speed and direction FROM (arrays of one shape):
    ``east_ms`` / ``north_ms`` point toward ``direction + 180``."""

    speed_ms: FloatArray
    direction_from_deg: FloatArray

    @property
    def east_ms(self) -> FloatArray:
        """East component of the air's motion (the wind blows FROM the direction)."""
        result: FloatArray = -self.speed_ms * np.sin(np.radians(self.direction_from_deg))
        return result

    @property
    def north_ms(self) -> FloatArray:
        result: FloatArray = -self.speed_ms * np.cos(np.radians(self.direction_from_deg))
        return result


@dataclass(frozen=True)
class WindAt(AirMotion):
    """The interpolated wind at a set of altitudes (arrays of one shape).

    ``held``: the value is a held one (below the lowest level, or above the top with no
    extension); ``extended``: the value comes from the extension above the data top;
    ``variable``: inside a variable level's band; ``sigma_speed_ms``: the profile's own speed
    error where its levels give one (NaN where they do not).
    """

    altitude_m_amsl: FloatArray
    speed_ms: FloatArray
    direction_from_deg: FloatArray
    variable: BoolArray
    held: BoolArray
    extended: BoolArray
    sigma_speed_ms: FloatArray


@dataclass(frozen=True)
class WindProfile:
    """Spot levels sorted by altitude (any input order) and the extension above the top.

    Build it with :meth:`from_levels`, which sorts the levels and rejects duplicates.
    """

    levels: tuple[WindLevel, ...]
    extension: WindExtension = field(default_factory=WindExtension)

    def __post_init__(self) -> None:
        if not self.levels:
            raise ModelInputError("levels", "at least one level is needed")
        altitudes = [lv.altitude_m_amsl for lv in self.levels]
        for i, (low, high) in enumerate(zip(altitudes, altitudes[1:], strict=False)):
            if high == low:
                raise ModelInputError(f"levels.{i + 1}", f"altitude {high:g} m is given twice")
            if high < low:
                raise ModelInputError("levels", "levels must be sorted by altitude")

    @classmethod
    def from_levels(
        cls, levels: list[WindLevel] | tuple[WindLevel, ...], extension: WindExtension | None = None
    ) -> WindProfile:
        ordered = tuple(sorted(levels, key=lambda lv: lv.altitude_m_amsl))
        return cls(ordered, extension or WindExtension())

    @property
    def bottom_m_amsl(self) -> float:
        return self.levels[0].altitude_m_amsl

    @property
    def top_m_amsl(self) -> float:
        return self.levels[-1].altitude_m_amsl

    def _arrays(self) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        h = np.array([lv.altitude_m_amsl for lv in self.levels], dtype=np.float64)
        speed = np.array([lv.speed_ms for lv in self.levels], dtype=np.float64)
        direction = np.array([lv.direction_from_deg for lv in self.levels], dtype=np.float64)
        # Unwrapped along the shorter arcs: linear interpolation of the unwrapped angle is
        # linear interpolation along the shorter arc between each pair of levels.
        unwrapped = direction[0] + np.concatenate(
            ([0.0], np.cumsum(shorter_arc_deg(direction[:-1], direction[1:])))
        )
        sigma = np.array(
            [np.nan if lv.sigma_speed_ms is None else lv.sigma_speed_ms for lv in self.levels]
        )
        return h, speed, unwrapped, sigma

    def extension_speed_ms(self, altitude_m_amsl: npt.ArrayLike) -> FloatArray:
        """Speed of the extension above the data top (for altitudes above the top)."""
        h = np.asarray(altitude_m_amsl, dtype=np.float64)
        ext = self.extension
        top = self.levels[-1]
        h_top, v_top = top.altitude_m_amsl, top.speed_ms
        h_peak, h_zero = ext.peak_altitude_m_amsl, ext.zero_altitude_m_amsl
        if h_top >= h_peak:
            # The data already reach the peak: fall straight from the top level to zero.
            falling = v_top * (h_zero - h) / (h_zero - h_top)
            result: FloatArray = np.clip(falling, 0.0, None)
            return result
        if ext.peak_speed_ms is not None:
            v_peak = ext.peak_speed_ms
        else:
            v_peak = max(v_top, v_top + self.top_slope_per_m * (h_peak - h_top))
        rising = v_top + (v_peak - v_top) * (h - h_top) / (h_peak - h_top)
        if ext.peak_speed_ms is None:
            rising = np.maximum(rising, v_top)
        falling = v_peak * (h_zero - h) / (h_zero - h_peak)
        result = np.where(h <= h_peak, rising, np.clip(falling, 0.0, None))
        return result

    @property
    def top_slope_per_m(self) -> float:
        """Slope of speed with altitude through the two highest levels (0 with one level)."""
        if len(self.levels) < 2:
            return 0.0
        a, b = self.levels[-2], self.levels[-1]
        return (b.speed_ms - a.speed_ms) / (b.altitude_m_amsl - a.altitude_m_amsl)

    def variable_bands(self) -> list[tuple[float, float]]:
        """(bottom, top) in m AMSL of each variable level's band."""
        h = [lv.altitude_m_amsl for lv in self.levels]
        bands = []
        for i, level in enumerate(self.levels):
            if not level.variable:
                continue
            low = -np.inf if i == 0 else 0.5 * (h[i - 1] + h[i])
            high = np.inf if i == len(h) - 1 else 0.5 * (h[i] + h[i + 1])
            bands.append((float(low), float(high)))
        return bands

    def at(self, altitude_m_amsl: npt.ArrayLike) -> WindAt:
        """Interpolate the profile to altitudes in metres AMSL (any shape)."""
        alt = np.asarray(altitude_m_amsl, dtype=np.float64)
        if not np.all(np.isfinite(alt)):
            raise ModelInputError("altitude_m_amsl", "must be finite")
        h, speed, unwrapped, sigma = self._arrays()
        speed_at = np.interp(alt, h, speed)
        direction_at = np.interp(alt, h, unwrapped) % 360.0
        sigma_at = np.interp(alt, h, sigma)
        below = alt < h[0]
        above = alt > h[-1]
        ext = self.extension
        can_extend = ext.enabled and h[-1] < ext.zero_altitude_m_amsl
        extended = above & can_extend
        held = below | (above & ~extended)
        if np.any(extended):
            speed_at = np.where(extended, self.extension_speed_ms(alt), speed_at)
        variable = np.zeros(alt.shape, dtype=bool)
        for low, high in self.variable_bands():
            variable |= (alt >= low) & (alt <= high)
        return WindAt(
            altitude_m_amsl=alt,
            speed_ms=speed_at,
            direction_from_deg=direction_at,
            variable=variable,
            held=held,
            extended=extended,
            sigma_speed_ms=sigma_at,
        )
