#!/usr/bin/env python3
"""Speed and memory of the grasp IRL (lff_learner.irl): training time per episode as grasp_irl
runs it, PolicyWalk iterations per second, the grasp sim's decision steps per second, peak
memory, and the paper-size experiment's estimated wall time.

Usage (after ``source env.sh``)::

    python bench/bench_irl.py                    # 20 training episodes per method, cuboid, 2:1
    python bench/bench_irl.py --episodes 40 --methods birlf,birlf_a

Each method trains once on the shipped cuboid bags (|Psi| = 60 at 2:1) with the grasp_irl
experiment's default options (behaviour cloning, an evaluation every ``eval_every`` episodes)
in this process; printed per method: its wall time, the time before the training episodes
(behaviour cloning, the warm-up updates), the training episodes' wall and CPU time per episode
(evaluation rollouts included, from the end of episode 1 to the end of the last),
PolicyWalk's iterations per second (BIRLF, BIRLF-A, BIRL: one iteration = a proposal, its
policy iteration and its acceptance test) and the process's peak resident memory so far. Last,
the paper-size ``experiments run grasp_irl --option episodes=600`` (36 jobs, each method's six
taking its cuboid 2:1 time) in CPU hours and in wall time on ``--workers`` workers with a core
each. First, the grasp episode alone: decision steps per second of the in-process sim (100 Hz,
5 substeps) under the scripted teleoperator.
"""
from __future__ import annotations

import argparse
import resource
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from lff_experiments.grasp_irl import EXPERIMENT
from lff_learner.irl.agent import AgentConfig
from lff_learner.irl.demos import load_grasp_demos, split_demos
from lff_learner.irl.training import METHODS, TrainConfig, train
from lff_sim_bridge.grasping import GraspEnv

ROOT = Path(__file__).resolve().parent.parent
PAPER_EPISODES = 600
JOBS_PER_METHOD = 6
"""grasp_irl's jobs per method and seed: 2 objects x 3 ratios."""


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--episodes", type=int, default=20)
    ap.add_argument("--methods", default=",".join(METHODS))
    ap.add_argument("--workers", type=int, default=2, help="for the paper-size estimate")
    args = ap.parse_args()
    if args.episodes < 2:
        ap.error("--episodes must be >= 2 (the time per episode is taken after the first)")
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
    option = {name: o.default for name, o in EXPERIMENT.options.items()}
    successes, failures = split_demos(demos, option["total"], (2, 1), np.random.default_rng(0))
    evaluation = [d for d in demos if d.success]
    config = TrainConfig(episodes=args.episodes, eval_every=option["eval_every"],
                         clone_steps=option["clone_steps"],
                         agent=replace(AgentConfig(), bc_weight=option["bc_weight"]))
    print(f"grasp_irl's defaults: eval_every {config.eval_every}, clone_steps "
          f"{config.clone_steps}, bc_weight {config.agent.bc_weight}; {args.episodes} episodes")
    print(f"{'method':<9} {'wall s':>7} {'start s':>8} {'ms/episode':>11} {'CPU ms/ep':>10} "
          f"{'walk it/s':>10} {'peak MiB':>9}")
    job_hours = 0.0
    methods = args.methods.split(",")
    for method in methods:
        marks: dict[int, tuple[float, float]] = {}
        start = time.perf_counter()
        result = train(method, "cuboid", successes, failures, evaluation, config, seed=0,
                       progress=lambda episode, _scores: marks.setdefault(
                           episode, (time.perf_counter(), time.process_time())))
        (w1, c1), (wn, cn) = marks[1], marks[max(marks)]
        per_episode, cpu_per_episode = (wn - w1) / (max(marks) - 1), (cn - c1) / (max(marks) - 1)
        before = w1 - start - per_episode
        job_hours += JOBS_PER_METHOD * (before + PAPER_EPISODES * per_episode) / 3600.0
        walk = result["walk"].get("iterations_per_s")
        print(f"{method:<9} {result['seconds']:7.1f} {before:8.1f} {1000 * per_episode:11.0f} "
              f"{1000 * cpu_per_episode:10.0f} {'-' if walk is None else f'{walk:.2f}':>10} "
              f"{resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024:9.0f}", flush=True)
    print(f"paper size ({PAPER_EPISODES} episodes, {JOBS_PER_METHOD * len(methods)} jobs of "
          f"{', '.join(methods)}): {job_hours:.1f} CPU hours, {job_hours / args.workers:.1f} h "
          f"on {args.workers} workers")


if __name__ == "__main__":
    main()
