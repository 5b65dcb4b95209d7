"""Demonstration and trial bags as the learner's :class:`~lff_learner.dataset.Trajectory`.

The glue between the bag store (lff_common.bags) and the learning library: the label, failure
mode, reward and robot come from the bag's /lff/demo_info message (a plain ``ros2 bag record``
bag has none: a failure of unknown mode), the positions of the requested joints from its
/joint_states. A trial bag's motion ends with its verdict: joint states stamped after
its /lff/trial_outcome (the sim time the task decided) are left out, so a trial learns the same
from a bag recorded over DDS as from the same trial run in-process. ROS-free.
"""
from __future__ import annotations

import math
from os import PathLike
from typing import Sequence

from lff_common.bags import TRIAL_OUTCOME_TOPIC, read_demo_bag, trial_outcome_data

from .dataset import Trajectory


def load_trajectory(path: str | PathLike[str], joints: Sequence[str] | None = None,
                    failure_mode: str | None = None) -> tuple[Trajectory, tuple[str, ...]]:
    """Read one bag.

    Parameters
    ----------
    path : a rosbag2 directory with /joint_states; its /lff/demo_info gives the label. A bag
        without one (what ``ros2 bag record /joint_states`` gives on a real robot) is a failure
        of unknown mode, demonstrated by an unknown robot
    joints : the joints to take, in this order; None: the bag's DemoInfo.joints, or for a bag
        without DemoInfo every joint of its /joint_states
    failure_mode : the label to use instead of the bag's: a failure of this mode ("" unknown);
        None keeps the bag's label

    Returns
    -------
    trajectory : positions (T, len(joints)) [rad], stamps [s], label, failure mode, reward,
        robot
    joints : the joints taken

    Raises
    ------
    BagError
        the bag is missing, empty or corrupt, or lacks a joint; the message names the file and
        the reason
    """
    bag = read_demo_bag(path)
    info = bag.info
    if not joints:
        joints = info.joints if info is not None else tuple(bag.joint_states.names)
    stamps, positions = bag.select(joints)
    verdicts = bag.other.get(TRIAL_OUTCOME_TOPIC)
    if verdicts:
        decided = trial_outcome_data(verdicts[-1][1]).stamp
        if decided > 0.0:
            keep = stamps <= decided + 1e-9
            stamps, positions = stamps[keep], positions[keep]
    labelled = info is not None and failure_mode is None
    trajectory = Trajectory(
        positions=positions, stamps=stamps, success=info.success if labelled else False,
        failure_mode=info.failure_mode if labelled else (failure_mode or ""),
        reward=info.reward if labelled else math.nan, name=str(bag.path),
        robot=info.robot if info is not None else "")
    return trajectory, tuple(joints)


def load_trajectories(paths: Sequence[str | PathLike[str]],
                      joints: Sequence[str] | None = None,
                      failure_modes: Sequence[str] | None = None
                      ) -> tuple[list[Trajectory], tuple[str, ...]]:
    """Read several bags with the same joints (the first bag's when None).

    Parameters
    ----------
    failure_modes : None, or one label per bag: a failure of that mode, instead of the bag's

    Raises
    ------
    BagError
        as :func:`load_trajectory`, for the first bag that fails
    ValueError
        ``paths`` is empty, or ``failure_modes`` does not hold one entry per bag
    """
    if not paths:
        raise ValueError("no bags given: name at least one demonstration bag")
    if failure_modes is not None and len(failure_modes) != len(paths):
        raise ValueError(f"failure_modes must hold one label per bag ({len(paths)}), got "
                         f"{len(failure_modes)}")
    demos = []
    for i, path in enumerate(paths):
        demo, joints = load_trajectory(path, joints,
                                       None if failure_modes is None else failure_modes[i])
        demos.append(demo)
    return demos, tuple(joints)
