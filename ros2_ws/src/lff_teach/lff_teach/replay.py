"""Replaying a recorded 1-D trajectory on the simulated robot, to judge it by the task monitor.

A refined skeleton throw (:mod:`lff_teach.refinement`) is a 30 fps RShoulderPitch trajectory;
to know whether the NAO throwing it gets the ball into the basket, the robot executes it in the
in-process :class:`lff_sim_bridge.sim.Simulation` through its velocity servo, as a velocity
controller would: the trajectory is interpolated linearly at the control period and each
command is the interpolant's mean velocity over its period, so the servo reference passes
through every recorded sample (the servo clips the commands to the joint's velocity limit).
After the last sample the joint is held until the task's verdict.
"""
from __future__ import annotations

import math

import numpy as np

from lff_sim_bridge.sim import Simulation
from lff_sim_bridge.task import Outcome
from lff_sim_bridge.tasks.scripted import check_one_joint_task, run_commands
from lff_common import validation


def trajectory_commands(stamps: np.ndarray, positions: np.ndarray, dt: float) -> np.ndarray:
    """Velocity commands that follow a sampled trajectory.

    Parameters
    ----------
    stamps : (T,) sample times [s], strictly increasing, T >= 2
    positions : (T,) joint positions [rad] at those times
    dt : control period [s]

    Returns
    -------
    np.ndarray
        Shape (ceil((stamps[-1] - stamps[0]) / dt),): command k [rad/s] is the mean velocity of
        the linear interpolant over ``[stamps[0] + k dt, stamps[0] + (k + 1) dt]`` (the last
        period cut at the final sample), so their integral from ``positions[0]`` meets every
        period's interpolated position and ends on ``positions[-1]``.

    Raises
    ------
    ValueError
        mismatched, non-finite or too short arrays, stamps not increasing, dt not positive
    """
    times = validation.float_array(stamps, "stamps", ndim=1)
    values = validation.float_array(positions, "positions", ndim=1)
    period = validation.positive(dt, "dt")
    if times.size != values.size or times.size < 2:
        raise ValueError(f"stamps and positions must have one length >= 2, got {times.size} "
                         f"and {values.size}")
    if np.any(np.diff(times) <= 0.0):
        raise ValueError("stamps must increase strictly")
    span = times[-1] - times[0]
    steps = max(1, math.ceil(span / period - 1e-9))
    grid = np.minimum(times[0] + np.arange(steps + 1) * period, times[-1])
    return np.diff(np.interp(grid, times, values)) / period


def replay(sim: Simulation, stamps: np.ndarray, positions: np.ndarray) -> Outcome:
    """Execute a trajectory of the task's controlled joint and return the task's verdict.

    The Simulation is reset with the joint at ``positions[0]``, commanded along the trajectory
    (:func:`trajectory_commands`), then held at zero velocity until the task decides or times
    out.

    Parameters
    ----------
    sim : a Simulation of a task with one controlled joint
    stamps, positions : (T,) the trajectory [s], [rad]

    Raises
    ------
    ValueError
        no task or more than one controlled joint, a start outside the joint's limits, or a
        malformed trajectory
    """
    check_one_joint_task(sim)
    commands = trajectory_commands(stamps, positions, sim.control_period)
    sim.reset(initial_position=[float(positions[0])])
    for _ in run_commands(sim, commands):
        pass
    return sim.outcome()
