#!/usr/bin/env python3
"""The experiment runner: speed-up of the local pool, overhead per job under Ray, worker memory.

Usage (after ``source env.sh``)::

    python bench/bench_experiments.py                  # 48 loaded jobs, 400 no-op jobs
    python bench/bench_experiments.py --jobs 96 --work 0.2 --noop-jobs 1000

Every run is ``run_experiment`` on the shipped ``selfcheck`` experiment (dims=3) in a fresh
temporary output directory, so each job's result is written atomically as in a real run.

1. Speed-up: ``--jobs`` jobs of about ``--work`` seconds of CPU each (Monte Carlo samples
   calibrated in this process first) on the local pool with 1 and with 2 workers, interleaved
   ``--repeats`` times so that load changes hit both; the median wall times, which include
   starting the pool's processes and writing the table and figure (a small run first pays
   the one-off imports). Target: >= 1.7x on 2 cores. Also printed: a job's own time and each
   run's fixed cost, wall time minus the jobs' own time per worker (starting the workers,
   storing results, reducing, the figure), the part that 2 workers cannot halve.
2. Overhead per job, Ray against the local pool: a private Ray cluster on 127.0.0.1 with 2 CPUs
   (``LocalRayCluster``), connected once (its connect time is printed apart); the same loaded
   jobs on it, and ``--noop-jobs`` jobs that do nothing (samples=1): the wall time per job of
   each executor and the difference, Ray minus local pool.
3. Peak resident memory per worker (``getrusage`` in each worker after each job, the maximum
   per worker), for the pool's and Ray's workers, and the driver's own.

Wall times on a shared machine are noisy: the load average is printed first, and every
figure but the speed-up is one run.
"""
from __future__ import annotations

import argparse
import os
import resource
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np

from lff_experiments.executors import Executor, LocalPool, RayCluster
from lff_experiments.local_cluster import LocalRayCluster
from lff_experiments.runner import RunReport, run_experiment
from lff_experiments.selfcheck import EXPERIMENT, run_job


def calibrate(work: float) -> int:
    """Samples per dims=3 job that take about ``work`` seconds of CPU here."""
    samples = 200_000
    params = {"dim": 3, "seed": 0, "samples": samples, "sleep": 0.0}
    run_job(params, np.random.SeedSequence(0))  # warm up
    start = time.process_time()
    for _ in range(5):
        run_job(params, np.random.SeedSequence(0))
    per_sample = (time.process_time() - start) / (5 * samples)
    return max(1, round(work / per_sample))


def timed(executor: Executor, jobs: int, samples: int) -> tuple[float, RunReport]:
    options = EXPERIMENT.resolve_options({"dims": "3", "samples": str(samples)})
    with tempfile.TemporaryDirectory() as out:
        start = time.perf_counter()
        report = run_experiment(EXPERIMENT, executor, Path(out), options=options,
                                seeds=list(range(1, jobs + 1)), progress=None)
        wall = time.perf_counter() - start
    assert report.ran == jobs and not report.failures, report
    return wall, report


def memory(report: RunReport) -> str:
    peaks = sorted(v / 1024 for v in report.peak_rss_kib.values())
    return (f"max {peaks[-1]:.0f} MiB, median {statistics.median(peaks):.0f} MiB over "
            f"{len(peaks)} workers")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--jobs", type=int, default=48, help="loaded jobs (default 48)")
    ap.add_argument("--work", type=float, default=0.2, help="CPU seconds per loaded job")
    ap.add_argument("--noop-jobs", type=int, default=400, help="no-op jobs (default 400)")
    ap.add_argument("--repeats", type=int, default=3, help="speed-up repeats (default 3)")
    args = ap.parse_args()

    samples = calibrate(args.work)
    load = ", ".join(f"{x:.2f}" for x in os.getloadavg())
    print(f"machine: {os.cpu_count()} cores, load average {load}; loaded job: {samples:,} "
          f"Monte Carlo samples (~{args.work} s CPU), {args.jobs} jobs; no-op jobs: "
          f"{args.noop_jobs}")

    with LocalPool(1) as pool:
        timed(pool, 2, 1)  # the one-off imports (matplotlib) of the reducer and the figure
    walls: dict[int, list[float]] = {1: [], 2: []}
    fixed: dict[int, list[float]] = {1: [], 2: []}
    per_job: list[float] = []
    for _ in range(args.repeats):
        for workers in (1, 2):
            with LocalPool(workers) as pool:
                wall, local_loaded = timed(pool, args.jobs, samples)
            walls[workers].append(wall)
            fixed[workers].append(wall - local_loaded.job_seconds / workers)
            per_job.append(local_loaded.job_seconds / args.jobs)
    one, two = statistics.median(walls[1]), statistics.median(walls[2])
    with LocalPool(2) as pool:
        local_noop, local_noop_report = timed(pool, args.noop_jobs, 1)
    runs = "; ".join(f"{w} worker{'s' if w > 1 else ''} " + " ".join(f"{x:.2f}" for x in v)
                     for w, v in walls.items())
    print(f"\nlocal pool, {args.jobs} loaded jobs ({runs} s): median 1 worker {one:.2f} s, "
          f"2 workers {two:.2f} s -> speed-up {one / two:.2f}x (target >= 1.7x)")
    print(f"  a job's own time: median {statistics.median(per_job):.3f} s; fixed cost of a run "
          f"(wall - jobs' own time / workers): median {statistics.median(fixed[1]):.2f} s with "
          f"1 worker, {statistics.median(fixed[2]):.2f} s with 2")

    with LocalRayCluster(num_cpus=2) as cluster:
        os.environ["RAY_AUTH_TOKEN"] = cluster.env["RAY_AUTH_TOKEN"]
        start = time.perf_counter()
        with RayCluster(cluster.address) as ray_executor:
            connect = time.perf_counter() - start
            ray_loaded, ray_loaded_report = timed(ray_executor, args.jobs, samples)
            ray_noop, ray_noop_report = timed(ray_executor, args.noop_jobs, 1)
        del os.environ["RAY_AUTH_TOKEN"]

    print(f"Ray, 2 CPUs on 127.0.0.1 (connect {connect:.2f} s, not counted below):")
    print(f"  {args.jobs} loaded jobs: Ray {ray_loaded:.2f} s, local pool {two:.2f} s -> "
          f"overhead {1e3 * (ray_loaded - two) / args.jobs:+.1f} ms per job")
    per_local = 1e3 * local_noop / args.noop_jobs
    per_ray = 1e3 * ray_noop / args.noop_jobs
    print(f"  {args.noop_jobs} no-op jobs: local pool {local_noop:.2f} s ({per_local:.2f} ms "
          f"per job, pool start included), Ray {ray_noop:.2f} s ({per_ray:.2f} ms per job) -> "
          f"Ray {per_ray - per_local:+.2f} ms per job")
    print("\npeak resident memory per worker:")
    print(f"  local pool, loaded jobs: {memory(local_loaded)}")
    print(f"  local pool, no-op jobs:  {memory(local_noop_report)}")
    print(f"  Ray, loaded jobs:        {memory(ray_loaded_report)}")
    print(f"  Ray, no-op jobs:         {memory(ray_noop_report)}")
    driver = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(f"  driver (this process, with ray imported): {driver:.0f} MiB")


if __name__ == "__main__":
    main()
