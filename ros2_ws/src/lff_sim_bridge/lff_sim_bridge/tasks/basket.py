"""WAM Basket ([GB12] Sect. 4.1 and 4.3, [GB11] Sect. IV-B): launch a ball with a catapult into a basket.

The scene (``models/basket.xml``): a catapult stands beside the arm, its throwing arm pointing
back towards the robot with a 40 mm ball in its cup, its pad forward of the pivot (set 20 deg up
on the lever) under the WAM's palm, which starts touching it (1 mm gap, [GB12]: "the robot's end
effector already touching the catapult"). ``wam/shoulder_pitch_joint`` drives the hand down
and forward, from 0.6 to 0.84 rad: the palm presses the pad, turning the lever 5-7 times as fast
as the shoulder, for the first 40 % of the way. The lever leaves the palm, at 44-48 % of the
motion's time, when the bell-shaped velocity profile is near its peak, the lever's gain in
speed no longer outpacing the palm's or the palm reaching the pad's end; it flies on into its
stop at 55 deg and the ball flies on, over the pivot, towards the wall 0.95 m in front of the
robot, where a basket (0.10 m deep) hangs with its lip at 0.85 m. The palm follows through past
the pad's end. The launch is so decided by the hand's speed around the middle of the motion,
and grows linearly with it (:class:`PalmPush`).

- Success: the ball comes to rest in the basket (nearly still for 0.2 s), reward 1.
- Failure: ``y`` is the ball's height above the basket's lip when it first touches something
  other than the catapult (the wall, the basket, the stand or the floor);
  ``failure_mode="over"`` for ``y >= 0`` (it hit the wall above the basket and rebounded out,
  or flew beyond), ``"under"`` for ``y < 0`` (below the basket, or short); reward
  ``exp(-|y|)``, ``y`` in metres. A ball that comes to rest on the catapult without touching
  anything else (never launched, or fallen back onto the throwing arm) is scored as one that
  fell to the floor, ``y`` = the floor's height minus the lip's: it is the worst of the
  too-slow attempts, and its height on the catapult says nothing of the throw. A failure is
  decided once the ball is below the basket's bottom after that first touch, or at rest outside
  the basket.
"""
from __future__ import annotations

import math
from types import MappingProxyType

import mujoco
import numpy as np

from ..task import Outcome, register_task
from .ball import BallTracker
from .fixtures import Box, box_top
from .scripted import ScriptedTask

PUSH = "push"
"""The scene's joint equality standing for the palm's push on the pad."""
BASKET_WALLS = ("basket_front", "basket_left", "basket_right", "wall")
LAUNCHER = ("lever", "stop", "rest")


@register_task
class Basket(ScriptedTask):
    """The Basket task (module docstring); the joint moves from 0.6 to 0.84 rad.

    Success window (docs/tasks.md): minimum-jerk attempts to 0.84 rad whose peak velocity lies in
    :attr:`success_window` succeed; slower ones fall short or below, faster ones hit the wall
    above the basket. :meth:`update` also switches the palm's push (:class:`PalmPush`) in
    ``data``.
    """

    name = "basket"
    robot = "wam"
    scene = "basket.xml"
    controlled_joints = ("wam/shoulder_pitch_joint",)
    initial_position = MappingProxyType({
        "wam/shoulder_pitch_joint": 0.6,
        "wam/elbow_pitch_joint": 1.2,
        "wam/wrist_yaw_joint": -1.5708,
        "wam/wrist_pitch_joint": 1.57,
    })
    end_position = 0.84
    timeout = 4.0
    failure_modes = ("under", "over")
    success_window = (1.17, 1.32)

    def reset(self, model: mujoco.MjModel, data: mujoco.MjData,
              rng: np.random.Generator) -> None:
        self._push = PalmPush(model, data, self.joint, self.end_position)
        self._ball = BallTracker(model, "ball", LAUNCHER)
        self._inside = Box.inside(model, BASKET_WALLS, "basket_bottom")
        self._lip = self.lip(model)
        self._floor = float(model.geom("floor").pos[2])

    @staticmethod
    def lip(model: mujoco.MjModel) -> float:
        """Height of the basket's lip, the top of its front rim [m]."""
        return box_top(model, "basket_front")

    def update(self, model: mujoco.MjModel, data: mujoco.MjData) -> Outcome | None:
        self._push.update(data)
        ball = self._ball
        success = ball.update_towards(data, self._inside)
        if success is not None:
            return success
        position = ball.position(data)
        resting = ball.resting(data)
        touch = ball.first_touch
        gone = touch is not None and position[2] < self._inside.lower[2]
        if not (resting or gone):
            return None
        height = touch.position[2] if touch is not None else self._floor
        offset = float(height - self._lip)
        where = (f"touched the {touch.geom} {abs(offset):.3f} m "
                 f"{'above' if offset >= 0 else 'below'} the lip" if touch is not None else
                 f"came to rest on the catapult without reaching anything, scored as on the "
                 f"floor {abs(offset):.3f} m below the lip")
        return Outcome(success=False, failure_mode="over" if offset >= 0.0 else "under",
                       reward=math.exp(-abs(offset)), time=float(data.time), note=where)


class PalmPush:
    """The palm pressing the catapult's pad, as a rigid contact that cannot pull or bounce.

    MuJoCo's soft contact between the servoed hand and the light lever chatters (the lever is
    kicked ahead, the accelerating hand catches up, again and again), which makes the launch
    speed jump from one attempt to the next. The push is therefore the scene's joint equality
    ``push``, lever angle = quartic in the driving joint, fitted here to the geometry: the
    palm's rim, a circle of radius R in the lever's plane, stays tangent to the pad's top face
    (but for :attr:`STANDOFF`). The equality (inactive in the scene file) is switched on once
    the hand has closed the gap it starts with, i.e. when the fitted angle reaches the lever's,
    and off for the rest of the trial when its force on the lever would turn into a pull (the
    lever would run ahead of the hand: the hand-off) or when the palm's contact point reaches
    the pad's end. The real palm-pad contact stays in the scene for whatever follows.

    Parameters
    ----------
    model, data : the scene, the robot in its start pose
    joint : the driving joint
    end : where the driving joint moves to [rad] (sets the direction of the fit)
    """

    SPAN = 0.25
    """Range of the driving joint over which the pad's end is sought and the fit made [rad]."""
    STANDOFF = 0.0005
    """Gap the push keeps between the palm and the pad [m], so that the real contact does not
    share (and chatter in) the push."""

    def __init__(self, model: mujoco.MjModel, data: mujoco.MjData, joint: str,
                 end: float) -> None:
        self._eq = model.equality(PUSH).id
        lever = model.joint(model.eq_obj1id[self._eq])
        self._lever = int(lever.qposadr[0])
        self._drive = int(model.joint(joint).qposadr[0])
        pad, palm = model.geom("pad"), model.geom("wam/palm")
        scratch = mujoco.MjData(model)
        scratch.qpos[:] = data.qpos
        mujoco.mj_kinematics(model, scratch)
        # The fit works in the pad's frame at rest (x along the pad, z its top face's normal, in
        # the lever's plane), so the pad may be set at any angle on the lever.
        pivot = scratch.xpos[lever.bodyid[0]][[0, 2]]
        axes = scratch.geom_xmat[pad.id].reshape(3, 3)[[0, 2]][:, [0, 2]].T   # (x, z) rows
        pad_centre = axes @ (scratch.geom_xpos[pad.id][[0, 2]] - pivot)
        start = float(data.qpos[self._drive])
        drive = start + np.sign(end - start) * np.linspace(0.0, self.SPAN, 101)
        centre = np.empty((drive.size, 2))
        for k, q in enumerate(drive):
            scratch.qpos[self._drive] = q
            mujoco.mj_kinematics(model, scratch)
            centre[k] = axes @ (scratch.geom_xpos[palm.id][[0, 2]] - pivot)
        radius = float(palm.size[0])
        # The pad's top face at lever angle t has the normal n = (sin t, cos t) in (x, z); the
        # rim touches it, but for STANDOFF, where centre . n = face height + R + STANDOFF.
        reach_z = float(pad_centre[1] + pad.size[2]) + radius + self.STANDOFF
        length = np.hypot(centre[:, 0], centre[:, 1])
        angle = np.arctan2(centre[:, 0], centre[:, 1]) - np.arccos(reach_z / length)
        normal = np.stack([np.sin(angle), np.cos(angle)], axis=1)
        along = np.stack([np.cos(angle), -np.sin(angle)], axis=1)
        reach = np.einsum("ij,ij->i", centre - radius * normal, along)
        pad_end = float(pad_centre[0] + pad.size[0])
        if reach[-1] < pad_end:
            raise ValueError(f"{PUSH}: the palm does not reach the pad's end within "
                             f"{self.SPAN} rad of {joint}")
        last = int(np.argmax(reach >= pad_end))
        self.release_angle = float(np.interp(pad_end, reach[:last + 1], angle[:last + 1]))
        """Lever angle at which the palm's contact point reaches the pad's end [rad]."""
        # Fitted in a scaled variable (well conditioned over a short range of q), then expressed
        # in q itself for polycoef: lever = sum_k a_k q^k (the reference positions in qpos0 are
        # zero).
        self._fit = np.polynomial.Polynomial.fit(drive[:last + 1], angle[:last + 1], 4).convert()
        model.eq_data[self._eq, :5] = self._fit.coef
        self._released = False

    def update(self, data: mujoco.MjData) -> None:
        """Switch the push on or off (class docstring)."""
        if self._released:
            return
        lever = data.qpos[self._lever]
        if not data.eq_active[self._eq]:
            data.eq_active[self._eq] = self._fit(data.qpos[self._drive]) >= lever
            return
        rows = (data.efc_type[:data.nefc] == mujoco.mjtConstraint.mjCNSTR_EQUALITY) & (
            data.efc_id[:data.nefc] == self._eq)
        if np.any(data.efc_force[:data.nefc][rows] < 0.0) or lever >= self.release_angle:
            data.eq_active[self._eq] = 0
            self._released = True

