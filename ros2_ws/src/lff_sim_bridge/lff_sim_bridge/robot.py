"""Robot models: the kinematic facts a model file holds, read back by ROS joint name.

A robot is one MJCF file, ``models/<name>.xml``, and everything the rest of the project needs to
know about it is in that file (lff_sim_bridge/README.md, "Model files"):

- hinge joints named like the robot's ROS joints, ``range`` = position limits [rad] and
  ``actuatorfrcrange`` = effort limits [N m]; slide joints (gripper fingers) likewise in m and N,
  their velocity limits in m/s;
- one ``<velocity>`` actuator per joint, named like its joint, ``ctrlrange`` = velocity limit
  [rad/s] and ``forcerange`` = effort limit [N m];
- a joint that mimics another (NAO's RHipYawPitch) has no actuator and follows its leader
  through a joint equality ``polycoef="0 1 0 0 0"``; it shares the leader's velocity limit;
- a keyframe named ``home`` with the start pose.
"""
from __future__ import annotations

import functools
from dataclasses import dataclass
from pathlib import Path
from types import MappingProxyType
from typing import Mapping, Sequence

import mujoco
import numpy as np

from .assets import model_path

ROBOT_NAMES = ("wam", "ur5", "baxter", "nao", "putter")
HOME_KEY = "home"
_IDENTITY_POLY = np.array([0.0, 1.0, 0.0, 0.0, 0.0])


@dataclass(frozen=True, eq=False)
class Robot:
    """The facts of one robot model, in the order of its reported joints.

    Attributes
    ----------
    name : robot name, e.g. ``"wam"``
    path : the MJCF file
    joint_names : every joint the robot reports (ROS names, model order), shape (n,)
    actuated_joints : the joints with a velocity servo (all but mimic joints), model order
    mimic : follower joint name -> the joint it copies
    prismatic : the slide joints (units m, m/s, N; every other joint is a hinge: rad, rad/s,
        N m)
    lower, upper : position limits [rad or m], shape (n,)
    velocity_limit : [rad/s or m/s], shape (n,)
    effort_limit : [N m or N], shape (n,)
    home : home pose [rad or m], shape (n,)
    """

    name: str
    path: Path
    joint_names: tuple[str, ...]
    actuated_joints: tuple[str, ...]
    mimic: Mapping[str, str]
    prismatic: tuple[str, ...]
    lower: np.ndarray
    upper: np.ndarray
    velocity_limit: np.ndarray
    effort_limit: np.ndarray
    home: np.ndarray

    def index(self, joint: str) -> int:
        """Position of ``joint`` in :attr:`joint_names`; ValueError for an unknown name."""
        try:
            return self.joint_names.index(joint)
        except ValueError:
            raise ValueError(f"joint: {joint!r} is not a joint of {self.name}; expected one of "
                             f"{', '.join(self.joint_names)}") from None

    def unit(self, joint: str) -> str:
        """The position unit of ``joint``: ``"m"`` for a slide joint, else ``"rad"``."""
        return "m" if joint in self.prismatic else "rad"

    def indices(self, joints: Sequence[str]) -> np.ndarray:
        """Positions of ``joints`` in :attr:`joint_names`, shape (len(joints),)."""
        return np.array([self.index(j) for j in joints], dtype=int)

    def check_position(self, joints: Sequence[str], position: Sequence[float] | np.ndarray,
                       field: str = "position") -> np.ndarray:
        """Validate joint positions against the limits.

        Parameters
        ----------
        joints : joint names, length m
        position : [rad, m for slide joints], length m, in ``joints`` order
        field : the argument's name, used in error messages

        Returns
        -------
        np.ndarray
            The positions as floats, shape (m,).

        Raises
        ------
        ValueError
            Wrong length, a non-finite value, or a value outside a joint's range (the message
            names the joint and its range).
        """
        q = np.asarray(position, dtype=float)
        if q.shape != (len(joints),):
            raise ValueError(f"{field}: expected {len(joints)} values in the order "
                             f"{', '.join(joints)}; got shape {q.shape}")
        idx = self.indices(joints)
        for joint, value, lo, hi in zip(joints, q, self.lower[idx], self.upper[idx]):
            if not (np.isfinite(value) and lo <= value <= hi):
                unit = self.unit(joint)
                raise ValueError(f"{field}: {joint} = {value} {unit} is outside its range "
                                 f"[{lo}, {hi}] {unit}")
        return q


@functools.cache
def load_robot(name: str) -> Robot:
    """The robot model ``models/<name>.xml``, read and checked.

    Parameters
    ----------
    name : one of :data:`ROBOT_NAMES`

    Raises
    ------
    ValueError
        For an unknown name, or a model file that breaks the conventions of this module.
    """
    if name not in ROBOT_NAMES:
        raise ValueError(f"robot: unknown robot {name!r}; expected one of {', '.join(ROBOT_NAMES)}")
    path = model_path(f"{name}.xml")
    return read_robot(mujoco.MjModel.from_xml_path(str(path)), name, path)


def read_robot(model: mujoco.MjModel, name: str, path: Path) -> Robot:
    """The :class:`Robot` facts of a compiled robot-only model (see the module docstring)."""
    joints = tuple(model.joint(j).name for j in range(model.njnt))
    kinds = (int(mujoco.mjtJoint.mjJNT_HINGE), int(mujoco.mjtJoint.mjJNT_SLIDE))
    for j, joint in enumerate(joints):
        if int(model.jnt_type[j]) not in kinds or not model.jnt_limited[j]:
            raise ValueError(f"{path}: joint {joint!r} must be a hinge or a slide with a range")
    prismatic = tuple(joint for j, joint in enumerate(joints)
                      if model.jnt_type[j] == mujoco.mjtJoint.mjJNT_SLIDE)
    mimic = _mimic_joints(model, path)
    actuator_of = {}
    for a in range(model.nu):
        if model.actuator_trntype[a] != mujoco.mjtTrn.mjTRN_JOINT:
            raise ValueError(f"{path}: actuator {model.actuator(a).name!r} must drive a joint")
        joint = joints[model.actuator_trnid[a, 0]]
        if model.actuator(a).name != joint:
            raise ValueError(f"{path}: the actuator of {joint!r} must be named like it")
        actuator_of[joint] = a
    actuated = tuple(j for j in joints if j not in mimic)
    if set(actuator_of) != set(actuated):
        raise ValueError(f"{path}: expected one actuator for each of {', '.join(actuated)}")
    key = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_KEY, HOME_KEY)
    if key < 0:
        raise ValueError(f"{path}: no keyframe named {HOME_KEY!r}")
    ids = np.arange(model.njnt)
    velocity = np.array([model.actuator_ctrlrange[actuator_of[mimic.get(j, j)], 1]
                         for j in joints])
    robot = Robot(
        name=name, path=path, joint_names=joints, actuated_joints=actuated,
        mimic=MappingProxyType(mimic), prismatic=prismatic,
        lower=_frozen(model.jnt_range[ids, 0]), upper=_frozen(model.jnt_range[ids, 1]),
        velocity_limit=_frozen(velocity), effort_limit=_frozen(model.jnt_actfrcrange[ids, 1]),
        home=_frozen(model.key_qpos[key, model.jnt_qposadr[ids]]))
    robot.check_position(joints, robot.home, field=f"{path}: keyframe {HOME_KEY!r}")
    return robot


def _mimic_joints(model: mujoco.MjModel, path: Path) -> dict[str, str]:
    """Follower -> leader for every joint equality of the form q1 = q2."""
    mimic = {}
    for e in range(model.neq):
        if model.eq_type[e] != mujoco.mjtEq.mjEQ_JOINT:
            continue
        if not np.array_equal(model.eq_data[e, :5], _IDENTITY_POLY):
            raise ValueError(f"{path}: joint equality {model.equality(e).name!r} must be "
                             "polycoef=\"0 1 0 0 0\" (a mimic joint)")
        mimic[model.joint(model.eq_obj1id[e]).name] = model.joint(model.eq_obj2id[e]).name
    return mimic


def _frozen(values: np.ndarray) -> np.ndarray:
    out = np.array(values, dtype=float)
    out.setflags(write=False)
    return out
