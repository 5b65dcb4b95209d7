"""A robot's kinematics from its model file and joint positions alone: site poses, Jacobians,
inverse kinematics, and the resolved-rate law that turns a Cartesian velocity into joint
velocities within the model's limits.

ROS-free. A controller knows the robot's joint positions (its /joint_states), not the
simulator's internals, so this module computes what it needs from the robot's own model file
(``models/<robot>.xml``), as a real robot's driver would from its URDF, never from a task scene:
what hangs off the flange (a compliant wrist) is the task's, not the arm's. This is what a
Cartesian controller sits on (MoveIt Servo's role on a real UR5).

- :class:`Kinematics`: forward kinematics and site Jacobians (MuJoCo's ``mj_kinematics`` and
  ``mj_jacSite`` on a private copy of the model), mimic joints followed.
- :class:`ArmKinematics`: one site of a serial arm: its pose and Jacobian at ``q``, inverse
  kinematics, and the wrench on the site estimated from the joints' efforts (what a UR
  controller computes from its joint currents for its force limit).
- :class:`ResolvedRate`: a site's linear velocity to joint velocities, orientation held, within
  the model's limits; one law for every controller here, with two ways of keeping the position
  limits (``limits``): ``"freeze"`` (joints near a limit frozen and the rest solved again, with
  a null-space pull towards a nominal pose: the grasp controllers') and ``"stop"`` (no joint past
  its range within one control period: the peg-in-hole servo, :meth:`ResolvedRate.for_arm`).

The law (damped least squares)::

    twist = [v; k_o * e_R],       e_R = the rotation vector of R* R^T (holds the orientation R*)
    qdot  = J^T (J J^T + lambda^2 I)^-1 twist  (+ (I - J^+ J) k_n (q_n - q) given a nominal q_n)

then ``qdot`` is scaled down as a whole (its direction kept) until every joint is within its
velocity limit. Nothing it returns exceeds a limit of the model.

Frames: the world frame of the robot's file (the base on the floor).
"""
from __future__ import annotations

import math
from typing import Sequence

import mujoco
import numpy as np

from lff_common import validation

from .robot import Robot, load_robot


def rotation_error(target: np.ndarray, current: np.ndarray) -> np.ndarray:
    """The rotation vector [rad] that turns ``current`` into ``target`` (world frame), shape (3,).

    Parameters
    ----------
    target, current : rotation matrices, shape (3, 3)
    """
    quat = np.empty(4)
    mujoco.mju_mat2Quat(quat, (target @ current.T).ravel())
    axis_angle = np.empty(3)
    mujoco.mju_quat2Vel(axis_angle, quat, 1.0)
    return axis_angle


class Kinematics:
    """Forward kinematics and site Jacobians of one robot model.

    Parameters
    ----------
    robot : a robot name or a loaded :class:`~lff_sim_bridge.robot.Robot`
    """

    def __init__(self, robot: str | Robot) -> None:
        self.robot = robot if isinstance(robot, Robot) else load_robot(robot)
        self._model = mujoco.MjModel.from_xml_path(str(self.robot.path))
        self._data = mujoco.MjData(self._model)
        ids = [self._model.joint(j).id for j in self.robot.joint_names]
        self._qadr = self._model.jnt_qposadr[ids]
        self._dadr = self._model.jnt_dofadr[ids]
        self._followers = self.robot.indices(list(self.robot.mimic))
        self._leaders = self.robot.indices(list(self.robot.mimic.values()))

    def set_position(self, position: Sequence[float] | np.ndarray) -> None:
        """Pose the model: every reported joint [rad or m], in ``robot.joint_names`` order."""
        q = validation.float_array(position, "position", shape=(len(self.robot.joint_names),))
        q = q.copy()
        q[self._followers] = q[self._leaders]
        self._data.qpos[self._qadr] = q
        mujoco.mj_kinematics(self._model, self._data)
        mujoco.mj_comPos(self._model, self._data)

    def site_position(self, site: str) -> np.ndarray:
        """The site's position in the world frame [m], shape (3,), at the last pose set."""
        return self._data.site(site).xpos.copy()

    def site_rotation(self, site: str) -> np.ndarray:
        """The site's orientation (columns: its axes in the world frame), shape (3, 3)."""
        return self._data.site(site).xmat.reshape(3, 3).copy()

    def site_jacobian(self, site: str, joints: Sequence[str]) -> np.ndarray:
        """d(site velocity)/d(joint velocity) at the last pose set, shape (6, len(joints)):
        rows 0-2 linear [m/s per rad/s], rows 3-5 angular [rad/s per rad/s], world frame."""
        jacp = np.zeros((3, self._model.nv))
        jacr = np.zeros((3, self._model.nv))
        mujoco.mj_jacSite(self._model, self._data, jacp, jacr, self._model.site(site).id)
        columns = self._dadr[self.robot.indices(joints)]
        return np.vstack([jacp[:, columns], jacr[:, columns]])


class ArmKinematics(Kinematics):
    """One site of a serial arm: its pose and Jacobian at given joint positions, and inverse
    kinematics.

    Parameters
    ----------
    robot : a robot name or a loaded Robot
    site : the site whose pose and velocity are meant (e.g. ``"tool0"``, the UR5's flange)

    Raises
    ------
    ValueError
        An unknown site, or a robot with mimic joints (not needed by any arm here).
    """

    def __init__(self, robot: str | Robot, site: str) -> None:
        super().__init__(robot)
        if self.robot.mimic:
            raise ValueError(f"robot: {self.robot.name} has mimic joints; ArmKinematics "
                             "handles serial arms without them")
        if mujoco.mj_name2id(self._model, mujoco.mjtObj.mjOBJ_SITE, site) < 0:
            raise ValueError(f"site: {self.robot.name} has no site {site!r}")
        self.site = site

    @property
    def n_joints(self) -> int:
        """The arm's joints, the length of every joint vector here."""
        return len(self.robot.joint_names)

    def pose(self, q: Sequence[float] | np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The site's position [m], shape (3,), and rotation matrix, shape (3, 3), at ``q``."""
        self.set_position(q)
        return self.site_position(self.site), self.site_rotation(self.site)

    def jacobian(self, q: Sequence[float] | np.ndarray) -> np.ndarray:
        """The site's Jacobian at ``q``, shape (6, n): linear [m/rad] over angular [1]."""
        self.set_position(q)
        return self.site_jacobian(self.site, self.robot.joint_names)

    def external_wrench(self, q: Sequence[float] | np.ndarray,
                        effort: Sequence[float] | np.ndarray) -> np.ndarray:
        """The wrench the surroundings apply at the site [N; N m], shape (6,), world frame,
        estimated quasi-statically from the joints' efforts: ``-(J^T)^+ (tau - g(q))``.

        ``g(q)`` is the gravity compensation of the robot's own model (its bodies'
        ``gravcomp``, routed through the actuators like the efforts reported); what the robot
        carries beyond its model (a tool, a wrist) adds its weight, a constant in the world
        frame that a caller tares. Accelerations and joint friction are neglected: the estimate
        is meant for slow motion in contact.

        Parameters
        ----------
        q : joint positions [rad], shape (n,)
        effort : joint efforts [N m], shape (n,), as /joint_states reports them

        Raises
        ------
        ValueError
            Wrong shapes or non-finite values (naming the argument).
        """
        tau = validation.float_array(effort, "effort", shape=(self.n_joints,))
        self.set_position(q)
        self._data.qvel[:] = 0.0
        mujoco.mj_forward(self._model, self._data)
        jac = self.site_jacobian(self.site, self.robot.joint_names)
        residual = tau - self._data.qfrc_gravcomp[self._dadr]
        return -np.linalg.lstsq(jac.T, residual, rcond=None)[0]

    def inverse(self, position: Sequence[float] | np.ndarray, rotation: np.ndarray,
                q0: Sequence[float] | np.ndarray, *, tol: float = 1e-9,
                max_iter: int = 200) -> np.ndarray:
        """Joint positions [rad] that put the site at ``position`` with ``rotation``.

        Damped Gauss-Newton from ``q0``, within the joint limits.

        Raises
        ------
        ValueError
            No solution within ``max_iter`` iterations (the message gives the residual).
        """
        target = validation.float_array(position, "position", shape=(3,))
        q = validation.float_array(q0, "q0", shape=(self.n_joints,)).copy()
        for _ in range(max_iter):
            p, r = self.pose(q)
            error = np.concatenate([target - p, rotation_error(rotation, r)])
            if float(error @ error) < tol ** 2:
                return q
            jac = self.jacobian(q)
            q = np.clip(q + jac.T @ np.linalg.solve(jac @ jac.T + 1e-8 * np.eye(6), error),
                        self.robot.lower, self.robot.upper)
        raise ValueError(f"position: no joint solution reaches {target.tolist()} within "
                         f"{max_iter} iterations (residual {math.sqrt(float(error @ error)):.3g})")


LIMIT_POLICIES = ("freeze", "stop")
"""How :class:`ResolvedRate` keeps the position limits (its Notes)."""


class ResolvedRate:
    """Resolved-rate control of a site: a linear velocity to joint velocities, within limits.

    The site's orientation is held at ``orientation`` (its angular velocity is
    ``orientation_gain`` times the rotation error), so a linear-velocity command moves it
    without turning it.

    Parameters
    ----------
    kinematics : the robot's :class:`Kinematics`
    site : the site moved (e.g. ``"right_gripper"``)
    joints : the joints used, in command order (e.g. one arm's 7)
    orientation : the orientation held, (3, 3) (columns: the site's axes in the world frame)
    nominal : (len(joints),) the pose the null space is pulled towards [rad]; None: no
        null-space term
    damping : lambda of the damped least squares [m/rad], > 0: small near singularities' cost
    orientation_gain : k_o [1/s]
    nullspace_gain : k_n [1/s] (with ``nominal``)
    limits : how the position limits are kept, one of :data:`LIMIT_POLICIES` (Notes)
    limit_margin : ``"freeze"``: a joint this close to a position limit [rad] is not driven
        further in
    period : ``"stop"``: the control period [s]

    Notes
    -----
    ``qdot = J^T (J J^T + lambda^2 I)^-1 [v; k_o e_R] (+ (I - J^+ J) k_n (q_n - q))``, scaled
    down as a whole (the direction kept) until every joint is within its velocity limit. The
    position limits, by ``limits``:

    - ``"freeze"`` (the grasp controllers'): joints within ``limit_margin`` of a limit that
      ``qdot`` drives further in are frozen (0) and the rest solved again, until none is;
      then the scaling.
    - ``"stop"`` (the peg-in-hole servo's, :meth:`for_arm`): after the scaling, a joint that
      would pass a limit within one ``period`` is stopped (0), the others kept.
    """

    def __init__(self, kinematics: Kinematics, site: str, joints: Sequence[str],
                 orientation: np.ndarray, nominal: Sequence[float] | None = None, *,
                 damping: float = 0.02, orientation_gain: float = 2.0,
                 nullspace_gain: float = 0.5, limits: str = "freeze",
                 limit_margin: float = 0.02, period: float = 0.01) -> None:
        robot = kinematics.robot
        self.kinematics = kinematics
        self.site = site
        self.joints = tuple(joints)
        self._index = robot.indices(self.joints)
        self.orientation = validation.float_array(orientation, "orientation", shape=(3, 3))
        self.nominal = None if nominal is None else robot.check_position(
            self.joints, nominal, field="nominal")
        self.damping = validation.positive(damping, "damping")
        self.orientation_gain = validation.positive(orientation_gain, "orientation_gain",
                                                    allow_zero=True)
        self.nullspace_gain = validation.positive(nullspace_gain, "nullspace_gain",
                                                  allow_zero=True)
        self.limits = validation.choice(limits, "limits", LIMIT_POLICIES)
        self.limit_margin = validation.positive(limit_margin, "limit_margin", allow_zero=True)
        self.period = validation.positive(period, "period")
        self._lower = robot.lower[self._index]
        self._upper = robot.upper[self._index]
        self._vmax = robot.velocity_limit[self._index]

    @classmethod
    def for_arm(cls, kinematics: ArmKinematics, orientation: np.ndarray, *,
                damping: float = 1e-3, orientation_gain: float = 2.0,
                period: float = 0.01) -> ResolvedRate:
        """The law on all joints of a serial arm at its site: no null-space term, the
        ``"stop"`` policy, ``damping`` 1e-3 (the peg-in-hole controllers' servo)."""
        return cls(kinematics, kinematics.site, kinematics.robot.joint_names, orientation,
                   damping=damping, orientation_gain=orientation_gain, limits="stop",
                   period=period)

    def joint_velocity(self, position: Sequence[float] | np.ndarray,
                       linear_velocity: Sequence[float] | np.ndarray) -> np.ndarray:
        """Joint velocities [rad/s] for ``linear_velocity`` [m/s] (3,) of the site.

        Parameters
        ----------
        position : every reported joint's position, ``robot.joint_names`` order
        linear_velocity : the site's wanted velocity in the world frame [m/s], finite

        Returns
        -------
        np.ndarray
            (len(joints),) [rad/s], within the velocity limits, never driving a joint past a
            position limit (``"stop"``: within one period; ``"freeze"``: further in within
            ``limit_margin`` of it).

        Raises
        ------
        ValueError
            Wrong shapes or non-finite values (naming the argument).
        """
        v = validation.float_array(linear_velocity, "linear_velocity", shape=(3,))
        kin = self.kinematics
        kin.set_position(position)
        q = np.asarray(position, dtype=float)[self._index]
        jac = kin.site_jacobian(self.site, self.joints)
        twist = np.concatenate([v, self.orientation_gain * rotation_error(
            self.orientation, kin.site_rotation(self.site))])
        if self.limits == "stop":
            qdot = self._within_velocity(self._solve(jac, twist, q, self.nominal))
            beyond = ((q + qdot * self.period > self._upper) & (qdot > 0)) | \
                     ((q + qdot * self.period < self._lower) & (qdot < 0))
            qdot[beyond] = 0.0
            return qdot
        free = np.ones(len(self.joints), dtype=bool)
        qdot = np.zeros(len(self.joints))
        for _ in range(len(self.joints)):
            qdot[:] = 0.0
            qdot[free] = self._solve(jac[:, free], twist, q[free],
                                     None if self.nominal is None else self.nominal[free])
            blocked = free & (((q <= self._lower + self.limit_margin) & (qdot < 0.0))
                              | ((q >= self._upper - self.limit_margin) & (qdot > 0.0)))
            if not blocked.any():
                break
            free &= ~blocked
            if not free.any():
                qdot[:] = 0.0
                break
        return self._within_velocity(qdot)

    def _solve(self, jac: np.ndarray, twist: np.ndarray, q: np.ndarray,
               nominal: np.ndarray | None) -> np.ndarray:
        gram = jac @ jac.T + self.damping ** 2 * np.eye(6)
        if nominal is None:  # no projector needed: one solve
            return jac.T @ np.linalg.solve(gram, twist)
        pinv = jac.T @ np.linalg.solve(gram, np.eye(6))
        null = np.eye(jac.shape[1]) - pinv @ jac
        return pinv @ twist + null @ (self.nullspace_gain * (nominal - q))

    def _within_velocity(self, qdot: np.ndarray) -> np.ndarray:
        scale = float(np.max(np.abs(qdot) / self._vmax))
        return qdot / scale if scale > 1.0 else qdot
