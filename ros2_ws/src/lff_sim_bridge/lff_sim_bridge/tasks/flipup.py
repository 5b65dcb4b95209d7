"""WAM FlipUp (000 Sect. 4.1 and 4.3, 001 Sect. IV-A): make a foam block stand on its end.

The scene (``models/flipup.xml``): a square foam block, 0.18 x 0.075 x 0.075 m and 36 g, lies on
a low bench (top 0.296 m), its near end protruding 56 mm over the bench's edge towards the robot.
The WAM's hand starts under the protruding end, touching it (1 mm gap), and rises with
``wam/shoulder_pitch_joint`` (the one joint with the lever arm for the job: the WAM's wrist
joints move the hand at most 0.12 m/s at their 2 rad/s limit). The block pivots about its far
bottom edge; the hand slides off its near end after lifting it about 45 deg, short of the
block's balance point (67.4 deg), so the block only stands up after a flight:

- too little momentum: it falls back onto the bench, ``failure_mode="too_little"``,
  reward ``exp(-min_t |phi|)``;
- too much: it passes upright and topples onto the bench beyond, ``failure_mode="too_much"``,
  reward ``exp(-6 |phidot(t*)|)``, t* the first instant it is upright;
- success: upright within 10 deg and nearly still for 1 s, reward 1.

``phi`` is the block's tilt from the bench's normal [rad] (000 Sect. 4.3): +pi/2 lying as it
starts, 0 standing on its far end, -pi/2 toppled; ``phidot`` its rate [rad/s].
"""
from __future__ import annotations

import math
from types import MappingProxyType

import mujoco
import numpy as np

from ..task import Outcome, register_task
from .fixtures import box_top
from .scripted import ScriptedTask

UPRIGHT = math.radians(10.0)
"""Largest tilt that counts as standing [rad]."""
STILL_TIME = 1.0
"""How long the block must stand nearly still [s]."""
STILL_RATE = 0.2
"""Largest angular speed [rad/s] of a block standing "nearly still" ..."""
STILL_SPEED = 0.02
"""... and largest speed of its centre [m/s]."""
LIFTED = math.radians(80.0)
"""A block tilted less than this has left its resting pose [rad] ..."""
FELL_BACK = math.radians(85.0)
"""... and one tilted more than this again after it has fallen back [rad]."""
TOPPLED = math.radians(-45.0)
"""A block tilted beyond this has toppled over its far edge [rad]."""
RATE_SCALE = 6.0
"""000 Sect. 4.3's scaling of |phidot| in the too-much reward [s/rad]."""


@register_task
class FlipUp(ScriptedTask):
    """The FlipUp task (module docstring); the joint moves from 1.75 to 1.3 rad.

    Success window (docs/tasks.md): minimum-jerk attempts to 1.3 rad whose peak velocity lies
    in :attr:`success_window` succeed; slower ones fall back, faster ones topple.
    """

    name = "flipup"
    robot = "wam"
    scene = "flipup.xml"
    controlled_joints = ("wam/shoulder_pitch_joint",)
    initial_position = MappingProxyType({
        "wam/shoulder_pitch_joint": 1.75,
        "wam/elbow_pitch_joint": -0.2,
        "wam/wrist_yaw_joint": -1.5708,
        "wam/wrist_pitch_joint": 1.57,
    })
    end_position = 1.3
    timeout = 5.0
    failure_modes = ("too_little", "too_much")
    success_window = (1.25, 1.42)

    def reset(self, model: mujoco.MjModel, data: mujoco.MjData,
              rng: np.random.Generator) -> None:
        block = model.body("block")
        self._body = block.id
        self._dof = int(model.jnt_dofadr[block.jntadr[0]])
        self._bench_top = box_top(model, "bench")
        self._closest = math.pi / 2   # min |phi| so far
        self._lifted = False
        self._upright_rate: float | None = None   # |phidot| at the first upright instant
        self._still_since: float | None = None

    def tilt(self, data: mujoco.MjData) -> tuple[float, float]:
        """The block's tilt ``phi`` [rad] and its rate ``phidot`` [rad/s] (module docstring)."""
        rotation = data.xmat[self._body].reshape(3, 3)
        # The block's x axis points from its near end to its far end (the pivot); phi is the
        # angle of the pivot-to-near-end direction from the vertical, in the x-z plane.
        phi = math.atan2(rotation[0, 0], -rotation[2, 0])
        omega = rotation @ data.qvel[self._dof + 3:self._dof + 6]   # world frame [rad/s]
        # Turning about +y lifts the near end, i.e. decreases phi.
        return phi, -float(omega[1])

    def update(self, model: mujoco.MjModel, data: mujoco.MjData) -> Outcome | None:
        phi, rate = self.tilt(data)
        time = float(data.time)
        self._closest = min(self._closest, abs(phi))
        self._lifted = self._lifted or phi < LIFTED
        if self._upright_rate is None and phi <= 0.0:
            self._upright_rate = abs(rate)
        fell_off = data.xpos[self._body, 2] < self._bench_top
        if phi < TOPPLED or (fell_off and phi < 0.0):
            speed = self._upright_rate
            return Outcome(success=False, failure_mode="too_much", time=time,
                           reward=math.exp(-RATE_SCALE * speed),
                           note=f"passed upright at {speed:.2f} rad/s and toppled"
                                + (" off the bench" if fell_off else ""))
        if (self._lifted and phi > FELL_BACK) or fell_off:
            return Outcome(success=False, failure_mode="too_little", time=time,
                           reward=math.exp(-self._closest),
                           note=f"fell back after coming within "
                                f"{math.degrees(self._closest):.1f} deg of upright"
                                + (" and off the bench" if fell_off else ""))
        velocity = data.qvel[self._dof:self._dof + 6]
        still = (abs(phi) <= UPRIGHT and np.linalg.norm(velocity[3:]) < STILL_RATE
                 and np.linalg.norm(velocity[:3]) < STILL_SPEED)
        if not still:
            self._still_since = None
        elif self._still_since is None:
            self._still_since = time
        elif time - self._still_since >= STILL_TIME - 1e-9:
            return Outcome(success=True, time=time, reward=1.0,
                           note=f"stood upright ({math.degrees(phi):+.1f} deg) and still for "
                                f"{STILL_TIME:g} s")
        return None
