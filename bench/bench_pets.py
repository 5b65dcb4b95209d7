#!/usr/bin/env python3
"""PETS speed and memory ([HDM20]: 5 Hz control): one CEM plan (300 candidates, 5 iterations,
100 elites, H = 3, B = 3 networks of 3 x 100 ReLU) against the 0.2 s control period, the
ensemble's training per episode at the data sizes of episodes 1, 5 and 10, the PC-GMM fit of
the 15 shipped demonstrations, and the process's peak memory.

    python bench/bench_pets.py              # about a minute; --threads 2 for both cores
"""
from __future__ import annotations

import argparse
import resource
import time
from pathlib import Path

import numpy as np
import torch

from lff_learner.pets import CEMPlanner, Ensemble, Eq15Reward
from lff_learner.pets_session import PetsSettings, reference_for

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--threads", type=int, default=1, help="torch threads (default 1)")
    ap.add_argument("--plans", type=int, default=100, help="plans timed")
    opts = ap.parse_args()
    torch.set_num_threads(opts.threads)
    settings = PetsSettings()
    rng = np.random.default_rng(0)
    model = Ensemble(6, 3, seed=0)
    reward = Eq15Reward(np.zeros((51, 3)), np.zeros(2), eps=settings.eps)
    planner = CEMPlanner(model, reward, settings.action_bound, settings.cem, seed=0)
    for episodes in (1, 5, 10):
        n = 50 * episodes
        s = rng.normal(0, 20, (n, 6))
        u = rng.uniform(-20, 20, (n, 3))
        t0 = time.perf_counter()
        model.fit(s, u, s + 0.2 * np.concatenate([u, u], 1), epochs=settings.epochs, rng=rng)
        print(f"ensemble training, {n} transitions, {settings.epochs} epochs: "
              f"{time.perf_counter() - t0:.2f} s")
    times = []
    for k in range(opts.plans):
        t0 = time.perf_counter()
        planner.plan(rng.normal(0, 20, 6), k % 50)
        times.append(time.perf_counter() - t0)
    times = np.array(times) * 1e3
    period = 1e3 / settings.control_rate
    print(f"CEM plan ({opts.threads} thread{'s' if opts.threads > 1 else ''}): p50 "
          f"{np.percentile(times, 50):.1f} ms, p99 {np.percentile(times, 99):.1f} ms, max "
          f"{times.max():.1f} ms against the {period:.0f} ms control period")
    bags = sorted(str(p) for p in (ROOT / "bags" / "peg_in_hole").iterdir() if p.is_dir())
    t0 = time.perf_counter()
    ref = reference_for("success_failure", bags, settings, 1)
    print(f"PC-GMM ({settings.pcgmm_sweeps} sweeps, {len(bags)} demonstrations, 750 points) + "
          f"GMR: {time.perf_counter() - t0:.1f} s, K = {ref.model.n_components} "
          f"({int(ref.model.success.sum())} assigned to successful data)")
    print(f"peak resident memory: {resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024:.0f}"
          " MiB")


if __name__ == "__main__":
    main()
