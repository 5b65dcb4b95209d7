"""Trajectory and trial bags as the learner's :class:`~lff_learner.dataset.Trajectory`.

The glue between the bag store (lff_common.bags) and the learning library: the label, failure mode
and reward come from the bag's /lff/demo_info message, the positions of the requested joints
from its /joint_states. A trial bag's motion ends with its verdict: joint states stamped after
its /lff/trial_outcome (the sim time the task decided) are left out, so a trial learns the same
from a bag recorded over DDS as from the same trial run in-process. ROS-free.
"""
from __future__ import annotations

from os import PathLike
from pathlib import Path
from typing import Sequence

from lff_common.bags import TRIAL_OUTCOME_TOPIC, BagError, read_demo_bag, trial_outcome_data

from .dataset import Trajectory


def load_trajectory(path: str | PathLike[str], joints: Sequence[str] | None = None
                       ) -> tuple[Trajectory, tuple[str, ...]]:
    """Read one bag.

    Parameters
    ----------
    path : a rosbag2 directory with /joint_states and /lff/demo_info
    joints : the joints to take, in this order; None: the bag's DemoInfo.joints

    Returns
    -------
    demonstration : positions (T, len(joints)) [rad], stamps [s], label, failure mode, reward
    joints : the joints taken

    Raises
    ------
    BagError
        the bag is missing, empty or corrupt, has no /lff/demo_info, or lacks a joint; the
        message names the file and the reason
    """
    bag = read_demo_bag(path)
    if bag.info is None:
        raise BagError(Path(path), "no /lff/demo_info message: the bag carries no label")
    if joints is None or len(joints) == 0:
        joints = bag.info.joints
        if not joints:
            raise BagError(bag.path, "DemoInfo names no joints and none were requested")
    stamps, positions = bag.select(joints)
    verdicts = bag.other.get(TRIAL_OUTCOME_TOPIC)
    if verdicts:
        decided = trial_outcome_data(verdicts[-1][1]).stamp
        if decided > 0.0:
            keep = stamps <= decided + 1e-9
            stamps, positions = stamps[keep], positions[keep]
    demo = Trajectory(positions=positions, stamps=stamps, success=bag.info.success,
                         failure_mode=bag.info.failure_mode, reward=bag.info.reward,
                         name=str(bag.path))
    return demo, tuple(joints)


def load_trajectories(paths: Sequence[str | PathLike[str]],
                        joints: Sequence[str] | None = None
                        ) -> tuple[list[Trajectory], tuple[str, ...]]:
    """Read several bags with the same joints (the first bag's DemoInfo.joints when None).

    Raises
    ------
    BagError
        as :func:`load_trajectory`, for the first bag that fails
    ValueError
        ``paths`` is empty
    """
    if not paths:
        raise ValueError("no bags given: name at least one demonstration bag")
    demos = []
    for path in paths:
        demo, joints = load_trajectory(path, joints)
        demos.append(demo)
    return demos, tuple(joints)
