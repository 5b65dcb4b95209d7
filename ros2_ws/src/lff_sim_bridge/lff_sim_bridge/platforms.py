"""Platforms: where a parameter vector theta is tried and judged, in process ([GB12] Sect. 7).

A platform takes one theta and says what happened: a :class:`ParameterTask` in a
:class:`~lff_sim_bridge.sim.Simulation` (:class:`SimPlatform`: the golf tasks), or
:class:`AbstractPlatform`, [GB12] Sect. 7's "alternate abstract platform with only one
'correct' goal point, where users received color-based feedback" (no physics). Simulated
players (lff_teach) and the learner's in-process sessions (lff_learner) try theta here;
:func:`get_platform` makes one by name.

A :class:`SimPlatform` trial is exactly what a trial manager runs over DDS on a lockstep sim
bridge: reset with theta, the task's controller's command for each control period (zero once
its motion is done) until the task's verdict.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Protocol, Sequence

import numpy as np

from lff_common import validation

from .parameter_task import ParameterSpace, ParameterTask
from .sim import Simulation
from .task import Outcome, get_task, task_names

NO_ROBOT = "none"
"""The robot name of a platform without one (DemoInfo.robot of its bags)."""


@dataclass(frozen=True, eq=False)
class RobotRecord:
    """What the robot did during a simulated trial.

    Attributes
    ----------
    names : every reported joint
    stamps : (T,) time since the reset [s], one row per control period and the start
    positions : (T, n) [rad]
    commands : (T - 1, m) the velocity commands sent, controlled joints' order [rad/s]
    controlled : the controlled joints
    """

    names: tuple[str, ...]
    stamps: np.ndarray
    positions: np.ndarray
    commands: np.ndarray
    controlled: tuple[str, ...]


@dataclass(frozen=True, eq=False)
class Attempt:
    """One theta tried on a platform.

    Attributes
    ----------
    parameters : theta, shape (P,)
    outcome : the verdict; ``outcome.reward`` is the graded feedback in [0, 1] (golf: how near
        the hole the ball stopped; abstract: the colour level)
    observation : what a person watching would perceive: the golf task's
        :class:`~lff_sim_bridge.tasks.golf.Shot`, or the abstract platform's colour level
    robot : the robot's motion (None: no robot, or not recorded)
    """

    parameters: np.ndarray
    outcome: Outcome
    observation: Any
    robot: RobotRecord | None = None


class Platform(Protocol):
    """Tries parameter vectors."""

    name: str
    space: ParameterSpace
    robot: str

    def attempt(self, theta: Sequence[float] | np.ndarray, record: bool = False) -> Attempt:
        """Run ``theta`` once (ValueError for a theta the space refuses); ``record`` keeps the
        robot's motion."""


class SimPlatform:
    """A :class:`ParameterTask` in its own Simulation (module notes).

    Parameters
    ----------
    task : a registered ParameterTask's name
    control_rate : [Hz], the sim bridge node's default

    Raises
    ------
    ValueError
        unknown task, or one that takes no parameters
    """

    def __init__(self, task: str, control_rate: float = 500.0) -> None:
        made = get_task(task)
        if not isinstance(made, ParameterTask):
            raise ValueError(f"task: {task!r} takes no parameters (parameter-space platforms: "
                             f"{', '.join(platform_names())})")
        self.task = made
        self.name, self.space, self.robot = made.name, made.space, made.robot
        self.sim = Simulation(made.robot, made, control_rate=control_rate)

    def attempt(self, theta: Sequence[float] | np.ndarray, record: bool = False) -> Attempt:
        sim, task = self.sim, self.task
        theta = self.space.check(theta)
        sim.reset(parameters=theta)
        period = sim.control_period
        positions = [sim.joint_state().position.copy()] if record else []
        commands = []
        # Past the controller's motion (and one zero command) the last command is repeated:
        # the same as sending zero every period, without checking it every period.
        moving = math.ceil(task.motion_duration / period) + 1
        step = 0
        while sim.outcome() is None:
            command = task.command(step, period)
            state = sim.step(command if step <= moving else None)
            step += 1
            if record:
                positions.append(state.position.copy())
                commands.append(command)
        robot = None
        if record:
            robot = RobotRecord(sim.joint_names, np.arange(step + 1) * period,
                                np.array(positions), np.array(commands).reshape(step, -1),
                                sim.controlled_joints)
        return Attempt(theta, sim.outcome(), getattr(task, "shot", None), robot)


class AbstractPlatform:
    """The abstract 4-D platform ([GB12] Sect. 7): one correct point, colour-like feedback.

    theta is in the unit box [0, 1]^4 (parameters ``p1`` .. ``p4``, unitless). An attempt
    succeeds when it lies within :attr:`radius` of :attr:`goal`; otherwise its feedback is a
    colour level, the distance ``d`` to the goal quantised into :attr:`levels` steps of
    :attr:`level_width`: ``level = max(0, levels - ceil(d / level_width)) / levels``, 1 just
    outside the goal's ball ... 0 far away, like a colour ramp a person reads off a screen
    (it says how near, never in which direction). ``outcome.reward`` is the level, the
    failure mode ``"miss"``.
    """

    name = "abstract_4d"
    robot = NO_ROBOT
    space = ParameterSpace(("p1", "p2", "p3", "p4"), np.zeros(4), np.ones(4), ("", "", "", ""))
    goal = np.array([0.62, 0.31, 0.74, 0.45])
    """The one correct point: away from the box's centre and its corners."""
    radius = 0.06
    """Success radius."""
    levels = 10
    level_width = 0.08
    """The distance one colour level spans."""

    def feedback(self, theta: np.ndarray) -> float:
        """The colour level of ``theta`` (class notes), shape (..., 4) -> (...)."""
        d = np.linalg.norm(np.asarray(theta, dtype=float) - self.goal, axis=-1)
        return np.maximum(0, self.levels - np.ceil(d / self.level_width)) / self.levels

    def attempt(self, theta: Sequence[float] | np.ndarray, record: bool = False) -> Attempt:
        theta = self.space.check(theta)
        distance = float(np.linalg.norm(theta - self.goal))
        if distance <= self.radius:
            return Attempt(theta, Outcome(success=True, reward=1.0, time=0.0,
                                          note="on the goal"), 1.0)
        level = float(self.feedback(theta))
        return Attempt(theta, Outcome(success=False, failure_mode="miss", reward=level,
                                      time=0.0,
                                      note=f"colour level {round(level * self.levels)} of "
                                           f"{self.levels}"), level)


def platform_names() -> tuple[str, ...]:
    """Every platform: the registered parameter-space tasks and the abstract one, sorted."""
    return tuple(sorted([*(n for n in task_names() if isinstance(get_task(n), ParameterTask)),
                         AbstractPlatform.name]))


def get_platform(name: str) -> Platform:
    """A new platform by name (:func:`platform_names`); ValueError for an unknown one."""
    validation.text(name, "platform")
    if name == AbstractPlatform.name:
        return AbstractPlatform()
    if name not in platform_names():
        raise ValueError(f"platform: unknown platform {name!r}; expected one of "
                         f"{', '.join(platform_names())}")
    return SimPlatform(name)


