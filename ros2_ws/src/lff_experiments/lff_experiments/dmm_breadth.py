"""``dmm_breadth``: how widely each method explores ([GB11] Sect. V, Fig. 5)::

    experiments run dmm_breadth                  # every training set of FlipUp and Basket
    experiments run dmm_breadth --option tasks=flipup --option sets=person01

[GB11] shows the spread of 10 trajectories each method generates from the same two failed
demonstrations, every generated trajectory assigned to one class and merged before the next
(so the spread comes from the method and from what it learns). One job does that for one
training set and one method, without the sim: the learner's trial stream (the robot's limits,
the demonstrated region, the end rule) commands a kinematic joint that moves exactly as
commanded, from the task's start position. Methods: ``dmm``, ``balanced`` (Balanced Mean)
and ``mean`` as the learner serves them, and [GB11]'s ``map`` and ``min`` (Eqs. 10-11): the
velocity of largest and of smallest conditional GMM density P(v | xi) of the mean model,
searched on a grid of :data:`GRID` velocities within the joint's velocity limits (the
demonstrations' region bounds ``min``, whose unbounded argmin is infinitely fast).

Breadth: over :data:`BINS` bins of the demonstrated positions, the range (max - min) of the
velocities the 10 trajectories had in the bin, averaged over the bins at least two of them
crossed [rad/s]. The table gives it per method (mean over sets) with its ratio to the DMM's,
and the largest |velocity| / limit; the figure shows the first set's trajectories in
state-velocity space with the demonstrations.
"""
from __future__ import annotations

from typing import Any, Iterator

import numpy as np

from .dmm_sessions import TASKS
from .experiment import Experiment, ExperimentError, JobResult, Option, Reduction
from .options import chosen_sets, names
from .registry import register
from .table import Table

METHODS = ("dmm", "balanced", "mean", "map", "min")
BINS = 20
GRID = 2001


class _GridExtremum:
    """[GB11] Eqs. 10-11 for one joint: the velocity of largest (``largest``) or smallest
    conditional density on a grid within the velocity limit."""

    def __init__(self, model: Any, largest: bool, limit: float) -> None:
        from lff_learner.policy import PolicyInfo

        if model.n_dims != 1:
            raise ExperimentError("map and min are searched on a grid: one joint only")
        self._info = PolicyInfo
        self.mixture, self.scaler, self.largest = model.mixtures[0], model.scaler, largest
        self.grid = np.linspace(-limit, limit, GRID)

    def velocity(self, state: np.ndarray, previous: object = None) -> tuple[np.ndarray, Any]:
        points = np.column_stack([np.full(GRID, state[0]), self.grid])
        log_density = self.mixture.score_samples(self.scaler.transform(points))
        best = np.argmax(log_density) if self.largest else np.argmin(log_density)
        velocity = self.grid[best:best + 1].copy()
        return velocity, self._info(velocity, 0.0, 0)


def _generate(model: Any, policy: Any, start: np.ndarray, dt: float
              ) -> tuple[np.ndarray, np.ndarray]:
    """One trajectory of ``policy`` from ``start``: (T, D) positions and (T, D) velocities."""
    from lff_learner.stream import TrialEndRule, TrialStream

    rule = TrialEndRule(max_duration=model.max_rollout_duration)
    stream = TrialStream(policy, model.joints, rule, envelope=model.envelope())
    period_ns = round(dt * 1e9)
    x, positions, velocities = start.copy(), [], []
    for step in range(int(model.max_rollout_duration / dt) + 2):
        v = stream.command(model.joints, x, (step + 1) * period_ns)
        if v is None:
            break
        positions.append(x.copy())
        velocities.append(v.copy())
        x = x + v * dt
    return np.array(positions), np.array(velocities)


def run_job(params: dict, rng_seed: np.random.SeedSequence) -> dict:
    """Ten generated trajectories of one method on one training set, each merged before the
    next.

    Parameters
    ----------
    params : ``task``, ``set``, ``method`` (of :data:`METHODS`), ``bags``, ``trajectories``

    Returns
    -------
    dict
        ``positions`` and ``velocities``: per trajectory, one joint's values every 10th step;
        ``breadth`` [rad/s], ``peak_limit_fraction``, ``region`` [rad] (lower, upper),
        ``stalled``: trajectories that never moved (not merged)
    """
    import logging

    from lff_learner.inprocess import learner_config
    from lff_learner.dataset import NoMotion
    from lff_learner.server import ModelServer
    from lff_sim_bridge.task import get_task

    task = get_task(params["task"])
    method = params["method"]
    learner = ModelServer(learner_config(method="mean" if method in ("map", "min") else method),
                          logging.getLogger("lff_experiments.dmm_breadth"))
    seeds = np.random.default_rng(rng_seed).integers(2**31, size=2 * params["trajectories"])
    answer = learner.fit(params["bags"], learner.config.method, [], 1, 8, 5, int(seeds[0]),
                         False)
    if not answer.ok:
        raise RuntimeError(answer.message)
    model = learner.model
    start = np.array([task.start_position])
    dt = model.dt
    limit = float(model.limits.velocity[0])
    positions, velocities, stalled = [], [], 0
    for i in range(params["trajectories"]):
        if method in ("map", "min"):
            policy = _GridExtremum(model, method == "map", limit)
        else:
            policy = model.policy(int(seeds[2 * i]))
        x, v = _generate(model, policy, start, dt)
        positions.append(x[:, 0])
        velocities.append(v[:, 0])
        try:
            model = model.update(x, dt, random_state=int(seeds[2 * i + 1]))
        except NoMotion:
            # never moved (MAP at a state of rest): nothing to merge, as in a session; the
            # next trajectory starts from the same model
            stalled += 1
    region = model.region[0]
    edges = np.linspace(region[0], region[1], BINS + 1)
    ranges = []
    for low, high in zip(edges[:-1], edges[1:]):
        inside = [v[(x >= low) & (x < high)] for x, v in zip(positions, velocities)]
        inside = [v for v in inside if v.size]
        if len(inside) >= 2:
            values = np.concatenate(inside)
            ranges.append(float(values.max() - values.min()))
    return {"positions": [x[::10].tolist() for x in positions],
            "velocities": [v[::10].tolist() for v in velocities],
            "breadth": float(np.mean(ranges)) if ranges else 0.0,
            "peak_limit_fraction": max(float(np.abs(v).max()) for v in velocities) / limit,
            "stalled": stalled,
            "region": [float(region[0]), float(region[1])]}


def make_jobs(options: dict[str, Any], seeds: list[int]) -> Iterator[tuple[str, dict]]:
    """Task-, set-, then method-major (one replication: ``--seeds`` picks which); keys
    ``<task>-<set>-<method>-s<seed>``."""
    if options["trajectories"] < 2:
        raise ExperimentError(f"option 'trajectories' must be >= 2, got "
                              f"{options['trajectories']}")
    methods = names(options["methods"], "methods", METHODS)
    for task in names(options["tasks"], "tasks", TASKS):
        for name, bags in chosen_sets(options, task).items():
            for method in methods:
                for seed in seeds:
                    yield (f"{task}-{name}-{method}-s{seed}",
                           {"task": task, "set": name, "method": method, "seed": seed,
                            "bags": bags, "trajectories": options["trajectories"]})


def reduce(results: list[JobResult], options: dict[str, Any]) -> Reduction:
    """Breadth per task and method (mean over sets and seeds), its ratio to the DMM's, the
    largest |velocity| / limit; the figure of each task's first set."""
    from matplotlib.figure import Figure

    from lff_learner.demos import load_trajectories

    by: dict[tuple[str, str], list[dict]] = {}
    for r in results:
        by.setdefault((r.job.params["task"], r.job.params["method"]), []).append(r.result)
    rows = []
    for (task, method), items in by.items():
        breadth = float(np.mean([i["breadth"] for i in items]))
        dmm = by.get((task, "dmm"))
        ratio = breadth / float(np.mean([i["breadth"] for i in dmm])) if dmm else None
        rows.append([task, method, len(items), breadth, ratio,
                     max(i["peak_limit_fraction"] for i in items),
                     sum(i["stalled"] for i in items), sum(len(i["positions"]) for i in items)])
    firsts = {}
    for r in results:
        p = r.job.params
        firsts.setdefault(p["task"], (p["set"], p["bags"], {}))
        if p["set"] == firsts[p["task"]][0]:
            firsts[p["task"]][2].setdefault(p["method"], r.result)
    tasks = list(firsts)
    methods = [m for m in METHODS if any(m in f[2] for f in firsts.values())]
    figure = Figure(figsize=(2.6 * len(methods), 2.6 * len(tasks)), layout="constrained")
    axes = figure.subplots(len(tasks), len(methods), squeeze=False, sharey="row")
    for row, task in enumerate(tasks):
        name, bags, generated = firsts[task]
        demos, _ = load_trajectories(bags)
        for col, method in enumerate(methods):
            ax = axes[row, col]
            for demo in demos:
                v = np.diff(demo.positions[:, 0]) / np.diff(demo.stamps)
                ax.plot(demo.positions[:-1, 0], v, color="0.2", lw=1.2)
            result = generated.get(method)
            if result is not None:
                for x, v in zip(result["positions"], result["velocities"]):
                    ax.plot(x, v, lw=0.8, alpha=0.8)
                ax.set_title(f"{task} {name}: {method}\nbreadth {result['breadth']:.2f} rad/s",
                             fontsize="small")
            ax.set_xlabel("position [rad]", fontsize="small")
        axes[row, 0].set_ylabel("velocity [rad/s]")
    table = Table(["task", "method", "sets x seeds", "breadth [rad/s]", "breadth / DMM's",
                   "largest |velocity| / limit", "never moved", "trajectories"], rows,
                  float_format=".3g")
    return Reduction(table, figure)


EXPERIMENT = register(Experiment(
    name="dmm_breadth",
    description="[GB11] Fig. 5: the spread of 10 trajectories each method generates from two "
                "failed demonstrations (DMM, Balanced Mean, mean, MAP, MIN).",
    job_function=run_job,
    make_jobs=make_jobs,
    reduce=reduce,
    options={
        "tasks": Option("flipup,basket", "comma-separated tasks"),
        "methods": Option(",".join(METHODS), "comma-separated methods"),
        "sets": Option("", "comma-separated training sets (empty: every set of each task)"),
        "trajectories": Option(10, "trajectories generated per method and set"),
        "bags_dir": Option("", "where the training sets are (empty: $LFF_ROOT/bags)"),
    },
    default_seeds=1,
))
