#!/usr/bin/env python3
"""How wide each task's success window is: a sweep of scripted minimum-jerk attempts (the 1-D
tasks), a map or a Monte Carlo sample of the parameter box (the parameter-space tasks).

Usage (from the repository root, after ``source env.sh``)::

    python ros2_ws/src/lff_sim_bridge/tools/task_window.py             # all tasks -> docs/tasks.md
    python ros2_ws/src/lff_sim_bridge/tools/task_window.py --tasks flipup --out -   # print only

Parameter-space tasks (mini-golf, and the abstract 4-D platform): a 2-parameter task is played
on a grid of its box (``--grid`` points a side) and drawn as a map of the outcomes
(``docs/images/window_<task>.png``, [GB12] Fig. 9 right); a 4-parameter task on a seeded
uniform sample of its box (``--samples``). Reported: the fraction of the box that succeeds (the
success window's size), the failure modes' shares, and where the successes lie. The abstract
platform's window is a ball of known radius: its fraction is exact.

For every registered 1-D task the family of minimum-jerk attempts from the task's start to its
end position (lff_sim_bridge.tasks.scripted) is swept in peak velocity, from 0.3 to 1.5 times the
centre of the task's documented success window, and each attempt is played in the in-process
Simulation to its verdict. Reported per task:

- the measured window: the longest run of successful attempts of the sweep (its edges are where
  the neighbouring attempts fail), and any success outside it;
- the window's width relative to its centre, and the fraction of the attempts between the two
  reference failures (0.4 and 1.3 times the centre: far too slow, too fast) that succeed;
- whether attempts at the window's centre and +-2 % around it succeed;
- the reference attempts' outcomes, and those of the attempts at the references' midpoint and
  at their harmonic mean (the two means of the failures a learner may land on), which must fail
  too;
- any contact of the robot with the scene other than the task's own object (the block, the
  catapult's pad; the NAO's ball never touches the robot);
- the outcome along the sweep: failure mode, reward, verdict time and the monitor's note.

The sweep is deterministic (each attempt is played from a reset with seed 0).
"""
from __future__ import annotations

import argparse
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from lff_sim_bridge.parameter_task import ParameterTask
from lff_sim_bridge.platforms import AbstractPlatform, get_platform
from lff_sim_bridge.sim import Simulation
from lff_sim_bridge.task import Outcome, get_task, task_names
from lff_sim_bridge.tasks.scripted import REFERENCE_FACTORS, Attempt, ScriptedTask, attempt_states

REPO = Path(__file__).resolve().parents[4]
SWEEP = (0.3, 1.5)
"""The sweep's range of peak velocities, as multiples of the window's centre."""
REFERENCE = REFERENCE_FACTORS
"""The reference failures' peak velocities, as multiples of the window's centre."""
ROBUSTNESS = 0.02
"""Relative change of the peak velocity a success near the centre must survive."""
TOOLS = {"flipup": ("block",), "basket": ("pad",), "nao_basket": ()}
"""Scene geoms the robot is meant to touch, per task."""
OUTCOME_COLOURS = {"success": "#2ca02c", "short": "#9ecae1", "wide": "#fdae6b",
                   "long": "#3182bd", "off_green": "#bdbdbd", "timeout": "#d62728"}
"""The map's colour of each golf outcome."""


@dataclass(frozen=True)
class Trial:
    """One played attempt."""

    peak: float
    attempt: Attempt
    outcome: Outcome
    touched: tuple[str, ...]


def play(sim: Simulation, attempt: Attempt, robot_geoms: frozenset[int]) -> Trial:
    """Play ``attempt`` to its verdict, recording which scene geoms the robot touched."""
    model, data = sim.model, sim.data
    touched: set[str] = set()
    for _ in attempt_states(sim, attempt, seed=0):
        for contact in data.contact[:data.ncon]:
            ours = (contact.geom1 in robot_geoms, contact.geom2 in robot_geoms)
            if ours[0] != ours[1]:
                other = contact.geom2 if ours[0] else contact.geom1
                touched.add(model.geom(other).name)
    return Trial(peak=attempt.peak_velocity(sim.task.start_position), attempt=attempt,
                 outcome=sim.outcome(), touched=tuple(sorted(touched)))


def robot_geom_ids(sim: Simulation) -> frozenset[int]:
    """The geoms of the robot's links (the bodies its joints move, and their ancestors)."""
    model = sim.model
    bodies = set()
    for joint in sim.robot.joint_names:
        body = int(model.joint(joint).bodyid[0])
        while body != 0:
            bodies.add(body)
            body = int(model.body_parentid[body])
    return frozenset(g for g in range(model.ngeom) if int(model.geom_bodyid[g]) in bodies)


def label(outcome: Outcome) -> str:
    return "success" if outcome.success else outcome.failure_mode


def longest_success_run(trials: list[Trial]) -> tuple[int, int] | None:
    """(first, last) index of the longest run of successes, None without any."""
    best, start = None, None
    for k, trial in enumerate(trials + [None]):
        if trial is not None and trial.outcome.success:
            start = k if start is None else start
        elif start is not None:
            if best is None or k - 1 - start > best[1] - best[0]:
                best = (start, k - 1)
            start = None
    return best


def study(name: str, points: int) -> tuple[str, list[str]]:
    """Sweep one task; the report's markdown section and its console summary lines."""
    task = get_task(name)
    if not isinstance(task, ScriptedTask):
        raise ValueError(f"task {name!r} has no scripted attempts")
    sim = Simulation(task.robot, task)
    ours = robot_geom_ids(sim)
    centre = 0.5 * sum(task.success_window)
    peaks = centre * np.linspace(*SWEEP, points)
    trials = [play(sim, task.attempt(p), ours) for p in peaks]
    run = longest_success_run(trials)
    low, high = (trials[run[0]].peak, trials[run[1]].peak) if run else (np.nan, np.nan)
    measured_centre = 0.5 * (low + high)
    in_reference = [t for t in trials if REFERENCE[0] * centre <= t.peak <= REFERENCE[1] * centre]
    fraction = np.mean([t.outcome.success for t in in_reference])
    outside = [t.peak for k, t in enumerate(trials)
               if t.outcome.success and not (run and run[0] <= k <= run[1])]
    robust = [play(sim, task.attempt(measured_centre * f), ours).outcome.success
              for f in (1 - ROBUSTNESS, 1.0, 1 + ROBUSTNESS)] if run else [False]
    references = {kind: play(sim, task.reference_attempt(kind), ours)
                  for kind in task.attempt_peaks}
    slow, fast = (references[kind].peak for kind in task.failure_modes)
    means = {"midpoint": play(sim, task.attempt(0.5 * (slow + fast)), ours),
             "harmonic mean": play(sim, task.attempt(2.0 * slow * fast / (slow + fast)), ours)}
    unexpected = sorted({g for t in [*trials, *references.values(), *means.values()]
                         for g in t.touched}
                        - set(TOOLS.get(name, ())))
    limit = float(sim.robot.velocity_limit[sim.robot.index(task.joint)])

    lines = [
        f"## {name}",
        "",
        sys.modules[type(task).__module__].__doc__.splitlines()[0],
        "",
        f"- robot `{task.robot}`, controlled joint `{task.joint}` (velocity limit {limit:g} "
        f"rad/s), start {task.start_position:g} rad, end {task.end_position:g} rad, timeout "
        f"{task.timeout:g} s",
        f"- documented success window (`success_window`): {task.success_window[0]:g} .. "
        f"{task.success_window[1]:g} rad/s peak velocity",
        f"- measured window: **{low:.3f} .. {high:.3f} rad/s** (durations "
        f"{trials[run[1]].attempt.duration:.3f} .. {trials[run[0]].attempt.duration:.3f} s), "
        f"centre {measured_centre:.3f} rad/s = {measured_centre / limit:.0%} of the limit"
        if run else "- measured window: none",
        f"- width {(high - low) / measured_centre:.1%} of its centre; **{fraction:.0%}** of the "
        f"attempts between the reference failures ({REFERENCE[0]:g} and {REFERENCE[1]:g} x "
        f"{centre:.3f} rad/s) succeed",
        "- successes outside the window: "
        + (", ".join(f"{p:.3f}" for p in outside) + " rad/s" if outside else "none"),
        f"- centre and +-{ROBUSTNESS:.0%}: {', '.join('success' if r else 'FAIL' for r in robust)}",
        "- reference attempts (`reference_attempt(kind)`): " + "; ".join(
            f"{kind} {t.peak:.3f} rad/s ({t.attempt.duration:.3f} s) -> {label(t.outcome)}, "
            f"reward {t.outcome.reward:.3g}" for kind, t in references.items()),
        "- means of the reference failures: " + "; ".join(
            f"{kind} {t.peak:.3f} rad/s -> {label(t.outcome)}, reward {t.outcome.reward:.3g}"
            for kind, t in means.items()),
        f"- the robot touched: {', '.join(TOOLS.get(name, ())) or 'nothing'} (its task object)"
        + (f"; UNEXPECTED: {', '.join(unexpected)}" if unexpected else "; nothing else"),
        "",
        "| peak [rad/s] | duration [s] | outcome | reward | verdict at [s] | note |",
        "|---|---|---|---|---|---|",
    ]
    for k, trial in enumerate(trials):
        near_edge = run and min(abs(k - run[0]), abs(k - run[1])) <= 1
        if k % 4 == 0 or near_edge or k == len(trials) - 1:
            o = trial.outcome
            lines.append(f"| {trial.peak:.3f} | {trial.attempt.duration:.3f} | {label(o)} | "
                         f"{o.reward:.3g} | {o.time:.2f} | {o.note} |")
    summary = [f"{name}: window {low:.3f} .. {high:.3f} rad/s, {fraction:.0%} of the "
               f"reference range, {(high - low) / measured_centre:.1%} of its centre, "
               f"+-2 %: {robust}, references "
               + ", ".join(f"{kind}->{label(t.outcome)}" for kind, t in
                           [*references.items(), *means.items()])
               + (f", robot touched {unexpected}" if unexpected else "")]
    summary.append("  " + "".join("S" if t.outcome.success else label(t.outcome)[0]
                                  for t in trials))
    return "\n".join(lines), summary


HEADER = """# Task success windows

Generated by `python ros2_ws/src/lff_sim_bridge/tools/task_window.py` (deterministic; rerun it
after changing a scene or a monitor). The tasks themselves are described in
`ros2_ws/src/lff_sim_bridge/README.md` ("Tasks").

Each 1-D task is swept over the family of scripted attempts: a minimum-jerk motion of the
controlled joint from the task's start to its fixed end position, at peak velocities from
{sweep0:g} to {sweep1:g} times the centre of the task's documented window, {points} attempts.
The measured window is the longest run of successes. Its width is given relative to its centre
and as the fraction of the attempts between the two reference failures ({ref0:g} and {ref1:g}
times the centre, the `too slow` and `too fast` attempts of `reference_attempt`) that succeed.
Near a window's edges neighbouring attempts can fall either way (FlipUp: how the block lands
on its end); the edges found move by a few hundredths of a rad/s with the sweep's spacing, the
window's core does not. The table lists every fourth attempt of the sweep and the attempts at
the window's edges.

A parameter-space task ([GB12] Sect. 7: mini-golf, and the abstract 4-D platform) is one
theta per trial, so its window is the part of the parameter box that succeeds: a 2-parameter
task is played on a {grid} x {grid} grid of its box and mapped, a 4-parameter task on
{samples} uniform draws (seed 0), given with a binomial standard error.
"""


def study_parameters(name: str, grid: int, samples: int, images: Path | None
                     ) -> tuple[str, list[str]]:
    """Map (2-D) or sample (4-D) a parameter-space task's box; its section and summary."""
    platform = get_platform(name)
    space = platform.space
    task = platform.task if hasattr(platform, "task") else None
    lines = [f"## {name}", ""]
    if task is not None:
        lines += [sys.modules[type(task).__module__].__doc__.splitlines()[0], "",
                  f"- {type(task).__doc__.strip()} Robot `{task.robot}` (controlled joints "
                  f"{', '.join(f'`{j}`' for j in task.controlled_joints)}), timeout "
                  f"{task.timeout:g} s"]
    else:
        lines += [(type(platform).__doc__ or "").strip().splitlines()[0], ""]
    lines.append(f"- parameters: {space.describe()}")
    if isinstance(platform, AbstractPlatform):
        exact = np.pi ** 2 / 2 * platform.radius ** 4
        lines += [f"- goal {', '.join(f'{g:g}' for g in platform.goal)}, success within "
                  f"{platform.radius:g} of it: **{exact:.2e}** of the box (the volume of a "
                  f"4-ball of that radius); colour levels every {platform.level_width:g}, "
                  f"{platform.levels} of them"]
        return "\n".join(lines), [f"{name}: {exact:.2e} of the box succeeds"]
    if space.dimension == 2:
        axes = [np.linspace(lo, hi, grid) for lo, hi in zip(space.lower, space.upper)]
        labels = np.array([[label(platform.attempt([a, b]).outcome) for b in axes[1]]
                           for a in axes[0]])
        flat = labels.ravel()
        wins = np.argwhere(labels == "success")
        where = (f"{space.names[0]} {axes[0][wins[:, 0]].min():.3g} .. "
                 f"{axes[0][wins[:, 0]].max():.3g} {space.units[0]}, {space.names[1]} "
                 f"{axes[1][wins[:, 1]].min():.3g} .. {axes[1][wins[:, 1]].max():.3g} "
                 f"{space.units[1]}" if wins.size else "nowhere")
        lines.append(f"- {grid} x {grid} grid: **{np.mean(flat == 'success'):.1%}** of the box "
                     f"succeeds ({int(np.sum(flat == 'success'))} points), at {where}")
        if images is not None:
            image = images / f"window_{name}.png"
            draw_map(name, space, axes, labels, image)
            lines.append(f"- map: [{image.name}](images/{image.name})")
    else:
        rng = np.random.default_rng(0)
        thetas = rng.uniform(space.lower, space.upper, size=(samples, space.dimension))
        outcomes = [platform.attempt(t).outcome for t in thetas]
        flat = np.array([label(o) for o in outcomes])
        share = float(np.mean(flat == "success"))
        error = np.sqrt(share * (1 - share) / samples)
        lines.append(f"- {samples} uniform draws: **{share:.1%} +- {error:.1%}** of the box "
                     f"succeeds")
        wins = thetas[flat == "success"]
        if wins.size:
            lines.append("- successes span " + ", ".join(
                f"{n} {lo:.3g} .. {hi:.3g}" for n, lo, hi in
                zip(space.names, wins.min(axis=0), wins.max(axis=0))))
    modes, counts = np.unique(flat, return_counts=True)
    lines.append("- outcomes: " + ", ".join(f"{m} {c / flat.size:.0%}" for m, c in
                                            sorted(zip(modes, counts), key=lambda x: -x[1])))
    return "\n".join(lines), [f"{name}: {np.mean(flat == 'success'):.2%} of the box succeeds"]


def draw_map(name: str, space, axes: list[np.ndarray], labels: np.ndarray, path: Path) -> None:
    """The outcome of every grid point, as [GB12] Fig. 9 right draws its 2-D golf."""
    from matplotlib.colors import ListedColormap
    from matplotlib.figure import Figure
    from matplotlib.patches import Patch

    kinds = list(OUTCOME_COLOURS)
    codes = np.vectorize(kinds.index)(labels)
    figure = Figure(figsize=(5.0, 4.0), dpi=100)
    ax = figure.subplots()
    step = [(a[1] - a[0]) / 2 for a in axes]
    ax.imshow(codes, origin="lower", aspect="auto", interpolation="nearest",
              cmap=ListedColormap(list(OUTCOME_COLOURS.values())), vmin=0, vmax=len(kinds) - 1,
              extent=[axes[1][0] - step[1], axes[1][-1] + step[1], axes[0][0] - step[0],
                      axes[0][-1] + step[0]])
    ax.set_xlabel(f"{space.names[1]} [{space.units[1]}]")
    ax.set_ylabel(f"{space.names[0]} [{space.units[0]}]")
    ax.set_title(f"{name}: {np.mean(labels == 'success'):.1%} of the box succeeds")
    present = [k for k in kinds if np.any(labels == k)]
    ax.legend(handles=[Patch(color=OUTCOME_COLOURS[k], label=k) for k in present],
              loc="upper left", fontsize=7)
    figure.tight_layout()
    figure.savefig(path)


def draw_greens(path: Path) -> None:
    """Both greens' heights as contour maps, with the tee area and the hole ([GB12] Fig. 9)."""
    from matplotlib.figure import Figure
    from matplotlib.patches import Circle, Rectangle

    from lff_sim_bridge.tasks.golf import TEE
    from lff_sim_bridge.tasks.greens import GREENS, HOLE, HOLE_RADIUS

    x, y = np.meshgrid(np.linspace(0.0, 4.0, 401), np.linspace(-1.0, 1.0, 201))
    figure = Figure(figsize=(10.0, 3.0), dpi=100)
    for ax, green in zip(figure.subplots(1, 2), GREENS.values()):
        image = ax.contourf(x, y, 1e3 * green.surface(x, y), levels=21, cmap="terrain")
        figure.colorbar(image, ax=ax, label="height [mm]")
        (x0, x1), (y0, y1) = TEE
        ax.add_patch(Rectangle((x0, y0), x1 - x0, y1 - y0, fill=False, ls="--", color="k",
                               label="where the ball may lie"))
        ax.add_patch(Circle(HOLE, HOLE_RADIUS * 2, color="k", label="the hole (x2)"))
        ax.set_aspect("equal")
        ax.set_title(f"{green.name}: {green.formula}", fontsize=8)
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
    figure.axes[0].legend(loc="lower right", fontsize=6)
    figure.tight_layout()
    figure.savefig(path)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--tasks", nargs="*", default=None,
                        help="default: every registered task and the abstract platform")
    parser.add_argument("--points", type=int, default=97, help="attempts per 1-D sweep")
    parser.add_argument("--grid", type=int, default=31,
                        help="points a side of a 2-parameter task's map")
    parser.add_argument("--samples", type=int, default=600,
                        help="uniform draws of a 4-parameter task's box")
    parser.add_argument("--out", default=str(REPO / "docs" / "tasks.md"),
                        help="markdown report to write, '-' for none")
    args = parser.parse_args(argv)
    images = None if args.out == "-" else Path(args.out).parent / "images"
    if images is not None:
        images.mkdir(parents=True, exist_ok=True)
    sections = []
    names = args.tasks or [*task_names(), AbstractPlatform.name]
    if images is not None and any(n.startswith("golf") for n in names):
        draw_greens(images / "greens.png")
    for name in names:
        parameterised = name == AbstractPlatform.name or isinstance(get_task(name),
                                                                    ParameterTask)
        section, summary = (study_parameters(name, args.grid, args.samples, images)
                            if parameterised else study(name, args.points))
        sections.append(section)
        print("\n".join(summary), flush=True)
    report = HEADER.format(sweep0=SWEEP[0], sweep1=SWEEP[1], points=args.points,
                           ref0=REFERENCE[0], ref1=REFERENCE[1], grid=args.grid,
                           samples=args.samples) + "\n" + "\n\n".join(sections)
    if args.out != "-":
        Path(args.out).write_text(report + "\n")
        print(f"wrote {args.out}", file=sys.stderr)


if __name__ == "__main__":
    main()
