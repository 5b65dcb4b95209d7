#!/usr/bin/env python3
"""How wide each task's success window is: a sweep of scripted minimum-jerk attempts.

Usage (from the repository root, after ``source env.sh``)::

    python ros2_ws/src/lff_sim_bridge/tools/task_window.py             # all tasks -> docs/tasks.md
    python ros2_ws/src/lff_sim_bridge/tools/task_window.py --tasks flipup --out -   # print only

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

Each task is swept over the 1-D family of scripted attempts: a minimum-jerk motion of the
controlled joint from the task's start to its fixed end position, at peak velocities from
{sweep0:g} to {sweep1:g} times the centre of the task's documented window, {points} attempts.
The measured window is the longest run of successes. Its width is given relative to its centre
and as the fraction of the attempts between the two reference failures ({ref0:g} and {ref1:g}
times the centre, the `too slow` and `too fast` attempts of `reference_attempt`) that succeed.
Near a window's edges neighbouring attempts can fall either way (FlipUp: how the block lands
on its end); the edges found move by a few hundredths of a rad/s with the sweep's spacing, the
window's core does not. The table lists every fourth attempt of the sweep and the attempts at
the window's edges.
"""


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--tasks", nargs="*", default=None, help="default: all registered")
    parser.add_argument("--points", type=int, default=97, help="attempts per sweep")
    parser.add_argument("--out", default=str(REPO / "docs" / "tasks.md"),
                        help="markdown report to write, '-' for none")
    args = parser.parse_args(argv)
    sections = []
    for name in args.tasks or task_names():
        section, summary = study(name, args.points)
        sections.append(section)
        print("\n".join(summary), flush=True)
    report = HEADER.format(sweep0=SWEEP[0], sweep1=SWEEP[1], points=args.points,
                           ref0=REFERENCE[0], ref1=REFERENCE[1]) + "\n" + "\n\n".join(sections)
    if args.out != "-":
        Path(args.out).write_text(report + "\n")
        print(f"wrote {args.out}", file=sys.stderr)


if __name__ == "__main__":
    main()
