#!/usr/bin/env python3
"""Trials to first success: dmm, balanced and mean on FlipUp and Basket, without and with reward.

Usage (after ``source env.sh``)::

    python bench/bench_sessions.py                       # 10 seeds, 30 trials, both tasks
    python bench/bench_sessions.py --tasks flipup --seeds 3 --methods dmm

Each session runs in process (lff_learner.inprocess.run_session): the trial manager's session
runner with the learner node's defaults over a Simulation instead of DDS, so a seed gives the
trials the nodes give. A session stops at the first success or after ``--max-trials``.

Printed per task, method and reward mode: how many of the seeds succeeded within the budget and
the mean +- std of the trials to first success over those, beside the seeds' figures ([GB12]
Sect. 4.2: 4.2 trials FlipUp, 6.7 Basket, without reward; Table 1: 4.30 +- 0.48 and 7.67 +- 0.58
with reward). Our tasks are simulated, not the papers' hardware: compare order and ranking.
``--json FILE`` writes every session's trial list.
"""
from __future__ import annotations

import argparse
import json
import multiprocessing
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
PAPER = {("flipup", False): "4.2 (10 sets)", ("basket", False): "6.7 (3 sets)",
         ("flipup", True): "4.30 +- 0.48", ("basket", True): "7.67 +- 0.58"}


def session(task_name: str, method: str, reward: bool, seed: int, max_trials: int,
            bags: list[str]) -> dict:
    from lff_learner.inprocess import run_session

    result = run_session(task_name, method, bags, seed=seed, max_trials=max_trials,
                         reward_mode=reward, log=_QuietLog())
    trials = [{"trial": r.trial_id, "success": r.success, "failure_mode": r.failure_mode,
               "reward": r.reward, "exploration": e}
              for r, e in zip(result.records, result.exploration)]
    return {"task": task_name, "method": method, "reward": reward, "seed": seed,
            "first_success": result.first_success or None, "trials": trials}


class _QuietLog:
    """The sessions' log, dropped: the table is what this benchmark prints."""

    def info(self, message: str) -> None:
        pass

    def warning(self, message: str) -> None:
        pass


def _run(args: tuple) -> dict:
    return session(*args)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--tasks", nargs="+", default=["flipup", "basket"])
    ap.add_argument("--methods", nargs="+", default=["dmm", "balanced", "mean"])
    ap.add_argument("--rewards", nargs="+", choices=["off", "on"], default=["off", "on"])
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--max-trials", type=int, default=30)
    ap.add_argument("--processes", type=int, default=2)
    ap.add_argument("--bags-dir", type=Path, default=ROOT / "bags",
                    help="demonstrations: <bags-dir>/<task>/<bag>/ (default: the shipped bags)")
    ap.add_argument("--json", type=Path)
    args = ap.parse_args()
    jobs = []
    for task in args.tasks:
        bags = sorted(str(p.parent) for p in (args.bags_dir / task).glob("*/metadata.yaml"))
        if not bags:
            sys.exit(f"no demonstrations in {args.bags_dir / task}/")
        for method in args.methods:
            for reward in args.rewards:
                for seed in range(1, args.seeds + 1):
                    jobs.append((task, method, reward == "on", seed, args.max_trials, bags))
    t0 = time.monotonic()
    with multiprocessing.get_context("spawn").Pool(args.processes) as pool:
        results = []
        for i, result in enumerate(pool.imap(_run, jobs), start=1):
            results.append(result)
            print(f"\r{i}/{len(jobs)} sessions ({time.monotonic() - t0:.0f} s)", end="",
                  file=sys.stderr, flush=True)
    print(file=sys.stderr)
    print(f"Trials to first success, {args.seeds} seeds, budget {args.max_trials} "
          f"({time.monotonic() - t0:.0f} s)")
    print(f"{'task':<8}{'method':<10}{'reward':<8}{'succeeded':>10}{'mean +- std':>16}"
          f"{'seeds (trials)':>40}   paper (dmm)")
    for task in args.tasks:
        for method in args.methods:
            for reward in (r == "on" for r in args.rewards):
                group = [r for r in results if (r["task"], r["method"], r["reward"]) ==
                         (task, method, reward)]
                firsts = [r["first_success"] for r in group if r["first_success"]]
                stat = (f"{np.mean(firsts):.2f} +- {np.std(firsts, ddof=1) if len(firsts) > 1 else 0:.2f}"
                        if firsts else "-")
                per_seed = " ".join(str(r["first_success"] or "x") for r in group)
                paper = PAPER[(task, reward)] if method == "dmm" else ""
                print(f"{task:<8}{method:<10}{'on' if reward else 'off':<8}"
                      f"{len(firsts):>5}/{len(group):<4}{stat:>16}{per_seed:>40}   {paper}")
    if args.json:
        args.json.write_text(json.dumps(results, indent=1))


if __name__ == "__main__":
    main()
