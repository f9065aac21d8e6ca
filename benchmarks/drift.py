"""Drift Monte Carlo speed and memory (issue 2, item 7).

For 10,000 / 100,000 / 1,000,000 samples from 24,000 ft and 40,000 ft AGL (the example
rocket and F214 winds, 100 ft layers) and each error model, it prints:

- samples x layers per second of the physics (``app.physics.drift.simulate``: layers, mean
  path and the chunked Monte Carlo; the JSON answer is not built),
- the peak of traced memory during the run (tracemalloc: numpy registers its buffers with
  it) and, at the end, the process's maximum resident set (``resource``),
- numpy's raw rate of drawing the same count of normal numbers (2 per sample-layer: speed
  and direction) into a reused buffer, in float32 (the model's dtype) and float64 (numpy's
  default), measured alternately with the model runs (best of ``--repeats``) so both see
  the same machine load, and the ratio raw time / model time (target >= 0.5: the draws are
  the model's floor).

Run: ``.venv/bin/python -m benchmarks.drift [--samples 10000 100000] [--models correlated]``.
"""

from __future__ import annotations

import argparse
import os
import resource
import time
import tracemalloc

import numpy as np

from app.examples import example_plan
from app.physics.drift import CHUNK_ELEMENTS, simulate
from app.schemas.plan import Plan
from app.services.convert import (
    atmosphere_from_plan,
    descent_body_from_plan,
    error_model_from_plan,
    flight_from_plan,
    wind_profile_from_plan,
)
from app.units import FT


def raw_normal_seconds(count: int, dtype: type[np.floating] = np.float32, seed: int = 99) -> float:
    """Time to draw ``count`` standard normals into a reused buffer (numpy's floor)."""
    rng = np.random.default_rng(seed)
    buffer = np.empty(min(count, CHUNK_ELEMENTS * 2), dtype=dtype)
    start = time.perf_counter()
    left = count
    while left > 0:
        n = min(left, buffer.size)
        rng.standard_normal(out=buffer[:n], dtype=dtype)
        left -= n
    return time.perf_counter() - start


def bench_case(apogee_ft: float, samples: int, model: str, repeats: int) -> dict[str, float]:
    data = example_plan()
    data["flight"]["apogee_m_agl"] = apogee_ft * FT
    data["simulation"].update(samples=samples, layer_m=100 * FT, error_model=model)
    plan = Plan.model_validate(data)
    args = (
        flight_from_plan(plan),
        wind_profile_from_plan(plan),
        descent_body_from_plan(plan),
        atmosphere_from_plan(plan),
        error_model_from_plan(plan),
        plan.simulation.layer_m,
        samples,
    )
    layers = args[0].layers(plan.simulation.layer_m).count
    work = samples * layers
    # Alternate raw draws and model runs and keep the best of each, so that a load spike
    # from the other processes on the machine does not land on one side only.
    raw32, raw64, model_s, peak = [], [], [], 0
    for _ in range(repeats):
        raw32.append(raw_normal_seconds(2 * work, np.float32))
        raw64.append(raw_normal_seconds(2 * work, np.float64))
        tracemalloc.start()
        start = time.perf_counter()
        result = simulate(*args, rng=np.random.default_rng(1))  # type: ignore[arg-type]
        model_s.append(time.perf_counter() - start)
        peak = max(peak, tracemalloc.get_traced_memory()[1])
        tracemalloc.stop()
        assert result.samples.count == samples
    best = min(model_s)
    return {
        "layers": layers,
        "model_s": best,
        "rate": work / best,
        "raw_rate_normals": 2 * work / min(raw32),
        "ratio": min(raw32) / best,
        "ratio64": min(raw64) / best,
        "peak_mb": peak / 1e6,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, nargs="+", default=[10_000, 100_000, 1_000_000])
    parser.add_argument("--apogees-ft", type=float, nargs="+", default=[24_000, 40_000])
    parser.add_argument("--models", nargs="+", default=["correlated", "layer"])
    parser.add_argument("--repeats", type=int, default=3, help="best of N (1 for 1M)")
    args = parser.parse_args()
    print(f"load average before: {os.getloadavg()[0]:.2f} (2 cores shared)")
    print(
        f"{'model':<10} {'apogee ft':>9} {'samples':>9} {'layers':>6} {'time s':>8} "
        f"{'sample-layers/s':>16} {'raw normals/s':>14} {'ratio':>6} {'ratio64':>7} "
        f"{'peak MB':>8}"
    )
    for model in args.models:
        for apogee in args.apogees_ft:
            for n in args.samples:
                r = bench_case(apogee, n, model, 1 if n >= 1_000_000 else args.repeats)
                print(
                    f"{model:<10} {apogee:>9,.0f} {n:>9,} {r['layers']:>6.0f} "
                    f"{r['model_s']:>8.3f} {r['rate']:>16.3e} {r['raw_rate_normals']:>14.3e} "
                    f"{r['ratio']:>6.2f} {r['ratio64']:>7.2f} {r['peak_mb']:>8.1f}"
                )
    maxrss_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(
        f"process max resident set: {maxrss_mb:.0f} MB; load average after: "
        f"{os.getloadavg()[0]:.2f}"
    )
    print(
        "ratio = time numpy takes to draw the same 2 x samples x layers float32 normals (the "
        "model's own dtype) / model time; ratio64 = the same against float64 draws"
    )


if __name__ == "__main__":
    main()
