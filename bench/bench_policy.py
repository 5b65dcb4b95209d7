#!/usr/bin/env python3
"""Latency of ``policy.velocity`` on a fitted K = 8 model (lff_learner.policy).

Usage (after ``source env.sh``)::

    python bench/bench_policy.py                  # D = 1 and D = 7, every method
    python bench/bench_policy.py --dims 7 --trajectories 20

Data: synthetic demonstration-like motions at 500 Hz: minimum-jerk strokes of 1.5 s, two "too
little" attempts (amplitudes 1.0 and 1.1 rad) and two "too much" ones (1.4 and 1.5 rad), scaled
per joint, the joints slightly out of step, with 2e-4 rad encoder noise (two attempts per class
so that Balanced Mean's K = 8 per class has more points than parameters at D = 7). The model
is ``fit_model(..., k_range=[8])``: K = 8 in standardised units. Each policy is then rolled out
in-process from the demonstrations' starts and from perturbed starts; every call after the
first of a trajectory is a warm-started single call, the 500 Hz case the learner node serves.
Printed per method: calls, wall-clock p50 / p99 / max [ms],
CPU time of the calling thread p50 / p99 [ms] (not counting time the process spent preempted),
the first call of a trajectory (Multi-way search) p50 [ms], and the optimiser iterations.

Targets (warm-started, K = 8): p99 under 0.25 ms for D = 1 and under 1 ms for D = 7. On a shared
machine wall-clock tails include preemption by other processes (multiples of the 4 ms scheduler
tick); the CPU-time column shows what the call itself costs. Compare runs made under the same load.
"""
from __future__ import annotations

import argparse
import time

import numpy as np

from lff_learner.dataset import Trajectory, build_dataset
from lff_learner.model import fit_model

RATE = 500.0  # [Hz]


def demonstrations(n_dims: int, seed: int = 0) -> list[Trajectory]:
    rng = np.random.default_rng(seed)
    t = np.arange(0.0, 1.5, 1.0 / RATE)
    s = t / t[-1]
    shape = 10 * s ** 3 - 15 * s ** 4 + 6 * s ** 5
    per_joint = np.linspace(0.6, 1.2, n_dims)
    out = []
    for amplitude, mode in ((1.0, "too_little"), (1.1, "too_little"), (1.4, "too_much"),
                            (1.5, "too_much")):
        lag = np.linspace(0.0, 0.08, n_dims)             # joints not quite in step
        strokes = [np.interp(t - d, t, shape) for d in lag]
        positions = np.stack(strokes, 1) * amplitude * per_joint
        positions += rng.normal(0.0, 2e-4, positions.shape)
        out.append(Trajectory(positions, t, failure_mode=mode, name=f"{mode} {amplitude}"))
    return out


def measure(model, starts: np.ndarray, steps: int, seed: int) -> dict[str, np.ndarray]:
    wall, cpu, first, iterations = [], [], [], []
    for i, x0 in enumerate(starts):
        policy = model.policy(seed + i)
        x, previous = x0.copy(), None
        for step in range(steps):
            c0, w0 = time.thread_time(), time.perf_counter()
            velocity, info = policy.velocity(x, previous)
            w1, c1 = time.perf_counter(), time.thread_time()
            (first if previous is None else wall).append(w1 - w0)
            if previous is not None:
                cpu.append(c1 - c0)
                iterations.append(info.iterations)
            previous = velocity
            x = x + velocity / RATE
    return {"wall": np.array(wall) * 1e3, "cpu": np.array(cpu) * 1e3,
            "first": np.array(first) * 1e3, "iterations": np.array(iterations)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--dims", type=int, nargs="+", default=[1, 7])
    parser.add_argument("--methods", nargs="+", default=["dmm", "mean", "balanced"])
    parser.add_argument("--trajectories", type=int, default=10,
                        help="rollouts per method (the demo starts, the rest perturbed)")
    parser.add_argument("--steps", type=int, default=900, help="calls per rollout (1.8 s)")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    print("policy.velocity latency, K = 8, warm-started single calls "
          "(wall and thread CPU time, ms)")
    print(f"{'D':>2} {'method':9s} {'calls':>6} {'p50':>7} {'p99':>7} {'max':>7} "
          f"{'cpu p50':>8} {'cpu p99':>8} {'first':>7} {'iter mean':>9} {'iter max':>8}")
    for n_dims in args.dims:
        dataset = build_dataset(demonstrations(n_dims, args.seed))
        rng = np.random.default_rng(args.seed)
        starts = np.vstack([dataset.start_positions,
                            dataset.start_positions[0] + rng.normal(
                                0.0, 0.02, (max(args.trajectories - 4, 0), n_dims))])
        joints = [f"joint{j + 1}" for j in range(n_dims)]
        for method in args.methods:
            model = fit_model(dataset, joints, method, k_range=[8], n_init=1,
                              random_state=args.seed)
            measure(model, starts[:1], 50, args.seed)            # warm-up
            r = measure(model, starts[:args.trajectories], args.steps, args.seed)
            p50, p99 = np.percentile(r["wall"], [50, 99])
            c50, c99 = np.percentile(r["cpu"], [50, 99])
            print(f"{n_dims:2d} {method:9s} {len(r['wall']):6d} {p50:7.3f} {p99:7.3f} "
                  f"{r['wall'].max():7.3f} {c50:8.3f} {c99:8.3f} {np.median(r['first']):7.3f} "
                  f"{r['iterations'].mean():9.2f} {r['iterations'].max():8d}")


if __name__ == "__main__":
    main()
