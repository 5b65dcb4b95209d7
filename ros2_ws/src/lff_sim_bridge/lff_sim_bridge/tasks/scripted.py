"""Scripted attempts of the 1-D tasks: minimum-jerk motions of the controlled joint.

A scripted attempt moves the task's one controlled joint from its start position to an end
position along a minimum-jerk profile (Flash and Hogan), at rest at both ends:

    q(t) = q0 + (q1 - q0) (10 s^3 - 15 s^4 + 6 s^5),   s = t / T,

so the velocity is a bell that peaks at mid-time with ``1.875 |q1 - q0| / T``. The family of
attempts with a fixed end position and a varying duration (equivalently, peak velocity) runs
from too slow through the task's success window to too fast; each task names one attempt of
each kind (:meth:`ScriptedTask.reference_attempt`), for the tests and the teach-mode
demonstrators, and ``tools/task_window.py`` sweeps the family to measure the window.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from types import MappingProxyType
from typing import TYPE_CHECKING, Iterator, Mapping

import numpy as np

from lff_common import validation

from ..task import Outcome, Task

if TYPE_CHECKING:
    from ..sim import JointStateSample, Simulation

PEAK_FACTOR = 1.875
"""Peak velocity of a minimum-jerk motion over its mean velocity, ``|q1 - q0| / T``."""
REFERENCE_FACTORS = (0.4, 1.3)
"""Peak velocities of the reference failures, as multiples of the success window's centre: far
too slow and clearly too fast, as a person who failed once far too gently and once too hard.
Asymmetric, so that the mean of the two fails too ([GB11] Sect. V), whichever mean a learner
lands on: their midpoint (0.85 times the centre, where Balanced Mean starts) and their harmonic
mean (0.61: a mixture fitted to both weighs each by the time it spends at a position, which
pulls its mean velocity from the midpoint towards there) both lie below the window. No pair
with both above it exists within the velocity limits: the harmonic mean stays near the slower
failure."""


def minimum_jerk_position(q0: float, q1: float, phase: np.ndarray) -> np.ndarray:
    """Positions [rad] of the minimum-jerk motion from ``q0`` to ``q1`` at ``phase`` = time /
    motion time (clipped to [0, 1]: at rest before and after)."""
    s = np.clip(phase, 0.0, 1.0)
    return q0 + (q1 - q0) * s**3 * (10.0 - 15.0 * s + 6.0 * s**2)


def minimum_jerk(q0: float, q1: float, duration: float, dt: float) -> np.ndarray:
    """Velocity commands that move a joint from ``q0`` to ``q1`` along a minimum-jerk profile.

    Parameters
    ----------
    q0, q1 : start and end position [rad]
    duration : motion time T [s]
    dt : command period [s] (the Simulation's ``control_period``)

    Returns
    -------
    np.ndarray
        Shape (ceil(T / dt),): command k [rad/s] is the mean velocity over
        ``[k dt, (k + 1) dt]`` (the last period is cut at T), so integrating the commands, as the
        servo reference does, lands exactly on the profile at every period and on ``q1`` at the
        end.

    Raises
    ------
    ValueError
        For a non-finite position or a duration or period that is not positive.
    """
    start, end = validation.real(q0, "q0"), validation.real(q1, "q1")
    total = validation.positive(duration, "duration")
    period = validation.positive(dt, "dt")
    steps = max(1, math.ceil(total / period - 1e-9))
    return np.diff(minimum_jerk_position(start, end, np.arange(steps + 1) * period / total)) \
        / period


@dataclass(frozen=True)
class Attempt:
    """One scripted attempt: a minimum-jerk motion from the task's start to ``end_position``.

    Attributes
    ----------
    duration : motion time [s], > 0
    end_position : where the controlled joint stops [rad]
    """

    duration: float
    end_position: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "duration", validation.positive(self.duration, "duration"))
        object.__setattr__(self, "end_position", validation.real(self.end_position, "end_position"))

    @classmethod
    def with_peak(cls, start: float, end: float, peak_velocity: float) -> "Attempt":
        """The attempt from ``start`` to ``end`` [rad] whose velocity peaks at ``peak_velocity``
        [rad/s] (magnitude)."""
        peak = validation.positive(peak_velocity, "peak_velocity")
        distance = abs(validation.real(end, "end") - validation.real(start, "start"))
        if distance == 0.0:
            raise ValueError("end: the attempt must move the joint (end == start)")
        return cls(duration=PEAK_FACTOR * distance / peak, end_position=end)

    def peak_velocity(self, start: float) -> float:
        """The peak speed [rad/s] of this attempt from ``start`` [rad]."""
        distance = abs(self.end_position - validation.real(start, "start"))
        return PEAK_FACTOR * distance / self.duration


class ScriptedTask(Task):
    """A 1-D task with scripted reference attempts (subclass it, then register it).

    Class attributes, besides those of :class:`~lff_sim_bridge.task.Task`
    ------------------------------------------------------------------------
    controlled_joints : exactly one joint; ``initial_position`` holds its start position
    end_position : where every scripted attempt stops [rad]
    failure_modes : (the too-slow failure, the too-fast failure), e.g. ("too_little",
        "too_much")
    success_window : (lowest, highest) peak velocity [rad/s] of the scripted family that
        succeeds, as ``tools/task_window.py`` measured it (docs/tasks.md)
    """

    end_position: float
    failure_modes: tuple[str, str]
    success_window: tuple[float, float]

    @property
    def attempt_peaks(self) -> Mapping[str, float]:
        """Attempt kind -> peak velocity [rad/s] of the reference attempt of that kind.

        ``"success"``: the centre of :attr:`success_window`; the too-slow failure mode:
        :data:`REFERENCE_FACTORS` [0] times that, the too-fast one [1] times that.
        """
        centre = 0.5 * (self.success_window[0] + self.success_window[1])
        slow, fast = self.failure_modes
        return MappingProxyType({slow: REFERENCE_FACTORS[0] * centre, "success": centre,
                                 fast: REFERENCE_FACTORS[1] * centre})

    @property
    def joint(self) -> str:
        """The controlled joint."""
        return self.controlled_joints[0]

    @property
    def start_position(self) -> float:
        """Where the controlled joint starts each trial [rad]."""
        return float(self.initial_position[self.joint])

    def attempt(self, peak_velocity: float) -> Attempt:
        """The scripted attempt of this task with the given peak velocity [rad/s]."""
        return Attempt.with_peak(self.start_position, self.end_position, peak_velocity)

    def reference_attempt(self, kind: str) -> Attempt:
        """The named attempt: a failure mode of :attr:`failure_modes` or ``"success"``.

        Raises
        ------
        ValueError
            For another kind (the message lists this task's kinds).
        """
        try:
            peak = self.attempt_peaks[kind]
        except KeyError:
            raise ValueError(f"kind: {self.name} has the attempts "
                             f"{', '.join(self.attempt_peaks)}; got {kind!r}") from None
        return self.attempt(peak)


def attempt_states(sim: Simulation, attempt: Attempt,
            seed: int | np.random.Generator | None = None) -> Iterator[JointStateSample]:
    """Run one scripted attempt in a Simulation of a 1-D task, one control period at a time.

    The Simulation is reset (with ``seed``, see :meth:`Simulation.reset`), then the attempt's
    commands are sent one per control period, then zero velocity (the joint holds its end
    position), until the task decides or times out.

    Parameters
    ----------
    sim : a :class:`~lff_sim_bridge.sim.Simulation` with a task and one controlled joint
    attempt : the motion to play
    seed : passed to ``sim.reset``

    Yields
    ------
    JointStateSample
        The state after each period; the last one is the period of the verdict
        (``sim.outcome()``), between yields the Simulation's model and data may be read.

    Raises
    ------
    ValueError
        When the Simulation has no task or more than one controlled joint.
    """
    check_one_joint_task(sim)
    start = sim.reset(seed=seed)[0]
    yield from run_commands(sim, minimum_jerk(start, attempt.end_position, attempt.duration,
                                              sim.control_period))


def check_one_joint_task(sim: Simulation) -> None:
    """ValueError unless ``sim`` is a Simulation of a task with one controlled joint."""
    if sim.task is None or len(sim.controlled_joints) != 1:
        raise ValueError(f"sim: expected a Simulation of a 1-D task, got task {sim.task!r} "
                         f"with controlled joints {sim.controlled_joints}")


def run_commands(sim: Simulation, commands: np.ndarray, min_steps: int = 0
                 ) -> Iterator[JointStateSample]:
    """Step a one-joint task with ``commands`` [rad/s], one per control period, then with zero
    velocity, until the task's verdict is in and at least ``min_steps`` periods have run.

    Yields
    ------
    JointStateSample
        The state after each period.
    """
    step = 0
    while step < min_steps or sim.outcome() is None:
        yield sim.step((commands[step] if step < commands.size else 0.0,))
        step += 1


def play(sim: Simulation, attempt: Attempt,
         seed: int | np.random.Generator | None = None) -> Outcome:
    """Run one scripted attempt to its verdict (:func:`attempt_states`) and return the outcome."""
    for _ in attempt_states(sim, attempt, seed):
        pass
    return sim.outcome()
