#!/usr/bin/env python3
"""Demonstration bags made from a task's reference failures, as a human who failed twice.

Usage (from the repository root, after ``source env.sh``)::

    python ros2_ws/src/lff_sim_bridge/tools/reference_demos.py --out /tmp/demos
    experiments run dmm_sessions --option bags_dir=/tmp/demos --seeds 5 --option budget=20

For every task named and each of its two failure modes, the reference failure
(:meth:`~lff_sim_bridge.tasks.scripted.ScriptedTask.reference_attempt`) is played in the
in-process Simulation with its peak velocity scaled by a factor drawn uniformly from
``1 +- variation`` (a person does not repeat a speed exactly), from :data:`LEAD` s of rest
before the motion to :data:`TAIL` s of rest after it (a complete demonstration: the recording
does not stop at the failure), and at least until the task's verdict. Every control period's
JointState is recorded into ``OUT/<task>/<failure mode>/`` (one training set) with
``lff_common.bags.write_demo_bag`` and a DemoInfo labelled with the failure mode and the
sim's reward. The draws come from ``numpy.random.default_rng(seed)``, one per bag in task and
failure-mode order, so the bags are reproducible from ``--seed``.

Refuses (exit status 1, naming the bag) when a varied attempt does not fail the way it should.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from lff_sim_bridge.sim import Simulation
from lff_sim_bridge.task import get_task
from lff_sim_bridge.tasks.scripted import ScriptedTask, minimum_jerk, run_commands
from lff_common.bags import DemoInfoData, JointStates, write_demo_bag

LEAD = 0.2
"""Rest recorded before the motion starts [s]."""
TAIL = 0.5
"""Rest recorded after the motion has ended [s]."""


def demonstrate(task: ScriptedTask, kind: str, factor: float, out: Path,
                seed: int = 0) -> tuple[Path, float, str]:
    """Record one varied reference failure as a demonstration bag.

    Parameters
    ----------
    task : the task
    kind : one of ``task.failure_modes``
    factor : multiple of the reference attempt's peak velocity to play
    out : the bag directory to write (replaced when it exists)
    seed : the Simulation's reset seed

    Returns
    -------
    path, peak, failure mode : the bag, the peak velocity played [rad/s] and the outcome's
        failure mode (``"success"`` when it succeeded)

    Raises
    ------
    ValueError
        For a kind that is not a failure mode of the task.
    """
    if kind not in task.failure_modes:
        raise ValueError(f"kind: expected one of {', '.join(task.failure_modes)}, got {kind!r}")
    peak = factor * task.attempt_peaks[kind]
    attempt = task.attempt(peak)
    sim = Simulation(task.robot, task)
    start = sim.reset(seed=seed)[0]
    period = sim.control_period
    commands = np.concatenate([np.zeros(round(LEAD / period)),
                               minimum_jerk(start, attempt.end_position, attempt.duration, period),
                               np.zeros(round(TAIL / period))])
    samples = [sim.joint_state(), *run_commands(sim, commands, min_steps=commands.size)]
    outcome = sim.outcome()
    mode = "success" if outcome.success else outcome.failure_mode
    info = DemoInfoData(task=task.name, robot=task.robot, joints=(task.joint,), labelled=True,
                        failure_mode=outcome.failure_mode, reward=outcome.reward,
                        demonstrator="reference_demos", kind="kinesthetic",
                        note=f"reference {kind} x {factor:.3f}: peak {peak:.3f} rad/s; "
                             f"{outcome.note}")
    states = JointStates(list(samples[0].names), np.array([s.time for s in samples]),
                         np.array([s.position for s in samples]),
                         velocities=np.array([s.velocity for s in samples]),
                         efforts=np.array([s.effort for s in samples]))
    return write_demo_bag(out, states, info, overwrite=True), peak, mode


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--out", type=Path, required=True, help="bags go to OUT/<task>/<mode>/")
    parser.add_argument("--tasks", nargs="+", default=["flipup", "basket"])
    parser.add_argument("--variation", type=float, default=0.03,
                        help="relative spread of the peak velocity (uniform), default 0.03")
    parser.add_argument("--seed", type=int, default=0, help="seed of the variation draws")
    args = parser.parse_args(argv)
    if not 0.0 <= args.variation < 1.0:
        parser.error(f"--variation: expected a fraction in [0, 1), got {args.variation}")
    rng = np.random.default_rng(args.seed)
    wrong = []
    for name in args.tasks:
        task = get_task(name)
        if not isinstance(task, ScriptedTask):
            parser.error(f"--tasks: {name} has no scripted attempts")
        for kind in task.failure_modes:
            factor = 1.0 + args.variation * rng.uniform(-1.0, 1.0)
            path, peak, mode = demonstrate(task, kind, factor, args.out / name / kind)
            print(f"{path}: {kind} x {factor:.3f} = {peak:.3f} rad/s -> {mode}")
            if mode != kind:
                wrong.append(f"{path} ({mode})")
    if wrong:
        sys.exit(f"attempts that did not fail as named: {', '.join(wrong)}")


if __name__ == "__main__":
    main()
