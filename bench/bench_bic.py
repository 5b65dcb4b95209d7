#!/usr/bin/env python3
"""BIC model selection speed: lff_learner.gmm.select_by_bic against scikit-learn.

Usage (after ``source env.sh``)::

    python bench/bench_bic.py                 # 2 demonstrations x 1,000 points, D = 1
    python bench/bench_bic.py --repeats 5 --points 2000

Data: two 1-D demonstrations of 1,000 points each (minimum-jerk strokes of amplitude 1.0 and
1.4 rad at 500 Hz with 2e-4 rad noise), as [xi, xidot] standardised: 2,000 points in 2-D. The
sweep is K = 1..8 with 5 restarts per K, the same tolerance (1e-3), iteration cap (100) and
ridge (1e-6) for both; scikit-learn runs GaussianMixture(K, n_init=5) for each K and keeps the
minimum ``bic``. Printed: the median wall time of each over the repeats (interleaved, so load
changes hit both), their ratio, the K each selected and the best log-likelihood per point each
found. scikit-learn is timed with its default threading and again limited to one thread (its
K-means uses OpenMP; on a busy 2-core machine threads can cost more than they give). Timings on a
shared machine are noisy.
"""
from __future__ import annotations

import argparse
import time

import numpy as np
from sklearn.mixture import GaussianMixture as SkGaussianMixture
from threadpoolctl import threadpool_limits

from lff_learner.dataset import Trajectory, build_dataset
from lff_learner.gmm import select_by_bic

K_RANGE = range(1, 9)


def data(points: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    t = np.arange(points + 1) / 500.0
    s = t / t[-1]
    demos = [Trajectory((a * (10 * s ** 3 - 15 * s ** 4 + 6 * s ** 5)
                            + rng.normal(0.0, 2e-4, len(t)))[:, None], t, name=f"demo {a}")
             for a in (1.0, 1.4)]
    X = build_dataset(demos, rest_speed=0.0).X
    return (X - X.mean(0)) / X.std(0)


def ours(X: np.ndarray, seed: int) -> tuple[float, int, float]:
    start = time.perf_counter()
    best, _ = select_by_bic(X, k_range=K_RANGE, n_init=5, random_state=seed)
    return time.perf_counter() - start, best.n_components, best.log_likelihood_ / len(X)


def theirs(X: np.ndarray, seed: int) -> tuple[float, int, float]:
    start = time.perf_counter()
    fits = [SkGaussianMixture(k, n_init=5, tol=1e-3, max_iter=100, reg_covar=1e-6,
                              random_state=seed).fit(X) for k in K_RANGE]
    elapsed = time.perf_counter() - start
    best = min(fits, key=lambda m: m.bic(X))
    return elapsed, best.n_components, best.score(X)


def theirs_one_thread(X: np.ndarray, seed: int) -> tuple[float, int, float]:
    with threadpool_limits(1):
        return theirs(X, seed)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--points", type=int, default=1000, help="points per demonstration")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    X = data(args.points, args.seed)
    runs: dict[str, list[tuple[float, int, float]]] = {"lff_learner": [], "scikit-learn": [],
                                                       "scikit-learn, 1 thread": []}
    for repeat in range(args.repeats):
        for label, sweep in (("lff_learner", ours), ("scikit-learn", theirs),
                             ("scikit-learn, 1 thread", theirs_one_thread)):
            runs[label].append(sweep(X, args.seed + repeat))
    print(f"select_by_bic: {len(X)} points in 2-D, K = 1..8, 5 restarts, "
          f"median of {args.repeats} interleaved runs")
    ours_time = float(np.median([r[0] for r in runs["lff_learner"]]))
    for label, results in runs.items():
        elapsed = float(np.median([r[0] for r in results]))
        ks = sorted({r[1] for r in results})
        loglik = max(r[2] for r in results)
        print(f"  {label:24s} {elapsed:7.3f} s   ours / this {ours_time / elapsed:5.2f}   "
              f"K chosen {ks}   best log-likelihood per point {loglik:.4f}")


if __name__ == "__main__":
    main()
