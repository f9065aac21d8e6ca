"""Wind interpolation: linear speed, shorter-arc direction, hold, extension, VRB bands."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from app.physics.errors import ModelInputError
from app.physics.wind import WindExtension, WindLevel, WindProfile, shorter_arc_deg

FT = 0.3048
KT = 1852 / 3600


def _f214(extension: WindExtension | None = None) -> WindProfile:
    rows = [
        (24, 50, 0, 25),
        (18, 50, 0, 20),
        (10, 30, 0, 15),
        (5, 90, 0, 20),
        (2, 110, 1, 5),
        (1, 120, 0, 10),
        (0, 120, 0, 4),
    ]
    levels = [WindLevel(kft * 1000 * FT, d, kt * KT, bool(v)) for kft, d, v, kt in rows]
    return WindProfile.from_levels(levels, extension)


def _two(low_dir: float, high_dir: float, low_speed: float = 0.0, high_speed: float = 10.0):
    return WindProfile.from_levels(
        [WindLevel(0.0, low_dir, low_speed), WindLevel(1000.0, high_dir, high_speed)]
    )


def test_speed_is_linear_in_altitude() -> None:
    wind = _two(0, 0).at([0.0, 250.0, 500.0, 1000.0])
    np.testing.assert_allclose(wind.speed_ms, [0.0, 2.5, 5.0, 10.0])
    assert not wind.held.any() and not wind.extended.any()


@pytest.mark.parametrize(
    ("low", "high", "mid"),
    [(350, 10, 0), (10, 350, 0), (300, 60, 0), (170, 190, 180), (90, 180, 135), (0, 360, 0)],
)
def test_direction_follows_the_shorter_arc(low: float, high: float, mid: float) -> None:
    direction = float(_two(low, high).at(500.0).direction_from_deg)
    assert direction == pytest.approx(mid % 360) or direction == pytest.approx(mid + 360)


def test_exactly_opposite_directions_turn_one_fixed_way() -> None:
    assert float(_two(90, 270).at(500.0).direction_from_deg) == pytest.approx(0.0)
    assert float(shorter_arc_deg(90, 270)) == -180.0


def test_below_lowest_level_is_held_and_flagged() -> None:
    profile = WindProfile.from_levels([WindLevel(500.0, 200, 7.0), WindLevel(900.0, 220, 9.0)])
    wind = profile.at([100.0, 499.0, 600.0])
    np.testing.assert_allclose(wind.speed_ms[:2], 7.0)
    np.testing.assert_allclose(wind.direction_from_deg[:2], 200.0)
    assert wind.held.tolist() == [True, True, False]


def test_extension_above_the_f214_top() -> None:
    profile = _f214()
    slope = 5 * KT / (6000 * FT)  # 20 kt at 18,000 ft -> 25 kt at 24,000 ft
    h = np.array([30_000, 40_000, 50_000, 60_000, 70_000]) * FT
    wind = profile.at(h)
    peak = 25 * KT + slope * 16_000 * FT
    np.testing.assert_allclose(
        wind.speed_ms, [30 * KT, peak, peak / 2, 0.0, 0.0], rtol=1e-12, atol=1e-12
    )
    np.testing.assert_allclose(wind.direction_from_deg, 50.0)
    assert wind.extended.all() and not wind.held.any()


def test_extension_never_falls_below_the_top_speed() -> None:
    profile = WindProfile.from_levels([WindLevel(0.0, 10, 30.0), WindLevel(5000.0, 10, 20.0)])
    wind = profile.at([6000.0, 12_000.0, 12_192.0])
    np.testing.assert_allclose(wind.speed_ms, 20.0)


def test_extension_overrides() -> None:
    ext = WindExtension(
        peak_altitude_m_amsl=10_000.0, peak_speed_ms=50.0, zero_altitude_m_amsl=15_000.0
    )
    profile = WindProfile.from_levels([WindLevel(0.0, 10, 0.0), WindLevel(5000.0, 10, 10.0)], ext)
    wind = profile.at([7500.0, 10_000.0, 12_500.0, 16_000.0])
    np.testing.assert_allclose(wind.speed_ms, [30.0, 50.0, 25.0, 0.0])


def test_disabled_extension_holds_the_top_and_flags_it() -> None:
    profile = _f214(WindExtension(enabled=False))
    wind = profile.at(30_000 * FT)
    assert float(wind.speed_ms) == pytest.approx(25 * KT)
    assert wind.held.all() and not wind.extended.any()


def test_variable_band_reaches_halfway_to_the_neighbours() -> None:
    profile = _f214()
    assert profile.variable_bands() == [(pytest.approx(1500 * FT), pytest.approx(3500 * FT))]
    wind = profile.at(np.array([1400, 1600, 3400, 3600]) * FT)
    assert wind.variable.tolist() == [False, True, True, False]


def test_levels_in_any_order_and_duplicates() -> None:
    a = WindLevel(0.0, 10, 1.0)
    b = WindLevel(1000.0, 20, 2.0)
    assert WindProfile.from_levels([b, a]).levels == (a, b)
    with pytest.raises(ModelInputError, match="twice"):
        WindProfile.from_levels([a, WindLevel(0.0, 30, 3.0)])


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"direction_from_deg": 361.0}, "direction_from_deg"),
        ({"direction_from_deg": -1.0}, "direction_from_deg"),
        ({"speed_ms": -0.1}, "speed_ms"),
        ({"speed_ms": float("nan")}, "speed_ms"),
        ({"altitude_m_amsl": float("inf")}, "altitude_m_amsl"),
    ],
)
def test_bad_level_values_are_named(kwargs: dict[str, float], name: str) -> None:
    args = {"altitude_m_amsl": 0.0, "direction_from_deg": 10.0, "speed_ms": 1.0, **kwargs}
    with pytest.raises(ModelInputError) as info:
        WindLevel(**args)  # type: ignore[arg-type]
    assert info.value.name == name


directions = st.floats(0.0, 359.9)


# No deadline: the machine is shared and a slow example is not a wrong one.
@settings(deadline=None)
@given(low=directions, high=directions, fraction=st.floats(0.0, 1.0))
def test_interpolated_direction_stays_on_the_shorter_arc(
    low: float, high: float, fraction: float
) -> None:
    turn = float(shorter_arc_deg(low, high))
    assume(abs(abs(turn) - 180) > 1e-6)
    got = float(_two(low, high).at(1000.0 * fraction).direction_from_deg)
    from_low = float(shorter_arc_deg(low, got))
    assert abs(from_low) <= abs(turn) + 1e-9
    assert from_low == pytest.approx(fraction * turn, abs=1e-6)


# No deadline: the machine is shared and a slow example is not a wrong one.
@settings(deadline=None)
@given(
    dirs=st.lists(directions, min_size=2, max_size=6),
    rotation=st.floats(0.0, 359.0),
    altitude=st.floats(-100.0, 9000.0),
)
def test_rotating_the_levels_rotates_the_wind(
    dirs: list[float], rotation: float, altitude: float
) -> None:
    # Exactly opposite neighbours have no shorter arc; rounding may pick either turn.
    turns = shorter_arc_deg(dirs[:-1], dirs[1:])
    assume(bool(np.all(np.abs(np.abs(turns) - 180) > 1e-6)))

    def profile(offset: float) -> WindProfile:
        return WindProfile.from_levels(
            [WindLevel(1000.0 * i, (d + offset) % 360, 5.0 + i) for i, d in enumerate(dirs)]
        )

    base = float(profile(0.0).at(altitude).direction_from_deg)
    turned = float(profile(rotation).at(altitude).direction_from_deg)
    assert float(shorter_arc_deg(base + rotation, turned)) == pytest.approx(0.0, abs=1e-6)
