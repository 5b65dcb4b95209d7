"""Where a learned model may drive a robot: the robot's limits and the demonstrated region.
ROS-free.

A model is learnt from a few demonstrations; far from them its velocity field means nothing (and
far enough, standardising a state overflows). Every velocity the learner serves therefore passes
an :class:`Envelope`:

- a state outside the demonstrated range of a joint by more than the margin is refused: a query
  gets no velocity, a trial's stream ends with a zero command and the reason ``left_region``;
- a velocity is scaled down, direction kept, until no joint exceeds its velocity limit;
- a velocity that is not finite is refused.

The demonstrated region is the per-joint [min, max] of every demonstrated position (rest
included: trials start there); the margin is ``margin_fraction`` of that joint's demonstrated
range, at least :data:`MIN_MARGIN`, and the region never reaches past the joint's position limits.
The limits come from the robot's model file (:func:`Limits.of_robot`), as a real robot's driver
would enforce them.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from . import kernels
from lff_common import validation

MIN_MARGIN = 0.05
"""The smallest margin beyond the demonstrated range of a joint [rad]: a joint the
demonstrations hardly moved still gets room for tremor."""
MARGIN_FRACTION = 0.5
"""The default margin, as a fraction of each joint's demonstrated range."""


@dataclass(frozen=True, eq=False)
class Limits:
    """A robot's limits for some of its joints.

    Attributes
    ----------
    robot : the robot's name ("" when the limits were given by hand)
    joints : the joints, in the model's order
    lower, upper : (D,) position limits [rad] (infinite when unknown)
    velocity : (D,) velocity limits [rad/s], finite and positive
    """

    robot: str
    joints: tuple[str, ...]
    lower: np.ndarray
    upper: np.ndarray
    velocity: np.ndarray

    def __post_init__(self) -> None:
        n = len(validation.names(self.joints, "joints"))
        lower = validation.float_array(self.lower, "lower", shape=(n,), finite=False)
        upper = validation.float_array(self.upper, "upper", shape=(n,), finite=False)
        if np.isnan(lower).any() or np.isnan(upper).any() or (lower >= upper).any():
            raise ValueError("position limits must have lower < upper for every joint")
        velocity = validation.float_array(self.velocity, "velocity limits", shape=(n,))
        if (velocity <= 0).any():
            raise ValueError(f"velocity limits must be > 0 rad/s, got {velocity.tolist()}")
        for name, value in (("lower", lower), ("upper", upper), ("velocity", velocity)):
            object.__setattr__(self, name, value)

    @classmethod
    def of_robot(cls, robot: str, joints: Sequence[str]) -> "Limits":
        """The limits of ``joints`` in the robot model ``robot`` (lff_sim_bridge's models).

        Raises
        ------
        ValueError
            an unknown robot, or a joint it does not have
        """
        from lff_sim_bridge.robot import load_robot

        model = load_robot(robot)
        index = model.indices(joints)
        return cls(robot, tuple(joints), model.lower[index], model.upper[index],
                   model.velocity_limit[index])

    def check_within(self, regions: np.ndarray, names: Sequence[str]) -> None:
        """Refuse demonstrations that reach beyond the position limits: a model of them would
        drive the robot there.

        Parameters
        ----------
        regions : (S, D, 2) each demonstration's [min, max] position per joint [rad]
        names : (S,) the demonstrations' names (bag paths), for the message

        Raises
        ------
        ValueError
            a demonstration outside the limits; the message names each such demonstration, its
            joint, the position it reached and the limits
        """
        below = regions[:, :, 0] < self.lower
        above = regions[:, :, 1] > self.upper
        problems = []
        for s, j in np.argwhere(below | above):
            value = regions[s, j, 0] if below[s, j] else regions[s, j, 1]
            problems.append(f"{names[s]}: {self.joints[j]} reaches {value:.4g} rad")
        if problems:
            joints = sorted({self.joints[j] for _, j in np.argwhere(below | above)})
            bounds = ", ".join(f"{name} [{self.lower[self.joints.index(name)]:.4g}, "
                               f"{self.upper[self.joints.index(name)]:.4g}] rad"
                               for name in joints)
            count = len({s for s, _ in np.argwhere(below | above)})
            raise ValueError(f"{count} demonstration(s) outside the {self.robot or 'given'} "
                             f"joint limits ({bounds}): {'; '.join(problems)}")

    @classmethod
    def given(cls, joints: Sequence[str], velocity: Sequence[float]) -> "Limits":
        """Velocity limits given by hand, without position limits (a robot that has no model
        here)."""
        n = len(joints)
        return cls("", tuple(joints), np.full(n, -np.inf), np.full(n, np.inf),
                   np.asarray(velocity, dtype=float))


@dataclass(frozen=True, eq=False)
class Envelope:
    """The states a model may act in and the velocities it may command.

    Parameters
    ----------
    joints : the model's joints
    region : (D, 2) demonstrated [min, max] positions [rad]
    limits : the robot's limits; None: none known (a library model, not driving a robot: only
        the region bounds it)
    margin_fraction : allowed distance beyond the region, as a fraction of each joint's range
    """

    joints: tuple[str, ...]
    region: np.ndarray
    limits: Limits | None
    margin_fraction: float = MARGIN_FRACTION

    def __post_init__(self) -> None:
        n = len(self.joints)
        region = validation.float_array(self.region, "region", shape=(n, 2))
        if (region[:, 0] > region[:, 1]).any():
            raise ValueError("region must hold [min, max] per joint")
        fraction = validation.positive(self.margin_fraction, "margin_fraction", allow_zero=True)
        margin = np.maximum(fraction * (region[:, 1] - region[:, 0]), MIN_MARGIN)
        object.__setattr__(self, "region", kernels.as_array(region))
        object.__setattr__(self, "margin", margin)
        low, high = region[:, 0] - margin, region[:, 1] + margin
        if self.limits is not None:
            low, high = np.maximum(low, self.limits.lower), np.minimum(high, self.limits.upper)
        object.__setattr__(self, "low", kernels.as_array(low))
        object.__setattr__(self, "high", kernels.as_array(high))
        object.__setattr__(self, "_speed_limits",
                           None if self.limits is None else kernels.as_array(self.limits.velocity))

    def check(self, state: np.ndarray) -> tuple[float, str | None]:
        """How far a (D,) float64 ``state`` [rad] lies outside the demonstrated region [rad]
        (0 inside), and why it is outside the envelope (None when it is inside; a non-finite
        state is outside)."""
        excursion, i = kernels.envelope_state(kernels.as_array(state), self.region, self.low,
                                              self.high)
        if i < 0:
            return excursion, None
        return excursion, (f"{self.joints[i]} at {state[i]:.4g} rad is outside the demonstrated "
                           f"range [{self.region[i, 0]:.4g}, {self.region[i, 1]:.4g}] rad by "
                           f"more than its margin {self.margin[i]:.3g} rad (or its joint limits)")

    def outside(self, state: np.ndarray) -> str | None:
        """Why (D,) ``state`` [rad] is outside the envelope, or None when it is inside."""
        return self.check(state)[1]

    def bound(self, velocity: np.ndarray) -> tuple[np.ndarray, float]:
        """``velocity`` (D,) float64 scaled down (direction kept) to the velocity limits (itself
        when within them), and the largest |v_i| / limit_i before scaling (0 without
        limits)."""
        if self._speed_limits is None:
            return velocity, 0.0
        return kernels.scale_to_limits(kernels.as_array(velocity), self._speed_limits)
