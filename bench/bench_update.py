#!/usr/bin/env python3
"""Sample-and-merge's cost after many merged trials ([GB12] Sect. 3.3.1): the 1st and the 20th
update of one model, timed.

Usage (from the repository root, after ``source env.sh``)::

    python bench/bench_update.py

The model: a 4-component mixture of 2000 points of a noisy sine, EM with ``tol = 0`` and 15
iterations, so every update does the same work; 20 trials of 200 points are merged one after
the other. Printed: the fastest of 15 interleaved repeats of the 1st and of the 20th update
[ms] and their ratio (the unit test ``test_update.py`` counts the points and iterations; a
ratio near 1 says the time does not grow either).
"""
from __future__ import annotations

import time

import numpy as np

from lff_learner.gmm import GaussianMixture
from lff_learner.update import sample_and_merge

REPEATS = 15


def curve(rng: np.random.Generator, n: int, offset: float = 0.0) -> np.ndarray:
    """(n, 2) points of sin(2x) + offset with 0.05 noise, x uniform in [-1, 1]."""
    x = rng.uniform(-1.0, 1.0, n)
    return np.c_[x, np.sin(2.0 * x) + offset + rng.normal(0.0, 0.05, n)]


def seconds(model: GaussianMixture, trial: np.ndarray) -> float:
    start = time.perf_counter()
    sample_and_merge(model, trial, random_state=0)
    return time.perf_counter() - start


def main() -> None:
    base = GaussianMixture(4, tol=0.0, max_iter=15, random_state=0).fit(
        curve(np.random.default_rng(0), 2000))
    rng = np.random.default_rng(1)
    trials = [curve(rng, 200, offset=0.1) for _ in range(20)]
    models = [base]
    for i, trial in enumerate(trials):
        models.append(sample_and_merge(models[-1], trial, random_state=i))
    first, last = [], []
    for _ in range(REPEATS):  # interleaved, the fastest of each: load only ever adds time
        first.append(seconds(models[0], trials[0]))
        last.append(seconds(models[19], trials[19]))
    print(f"update 1: {1e3 * min(first):.2f} ms, update 20: {1e3 * min(last):.2f} ms, "
          f"ratio {min(last) / min(first):.2f} (fastest of {REPEATS})")


if __name__ == "__main__":
    main()
