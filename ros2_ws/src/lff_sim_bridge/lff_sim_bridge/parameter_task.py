"""Parameter-space tasks ([GB12] Sect. 6): a trial run from one parameter vector theta.

In parameter space a whole trial is set by one vector ``theta`` (math.md §6.1): in mini-golf
where the ball lies and how fast and in which direction it is struck. A
:class:`ParameterSpace` names the parameters and their box; a :class:`ParameterTask` is a
:class:`~lff_sim_bridge.task.Task` whose trial ``theta`` sets up at the reset
(:meth:`ParameterTask.set_parameters`, then the Simulation's reset) and whose controller then
drives the robot: :meth:`ParameterTask.command` is the velocity of the controlled joints at
each control period, a function of ``theta`` and the number of periods since the reset only, so the same
theta gives the same trial in process and over DDS (where a trial manager streams the same
commands to a lockstep sim).
"""
from __future__ import annotations

import abc
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from lff_common import validation

from .task import Task


@dataclass(frozen=True, eq=False)
class ParameterSpace:
    """The named box a task's parameter vectors live in.

    Parameters
    ----------
    names : parameter names, distinct, e.g. ``("ball_x", "ball_y", "speed", "angle")``
    lower, upper : the box, shape (P,) each, lower < upper [the parameters' units]
    units : unit of each parameter, e.g. ``("m", "m", "m/s", "rad")`` ("" unitless)
    """

    names: tuple[str, ...]
    lower: np.ndarray
    upper: np.ndarray
    units: tuple[str, ...]

    def __post_init__(self) -> None:
        names = validation.names(self.names, "names")
        lower = validation.float_array(self.lower, "lower", shape=(len(names),))
        upper = validation.float_array(self.upper, "upper", shape=(len(names),))
        if np.any(lower >= upper):
            k = int(np.argmax(lower >= upper))
            raise ValueError(f"lower must be below upper, got {names[k]} in "
                             f"[{lower[k]:g}, {upper[k]:g}]")
        units = tuple(validation.text(u, "units") for u in self.units)
        if len(units) != len(names):
            raise ValueError(f"units must give one unit per parameter ({len(names)}), "
                             f"got {len(units)}")
        for name, value in (("names", names), ("units", units)):
            object.__setattr__(self, name, value)
        for name, value in (("lower", lower), ("upper", upper)):
            value.setflags(write=False)
            object.__setattr__(self, name, value)

    @property
    def dimension(self) -> int:
        """P, the number of parameters."""
        return len(self.names)

    @property
    def span(self) -> np.ndarray:
        """``upper - lower``, shape (P,)."""
        return self.upper - self.lower

    def contains(self, theta: np.ndarray) -> np.ndarray:
        """Whether each row of ``theta`` (shape (..., P)) lies in the box (bounds included)."""
        return np.all((theta >= self.lower) & (theta <= self.upper), axis=-1)

    def check(self, theta: Sequence[float] | np.ndarray, field: str = "parameters"
              ) -> np.ndarray:
        """``theta`` validated against the space.

        Returns
        -------
        np.ndarray
            The parameters as floats, shape (P,).

        Raises
        ------
        ValueError
            Wrong count, a non-finite value, or a value outside its range; the message names
            ``field``, the parameter, its unit and its range.
        """
        try:
            values = np.asarray(theta, dtype=float)
        except (TypeError, ValueError):
            raise ValueError(f"{field}: expected {self.dimension} numbers "
                             f"({', '.join(self.names)}), got {theta!r}") from None
        if values.shape != (self.dimension,):
            raise ValueError(f"{field}: expected {self.dimension} values "
                             f"({', '.join(self.names)}), got {values.size}")
        for name, unit, value, lo, hi in zip(self.names, self.units, values, self.lower,
                                            self.upper):
            if not (np.isfinite(value) and lo <= value <= hi):
                unit = f" {unit}" if unit else ""
                raise ValueError(f"{field}: {name} = {value:g}{unit} is outside its range "
                                 f"[{lo:g}, {hi:g}]{unit}")
        return values

    def describe(self) -> str:
        """One line: each parameter with its range and unit."""
        return ", ".join(f"{n} [{lo:g}, {hi:g}]{' ' + u if u else ''}"
                         for n, lo, hi, u in zip(self.names, self.lower, self.upper, self.units))


class ParameterTask(Task):
    """A Task whose trial is set by a parameter vector (module notes).

    Subclasses set :attr:`space` and :attr:`default_parameters` (both may be instance
    attributes) and implement :meth:`command`; :meth:`reset` reads :attr:`parameters`.
    """

    space: ParameterSpace
    default_parameters: np.ndarray

    def __init__(self) -> None:
        self._parameters = self.space.check(self.default_parameters, "default_parameters")

    @property
    def parameters(self) -> np.ndarray:
        """The parameters of the current (or next) trial, shape (P,) (a copy)."""
        return self._parameters.copy()

    def set_parameters(self, theta: Sequence[float] | np.ndarray) -> np.ndarray:
        """Set the next reset's parameters; returns them checked.

        Raises
        ------
        ValueError
            ``theta`` the space refuses (:meth:`ParameterSpace.check`); nothing changes.
        """
        self._parameters = self.space.check(theta)
        return self.parameters

    @abc.abstractmethod
    def command(self, step: int, period: float) -> np.ndarray:
        """The controller: velocity of the controlled joints [rad/s], shape (m,), for control
        period ``step`` after the reset (0: the first), each ``period`` [s] long, from
        :attr:`parameters`."""

    @property
    @abc.abstractmethod
    def motion_duration(self) -> float:
        """How long the controller moves the robot after a reset [s]; it commands zero
        velocity after that (the world goes on until the task's verdict)."""
