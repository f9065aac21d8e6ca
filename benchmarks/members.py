"""Members speed check (issue 12): 51 members x 10,000 samples against one profile.

The target: a run with members costs no more than the same samples of one profile plus the
members' interpolation. It prints, best of ``--repeats`` (alternated so both see the same
load on the shared machine):

- the one-profile Monte Carlo (``monte_carlo`` with no members),
- the members' interpolation alone (``member_winds`` at the layers' mid-heights),
- the Monte Carlo with the members (member draws, the per-chunk sort and the per-member
  broadcast adds), and the ratio (members MC) / (one-profile MC); the whole with members
  (interpolation + MC) against one profile + interpolation.

The example plan's flight (24,000 ft, 100 ft layers, correlated errors); members are the
example wind turned and scaled (the count and the level count are what costs, not values).
Run: ``.venv/bin/python -m benchmarks.members [--members 51] [--samples 10000]``.
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

from app.examples import example_plan
from app.physics.drift import mean_path, member_winds, monte_carlo
from app.physics.wind import WindLevel, WindProfile
from app.schemas.plan import Plan
from app.services.convert import (
    atmosphere_from_plan,
    descent_body_from_plan,
    error_model_from_plan,
    flight_from_plan,
    wind_profile_from_plan,
)
from app.units import FT


def perturbed(profile: WindProfile, count: int, seed: int = 4) -> list[WindProfile]:
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(count):
        turn, scale = rng.normal(0.0, 20.0), rng.uniform(0.7, 1.3)
        out.append(
            WindProfile.from_levels(
                [
                    WindLevel(
                        lv.altitude_m_amsl,
                        (lv.direction_from_deg + turn) % 360.0,
                        lv.speed_ms * scale,
                        lv.variable,
                    )
                    for lv in profile.levels
                ],
                profile.extension,
            )
        )
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--members", type=int, default=51)
    parser.add_argument("--samples", type=int, default=10_000)
    parser.add_argument("--apogee-ft", type=float, default=24_000)
    parser.add_argument("--repeats", type=int, default=7)
    args = parser.parse_args()
    data = example_plan()
    data["flight"]["apogee_m_agl"] = args.apogee_ft * FT
    data["simulation"].update(samples=args.samples, layer_m=100 * FT)
    plan = Plan.model_validate(data)
    profile = wind_profile_from_plan(plan)
    layers = flight_from_plan(plan).layers(plan.simulation.layer_m)
    path = mean_path(layers, profile, descent_body_from_plan(plan), atmosphere_from_plan(plan))
    errors = error_model_from_plan(plan)
    members = perturbed(profile, args.members)
    single_s, interp_s, members_s = [], [], []
    for _ in range(args.repeats):
        start = time.perf_counter()
        monte_carlo(path, errors, args.samples, np.random.default_rng(1))
        single_s.append(time.perf_counter() - start)
        start = time.perf_counter()
        winds = member_winds(members, layers.mid_m_amsl)
        interp_s.append(time.perf_counter() - start)
        start = time.perf_counter()
        monte_carlo(path, errors, args.samples, np.random.default_rng(1), members=winds)
        members_s.append(time.perf_counter() - start)
    one, interp, many = min(single_s), min(interp_s), min(members_s)
    print(f"load average: {os.getloadavg()[0]:.2f} (2 cores shared)")
    print(
        f"{args.samples:,} samples, {layers.count} layers, {len(profile.levels)} levels a "
        f"member; best of {args.repeats}"
    )
    print(f"one profile, Monte Carlo:              {1e3 * one:8.2f} ms")
    print(f"{args.members} members, interpolation:          {1e3 * interp:8.2f} ms")
    print(f"{args.members} members, Monte Carlo:            {1e3 * many:8.2f} ms")
    print(f"members MC / one-profile MC:           {many / one:8.3f}")
    print(
        f"members total / (one profile + interpolation): {(many + interp) / (one + interp):.3f} "
        "(target <= 1 within timing noise)"
    )


if __name__ == "__main__":
    main()
