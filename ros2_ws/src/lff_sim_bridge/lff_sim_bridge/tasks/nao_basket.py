"""NAO basket throw ([MRM13] Sect. VI): throw a ball into a basket 0.40 m in front of the robot.

The scene (``models/nao_basket.xml``): NAO (torso fixed) holds a 50 mm foam ball in its right
hand, the straight arm raised up and back (``RShoulderPitch`` -2.0 rad, 25 deg behind the
vertical); a basket, inside 0.08 x 0.08 x 0.06 m, stands on the floor 0.40 m in front of the
robot, on the throwing arm's line. The throw is made with ``RShoulderPitch`` alone, from
:attr:`NaoBasket.start_position` (-2.0 rad) to :attr:`NaoBasket.end_position` (-0.9 rad, the
arm 38 deg in front of the vertical), and the hand lets go of the ball (the weld ``grip`` is
switched off) when ``RShoulderPitch`` passes :attr:`NaoBasket.release_angle` (-1.7 rad), where
the hand moves forward and 7 deg up; the arm then swings on to its end.

The human throws of the IAS-Lab data set are to be refined into this range,
``lff_teach.refinement.ThrowRefinement(target=(task.start_position, task.end_position))``.
The refined throws keep about the same mean speed along the whole range (the elbow's
extension, which the refinement keeps, is under way where it starts and ends), their spread
much the same too (a little less than elsewhere at the release), so the ball's flight is set by
a speed on which the throws disagree by about +-25 %. Rescaled into these 1.1 rad, the 34
usable synthetic throws (``lff_teach.synthetic_skeleton``, seed 0) let go of it at
2.4-5.6 rad/s and 12 of them land in the basket, 15 short, 7 long (the top-level ``tools/human_throws.py``;
[MRM13] found 11 of its 34 in).
Into a range ending at -1.3 rad they were all but one short: the refinement's time scale is the
human's, so the narrower the range, the slower the throw.

- Success: the ball comes to rest in the basket, reward 1.
- Failure: ``d`` is the ball's horizontal distance past the basket's centre, along the throw,
  where it first comes down through the basket's rim height; ``failure_mode="short"`` for
  ``d < 0``, ``"long"`` for ``d >= 0``; reward ``exp(-|d|)``, ``d`` in metres (as the WAM
  Basket's ``exp(-|y|)``). Decided once the ball is below the rim outside the basket, or at
  rest outside it.
"""
from __future__ import annotations

import math
from types import MappingProxyType

import mujoco
import numpy as np

from ..task import Outcome, register_task
from .ball import BallTracker
from .fixtures import Box
from .scripted import ScriptedTask

GRIP = "grip"
"""The scene's weld holding the ball in the hand."""
BASKET_WALLS = ("basket_near", "basket_far", "basket_left", "basket_right")


@register_task
class NaoBasket(ScriptedTask):
    """The NAO basket throw (module docstring).

    Success window (docs/tasks.md): minimum-jerk throws from -2.0 to -0.9 rad whose peak
    velocity lies in :attr:`success_window` succeed; slower ones fall short, faster ones long.
    :meth:`update` also lets go of the ball, switching the weld off in ``data``.
    """

    name = "nao_basket"
    robot = "nao"
    scene = "nao_basket.xml"
    controlled_joints = ("RShoulderPitch",)
    initial_position = MappingProxyType({
        "RShoulderPitch": -2.0,
        "RShoulderRoll": 0.0,
        "RElbowYaw": 0.0,
        "RElbowRoll": 0.04,
        "RWristYaw": 0.0,
    })
    end_position = -0.9
    release_angle = -1.7
    """RShoulderPitch [rad] at which the hand lets go of the ball."""
    timeout = 4.0
    failure_modes = ("short", "long")
    success_window = (4.52, 5.38)

    def reset(self, model: mujoco.MjModel, data: mujoco.MjData,
              rng: np.random.Generator) -> None:
        self._grip = model.equality(GRIP).id
        self._pitch = int(model.joint(self.joint).qposadr[0])
        self._inside = Box.inside(model, BASKET_WALLS, "basket_bottom")
        self._rim = float(self._inside.upper[2])
        self._ball = BallTracker(model, "ball", heights=(self._rim,))
        self._centre = float(0.5 * (self._inside.lower[0] + self._inside.upper[0]))
        self._place_ball(model, data)

    def _place_ball(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        """Put the ball where the weld holds it, in the hand of the start pose."""
        mujoco.mj_kinematics(model, data)
        hand = model.eq_obj1id[self._grip]
        offset = model.eq_data[self._grip, 3:6]        # relpose: position in the hand's frame
        rotation = data.xmat[hand].reshape(3, 3)
        qpos = model.jnt_qposadr[model.body("ball").jntadr[0]]
        data.qpos[qpos:qpos + 3] = data.xpos[hand] + rotation @ offset
        data.qpos[qpos + 3:qpos + 7] = data.xquat[hand]

    def update(self, model: mujoco.MjModel, data: mujoco.MjData) -> Outcome | None:
        if data.eq_active[self._grip] and data.qpos[self._pitch] >= self.release_angle:
            data.eq_active[self._grip] = 0
        ball = self._ball
        success = ball.update_towards(data, self._inside)
        if success is not None:
            return success
        position = ball.position(data)
        resting = ball.resting(data)
        crossing = ball.descent(self._rim)
        gone = crossing is not None and position[2] < self._rim and not self._inside.above(
            position)
        if not (resting or gone):
            return None
        miss = float((crossing if crossing is not None else position)[0] - self._centre)
        return Outcome(success=False, failure_mode="short" if miss < 0.0 else "long",
                       reward=math.exp(-abs(miss)), time=float(data.time),
                       note=f"came down {abs(miss):.3f} m {'short of' if miss < 0 else 'past'} "
                            "the basket's centre")

