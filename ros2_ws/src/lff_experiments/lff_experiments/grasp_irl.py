"""``grasp_irl``: [XLZ19]'s Table I (reward MSE) and Fig. 5 (AVD curves) on the simulated grasp::

    experiments run grasp_irl                          # the default size (README: its wall time)
    experiments run grasp_irl --option episodes=600 --seeds 3     # the paper's length

One job per method, object, |D|:|F| ratio and seed: a training set of ``total``
demonstrations at that ratio drawn from the object's shipped bags (``bags/grasp/<object>``,
[XLZ19]'s 120: cuboid 87 successes / 33 failures, mug 76 / 44), then
:func:`lff_learner.irl.training.train` (the methods that use only D get D's part; every method
is scored against all of the object's successful demonstrations). The training set and the
training's seed (networks, exploration) come from a seed shared by every method of one object,
ratio and replication seed (:func:`lff_experiments.seeding.shared_seed`): the rows of a cell
differ in their method alone, and ``--option methods=...`` reproduces a full run's rows. A
job's result names its training set's bags (``train_set``: D and F). The table gives, per method
(Table I's rows) and ratio x object, the final MSE of the relative reward difference [%]
(mean over seeds), then the final AVD and how many final policies' grasps succeeded; the
figure gives AVD against training episodes at 2:1 (Fig. 5), one panel per object. Two rows
of ours come last (methods ``bc`` and ``oracle``, :mod:`lff_learner.irl.yardsticks`): the
policy learner's clone of D alone, and its DDPG on the evaluation reward itself; what the IRL
rows can be measured against. Two more (``demos_d``, ``demos_f``) score the training set's
demonstrations themselves as if each were the policy's trajectory (no training): the MSE of a
person's successful grasp and of a failed one. Their "grasps" cell counts demonstrations.

Options: ``methods``, ``objects``, ``ratios`` (e.g. ``1:1,2:1,4:1``), ``total`` (60: the
largest |Psi| whose 1:1 split the cuboid's 33 failures allow), ``episodes``, ``eval_every``,
``bc_weight`` and ``clone_steps`` (the policy learner's behaviour-cloning terms, additions of
ours shared by every method; 0 and 0 is [XLZ19]'s plain DDPG), ``alpha``, ``beta``, ``beta1``
and ``beta2`` (the PolicyWalk likelihood's coefficients, Eqs. 4, 6 and 14; [XLZ19]'s values
by default; a job's params carry the ones its row uses), ``bags``.
"""
from __future__ import annotations

from pathlib import Path
from typing import Any, Iterator

import numpy as np

from .experiment import Experiment, ExperimentError, JobResult, Option, Reduction
from .registry import register
from .seeding import shared_seed
from .table import Table

RATIOS = {"1:1": (1, 1), "2:1": (2, 1), "4:1": (4, 1)}
OBJECTS = ("cuboid", "mug")
LABELS = {"birlf_a": "BIRLF-A", "birlf": "BIRLF", "birl": "BIRL", "ssirl": "SSIRL",
          "maxent": "MaxEntIRL", "gpirl": "GPIRL",
          # reference rows of ours (lff_learner.irl.yardsticks), last: the paper has none
          "bc": "BC alone (ours)", "oracle": "DDPG on Eq. 15 (ours)",
          "demos_d": "D itself (ours)", "demos_f": "F itself (ours)"}
DEMONSTRATION_ROWS = ("demos_d", "demos_f")
"""Rows that score the training set's demonstrations themselves (no policy, no training)."""
COEFFICIENTS = ("alpha", "beta", "beta1", "beta2")
USES = {"birl": ("alpha",), "birlf": ("alpha", "beta"), "birlf_a": ("beta1", "beta2")}
"""The PolicyWalk likelihood's options each row uses (Eqs. 4, 6 and 14), in its job params
only: the stored results of the rows that do not use an option stay valid when it changes."""
PAPER_MSE = {  # [XLZ19] Table I, % (cuboid, mug) at 1:1, 2:1, 4:1
    "birlf_a": ((0.90, 3.95), (0.72, 2.44), (0.84, 2.53)),
    "birlf": ((1.30, 5.88), (0.78, 3.12), (0.82, 3.93)),
    "birl": ((8.00, 9.67), (7.15, 8.42), (7.20, 9.09)),
    "ssirl": ((2.17, 5.98), (1.15, 5.19), (1.18, 5.26)),
    "maxent": ((4.33, 6.10), (3.99, 5.77), (4.13, 6.04)),
    "gpirl": ((4.81, 7.20), (3.65, 6.29), (3.79, 6.84)),
}


def run_job(params: dict, rng_seed: np.random.SeedSequence) -> dict:
    """Train one method on one training set (module docstring); the training result."""
    from dataclasses import replace

    from lff_learner.irl.agent import AgentConfig
    from lff_learner.irl.demos import load_grasp_demos, split_demos
    from lff_learner.irl.training import TrainConfig, train
    from lff_learner.irl.yardsticks import demonstration_scores

    obj = params["object"]
    demos = load_grasp_demos(f"{params['bags']}/{obj}", obj)
    ratio = RATIOS[params["ratio"]]
    rng = np.random.default_rng(shared_seed(rng_seed, (OBJECTS.index(obj), *ratio,
                                                       params["seed"])))
    successes, failures = split_demos(demos, params["total"], ratio, rng)
    train_set = {"D": [Path(d.name).name for d in successes],
                 "F": [Path(d.name).name for d in failures]}
    if params["method"] in DEMONSTRATION_ROWS:
        scored = successes if params["method"] == "demos_d" else failures
        return {"method": params["method"], "object": obj, "curve": [],
                "final": demonstration_scores(scored, [d for d in demos if d.success]),
                "train_sizes": [len(successes), len(failures)], "train_set": train_set}
    config = TrainConfig(episodes=params["episodes"], eval_every=params["eval_every"],
                         clone_steps=params["clone_steps"],
                         agent=replace(AgentConfig(), bc_weight=params["bc_weight"]),
                         **{name: params[name] for name in COEFFICIENTS if name in params})
    result = train(params["method"], obj, successes, failures,
                   [d for d in demos if d.success], config, int(rng.integers(2 ** 31)))
    result.pop("config")
    return {**result, "train_set": train_set}


def _list(options: dict, name: str, allowed) -> list[str]:
    values = [v.strip() for v in str(options[name]).split(",") if v.strip()]
    bad = [v for v in values if v not in allowed]
    if not values or bad:
        raise ExperimentError(f"option {name!r} must list some of {', '.join(allowed)}; got "
                              f"{options[name]!r}")
    return values


def make_jobs(options: dict[str, Any], seeds: list[int]) -> Iterator[tuple[str, dict]]:
    """One job per method, object, ratio and seed: keys ``<method>-<object>-<d>to<f>-s<seed>``."""
    methods = _list(options, "methods", LABELS)
    objects = _list(options, "objects", OBJECTS)
    ratios = _list(options, "ratios", RATIOS)
    for name in ("total", "episodes", "eval_every"):
        if options[name] < 1:
            raise ExperimentError(f"option {name!r} must be >= 1, got {options[name]}")
    for name in COEFFICIENTS:  # the option parser has refused non-finite values
        if options[name] < 0.0 or (name == "alpha" and options[name] == 0.0):
            raise ExperimentError(f"option {name!r} must be {'> 0' if name == 'alpha' else '>= 0'}"
                                  f", got {options[name]}")
    for method in methods:
        for obj in objects:
            for ratio in ratios:
                for seed in seeds:
                    params = {
                        "method": method, "object": obj, "ratio": ratio, "seed": seed,
                        "total": options["total"], "episodes": options["episodes"],
                        "eval_every": options["eval_every"],
                        "bc_weight": options["bc_weight"],
                        "clone_steps": options["clone_steps"], "bags": options["bags"]}
                    params.update({name: options[name] for name in USES.get(method, ())})
                    yield f"{method}-{obj}-{ratio.replace(':', 'to')}-s{seed}", params


def _grasps(final: dict) -> tuple[int, int]:
    """(successful grasps, grasps) of a job: its final policy's one, or a demonstration row's."""
    if "trials" in final:
        return final["grasped"], final["trials"]
    return int(final["success"]), 1


def reduce(results: list[JobResult], options: dict[str, Any]) -> Reduction:
    """Table I (MSE, AVD, successes per cell) and Fig. 5 (AVD curves at 2:1)."""
    from matplotlib.figure import Figure

    cells: dict[tuple, list[dict]] = {}
    for r in results:
        p = r.job.params
        cells.setdefault((p["method"], p["ratio"], p["object"]), []).append(r.result)
    methods = list(dict.fromkeys(r.job.params["method"] for r in results))
    ratios = list(dict.fromkeys(r.job.params["ratio"] for r in results))
    objects = list(dict.fromkeys(r.job.params["object"] for r in results))
    columns = ["method"]
    for ratio in ratios:
        for obj in objects:
            columns += [f"{ratio} {obj} MSE %", f"{ratio} {obj} paper %",
                        f"{ratio} {obj} AVD", f"{ratio} {obj} grasps"]
    rows = []
    for method in methods:
        row: list = [LABELS[method]]
        for ratio in ratios:
            for obj in objects:
                items = cells.get((method, ratio, obj), [])
                finals = [i["final"] for i in items]
                paper = PAPER_MSE[method][list(RATIOS).index(ratio)][
                    OBJECTS.index(obj)] if method in PAPER_MSE else None
                grasped, trials = np.sum([_grasps(f) for f in finals], axis=0, dtype=int)
                row += [float(np.mean([f["mse"] for f in finals])), paper,
                        float(np.mean([f["avd"] for f in finals])), f"{grasped}/{trials}"]
        rows.append(row)
    figure = Figure(figsize=(10, 4), layout="constrained")
    ratio = "2:1" if "2:1" in ratios else ratios[0]
    for k, obj in enumerate(objects):
        ax = figure.add_subplot(1, len(objects), k + 1)
        for method in methods:
            items = cells.get((method, ratio, obj), [])
            if not items or not items[0]["curve"]:  # no curve: a row of demonstrations
                continue
            episodes = [c["episode"] for c in items[0]["curve"]]
            avd = np.mean([[c["avd"] for c in i["curve"]] for i in items], axis=0)
            ax.plot(episodes, avd, marker="o", ms=3, label=LABELS[method])
        ax.set_title(f"{obj}, |D|:|F| = {ratio}")
        ax.set_xlabel("training episodes")
        ax.set_ylabel("AVD (Eq. 15 returns)")
        ax.axhline(0.0, color="0.4", lw=0.8)
        ax.legend(fontsize="small")
    return Reduction(Table(columns, rows, float_format=".3g"), figure)


EXPERIMENT = register(Experiment(
    name="grasp_irl",
    description="[XLZ19] Table I and Fig. 5: BIRLF, BIRLF-A and the baselines on the "
                "simulated Baxter grasp (reward MSE, AVD) over |D|:|F| ratios.",
    job_function=run_job, make_jobs=make_jobs, reduce=reduce,
    options={
        "methods": Option(",".join(LABELS), "comma-separated methods (Table I's rows)"),
        "objects": Option("cuboid,mug", "comma-separated objects"),
        "ratios": Option("1:1,2:1,4:1", "comma-separated |D|:|F| ratios"),
        "total": Option(60, "|Psi|, the training set's size at every ratio"),
        "episodes": Option(10, "training episodes per job ([XLZ19]: 600)"),
        "eval_every": Option(2, "episodes between two AVD points"),
        "bc_weight": Option(2.5, "the actor's behaviour-cloning weight (ours; 0: plain DDPG)"),
        "clone_steps": Option(500, "behaviour-cloning steps before training (ours; 0: none)"),
        "alpha": Option(1.0, "PolicyWalk: the demonstrations' confidence alpha (Eq. 6)"),
        "beta": Option(1e2, "BIRLF: the potential's coefficient beta (Eq. 6)"),
        "beta1": Option(1e2, "BIRLF-A: beta1 (Eq. 14)"),
        "beta2": Option(1e3, "BIRLF-A: beta2 at the start, annealed to beta1 (Eq. 14)"),
        "bags": Option("bags/grasp", "directory of <object>/ bag directories"),
    },
    default_seeds=1,
))
