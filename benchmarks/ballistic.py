"""Ballistic range-vs-angle curve speed (issue 3): 61 launch angles (0-60 deg) of a K motor.

The rocket: 3 kg dry, 54 mm body, Cd 0.5, a 3 m rail, the project's K450-TS test motor
(tests/fixtures/motors/k450.eng, 1,542 N s), sea-level site, default steps (0.05 s in the
burn, 0.2 s in the coast). It times ``app.physics.trajectory.simulate`` for the 61 angles
together (still air, and with the example plan's F214 wind as a table), and the whole
service ``app.services.ballistic.run`` (the curve, the refinement flights for the inverse
answers, the step-halving check and the answer model). It prints the minimum and median of
``--repeats`` runs. Target (issue 3): the 61-angle curve under 0.5 s.

Run: ``.venv/bin/python -m benchmarks.ballistic [--repeats 7]``.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from app.examples import example_plan
from app.formats.eng import parse_eng
from app.physics.trajectory import Airframe, Launch, ThrustCurve, simulate
from app.schemas.plan import Plan
from app.services import ballistic as service

ENG = Path(__file__).resolve().parent.parent / "tests" / "fixtures" / "motors" / "k450.eng"
ANGLES = np.arange(0.0, 61.0)


def _times(fn: Callable[[], Any], repeats: int) -> tuple[float, float, float]:
    """Minimum and median wall time, and the minimum CPU time of this process (the wall
    time on a shared 2-core machine includes waiting for other people's work)."""
    wall, cpu = [], []
    for _ in range(repeats):
        start, start_cpu = time.perf_counter(), time.process_time()
        fn()
        wall.append(time.perf_counter() - start)
        cpu.append(time.process_time() - start_cpu)
    return min(wall), statistics.median(wall), min(cpu)


def _line(label: str, times: tuple[float, float, float]) -> str:
    best, median, cpu = times
    return (
        f"{label:<32} wall min {best * 1e3:5.0f} ms, median {median * 1e3:5.0f} ms; "
        f"CPU min {cpu * 1e3:5.0f} ms"
    )


def _plan(with_wind: bool) -> Plan:
    plan = example_plan()
    plan["rocket"].update(dry_mass_kg=3.0, body_diameter_m=0.054, drag_coefficient=0.5)
    plan["flight"].update(apogee_m_agl=2000.0, main_deploy_m_agl=300.0, rail_length_m=3.0)
    plan["site"]["distance_to_nearest_dwelling_m"] = 1500.0
    plan["motor"] = {"eng": ENG.read_text()}
    if not with_wind:
        plan.pop("wind")
    return Plan.model_validate(plan)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7)
    args = parser.parse_args()
    [motor] = parse_eng(ENG.read_text())
    thrust = ThrustCurve(np.array(motor.time_s), np.array(motor.thrust_n), motor.propellant_kg)
    airframe = Airframe(3.0, np.pi * 0.054**2 / 4, 0.5)
    launch = Launch(rail_length_m=3.0)
    result = simulate(ANGLES, airframe, thrust=thrust, launch=launch)
    print(
        f"{motor.designation} ({motor.total_impulse_ns:.0f} N s), 61 angles: max range "
        f"{result.range_m.max():.0f} m at {ANGLES[np.argmax(result.range_m)]:g} deg, "
        f"apogee {result.apogee_m_agl[0]:.0f} m, longest flight {result.flight_time_s.max():.0f} s"
    )
    print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    run = _times(lambda: simulate(ANGLES, airframe, thrust=thrust, launch=launch), args.repeats)
    print(_line("physics, 61 angles, still air:", run))
    for with_wind in (False, True):
        plan = _plan(with_wind)
        times = _times(lambda plan=plan: service.run(plan), args.repeats)
        label = "service run(), example wind:" if with_wind else "service run(), still air:"
        print(_line(label, times))


if __name__ == "__main__":
    main()
