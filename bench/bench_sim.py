#!/usr/bin/env python3
"""Speed and servo figures of the in-process simulation core (lff_sim_bridge.sim).

Usage (after ``source env.sh``)::

    python bench/bench_sim.py                 # every robot alone and every registered task
    python bench/bench_sim.py --steps 20000 --robots wam

Speed: each Simulation is stepped at 500 Hz (timestep 0.002 s) with a smooth velocity command
(0.3 rad/s sinusoids, a different phase per joint); printed are steps/s, the multiple of real
time, the per-step wall time (p50 / p99 / max) and, for comparison, the same number of bare
``mujoco.mj_step`` calls on the same model (the floor the Python around it adds to). Target:
at least 20 x real time for the WAM with a task at 500 Hz. Timings depend on what else runs on
the machine: on a shared machine they are noisy, so compare runs made under the same load.

Servo (deterministic, the numbers README.md quotes): for each robot, a 0.5 rad/s step on each
joint in turn for 0.3 s; after a 0.1 s rise, the mean and worst velocity error, the worst
position lag against the integrated command, and the worst motion of the joints told to hold.
"""
from __future__ import annotations

import argparse
import time

import mujoco
import numpy as np

from lff_sim_bridge.robot import ROBOT_NAMES
from lff_sim_bridge.sim import Simulation
from lff_sim_bridge.task import get_task, task_names

RATE = 500.0  # [Hz]


def _commands(sim: Simulation, steps: int) -> np.ndarray:
    """0.3 rad/s sinusoids at 0.5 Hz, shape (steps, controlled joints)."""
    t = np.arange(steps)[:, None] / RATE
    phase = np.linspace(0.0, np.pi, len(sim.controlled_joints))[None, :]
    return 0.3 * np.sin(2 * np.pi * 0.5 * t + phase)


def bench_speed(label: str, sim: Simulation, steps: int) -> None:
    commands = _commands(sim, steps)
    for command in commands[:200]:  # warm-up
        sim.step(command)
    sim.reset()
    durations = np.empty(steps)
    for k, command in enumerate(commands):
        start = time.perf_counter()
        sim.step(command)
        durations[k] = time.perf_counter() - start
    substeps = round(sim.control_period / sim.timestep)
    start = time.perf_counter()
    for _ in range(steps):
        mujoco.mj_step(sim.model, sim.data, nstep=substeps)
    bare = (time.perf_counter() - start) / steps
    per_step = durations.mean()
    p50, p99 = np.percentile(durations, [50, 99]) * 1e6
    print(f"{label:18s} {1 / per_step:10.0f} {sim.control_period / per_step:8.1f} "
          f"{p50:8.1f} {p99:8.1f} {durations.max() * 1e6:8.0f} {bare * 1e6:9.1f}")


def servo_figures(robot: str) -> None:
    sim = Simulation(robot)
    limits = sim.robot
    errors, worst, lags, held_motion = [], 0.0, 0.0, 0.0
    for k, joint in enumerate(sim.controlled_joints):
        start = sim.reset()
        i = limits.index(joint)
        sign = 1.0 if start[k] < 0.5 * (limits.lower[i] + limits.upper[i]) else -1.0
        command = np.zeros(len(sim.controlled_joints))
        command[k] = 0.5 * sign
        states = [sim.step(command) for _ in range(int(0.3 * RATE))]
        t = np.array([s.time for s in states])
        position = np.array([s.position for s in states])
        velocity = np.array([s.velocity[i] for s in states])
        settled = t > 0.1
        error = np.abs(velocity[settled] - command[k])
        errors.append(error.mean())
        worst = max(worst, error.max())
        lags = max(lags, np.abs(position[settled, i] - start[k] - command[k] * t[settled]).max())
        held = [limits.index(j) for j in sim.controlled_joints if j != joint]
        held_motion = max(held_motion, np.abs(position[:, held] - position[0, held]).max())
    print(f"{robot:8s} {len(errors):6d} {np.mean(errors):12.4f} {max(errors):12.4f} "
          f"{worst:10.4f} {lags * 1e3:10.2f} {held_motion * 1e3:10.2f}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--steps", type=int, default=5000, help="control steps per case")
    parser.add_argument("--robots", nargs="*", default=list(ROBOT_NAMES))
    parser.add_argument("--tasks", nargs="*", default=None, help="default: all registered")
    args = parser.parse_args()
    tasks = task_names() if args.tasks is None else args.tasks

    print(f"Speed at {RATE:.0f} Hz, timestep 0.002 s, {args.steps} steps per case")
    print(f"{'case':18s} {'steps/s':>10s} {'x real':>8s} {'p50 us':>8s} {'p99 us':>8s} "
          f"{'max us':>8s} {'mj_step us':>9s}")
    for robot in args.robots:
        bench_speed(robot, Simulation(robot), args.steps)
    for name in tasks:
        task = get_task(name)
        bench_speed(f"{task.robot}+{name}", Simulation(task.robot, task), args.steps)
    if not tasks:
        print("(no task registered yet: lff_sim_bridge.tasks is empty)")

    print("\nServo: 0.5 rad/s step on each joint in turn, figures after a 0.1 s rise")
    print(f"{'robot':8s} {'joints':>6s} {'mean|dv|':>12s} {'worst mean':>12s} "
          f"{'max|dv|':>10s} {'lag mrad':>10s} {'held mrad':>10s}")
    for robot in args.robots:
        servo_figures(robot)


if __name__ == "__main__":
    main()
