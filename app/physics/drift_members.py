"""The wind members of one drift run (docs/ensembles.md): each member's mean wind at the
layers, their weights, and each sample's draw of a member.

:mod:`app.physics.drift` uses them; see its docstring for how a sample flies its member.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from app.physics.errors import ModelInputError
from app.physics.wind import AirMotion, WindProfile

FloatArray = npt.NDArray[np.float64]
IndexArray = npt.NDArray[np.int16]

# At most this many members in one run (two ensembles of 51 and a few models fit; the
# member index is an int16 per sample).
MAX_MEMBERS = 200
DRAW_BLOCK = 1 << 20  # member draws per block


@dataclass(frozen=True)
class MemberWinds(AirMotion):
    """Each member's mean wind at a set of altitudes, with the members' weights.

    ``speed_ms`` and ``direction_from_deg`` are (members, nodes); ``weights`` (members,)
    sum to 1. ``east_ms`` / ``north_ms`` are the air's motion (toward ``direction + 180``).
    """

    altitude_m_amsl: FloatArray
    speed_ms: FloatArray
    direction_from_deg: FloatArray
    weights: FloatArray

    @property
    def count(self) -> int:
        return int(self.weights.size)


def member_weights(weights: npt.ArrayLike | None, count: int) -> FloatArray:
    """Weights normalised to sum 1 (equal when None); each finite and >= 0, sum > 0."""
    if count < 1:
        raise ModelInputError("members", "at least one member is needed")
    if count > MAX_MEMBERS:
        raise ModelInputError("members", f"{count} members: at most {MAX_MEMBERS} in one run")
    if weights is None:
        return np.full(count, 1.0 / count)
    w = np.asarray(weights, dtype=np.float64)
    if w.shape != (count,):
        raise ModelInputError("weights", f"expected {count} weights, got shape {w.shape}")
    if not np.all(np.isfinite(w)) or np.any(w < 0):
        raise ModelInputError("weights", "every weight must be a finite number >= 0")
    total = float(w.sum())
    if total <= 0:
        raise ModelInputError("weights", "the weights must not all be zero")
    result: FloatArray = w / total
    return result


def member_winds(
    profiles: Sequence[WindProfile],
    altitudes_m_amsl: npt.ArrayLike,
    weights: npt.ArrayLike | None = None,
) -> MemberWinds:
    """Interpolate every member's profile to ``altitudes_m_amsl`` (docs/model.md section 4).

    Each member is a :class:`~app.physics.wind.WindProfile` in its own right: its own levels
    (any count, any altitudes), the shorter-arc interpolation, the hold below its lowest
    level and the extension above its top. So members of different level counts need no
    common grid. Cost: one interpolation per member, ``O(members x (levels + nodes))``.
    """
    w = member_weights(weights, len(profiles))
    alt = np.asarray(altitudes_m_amsl, dtype=np.float64)
    speed = np.empty((len(profiles), alt.size))
    direction = np.empty((len(profiles), alt.size))
    for i, profile in enumerate(profiles):
        at = profile.at(alt.ravel())
        speed[i] = at.speed_ms
        direction[i] = at.direction_from_deg
    return MemberWinds(
        altitude_m_amsl=alt.ravel(), speed_ms=speed, direction_from_deg=direction, weights=w
    )


def member_generator(rng: np.random.Generator) -> np.random.Generator:
    """A child generator for the member draws, spawned off ``rng``'s seed sequence.

    Spawning does not advance ``rng``: the normal draws of a run with members are the ones
    the same seed gives without them. A generator without a seed sequence falls back to
    one seeded from ``rng`` (which then advances).
    """
    try:
        return rng.spawn(1)[0]
    except (TypeError, ValueError, AttributeError):
        return np.random.default_rng(int(rng.integers(0, 2**63 - 1)))


def draw_members(weights: npt.ArrayLike, samples: int, rng: np.random.Generator) -> IndexArray:
    """Each sample's member, drawn independently with probability ``weights`` (int16).

    Inverse-CDF draws: ``searchsorted(cumsum(w), u)`` for uniform ``u``, so the count of a
    member is binomial(samples, w_m).
    """
    w = np.asarray(weights, dtype=np.float64)
    cdf = np.cumsum(w / w.sum())
    cdf[-1] = 1.0
    result: IndexArray = np.empty(samples, dtype=np.int16)
    # In blocks (the same uniforms as one call: each double is one draw of the stream), so
    # that ten million samples need no 160 MB of temporaries.
    for start in range(0, samples, DRAW_BLOCK):
        u = rng.random(min(DRAW_BLOCK, samples - start))
        # A member of weight 0 is never drawn: side="right" skips its empty interval.
        index = np.searchsorted(cdf, u, side="right")
        result[start : start + u.size] = np.minimum(index, w.size - 1)
    return result
