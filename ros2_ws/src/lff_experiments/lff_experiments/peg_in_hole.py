"""``peg_in_hole``: [HDM20] Table I and Fig. 7, PETS on the UR5 peg-in-hole with a compliant
wrist under three conditions: references from successful and failed demonstrations, from
successful ones only, and none (the hole's position)::

    experiments run peg_in_hole                          # 3 conditions x 10 seeds x 10 episodes
    experiments run peg_in_hole --seeds 3 --option episodes=5
    experiments run peg_in_hole --option reference=pose --out results/peg_in_hole_pose

Each job is one learning session (:func:`lff_learner.pets_session.run_session`) on the shipped
device demonstrations (``bags/peg_in_hole``, or ``--option bags=DIR``): one exploration
episode, then ``episodes`` learning episodes. A session succeeds when its last episode inserts
the peg ([HDM20] counts a session a success when the learned strategy inserts it). The table
gives the successes of 10 beside [HDM20]'s 8, 5 and 0; the figure, like Fig. 7, the mean
absolute x-y-z error (norm) and z error at the end of each learning episode over the sessions,
with their standard deviations. ``reference=pose`` makes the references and the reward follow
the device's pose (the tip and the peg's top) instead of the tip alone
(:class:`~lff_learner.pets_session.PetsSettings`). Job keys: ``<condition>-s<seed>``, with
``reference=pose`` ``<condition>-pose-s<seed>``, with another ``force_limit`` (the protective
stop, 150 N) ``<condition>-f<N>-s<seed>``.
"""
from __future__ import annotations

from pathlib import Path
from typing import Any, Iterator

import numpy as np

from .experiment import Experiment, ExperimentError, JobResult, Option, Reduction
from .options import bags_dir
from .registry import register
from .table import Table

CONDITIONS = ("success_failure", "success_only", "no_demo")
REFERENCES = ("tip", "pose")
FORCE_LIMIT = 150.0
"""PetsSettings.force_limit's default [N]."""
"""lff_learner.reference.REFERENCES (not imported here: the job imports the learner)."""
PAPER = {"success_failure": "8/10", "success_only": "5/10", "no_demo": "0/10"}
LABELS = {"success_failure": "success and failure", "success_only": "success only",
          "no_demo": "no demo"}


def _default_bags() -> str:
    return str(bags_dir("") / "peg_in_hole")


def run_job(params: dict, rng_seed: Any) -> dict:
    """One PETS session; ``params``: condition, seed, episodes, bags (a directory), reference
    (absent: ``tip``), force_limit (absent: :data:`FORCE_LIMIT`). The session's seed is the replication seed, the same for the three
    conditions (paired sessions, as [HDM20]'s 10 seeds), so ``rng_seed`` is not used."""
    from lff_learner.pets_session import PetsSettings, run_session

    bags = sorted(str(p) for p in Path(params["bags"]).iterdir() if p.is_dir())
    settings = PetsSettings(episodes=params["episodes"],
                            reference=params.get("reference", "tip"),
                            force_limit=params.get("force_limit", FORCE_LIMIT))
    results = run_session(params["condition"], bags, seed=params["seed"], settings=settings)
    return {"episodes": [{"index": r.index, "explore": r.explore, "success": r.success,
                          "failure_mode": r.failure_mode, "error": list(r.error),
                          "steps": r.steps, "wall": r.wall, "note": r.note, "tilt": r.tilt,
                          "deflection": list(r.deflection), "push": r.push}
                         for r in results]}


def make_jobs(options: dict[str, Any], seeds: list[int]) -> Iterator[tuple[str, dict]]:
    if options["episodes"] < 1:
        raise ExperimentError(f"option 'episodes' must be >= 1, got {options['episodes']}")
    conditions = [c.strip() for c in options["conditions"].split(",") if c.strip()]
    unknown = [c for c in conditions if c not in CONDITIONS]
    if unknown or not conditions:
        raise ExperimentError(f"option 'conditions' must list some of {', '.join(CONDITIONS)}; "
                              f"got {options['conditions']!r}")
    if options["reference"] not in REFERENCES:
        raise ExperimentError(f"option 'reference' must be one of {', '.join(REFERENCES)}; "
                              f"got {options['reference']!r}")
    bags = options["bags"] or _default_bags()
    if not options["force_limit"] > 0:
        raise ExperimentError(f"option 'force_limit' must be > 0 N, got {options['force_limit']}")
    # Options at their defaults stay out of the jobs' params and keys.
    extra = {}
    if options["reference"] != "tip":
        extra["reference"] = options["reference"]
    if options["force_limit"] != FORCE_LIMIT:
        extra["force_limit"] = float(options["force_limit"])
    tag = "".join(f"-{v}" if k == "reference" else f"-f{v:g}" for k, v in extra.items())
    for condition in conditions:
        for seed in seeds:
            yield f"{condition}{tag}-s{seed}", {"condition": condition, "seed": seed,
                                                "episodes": options["episodes"], "bags": bags,
                                                **extra}


def reduce(results: list[JobResult], options: dict[str, Any]) -> Reduction:
    from matplotlib.figure import Figure

    by: dict[str, list[list[dict]]] = {}
    for r in results:
        learned = [e for e in r.result["episodes"] if not e["explore"]]
        by.setdefault(r.job.params["condition"], []).append(learned)
    rows = []
    figure = Figure(figsize=(9.0, 3.6), layout="constrained")
    ax_xyz, ax_z = figure.add_subplot(1, 2, 1), figure.add_subplot(1, 2, 2)
    colours = {"success_failure": "tab:green", "success_only": "tab:blue",
               "no_demo": "yellowgreen"}
    for condition, sessions in by.items():
        final = [s[-1]["success"] for s in sessions]
        ever = [any(e["success"] for e in s) for s in sessions]
        errors = np.array([[e["error"] for e in s] for s in sessions])      # (S, E, 3)
        xyz = np.linalg.norm(errors, axis=-1)
        z = np.abs(errors[..., 2])
        rows.append([LABELS[condition], f"{sum(final)}/{len(final)}", PAPER[condition],
                     f"{sum(ever)}/{len(ever)}", float(xyz[:, -1].mean()),
                     float(z[:, -1].mean())])
        episodes = np.arange(1, errors.shape[1] + 1)
        for ax, values in ((ax_xyz, xyz), (ax_z, z)):
            ax.errorbar(episodes, values.mean(0), yerr=values.std(0), capsize=3, marker="o",
                        ms=3, color=colours[condition], label=LABELS[condition])
    for ax, what in ((ax_xyz, "x-y-z"), (ax_z, "z")):
        ax.set_xlabel("episode")
        ax.set_ylabel(f"|{what} error| at the episode's end [mm]")
        ax.set_xticks(range(1, len(episodes) + 1))
    ax_xyz.legend(fontsize="small")
    figure.suptitle("PETS on the UR5 peg-in-hole (mean and std over the sessions)")
    table = Table(["condition", "success rate", "[HDM20] Table I", "any episode inserted",
                   "final |x-y-z error| [mm]", "final |z error| [mm]"], rows)
    return Reduction(table, figure)


EXPERIMENT = register(Experiment(
    name="peg_in_hole",
    description="[HDM20] Table I and Fig. 7: PETS on the UR5 peg-in-hole with references "
                "from successful and failed demonstrations, successful ones only, or none.",
    job_function=run_job, make_jobs=make_jobs, reduce=reduce,
    options={"conditions": Option(",".join(CONDITIONS), "comma-separated conditions"),
             "episodes": Option(10, "learning episodes per session ([HDM20]: 10)"),
             "reference": Option("tip", "what the references and the reward follow: tip, or "
                                        "pose (the tip and the peg's top)"),
             "force_limit": Option(FORCE_LIMIT, "the controller's protective stop on the tool "
                                                "force [N]"),
             "bags": Option("", "directory of the device demonstrations (default: "
                                "$LFF_ROOT/bags/peg_in_hole)")},
    default_seeds=10,
))
