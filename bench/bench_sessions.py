#!/usr/bin/env python3
"""Trials to first success: dmm, balanced and mean on FlipUp and Basket, without and with reward.

Usage (after ``source env.sh``)::

    python bench/bench_sessions.py                       # 10 seeds, 30 trials, both tasks
    python bench/bench_sessions.py --tasks flipup --seeds 3 --methods dmm

Each session runs in-process, the same loop the trial manager runs over DDS: fit the learner's
model on the shipped demonstrations (bags/<task>/), then per trial reset the Simulation (seed
``session_seed * 1000 + trial``), stream the policy at 500 Hz on the simulated joint state
(a new policy per trial, seeded like the learner node's), stop the stream by the same
TrialEndRule (the task ends the trial, the commanded speed stays near zero, or 1.5 x the longest
demonstration passes), let the world run with the joint held until the task monitor decides,
and merge the trial's joint positions (sample-and-merge; reward-weighted with the sim's reward in
reward mode). A session stops at the first success or after ``--max-trials``.

Printed per task, method and reward mode: how many of the seeds succeeded within the budget and
the mean +- std of the trials to first success over those, beside the seeds' figures (000 Sect.
4.2: 4.2 trials FlipUp, 6.7 Basket, without reward; Table 1: 4.30 +- 0.48 and 7.67 +- 0.58 with
reward). Our tasks are simulated, not the papers' hardware: compare order and ranking.
``--json FILE`` writes every session's trial list.
"""
from __future__ import annotations

import argparse
import json
import math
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
    from lff_learner.dataset import build_dataset
    from lff_learner.demos import load_demonstrations
    from lff_learner.model import fit_model
    from lff_learner.session import TrialEndDetector, TrialEndRule, trial_seed, update_reward
    from lff_sim_bridge.sim import Simulation
    from lff_sim_bridge.task import get_task

    from lff_learner.nodes.learner import PARAMETERS

    # The learner node's defaults, so in-process sessions are the node's sessions.
    p = {name: default for name, (default, _) in PARAMETERS.items()}
    options = {k: p[k] for k in ("lambda_max", "exploration_norm", "optimizer", "first_step",
                                 "multiway", "alpha")}
    demos, joints = load_demonstrations(bags)
    dataset = build_dataset(demos, smoothing=p["smoothing"], rest_speed=p["rest_speed"])
    model = fit_model(dataset, joints, method, k_range=range(p["k_min"], p["k_max"] + 1),
                      n_init=p["restarts"], random_state=seed, reward_weighted=reward,
                      reg_covar=p["reg_covar"] or None, **options)
    task = get_task(task_name)
    sim = Simulation(task.robot, task, seed=seed)
    columns = [sim.joint_names.index(j) for j in joints]
    trials, trials_on_model = [], 0
    for trial_id in range(1, max_trials + 1):
        sim.reset(seed=seed * 1000 + trial_id)
        policy = model.policy(trial_seed(seed, "trial", model.n_updates,
                                         trials_on_model))
        trials_on_model += 1
        detector = TrialEndDetector(TrialEndRule(model.max_rollout_duration, p["min_speed"],
                                                 p["settle_time"]))
        state = sim.joint_state()
        positions, stamps, exploration = [state.position[columns]], [state.time], []
        previous, hold = None, np.zeros(len(joints))
        while sim.outcome() is None:
            # the learner node's stream: a command per state, the end rule on the state's time
            t = state.time
            velocity, info = policy.velocity(state.position[columns], previous)
            previous = velocity
            exploration.append(info.exploration)
            state = sim.step(velocity)
            positions.append(state.position[columns])
            stamps.append(state.time)
            if detector.update(t, float(np.linalg.norm(velocity))):
                break
        while sim.outcome() is None:  # the world goes on, the joint holds
            state = sim.step(hold)
            positions.append(state.position[columns])
            stamps.append(state.time)
        outcome = sim.outcome()
        trials.append({"trial": trial_id, "success": outcome.success,
                       "failure_mode": outcome.failure_mode, "reward": outcome.reward,
                       "exploration": float(np.mean(exploration))})
        if outcome.success:
            break
        try:
            model = model.update(np.array(positions), np.array(stamps), success=False,
                                 failure_mode=outcome.failure_mode,
                                 reward=update_reward(outcome.reward) if reward else math.nan,
                                 random_state=trial_seed(seed, "update",
                                                         model.n_updates))
            trials_on_model = 0
        except ValueError:  # the trial manager skips a trial the learner refuses to merge
            pass
    first = next((t["trial"] for t in trials if t["success"]), None)
    return {"task": task_name, "method": method, "reward": reward, "seed": seed,
            "first_success": first, "trials": trials}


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
