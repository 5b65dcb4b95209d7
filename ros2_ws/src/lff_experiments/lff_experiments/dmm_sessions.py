"""``dmm_sessions``: [GB12] Sect. 4.2-4.3, learning FlipUp and Basket from two failed
demonstrations per training set, in simulation::

    experiments run dmm_sessions                          # every set, 5 seeds each
    experiments run dmm_sessions --option tasks=flipup --option methods=dmm --seeds 2
    experiments run dmm_sessions --option methods=dmm,power --option rewards=on   # Table 1

One job is one learning session (:func:`lff_learner.inprocess.run_session`: the trial
manager's session without DDS, the sim's verdict labelling every trial) on one training set
(the bags of one demonstrator, :mod:`lff_common.bags.sets`), with one method, reward off or on
(the sim's reward weighting the trials, Sect. 4.3), until the first success or ``budget``
trials. The session's seed comes from the job's seed.

The table has one row per task, method and reward: the sessions that succeeded, the sets
every one of whose sessions succeeded, the mean +- std of the trials to success over the
successful sessions, the median with a failed session counted as budget + 1, and what the
trials did to the robot: the successes whose trial the learner had stopped at the edge of the
demonstrated region (the task then succeeded on the momentum), the largest commanded
|velocity| / limit any trial asked for (the
stream bounds what it sends to 1), the farthest any trial got outside the demonstrated
region [rad], and the trials ended by leaving it. ``paper`` is [GB12]'s figure for the DMM
(no reward: 4.2 FlipUp, 6.7 Basket; reward, Table 1: 4.30 +- 0.48, 7.67 +- 0.58) and for
PoWER (Table 1: 4.60 +- 2.17, 11.00 +- 5.29). The figure shows each session's trials to success
by training set.

Methods: ``dmm``, ``balanced`` (Balanced Mean, [GB11]) and ``mean`` (the GMR mean) as the
learner serves them by default; ``dmm_spread`` is the DMM with the extension beyond the papers
that sets its covariance floor from the spread between the demonstrations
(``floor_from: demonstrations``); ``dmm_path`` the DMM with the other extension, points weighted
by the path they cover instead of one per time step (``point_weights: path``), against the
weight a slow demonstration gains by its many points; ``power`` is PoWER over the DMM's
mixture ([GB12] Sect. 4.3, :mod:`lff_learner.power`), which weighs attempts by their reward and
so runs with rewards on only.
"""
from __future__ import annotations

import time
from typing import Any, Iterator

import numpy as np

from .experiment import Experiment, ExperimentError, JobResult, Option, Reduction
from .options import chosen_sets, names
from .registry import register
from .table import Table

METHODS = {"dmm": ("dmm", {}), "balanced": ("balanced", {}), "mean": ("mean", {}),
           "dmm_spread": ("dmm", {"floor_from": "demonstrations"}),
           "dmm_path": ("dmm", {"point_weights": "path"}), "power": ("power", {})}
"""Method name in the table -> (the learner's method, its parameter overrides)."""

PAPER = {("dmm", "flipup", False): "4.2", ("dmm", "basket", False): "6.7",
         ("dmm", "flipup", True): "4.30 +- 0.48", ("dmm", "basket", True): "7.67 +- 0.58",
         ("power", "flipup", True): "4.60 +- 2.17", ("power", "basket", True): "11.00 +- 5.29"}
"""[GB12]'s trials to success of the DMM (Sect. 4.2 and Table 1) and of PoWER (Table 1)."""
REWARD_ONLY = ("power",)
"""Methods that need the trials' rewards."""

TASKS = ("flipup", "basket")


def run_job(params: dict, rng_seed: np.random.SeedSequence) -> dict:
    """One learning session.

    Parameters
    ----------
    params : ``task``, ``set``, ``method`` (a key of :data:`METHODS`), ``reward`` (bool),
        ``bags`` (the set's bag directories), ``budget`` (trials), ``seed`` (the replication,
        for the table only)
    rng_seed : the job's seed: the session's seed is drawn from it

    Returns
    -------
    dict
        ``first_success`` (0: none), ``trials``, per trial its ``modes`` (failure mode, "" for
        the success), ``peaks`` (peak commanded speed [rad/s]), ``excursions`` [rad] and
        ``left`` (whether it left the demonstrated region), and over the session
        ``peak_limit_fraction``, ``max_excursion`` [rad], ``left_region`` (trials),
        ``session_seed``, ``message``, ``seconds``
    """
    import logging

    from lff_learner.inprocess import run_session
    from lff_learner.stream import LEFT_REGION

    started = time.perf_counter()
    session_seed = int(rng_seed.generate_state(1)[0] % 2**31)
    method, overrides = METHODS[params["method"]]
    summaries = []
    log = logging.getLogger("lff_experiments.dmm_sessions")
    log.setLevel(logging.WARNING)
    result = run_session(params["task"], method, params["bags"], seed=session_seed,
                         max_trials=params["budget"], reward_mode=params["reward"],
                         learner=dict(overrides), log=log,
                         on_trial=lambda record, summary: summaries.append(summary))
    return {"first_success": result.first_success, "trials": len(result.records),
            "modes": [r.failure_mode for r in result.records],
            "peaks": [s.peak_speed for s in summaries],
            "excursions": [s.max_excursion for s in summaries],
            "left": [s.stop_reason.startswith(LEFT_REGION) for s in summaries],
            "peak_limit_fraction": max((s.peak_limit_fraction for s in summaries), default=0.0),
            "max_excursion": max((s.max_excursion for s in summaries), default=0.0),
            "left_region": sum(s.stop_reason.startswith(LEFT_REGION) for s in summaries),
            "session_seed": session_seed, "status": int(result.status),
            "message": result.message, "seconds": time.perf_counter() - started}


def make_jobs(options: dict[str, Any], seeds: list[int]) -> Iterator[tuple[str, dict]]:
    """Task-, set-, method-, reward-, then seed-major: keys ``<task>-<set>-<method>-<reward>-s<seed>``."""
    if options["budget"] < 1:
        raise ExperimentError(f"option 'budget' must be >= 1 trial, got {options['budget']}")
    methods = names(options["methods"], "methods", tuple(METHODS))
    rewards = [name == "on" for name in names(options["rewards"], "rewards", ("off", "on"))]
    unrewarded = sorted(set(methods) & set(REWARD_ONLY))
    if unrewarded and not all(rewards):
        raise ExperimentError(f"option 'rewards' must be 'on' for method(s) "
                              f"{', '.join(unrewarded)}, which weigh trials by their reward")
    for task in names(options["tasks"], "tasks", TASKS):
        for name, bags in chosen_sets(options, task).items():
            for method in methods:
                for reward in rewards:
                    for seed in seeds:
                        yield (f"{task}-{name}-{method}-{'on' if reward else 'off'}-s{seed}",
                               {"task": task, "set": name, "method": method, "reward": reward,
                                "bags": bags, "budget": options["budget"], "seed": seed})


def _mean_std(values: list[int]) -> str:
    if not values:
        return "-"
    if len(values) == 1:
        return f"{values[0]:.2f}"
    return f"{np.mean(values):.2f} +- {np.std(values, ddof=1):.2f}"


def reduce(results: list[JobResult], options: dict[str, Any]) -> Reduction:
    """One row per task, method and reward (module notes); the figure by training set."""
    from matplotlib.figure import Figure

    groups: dict[tuple[str, str, bool], list[JobResult]] = {}
    for r in results:
        p = r.job.params
        groups.setdefault((p["task"], p["method"], p["reward"]), []).append(r)
    rows = []
    tasks = list(dict.fromkeys(k[0] for k in groups))
    figure = Figure(figsize=(6.4, 2.8 * len(tasks)), layout="constrained")
    axes = figure.subplots(len(tasks), 1, squeeze=False)[:, 0]
    # one column offset and colour per method and reward, the same in every task's panel
    series = list(dict.fromkeys(f"{k[1]}, reward {'on' if k[2] else 'off'}" for k in groups))
    colors = {label: f"C{i % 10}" for i, label in enumerate(series)}
    for (task, method, reward), items in groups.items():
        budget = items[0].job.params["budget"]
        firsts = [i.result["first_success"] for i in items]
        wins = [f for f in firsts if f]
        by_set: dict[str, list[int]] = {}
        for i in items:
            by_set.setdefault(i.job.params["set"], []).append(i.result["first_success"])
        solved = sum(all(f for f in fs) for fs in by_set.values())
        counted = [f if f else budget + 1 for f in firsts]
        # a success whose stream the envelope had ended: the arm stopped at the region's edge
        cut = sum(i.result["left"][i.result["first_success"] - 1] for i in items
                  if i.result["first_success"])
        rows.append([task, method, "on" if reward else "off", len(by_set), len(items),
                     len(wins), cut, solved, _mean_std(wins), float(np.median(counted)),
                     max(i.result["peak_limit_fraction"] for i in items),
                     max(i.result["max_excursion"] for i in items),
                     sum(i.result["left_region"] for i in items),
                     sum(i.result["trials"] for i in items),
                     PAPER.get((method, task, reward), "")])
        ax = axes[tasks.index(task)]
        names = list(by_set)
        label = f"{method}, reward {'on' if reward else 'off'}"
        offset = (series.index(label) - (len(series) - 1) / 2) * min(0.12, 0.8 / len(series))
        ax.plot([names.index(i.job.params["set"]) + offset for i in items], counted, "o",
                ms=3.5, label=label, color=colors[label])
        ax.set_xlim(-0.5, len(names) - 0.5)
        ax.set_xticks(range(len(names)), names, rotation=45, fontsize="small")
        ax.axhline(budget + 1, color="0.6", lw=0.8, ls=":")
        ax.set_ylabel("trials to success")
        ax.set_title(f"{task} (dotted: no success in {budget} trials)", fontsize="medium")
    for ax in axes:
        ax.legend(fontsize="x-small", ncol=2)
    table = Table(["task", "method", "reward", "sets", "sessions", "successes",
                   "of them left the region", "sets solved",
                   "trials to success", "median (failure = budget + 1)",
                   "largest asked |v| / limit (sent <= 1)", "largest excursion [rad]",
                   "trials left region", "trials", "paper ([GB12])"], rows,
                  float_format=".3g")
    return Reduction(table, figure)


EXPERIMENT = register(Experiment(
    name="dmm_sessions",
    description="[GB12] Sect. 4.2-4.3: learning sessions on every training set of FlipUp and "
                "Basket, DMM against Balanced Mean, the GMR mean and PoWER, reward off and "
                "on.",
    job_function=run_job,
    make_jobs=make_jobs,
    reduce=reduce,
    options={
        "tasks": Option("flipup,basket", "comma-separated tasks"),
        "methods": Option("dmm,balanced,mean", f"comma-separated methods of "
                                               f"{', '.join(METHODS)}"),
        "rewards": Option("off,on", "reward weighting of the trials: off, on or both"),
        "sets": Option("", "comma-separated training sets (empty: every set of each task)"),
        "budget": Option(30, "trials per session before it counts as a failure"),
        "bags_dir": Option("", "where the training sets are (empty: $LFF_ROOT/bags)"),
    },
    default_seeds=5,
))
