#!/usr/bin/env python3
"""Speed and memory of the grasp IRL (lff_learner.irl): PolicyWalk iterations per second,
training wall time per episode, the grasp sim's decision steps per second, peak memory.

Usage (after ``source env.sh``)::

    python bench/bench_irl.py                    # 20 training episodes per method, cuboid, 2:1
    python bench/bench_irl.py --episodes 40 --methods birlf,birlf_a

Each method trains once on the shipped cuboid bags (|Psi| = 60 at 2:1, the experiment's
defaults otherwise) in this process; printed per method: its wall time, seconds per training
episode, PolicyWalk's iterations per second (BIRLF, BIRLF-A, BIRL: one iteration = a proposal,
its policy iteration and its acceptance test) and the process's peak resident memory so far.
First, the grasp episode alone: decision steps per second of the in-process sim (100 Hz,
5 substeps) under the scripted teleoperator.
"""
from __future__ import annotations

import argparse
import resource
import time
from pathlib import Path

import numpy as np

from lff_learner.irl.demos import load_grasp_demos, split_demos
from lff_learner.irl.training import METHODS, TrainConfig, train
from lff_sim_bridge.grasping import GraspEnv

ROOT = Path(__file__).resolve().parent.parent


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--episodes", type=int, default=20)
    ap.add_argument("--methods", default=",".join(METHODS))
    args = ap.parse_args()
    env = GraspEnv("cuboid")
    demos = load_grasp_demos(ROOT / "bags" / "grasp" / "cuboid", "cuboid")
    # the grasp episode alone: replay the first demonstration's actions
    actions = demos[0].actions
    t0 = time.perf_counter()
    steps = 0
    for _ in range(5):
        record = env.rollout(lambda s, k: actions[min(k, len(actions) - 1)], validate=False)
        steps += len(record.actions)
    print(f"grasp sim: {steps / (time.perf_counter() - t0):.0f} decision steps/s "
          f"(0.1 s of sim each)")
    successes, failures = split_demos(demos, 60, (2, 1), np.random.default_rng(0))
    evaluation = [d for d in demos if d.success]
    print(f"{'method':<9} {'wall s':>7} {'s/episode':>10} {'walk it/s':>10} {'peak MiB':>9}")
    for method in args.methods.split(","):
        result = train(method, "cuboid", successes, failures, evaluation,
                       TrainConfig(episodes=args.episodes, eval_every=args.episodes), seed=0)
        walk = result["walk"].get("iterations_per_s")
        print(f"{method:<9} {result['seconds']:7.1f} {result['seconds'] / args.episodes:10.2f} "
              f"{'-' if walk is None else f'{walk:.2f}':>10} "
              f"{resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024:9.0f}", flush=True)


if __name__ == "__main__":
    main()
