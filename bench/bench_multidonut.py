#!/usr/bin/env python3
"""Time to draw one accepted sample from each parameter-space model (lff_learner.paramspace).

Usage (after ``source env.sh``)::

    python bench/bench_multidonut.py                 # D = 4, the shipped players' attempts
    python bench/bench_multidonut.py --draws 2000 --holes 200

What is timed is :meth:`lff_learner.paramspace.learner.ParameterLearner.draw`, what a trial
costs before it runs: a rejection-sampling draw ([GB12] Eq. 20) from the trial's MultiDonut,
proposals in vectorised batches. Models: each of the seven (model 5 twice), built from a shipped
player's failed attempts at the 4-parameter platforms (bags/golf_wavy, bags/abstract_4d), and a
harder case: the incremental model after ``--holes`` robot failures drawn from itself (every
failure a hole: the acceptance rate falls as they fill the naught Gaussian). Printed per case:
holes K, the acceptance rate Z (Monte Carlo), mean proposals per sample, the wall-clock p50 /
p99 per draw [ms] and the CPU time of the calling thread p50 [ms].

Target: p50 under 5 ms per accepted sample in D = 4.
"""
from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from lff_learner.paramspace.learner import ParameterLearner
from lff_learner.paramspace.models import MODEL_NAMES
from lff_learner.paramspace.sampling import estimate_normaliser
from lff_learner.session import SessionSettings
from lff_sim_bridge.platforms import get_platform

BAGS = Path(__file__).resolve().parents[1] / "bags"
TARGET_MS = 5.0


class _Quiet:
    def info(self, message: str) -> None:
        pass

    def warning(self, message: str) -> None:
        pass


def learner(platform: str, player: str, model: str) -> ParameterLearner:
    space = get_platform(platform).space
    out = ParameterLearner(space, model, _Quiet())
    out.fit(SessionSettings(platform, "multidonut", (str(BAGS / platform / f"player_{player}"),),
                            0, model=model))
    return out


def measure(case: ParameterLearner, draws: int) -> dict[str, float]:
    wall, cpu, proposals = [], [], []
    for trial in range(1, draws + 1):
        c0, w0 = time.thread_time(), time.perf_counter()
        draw = case.draw(trial, 0)
        wall.append(time.perf_counter() - w0)
        cpu.append(time.thread_time() - c0)
        proposals.append(draw.proposals)
    distribution = case.model.distribution()
    z, _ = estimate_normaliser(distribution, 0, 100_000)
    return {"holes": distribution.n_holes, "z": z, "proposals": float(np.mean(proposals)),
            "p50": 1e3 * float(np.median(wall)), "p99": 1e3 * float(np.percentile(wall, 99)),
            "cpu": 1e3 * float(np.median(cpu))}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--draws", type=int, default=1000, help="draws per case")
    parser.add_argument("--holes", type=int, default=500,
                        help="robot failures of the incremental model's hard case")
    parser.add_argument("--player", default="K", help="the shipped player (default K)")
    args = parser.parse_args()
    print(f"{'platform':<12} {'model':<22} {'K':>5} {'Z':>6} {'prop.':>6} {'p50 ms':>8} "
          f"{'p99 ms':>8} {'cpu p50':>8}")
    worst = 0.0
    for platform in ("golf_wavy", "abstract_4d"):
        cases = [(m, learner(platform, args.player, m)) for m in MODEL_NAMES]
        hard = learner(platform, args.player, "incremental")
        for trial in range(1, args.holes + 1):
            hard.model.observe(hard.draw(10_000 + trial, 1).value)
        cases.append((f"incremental +{args.holes}", hard))
        for name, case in cases:
            r = measure(case, args.draws)
            worst = max(worst, r["p50"])
            print(f"{platform:<12} {name:<22} {r['holes']:>5d} {r['z']:>6.3f} "
                  f"{r['proposals']:>6.2f} {r['p50']:>8.3f} {r['p99']:>8.3f} {r['cpu']:>8.3f}",
                  flush=True)
    print(f"largest p50: {worst:.3f} ms ({'within' if worst < TARGET_MS else 'ABOVE'} the "
          f"{TARGET_MS:g} ms target)")


if __name__ == "__main__":
    main()
