"""WAM FlipUp ([GB12] Sect. 4.1 and 4.3, [GB11] Sect. IV-A): make a foam block stand on its end.

The scene (``models/flipup.xml``): a square foam block, 0.12 x 0.058 x 0.058 m and 12 g, lies on
a bench (top 0.504 m), its near end protruding 42 mm over the bench's edge towards the robot.
``wam/shoulder_pitch_joint`` (the one joint with the lever arm for the job: the WAM's wrist
joints move the hand at most 0.12 m/s at their 2 rad/s limit) swings the hand up from 1.66 to
1.2 rad. The hand starts 0.14 m below the block and comes from below ([GB12] Sect. 4.1): the rim
of its palm, which faces the bench, meets the block's underside on its way up, when the joint
has travelled 35 % of the way, near the peak of a bell-shaped velocity profile, and has slid
off the block 0.05 rad later: the block's flight, and so the outcome, is set by the hand's
speed at contact. The block pivots about its far bottom edge; it has to fly past its balance
point (64.2 deg from lying) to land on its end:

- too little momentum: it falls back onto the bench, or comes to rest lifted (on the hand) or
  untouched once the hand has stopped, ``failure_mode="too_little"``, reward
  ``exp(-min_t |phi|)``;
- too much: it passes upright and topples onto the bench beyond, ``failure_mode="too_much"``,
  reward ``exp(-|phidot(t*)| / 6)``, t* the first instant it is upright;
- success: upright within 10 deg and nearly still for 1 s, reward 1.

``phi`` is the block's tilt from the bench's normal [rad] ([GB12] Sect. 4.3): +pi/2 lying as it
starts, 0 standing on its far end, -pi/2 toppled; ``phidot`` its rate [rad/s].

The too-much reward: [GB12] Sect. 4.3 prints ``exp(-6 |phidot|)`` and calls 6 "a scaling constant
to account for the magnitude difference between phi and phidot". A toppling block passes
upright at several rad/s, several times the |phi| of any fall-back (at most pi/2 rad), so the
constant must scale |phidot| down to phi's range: ``|phidot| / 6``. Read literally, the reward
of every toppled block would be 1e-13 or less, below any fall-back's (at least exp(-pi/2) =
0.21), and reward-weighted learning would ignore the too-much failures altogether.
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
"""[GB12] Sect. 4.3's scaling constant: the too-much reward is exp(-|phidot| / RATE_SCALE)
[rad/s] (module docstring)."""
HAND_MOVED = 0.01
"""The hand has set out once its joint is this far from the start [rad] ..."""
HAND_STOPPED = 0.05
"""... and has stopped while the joint is slower than this [rad/s]."""
STUCK_TIME = 0.5
"""How long a block off its end must lie nearly still beside a stopped hand to be judged [s]."""


def _since(start: float | None, holds: bool, time: float) -> float | None:
    """When a condition that holds now began holding: ``start`` if it already did, ``time``
    if it starts now, None while it does not hold."""
    if not holds:
        return None
    return time if start is None else start


@register_task
class FlipUp(ScriptedTask):
    """The FlipUp task (module docstring); the joint moves from 1.66 to 1.2 rad.

    Success window (docs/tasks.md): minimum-jerk attempts to 1.2 rad whose peak velocity lies
    in :attr:`success_window` succeed; slower ones fall back, faster ones topple.
    """

    name = "flipup"
    robot = "wam"
    scene = "flipup.xml"
    controlled_joints = ("wam/shoulder_pitch_joint",)
    initial_position = MappingProxyType({
        "wam/shoulder_pitch_joint": 1.66,
        "wam/elbow_pitch_joint": -0.2,
        "wam/wrist_pitch_joint": 0.27,
    })
    end_position = 1.2
    timeout = 5.0
    failure_modes = ("too_little", "too_much")
    success_window = (0.96, 1.06)

    def reset(self, model: mujoco.MjModel, data: mujoco.MjData,
              rng: np.random.Generator) -> None:
        block = model.body("block")
        self._body = block.id
        self._dof = int(model.jnt_dofadr[block.jntadr[0]])
        hand = model.joint(self.joint)
        self._hand_qpos, self._hand_dof = int(hand.qposadr[0]), int(hand.dofadr[0])
        self._bench_top = box_top(model, "bench")
        self._closest = math.pi / 2   # min |phi| so far
        self._lifted = False
        self._hand_set_out = False
        self._upright_rate: float | None = None   # |phidot| at the first upright instant
        self._still_since: float | None = None    # standing upright and still since
        self._stuck_since: float | None = None    # off its end, still, the hand stopped, since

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
                           reward=math.exp(-speed / RATE_SCALE),
                           note=f"passed upright at {speed:.2f} rad/s and toppled"
                                + (" off the bench" if fell_off else ""))
        if (self._lifted and phi > FELL_BACK) or fell_off:
            return self._too_little(time, "fell back" + (" off the bench" if fell_off else ""))
        velocity = data.qvel[self._dof:self._dof + 6]
        still = (np.linalg.norm(velocity[3:]) < STILL_RATE
                 and np.linalg.norm(velocity[:3]) < STILL_SPEED)
        self._still_since = _since(self._still_since, still and abs(phi) <= UPRIGHT, time)
        if self._still_since is not None and time - self._still_since >= STILL_TIME - 1e-9:
            return Outcome(success=True, time=time, reward=1.0,
                           note=f"stood upright ({math.degrees(phi):+.1f} deg) and still for "
                                f"{STILL_TIME:g} s")
        # A block that lies still off its end once the hand has stopped will not flip: judged
        # now rather than left to the timeout (a trial that stops under the block or short of it).
        self._hand_set_out = self._hand_set_out or abs(
            data.qpos[self._hand_qpos] - self.start_position) > HAND_MOVED
        stopped = self._hand_set_out and abs(data.qvel[self._hand_dof]) < HAND_STOPPED
        self._stuck_since = _since(self._stuck_since, still and stopped and abs(phi) > UPRIGHT,
                                   time)
        if self._stuck_since is not None and time - self._stuck_since >= STUCK_TIME - 1e-9:
            where = "on the stopped hand" if self._lifted else "untouched, the hand stopped short,"
            return self._too_little(time, f"came to rest {where} at {math.degrees(phi):.1f} deg")
        return None

    def _too_little(self, time: float, what: str) -> Outcome:
        """The too-little verdict: ``what`` happened, scored by the closest approach to upright."""
        return Outcome(success=False, failure_mode="too_little", time=time,
                       reward=math.exp(-self._closest),
                       note=f"{what} after coming within {math.degrees(self._closest):.1f} deg "
                            "of upright")
