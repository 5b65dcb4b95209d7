"""An arm's kinematics from its model file: forward kinematics, the Jacobian of a site, inverse
kinematics, and the resolved-rate servo that turns a Cartesian velocity into joint velocities.

ROS-free. This is what a Cartesian controller sits on (MoveIt Servo's role on the real UR5 of
[HDM20]): a controller that plans end-effector velocities maps them onto the joints here, from the
measured joint positions, and sends the sim joint velocities as it would send a real robot's
driver. The model is the robot's own file (``models/<robot>.xml``), never a task scene: what
hangs off the flange (a compliant wrist) is the task's, not the arm's.

Frames: the world frame of the robot's file (the base on the floor). Orientation errors use the
rotation vector of ``R_target R^T`` (axis times angle, [rad]).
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


class ArmKinematics:
    """Forward kinematics and site Jacobians of a robot's arm, from its model file.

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
        self.robot = robot if isinstance(robot, Robot) else load_robot(robot)
        if self.robot.mimic:
            raise ValueError(f"robot: {self.robot.name} has mimic joints; ArmKinematics "
                             "handles serial arms without them")
        self._model = mujoco.MjModel.from_xml_path(str(self.robot.path))
        self._data = mujoco.MjData(self._model)
        self._site = mujoco.mj_name2id(self._model, mujoco.mjtObj.mjOBJ_SITE, site)
        if self._site < 0:
            raise ValueError(f"site: {self.robot.name} has no site {site!r}")
        self.site = site
        ids = [self._model.joint(j).id for j in self.robot.joint_names]
        self._qadr = self._model.jnt_qposadr[ids]
        self._dadr = self._model.jnt_dofadr[ids]
        self._jp = np.zeros((3, self._model.nv))
        self._jr = np.zeros((3, self._model.nv))

    @property
    def n_joints(self) -> int:
        """The arm's joints, the length of every joint vector here."""
        return len(self.robot.joint_names)

    def _forward(self, q: Sequence[float] | np.ndarray) -> None:
        q = validation.float_array(q, "q", shape=(self.n_joints,))
        self._data.qpos[self._qadr] = q
        mujoco.mj_kinematics(self._model, self._data)
        mujoco.mj_comPos(self._model, self._data)

    def pose(self, q: Sequence[float] | np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The site's position [m], shape (3,), and rotation matrix, shape (3, 3), at ``q``."""
        self._forward(q)
        return (self._data.site_xpos[self._site].copy(),
                self._data.site_xmat[self._site].reshape(3, 3).copy())

    def jacobian(self, q: Sequence[float] | np.ndarray) -> np.ndarray:
        """The site's Jacobian at ``q``, shape (6, n): linear [m/rad] over angular [1]."""
        self._forward(q)
        mujoco.mj_jacSite(self._model, self._data, self._jp, self._jr, self._site)
        return np.vstack([self._jp[:, self._dadr], self._jr[:, self._dadr]])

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
