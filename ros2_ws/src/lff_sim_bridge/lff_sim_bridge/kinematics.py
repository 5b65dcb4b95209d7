"""A robot's kinematics from its model file and joint positions alone: site poses, Jacobians,
inverse kinematics, and the resolved-rate laws that turn a Cartesian velocity into joint
velocities within the model's limits.

ROS-free. A controller knows the robot's joint positions (its /joint_states), not the
simulator's internals, so this module computes what it needs from the robot's own model file
(``models/<robot>.xml``), as a real robot's driver would from its URDF, never from a task scene:
what hangs off the flange (a compliant wrist) is the task's, not the arm's. This is what a
Cartesian controller sits on (MoveIt Servo's role on a real UR5).

- :class:`Kinematics`: forward kinematics and site Jacobians (MuJoCo's ``mj_kinematics`` and
  ``mj_jacSite`` on a private copy of the model), mimic joints followed.
- :class:`ArmKinematics`: one site of a serial arm: its pose and Jacobian at ``q``, and inverse
  kinematics.
- :class:`CartesianServo`: a site's linear velocity to joint velocities, orientation held, no
  joint past its range within one control period (the peg-in-hole controllers').
- :class:`ResolvedRate`: the same law with a null-space pull towards a nominal pose and joints
  near a limit frozen and the rest solved again (the grasp controllers').

Both laws (damped least squares)::

    twist = [v; k_o * e_R],       e_R = the rotation vector of R* R^T (holds the orientation R*)
    qdot  = J^T (J J^T + lambda^2 I)^-1 twist  (+ (I - J^+ J) k_n (q_n - q) in ResolvedRate)

then ``qdot`` is scaled down as a whole (its direction kept) until every joint is within its
velocity limit. Nothing they return exceeds a limit of the model.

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


class CartesianServo:
    """Resolved-rate control of a site: a linear velocity to joint velocities, within limits.

    The site's orientation is held at ``orientation`` (its angular velocity is
    ``orientation_gain`` times the rotation error), so a linear-velocity command moves it
    without turning it.

    Parameters
    ----------
    kinematics : the arm and its site
    orientation : the rotation matrix to hold, shape (3, 3)
    damping : damped least squares' lambda [m/rad]: small near singularities' cost
    orientation_gain : [1/s]
    period : the control period [s]: a joint never gets a velocity that would take it past its
        position limit within one period

    Notes
    -----
    ``qdot = J^T (J J^T + lambda^2 I)^-1 [v; w]``, then scaled down as a whole (the direction
    kept) until every joint is within its velocity limit, and zeroed where a joint would leave
    its range within one period.
    """

    def __init__(self, kinematics: ArmKinematics, orientation: np.ndarray, *,
                 damping: float = 1e-3, orientation_gain: float = 2.0,
                 period: float = 0.01) -> None:
        self.kinematics = kinematics
        self.orientation = validation.float_array(orientation, "orientation", shape=(3, 3))
        self.damping = validation.positive(damping, "damping")
        self.orientation_gain = validation.positive(orientation_gain, "orientation_gain",
                                                    allow_zero=True)
        self.period = validation.positive(period, "period")
        robot = kinematics.robot
        self._limit = robot.velocity_limit

    def joint_velocity(self, q: Sequence[float] | np.ndarray,
                       linear_velocity: Sequence[float] | np.ndarray) -> np.ndarray:
        """Joint velocities [rad/s], shape (n,), moving the site at ``linear_velocity`` [m/s].

        Raises
        ------
        ValueError
            Wrong shapes or non-finite values (naming the argument).
        """
        q = validation.float_array(q, "q", shape=(self.kinematics.n_joints,))
        v = validation.float_array(linear_velocity, "linear_velocity", shape=(3,))
        _, rotation = self.kinematics.pose(q)
        twist = np.concatenate([v, self.orientation_gain
                                * rotation_error(self.orientation, rotation)])
        jac = self.kinematics.jacobian(q)
        qdot = jac.T @ np.linalg.solve(jac @ jac.T + self.damping ** 2 * np.eye(6), twist)
        scale = float(np.max(np.abs(qdot) / self._limit))
        if scale > 1.0:
            qdot /= scale
        robot = self.kinematics.robot
        beyond = ((q + qdot * self.period > robot.upper) & (qdot > 0)) | \
                 ((q + qdot * self.period < robot.lower) & (qdot < 0))
        qdot[beyond] = 0.0
        return qdot


class ResolvedRate:
    """Joint velocities that move a site at a Cartesian velocity and hold its orientation.

    Parameters
    ----------
    kinematics : the robot's :class:`Kinematics`
    site : the site moved (e.g. ``"right_gripper"``)
    joints : the joints used, in command order (e.g. one arm's 7)
    orientation : the orientation held, (3, 3) (columns: the site's axes in the world frame)
    nominal : (len(joints),) the pose the null space is pulled towards [rad]
    damping : lambda of the damped least squares [m/s-ish], > 0
    orientation_gain : k_o [1/s]
    nullspace_gain : k_n [1/s]
    limit_margin : a joint this close to a position limit [rad] is not driven further in
    """

    def __init__(self, kinematics: Kinematics, site: str, joints: Sequence[str],
                 orientation: np.ndarray, nominal: Sequence[float], *, damping: float = 0.02,
                 orientation_gain: float = 2.0, nullspace_gain: float = 0.5,
                 limit_margin: float = 0.02) -> None:
        robot = kinematics.robot
        self.kinematics = kinematics
        self.site = site
        self.joints = tuple(joints)
        self._index = robot.indices(self.joints)
        self.orientation = validation.float_array(orientation, "orientation", shape=(3, 3))
        self.nominal = robot.check_position(self.joints, nominal, field="nominal")
        self.damping = validation.positive(damping, "damping")
        self.orientation_gain = validation.positive(orientation_gain, "orientation_gain",
                                                    allow_zero=True)
        self.nullspace_gain = validation.positive(nullspace_gain, "nullspace_gain",
                                                  allow_zero=True)
        self.limit_margin = validation.positive(limit_margin, "limit_margin", allow_zero=True)
        self._lower = robot.lower[self._index]
        self._upper = robot.upper[self._index]
        self._vmax = robot.velocity_limit[self._index]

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
            (len(joints),) [rad/s], within the velocity limits, never driving a joint within
            ``limit_margin`` of a position limit further towards it.
        """
        v = validation.float_array(linear_velocity, "linear_velocity", shape=(3,))
        kin = self.kinematics
        kin.set_position(position)
        q = np.asarray(position, dtype=float)[self._index]
        jac = kin.site_jacobian(self.site, self.joints)
        twist = np.concatenate([v, self.orientation_gain * rotation_error(
            self.orientation, kin.site_rotation(self.site))])
        free = np.ones(len(self.joints), dtype=bool)
        qdot = np.zeros(len(self.joints))
        for _ in range(len(self.joints)):
            qdot[:] = 0.0
            qdot[free] = self._solve(jac[:, free], twist, q[free], free)
            blocked = free & (((q <= self._lower + self.limit_margin) & (qdot < 0.0))
                              | ((q >= self._upper - self.limit_margin) & (qdot > 0.0)))
            if not blocked.any():
                break
            free &= ~blocked
            if not free.any():
                qdot[:] = 0.0
                break
        scale = np.max(np.abs(qdot) / self._vmax)
        return qdot / scale if scale > 1.0 else qdot

    def _solve(self, jac: np.ndarray, twist: np.ndarray, q: np.ndarray,
               free: np.ndarray) -> np.ndarray:
        lam2 = self.damping ** 2
        pinv = jac.T @ np.linalg.solve(jac @ jac.T + lam2 * np.eye(6), np.eye(6))
        null = np.eye(jac.shape[1]) - pinv @ jac
        return pinv @ twist + null @ (self.nullspace_gain * (self.nominal[free] - q))
