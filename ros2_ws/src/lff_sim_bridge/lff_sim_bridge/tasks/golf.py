"""Mini-golf ([GB12] Sect. 7, Fig. 9): putt a ball into a hole on a wavy or a tiered green.

The scene (``models/golf.xml``): a 4 x 2 m green with a hole at (2.8, 0.15) m (the greens:
:mod:`.greens`), a golf ball, and the putter robot (``models/putter.xml``): a pendulum putter
whose ``putter/aim_joint`` turns it about the vertical through the ball and whose
``putter/swing_joint`` swings the head.

A trial is one parameter vector ([GB12] Sect. 7's four parameters):

- ``ball_x``, ``ball_y`` [m]: where the ball is placed, in the tee area x 0.4..1.2 m,
  y -0.6..0.6 m (the 2-parameter tasks ``golf_*_2d`` fix it at (0.8, 0)). The putter is set
  down at the ball: its base body is moved there at the reset (a golfer walking up to the
  ball; the base is not a joint);
- ``speed`` [m/s], 0.5..3: the head's speed as it passes the bottom of its swing, where it meets
  the ball;
- ``angle`` [rad], -0.5..0.5: the aim, from +x (towards the green's far end) counter-clockwise.

The controller (:meth:`GolfTask.command`) is a putting stroke of fixed tempo: the swing joint
starts at the backswing angle ``-phi0`` and moves to ``+phi0`` along a minimum-jerk profile of
:data:`STROKE_TIME` (0.6 s), whose peak velocity, at the bottom, is ``speed / L`` (L the
pendulum's 0.8 m): ``phi0 = speed T / (2 L 1.875)``, so a harder putt takes a longer backswing,
as a person's does. The aim joint holds ``angle``.

The green's rolling resistance is a force the task applies to the ball each control period,
against its horizontal velocity: ``ROLLING_RESISTANCE m g`` (7 %, a slow green: a ball rolling
at 1.5 m/s stops after about 2.3 m on the flat), scaled down linearly below 4 mm/s so that a
ball at rest on a gentle slope stays (nearly) put.

Verdict:

- success: the ball drops into the hole (its centre within the hole's radius and a ball's
  radius below the green's surface), reward 1;
- ``off_green``: the ball leaves the green (it falls onto the floor);
- ``short`` / ``long`` / ``wide``: the ball comes to rest (below 2 cm/s for 0.25 s) before the
  hole, past it, or level with it but beside it, along the line from where it lay to the hole;
- reward of a failure: ``exp(-d / 0.5 m)``, ``d`` the distance from where it stopped (or left
  the green) to the hole: the graded feedback a player sees.

The shot's course (:class:`Shot`, :attr:`GolfTask.shot`) is what a simulated player watches.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Mapping

import mujoco
import numpy as np

from ..parameter_task import ParameterSpace, ParameterTask
from ..task import Outcome, register_task
from .greens import GREEN_LENGTH, GREEN_WIDTH, GREENS, HOLE, HOLE_RADIUS, Green, fill_hfield
from .scripted import PEAK_FACTOR, minimum_jerk

BALL_RADIUS = 0.02135
"""[m] (42.7 mm ball)."""
PENDULUM = 0.8
"""Swing axis to the head's centre [m] (models/putter.xml)."""
STROKE_TIME = 0.6
"""The stroke's duration, backswing to follow-through [s]: a fixed tempo."""
ROLLING_RESISTANCE = 0.07
"""The green's rolling resistance, a fraction of the ball's weight."""
CREEP_SPEED = 0.004
"""Below this speed the resistance fades linearly to zero [m/s], so it never reverses a ball."""
REST_SPEED = 0.02
"""A ball slower than this ... [m/s]"""
REST_TIME = 0.25
"""... for this long has come to rest [s]."""
STRUCK_SPEED = 0.1
"""A ball faster than this has been struck [m/s]."""
REWARD_SCALE = 0.5
"""The distance over which the failure reward falls to 1/e [m]."""
TEE = ((0.4, 1.2), (-0.6, 0.6))
"""Where the ball may be placed: x and y ranges [m]."""
SPEEDS = (0.5, 3.0)
"""Head speeds [m/s]."""
ANGLES = (-0.5, 0.5)
"""Aims [rad]."""
FIXED_BALL = (0.8, 0.0)
"""The ball's place in the 2-parameter tasks [m]."""
AIM, SWING = "putter/aim_joint", "putter/swing_joint"

SPACE_4D = ParameterSpace(("ball_x", "ball_y", "speed", "angle"),
                          np.array([TEE[0][0], TEE[1][0], SPEEDS[0], ANGLES[0]]),
                          np.array([TEE[0][1], TEE[1][1], SPEEDS[1], ANGLES[1]]),
                          ("m", "m", "m/s", "rad"))
SPACE_2D = ParameterSpace(("speed", "angle"), np.array([SPEEDS[0], ANGLES[0]]),
                          np.array([SPEEDS[1], ANGLES[1]]), ("m/s", "rad"))


def backswing(speed: float) -> float:
    """The backswing angle phi0 [rad] of a stroke whose head passes the bottom at ``speed``
    [m/s]."""
    return speed * STROKE_TIME / (2.0 * PENDULUM * PEAK_FACTOR)


@dataclass
class Shot:
    """What happened to the ball in one trial (what a person watching the shot sees).

    Attributes
    ----------
    start : where the ball lay (x, y) [m], shape (2,)
    end : where it came to rest, left the green or dropped (x, y) [m], shape (2,)
    closest : the closest its centre came to the hole's [m]
    off_green : it left the green
    holed : it dropped into the hole
    """

    start: np.ndarray
    end: np.ndarray = field(default_factory=lambda: np.full(2, np.nan))
    closest: float = math.inf
    off_green: bool = False
    holed: bool = False

    def errors(self) -> tuple[float, float]:
        """(along, across) [m]: where the ball ended relative to the hole, along the line from
        the start to the hole (positive: past it) and across it (positive: to the left)."""
        to_hole = HOLE - self.start
        u = to_hole / np.linalg.norm(to_hole)
        d = self.end - HOLE
        return float(d @ u), float(u[0] * d[1] - u[1] * d[0])


class GolfTask(ParameterTask):
    """A mini-golf task on one green (module notes); subclasses pick the green and whether the
    ball's place is a parameter."""

    robot = "putter"
    scene = "golf.xml"
    controlled_joints = (AIM, SWING)
    timeout = 15.0
    green: Green
    fixed_ball: tuple[float, float] | None = None

    def __init__(self) -> None:
        self.space = SPACE_2D if self.fixed_ball is not None else SPACE_4D
        centre = 0.5 * (self.space.lower + self.space.upper)
        self.default_parameters = centre
        super().__init__()
        self._filled: int | None = None
        self._stroke: tuple[object, np.ndarray] = (None, np.zeros(0))
        self.shot: Shot | None = None

    @property
    def motion_duration(self) -> float:
        return STROKE_TIME

    def ball_place(self, theta: np.ndarray | None = None) -> np.ndarray:
        """(x, y) of the ball [m] for ``theta`` (default: the current parameters)."""
        theta = self.parameters if theta is None else theta
        if self.fixed_ball is not None:
            return np.array(self.fixed_ball)
        return np.asarray(theta[:2], dtype=float)

    def _speed_angle(self) -> tuple[float, float]:
        theta = self._parameters
        return float(theta[-2]), float(theta[-1])

    def command(self, step: int, period: float) -> np.ndarray:
        key = (self._parameters.tobytes(), period)
        if self._stroke[0] != key:
            speed, _ = self._speed_angle()
            phi0 = backswing(speed)
            self._stroke = (key, minimum_jerk(-phi0, phi0, STROKE_TIME, period))
        swing = self._stroke[1]
        return np.array([0.0, swing[step] if 0 <= step < swing.size else 0.0])

    # -- the Task hooks ------------------------------------------------------------------------

    def reset(self, model: mujoco.MjModel, data: mujoco.MjData,
              rng: np.random.Generator) -> None:
        if self._filled != id(model):
            fill_hfield(model, self.green)
            self._filled = id(model)
        place = self.ball_place()
        speed, angle = self._speed_angle()
        ground = self.green.world_height(*place)
        model.body("putter/base_link").pos[:] = [place[0], place[1], ground]
        ball = model.joint("ball")
        adr = int(ball.qposadr[0])
        data.qpos[adr:adr + 7] = [place[0], place[1], ground + BALL_RADIUS, 1.0, 0.0, 0.0, 0.0]
        data.qvel[int(ball.dofadr[0]):int(ball.dofadr[0]) + 6] = 0.0
        data.qpos[int(model.joint(AIM).qposadr[0])] = angle
        data.qpos[int(model.joint(SWING).qposadr[0])] = -backswing(speed)
        self._ball_body = model.body("ball").id
        self._ball_dof = int(ball.dofadr[0])
        self._ball_qpos = adr
        self._resistance = ROLLING_RESISTANCE * float(model.body("ball").mass[0]) * float(
            -model.opt.gravity[2])
        self._drop_height = self.green.world_height(*HOLE) - BALL_RADIUS
        self._struck = False
        self._still_since: float | None = None
        self.shot = Shot(start=place.copy())

    def update(self, model: mujoco.MjModel, data: mujoco.MjData) -> Outcome | None:
        # Plain floats: this runs every control period, beside a 25 us mj_step.
        x, y, z = data.qpos[self._ball_qpos:self._ball_qpos + 3].tolist()
        vx, vy, vz = data.qvel[self._ball_dof:self._ball_dof + 3].tolist()
        speed = math.hypot(vx, vy)
        # Rolling resistance for the next period, against the horizontal velocity.
        force = data.xfrc_applied[self._ball_body]
        if speed > 0.0:
            scale = self._resistance * min(speed / CREEP_SPEED, 1.0) / speed
            force[0], force[1] = -scale * vx, -scale * vy
        else:
            force[0] = force[1] = 0.0
        shot, time = self.shot, float(data.time)
        to_hole = math.hypot(x - HOLE[0], y - HOLE[1])
        shot.closest = min(shot.closest, to_hole)
        self._struck = self._struck or speed > STRUCK_SPEED
        if to_hole < HOLE_RADIUS and z < self._drop_height:
            shot.end, shot.holed = np.array([x, y]), True
            return Outcome(success=True, reward=1.0, time=time, note="holed")
        if not (0.0 <= x <= GREEN_LENGTH and abs(y) <= GREEN_WIDTH / 2):
            shot.end, shot.off_green = np.array([x, y]), True
            return self._failure("off_green", time, "left the green")
        if not self._struck or math.sqrt(speed * speed + vz * vz) >= REST_SPEED:
            self._still_since = None
            return None
        if self._still_since is None:
            self._still_since = time
        if time - self._still_since < REST_TIME - 1e-9:
            return None
        shot.end = np.array([x, y])
        along, _ = shot.errors()
        mode = ("short" if along < -HOLE_RADIUS else "long" if along > HOLE_RADIUS else "wide")
        return self._failure(mode, time, "came to rest")

    def _failure(self, mode: str, time: float, what: str) -> Outcome:
        shot = self.shot
        distance = float(np.linalg.norm(shot.end - HOLE))
        along, across = shot.errors()
        return Outcome(success=False, failure_mode=mode, time=time,
                       reward=math.exp(-distance / REWARD_SCALE),
                       note=f"{what} {distance:.3f} m from the hole ({along:+.3f} m along, "
                            f"{across:+.3f} m across); closest {shot.closest:.3f} m")


def _golf(name: str, green: str, fixed: tuple[float, float] | None) -> type[GolfTask]:
    doc = (f"Mini-golf on the {green} green, "
           + ("4 parameters (ball_x, ball_y, speed, angle)." if fixed is None else
              f"2 parameters (speed, angle), the ball at {fixed}."))
    attributes: Mapping[str, object] = {"name": name, "green": GREENS[green],
                                        "fixed_ball": fixed, "__doc__": doc,
                                        "__module__": __name__}
    return register_task(type(f"Golf_{name}", (GolfTask,), dict(attributes)))


GolfWavy = _golf("golf_wavy", "wavy", None)
GolfArctan = _golf("golf_arctan", "arctan", None)
GolfWavy2D = _golf("golf_wavy_2d", "wavy", FIXED_BALL)
GolfArctan2D = _golf("golf_arctan_2d", "arctan", FIXED_BALL)
