"""HTTP drift timing: POST /api/v1/drift with 2,000 samples through uvicorn on 127.0.0.1.

It starts ``uvicorn --factory app.main:create_app`` in a child process (a temporary SQLite
file, one worker process, the app's own thread pool), waits for /healthz, posts the built-in
example plan with 2,000 samples (100 ft layers from 24,000 ft: 240 layers) ``--requests``
times over one keep-alive connection with httpx, and prints the minimum, median and 95th
percentile wall time per request, from sending the body to having the whole JSON answer
parsed. Target (issue 2): under 150 ms on this 2-core machine.

Run: ``.venv/bin/python -m benchmarks.http_drift [--requests 50] [--samples 2000]``.
"""

from __future__ import annotations

import argparse
import os
import socket
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import httpx

from app.examples import example_plan


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def _wait_ready(base: str, timeout_s: float = 30.0) -> None:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        try:
            if httpx.get(f"{base}/healthz", timeout=1.0).status_code == 200:
                return
        except httpx.HTTPError:
            time.sleep(0.1)
    raise SystemExit("uvicorn did not answer /healthz in time")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--requests", type=int, default=50)
    parser.add_argument("--samples", type=int, default=2_000)
    args = parser.parse_args()
    port = _free_port()
    base = f"http://127.0.0.1:{port}"
    with tempfile.TemporaryDirectory() as tmp:
        env = {**os.environ, "RSO_DB_PATH": str(Path(tmp) / "bench.sqlite3")}
        server = subprocess.Popen(
            [sys.executable, "-m", "uvicorn", "--factory", "app.main:create_app",
             "--host", "127.0.0.1", "--port", str(port), "--log-level", "warning"],
            env=env,
        )  # fmt: skip
        try:
            _wait_ready(base)
            plan = example_plan()
            plan["simulation"]["samples"] = args.samples
            times = []
            with httpx.Client(base_url=base, timeout=30.0) as client:
                for i in range(args.requests + 3):
                    start = time.perf_counter()
                    response = client.post("/api/v1/drift", json=plan)
                    body = response.json()
                    elapsed = time.perf_counter() - start
                    if response.status_code != 200:
                        raise SystemExit(f"HTTP {response.status_code}: {response.text[:500]}")
                    assert len(body["landing_points"]) == args.samples
                    if i >= 3:  # the first requests warm imports and the thread pool
                        times.append(elapsed)
        finally:
            server.terminate()
            server.wait(timeout=10)
    times_ms = sorted(1000 * t for t in times)
    p95 = times_ms[min(len(times_ms) - 1, int(0.95 * len(times_ms)))]
    print(f"load average: {os.getloadavg()[0]:.2f} (2 cores shared)")
    print(
        f"POST /api/v1/drift, {args.samples} samples, 240 layers, uvicorn on 127.0.0.1, "
        f"{len(times_ms)} requests: min {times_ms[0]:.1f} ms, median "
        f"{statistics.median(times_ms):.1f} ms, p95 {p95:.1f} ms, answer {len(response.content):,} "
        f"bytes"
    )


if __name__ == "__main__":
    main()
