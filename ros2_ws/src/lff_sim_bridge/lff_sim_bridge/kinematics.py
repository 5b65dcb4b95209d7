"""Kinematics of a robot model from joint positions alone: site poses, Jacobians, resolved rates.

A controller knows the robot's joint positions (its /joint_states), not the simulator's
internals, so this module computes what it needs from the robot's own model file, as a real
robot's driver would from its URDF: :class:`Kinematics` (forward kinematics and site Jacobians
with MuJoCo's ``mj_kinematics``/``mj_jacSite`` on a private copy of the model) and
:class:`ResolvedRate`, which turns a Cartesian velocity of a site into joint velocities that
stay within the joints' velocity and position limits.

Resolved-rate law (damped least squares, math.md §10)::

    twist = [v; k_o * e_R],       e_R = the rotation vector of R* R^T (holds the orientation R*)
    qdot  = J^T (J J^T + lambda^2 I)^-1 twist + (I - J^+ J) k_n (q_n - q)

then joints within ``limit_margin`` of a position limit that ``qdot`` drives further in are
frozen and the rest solved again, and ``qdot`` is scaled down as a whole (its direction kept)
until every joint is within its velocity limit. Nothing it returns exceeds a limit of the model.
"""
from __future__ import annotations

from typing import Sequence

import mujoco
import numpy as np

from lff_common import validation

from .robot import Robot, load_robot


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


def rotation_error(target: np.ndarray, current: np.ndarray) -> np.ndarray:
    """The rotation vector [rad] that turns ``current`` into ``target`` (both (3, 3)), world
    frame, shape (3,)."""
    delta = target @ current.T
    vec = np.array([delta[2, 1] - delta[1, 2], delta[0, 2] - delta[2, 0],
                    delta[1, 0] - delta[0, 1]]) / 2.0
    sin = np.linalg.norm(vec)
    cos = (np.trace(delta) - 1.0) / 2.0
    angle = np.arctan2(sin, cos)
    return vec * (angle / sin) if sin > 1e-12 else vec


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
