"""Trajectory generation from a velocity policy without a simulator ([GB11] Sect. III, math.md §5).

    xi_{t+1} = xi_t + xidot_t dt

until the speed falls below a threshold or the time passes a limit ([GB11] uses 1.5 x the longest
demonstration: :data:`DURATION_FACTOR`). Joint limits, when given, clip the integrated position;
the recorded velocity is the one actually applied.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .policy import VelocityPolicy
from lff_common import validation

DURATION_FACTOR = 1.5


@dataclass(frozen=True)
class Rollout:
    """A generated trajectory of T steps.

    Attributes
    ----------
    positions : (T + 1, D) positions, starting with x0 [rad]
    velocities : (T, D) applied velocities [rad/s]
    mean_velocities : (T, D) the GMR mean at each step [rad/s]
    exploration : (T,) eps at each step
    iterations : (T,) optimiser iterations at each step
    dt : step [s]
    stop_reason : "min_speed" (the policy came to rest), "joint_limit" (a limit stopped the
        motion) or "max_duration"
    """

    positions: np.ndarray
    velocities: np.ndarray
    mean_velocities: np.ndarray
    exploration: np.ndarray
    iterations: np.ndarray
    dt: float
    stop_reason: str

    @property
    def times(self) -> np.ndarray:
        """(T + 1,) time of each position [s]."""
        return np.arange(len(self.positions)) * self.dt


def rollout(policy: VelocityPolicy, x0: object, dt: float, *, max_duration: float,
            min_speed: float, joint_limits: object = None) -> Rollout:
    """Roll a policy out from ``x0``.

    Parameters
    ----------
    policy : anything with ``velocity(state, previous=None) -> (velocity, info)``
    x0 : (D,) start position [rad]
    dt : integration step [s] > 0
    max_duration : time limit [s] > 0 (e.g. DURATION_FACTOR x the longest demonstration)
    min_speed : stop once the applied speed (Euclidean norm) is below this [rad/s] >= 0
    joint_limits : optional (D, 2) [lower, upper] position limits [rad]; x0 must lie within

    Returns
    -------
    Rollout
    """
    x = validation.float_array(x0, "x0", ndim=1)
    n = len(x)
    dt = validation.positive(dt, "dt")
    max_duration = validation.positive(max_duration, "max_duration")
    min_speed = validation.positive(min_speed, "min_speed", allow_zero=True)
    lower = upper = None
    if joint_limits is not None:
        limits = validation.float_array(joint_limits, "joint_limits", shape=(n, 2))
        lower, upper = limits[:, 0], limits[:, 1]
        if (lower >= upper).any():
            raise ValueError("joint_limits must have lower < upper in every row")
        if ((x < lower) | (x > upper)).any():
            raise ValueError(f"x0 {x.tolist()} lies outside joint_limits")
    n_steps = int(np.floor(max_duration / dt + 1e-9))
    positions, velocities, means, eps, iterations = [x], [], [], [], []
    previous = None
    stop_reason = "max_duration"
    for _ in range(n_steps):
        velocity, info = policy.velocity(x, previous)
        previous = velocity
        target = x + velocity * dt
        reached = target if lower is None else np.clip(target, lower, upper)
        applied = (reached - x) / dt
        if np.linalg.norm(applied) < min_speed:
            clipped = np.linalg.norm(velocity) >= min_speed
            stop_reason = "joint_limit" if clipped else "min_speed"
            break
        x = reached
        positions.append(x)
        velocities.append(applied)
        means.append(info.mean_velocity)
        eps.append(info.exploration)
        iterations.append(info.iterations)
    return Rollout(np.array(positions), np.array(velocities).reshape(-1, n),
                   np.array(means).reshape(-1, n), np.array(eps, dtype=float),
                   np.array(iterations, dtype=int), dt, stop_reason)
