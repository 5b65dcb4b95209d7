"""A scripted person using the peg-in-hole teaching device ([HDM20] Sect. IV-A, Figs. 4-5).

ROS-free. The person holds the device (the ``peg_in_hole_teach`` scene: a mocap hand holding the
device through a soft weld) and moves it along a plan of waypoints for the device's tip and tilt,
joined by minimum-jerk segments; watching the tip (hand-eye feedback), they correct its sideways
drift with an integral term (gain :attr:`DevicePerson.correction_gain`, at most
:attr:`DevicePerson.max_correction`), never its height: pressed onto the block, the hand sits a
little below the tip and the soft grip pushes.

Kinds ([HDM20]: 3 successful and 12 failed demonstrations of 10 s):

- ``success``, the manipulation primitives: (1) approach tilted (the top 0.10-0.18 rad towards
  the hole, so the leading edge of the peg's end is lowest), touch the block 8 mm before the
  hole's axis and slide until the tip fits into the hole's mouth; (2) align the device vertically
  while keeping contact; (3) insert to the bottom;
- ``overshoot_+x``, ``overshoot_-x``, ``overshoot_+y``, ``overshoot_-y``: the same approach and
  touch, then, as a robot that overshoots would, the slide goes 12-18 mm past the hole in that
  direction (+y carries on over the hole, -y slides back, +-x to the side) and the device is
  righted there.

Each seed varies the start (+-1 mm), the phases' timing (x U[0.9, 1.1], within 10 s), the tilt,
the press (0.5-1.5 mm) and the overshoot. Positions are in the world frame of the scene [m].
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from lff_common import validation

DEVICE_KINDS = ("success", "overshoot_+x", "overshoot_-x", "overshoot_+y", "overshoot_-y")
"""What a demonstration aims at."""
TIP_OFFSET = 0.12
"""The device's tip below its marker frame (the hand) along the device's axis [m]."""
_DIRECTIONS = {"overshoot_+x": (1.0, 0.0), "overshoot_-x": (-1.0, 0.0),
               "overshoot_+y": (0.0, 1.0), "overshoot_-y": (0.0, -1.0)}


def minimum_jerk(s: float) -> float:
    """The minimum-jerk blend 10 s^3 - 15 s^4 + 6 s^5 of s clipped to [0, 1]."""
    s = min(max(s, 0.0), 1.0)
    return s ** 3 * (10.0 - 15.0 * s + 6.0 * s ** 2)


@dataclass(frozen=True)
class Waypoint:
    """Where the person wants the tip [m], shape (3,), and the device's tilt about x [rad]
    (positive: the top leans towards +y) at ``time`` [s]."""

    time: float
    tip: tuple[float, float, float]
    tilt: float


def plan(kind: str, hole: Sequence[float], start: Sequence[float],
         rng: np.random.Generator) -> list[Waypoint]:
    """The person's waypoints for one demonstration of ``kind``.

    Parameters
    ----------
    kind : one of :data:`DEVICE_KINDS`
    hole : the hole's axis and mouth (x, y, top z) [m]
    start : the tip's start [m], shape (3,)
    rng : the demonstration's variability
    """
    validation.choice(kind, "kind", DEVICE_KINDS)
    hx, hy, top = (float(v) for v in hole)
    sx, sy, sz = (float(v) + d for v, d in zip(start, (*rng.uniform(-0.001, 0.001, 2), 0.0)))
    tilt = float(rng.uniform(0.10, 0.18))
    press = float(rng.uniform(0.0005, 0.0015))
    times = np.array([1.5, 3.0, 5.5, 7.5, 9.5]) * rng.uniform(0.9, 1.1, 5)
    times = np.minimum(np.maximum.accumulate(times), 9.6)
    touch = Waypoint(float(times[1]), (hx, hy - 0.008, top - press), tilt)
    common = [Waypoint(0.0, (sx, sy, sz), 0.0),
              Waypoint(float(times[0]), (hx, hy - 0.008, top + 0.003), tilt), touch]
    if kind == "success":
        return common + [
            Waypoint(float(times[2]), (hx, hy - 0.001, top - press), tilt),
            Waypoint(float(times[3]), (hx, hy, top - press - 0.001), 0.0),
            Waypoint(float(times[4]), (hx, hy, top - 0.021), 0.0)]
    dx, dy = _DIRECTIONS[kind]
    reach = float(rng.uniform(0.012, 0.018))
    end = (hx + dx * reach, hy + dy * reach, top - press)
    return common + [Waypoint(float(times[2]), end, tilt * 0.5),
                     Waypoint(float(times[3]), end, 0.0)]


class DevicePerson:
    """Moves the device's hand so that its tip follows :func:`plan`.

    Parameters
    ----------
    kind : one of :data:`DEVICE_KINDS`
    hole, start : as :func:`plan`
    seed : the demonstration's variability (an int >= 0 or a Generator)
    """

    correction_gain = 4.0
    """[1/s]: how fast the person corrects the tip's sideways error."""
    max_correction = 0.015
    """[m]: the largest sideways correction."""

    def __init__(self, kind: str, hole: Sequence[float], start: Sequence[float],
                 seed: int | np.random.Generator = 0) -> None:
        self.kind = kind
        self.waypoints = plan(kind, hole, start, validation.random_state(seed))
        self._correction = np.zeros(2)

    def reference(self, t: float) -> tuple[np.ndarray, float]:
        """The tip [m], shape (3,), and tilt [rad] the person aims at, at ``t`` [s]."""
        points = self.waypoints
        for a, b in zip(points, points[1:]):
            if t < b.time:
                s = minimum_jerk((t - a.time) / (b.time - a.time))
                tip = np.array(a.tip) + s * (np.array(b.tip) - np.array(a.tip))
                return tip, a.tilt + s * (b.tilt - a.tilt)
        return np.array(points[-1].tip), points[-1].tilt

    def hand_pose(self, t: float, tip: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
        """The hand's pose for time ``t`` [s] given the measured tip [m], shape (3,).

        Returns
        -------
        position : [m], shape (3,)
        quaternion : (w, x, y, z), shape (4,)
        """
        target, tilt = self.reference(t)
        self._correction = np.clip(
            self._correction + self.correction_gain * (target[:2] - tip[:2]) * dt,
            -self.max_correction, self.max_correction)
        axis = np.array([0.0, math.sin(tilt), math.cos(tilt)])
        position = target + TIP_OFFSET * axis
        position[:2] += self._correction
        return position, np.array([math.cos(-tilt / 2), math.sin(-tilt / 2), 0.0, 0.0])
