"""Tracked poses in bags: a teaching device's demonstrations ([HDM20] Sect. IV-A) and the
motion capture's pose of a robot's tool, on :data:`TRACKED_POSE_TOPIC` as
geometry_msgs/PoseStamped.

A device bag holds the poses (header stamps: the samples' times) and one /lff/demo_info with
``kind`` ``"device"`` and ``joints`` naming the tip's coordinates (``tip_x``, ``tip_y``,
``tip_z``): the demonstration is a pose, not joint angles.
"""
from __future__ import annotations

from dataclasses import dataclass
from os import PathLike
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from lff_common import validation
from lff_common.bags.errors import BagError
from lff_common.bags.layout import DEMO_INFO_TOPIC, POSE_STAMPED_TYPE, TRACKED_POSE_TOPIC
from lff_common.bags.messages import message_type, demo_info_data, header_message, time_seconds
from lff_common.bags.reader import read_bag
from lff_common.bags.records import DemoInfoData

#: DemoInfo.joints of a device demonstration: the tip's coordinates it demonstrates.
DEVICE_COORDINATES = ("tip_x", "tip_y", "tip_z")
#: The frame of the tracked poses: the simulated world (the robot's base on the floor).
WORLD_FRAME = "world"


def pose_stamped_message(position: Sequence[float] | np.ndarray,
                         quaternion: Sequence[float] | np.ndarray, *, stamp: float,
                         frame_id: str = WORLD_FRAME) -> Any:
    """geometry_msgs/PoseStamped from a position [m], shape (3,), and a unit quaternion
    (w, x, y, z, MuJoCo's order), shape (4,), at ``stamp`` [s]."""
    p = validation.float_array(position, "position", shape=(3,))
    q = validation.float_array(quaternion, "quaternion", shape=(4,))
    pose = message_type("geometry_msgs/msg/Pose")(
        position=message_type("geometry_msgs/msg/Point")(x=p[0], y=p[1], z=p[2]),
        orientation=message_type("geometry_msgs/msg/Quaternion")(x=q[1], y=q[2], z=q[3], w=q[0]))
    return message_type(POSE_STAMPED_TYPE)(header=header_message(stamp, frame_id), pose=pose)


def pose_arrays(message: Any) -> tuple[float, np.ndarray, np.ndarray]:
    """(stamp [s], position (3,) [m], quaternion (4,) w, x, y, z) of a PoseStamped."""
    p, q = message.pose.position, message.pose.orientation
    return (time_seconds(message.header.stamp), np.array([p.x, p.y, p.z]),
            np.array([q.w, q.x, q.y, q.z]))


@dataclass(frozen=True, eq=False)
class PoseBag:
    """A bag of tracked poses (a device demonstration), as arrays.

    Attributes
    ----------
    path : the bag directory
    info : its /lff/demo_info label, None when it has none (the caller decides)
    stamps : (T,) [s], the header stamps, increasing
    positions : (T, 3) [m]
    quaternions : (T, 4) (w, x, y, z)
    """

    path: Path
    info: DemoInfoData | None
    stamps: np.ndarray
    positions: np.ndarray
    quaternions: np.ndarray


def read_pose_bag(path: str | PathLike[str], topic: str = TRACKED_POSE_TOPIC) -> PoseBag:
    """Read the tracked poses of ``topic`` and the label of a bag.

    Raises
    ------
    BagError
        everything :func:`~lff_common.bags.read_bag` rejects, no PoseStamped messages on
        ``topic``, non-finite values, stamps that do not increase, an invalid DemoInfo
    """
    contents = read_bag(path)
    entries = contents.on(topic, POSE_STAMPED_TYPE)
    rows = [pose_arrays(message) for _, message in entries]
    stamps = np.array([r[0] for r in rows])
    positions = np.array([r[1] for r in rows])
    quaternions = np.array([r[2] for r in rows])
    if not (np.isfinite(positions).all() and np.isfinite(quaternions).all()):
        raise BagError(contents.path, f"non-finite pose on {topic}")
    if np.any(np.diff(stamps) <= 0.0):
        raise BagError(contents.path, f"the stamps on {topic} do not increase")
    info = None
    if contents.messages.get(DEMO_INFO_TOPIC):
        try:
            info = demo_info_data(contents.messages[DEMO_INFO_TOPIC][-1][1])
        except (ValueError, AttributeError) as exc:
            raise BagError(contents.path, f"invalid {DEMO_INFO_TOPIC} message: {exc}") from None
    return PoseBag(contents.path, info, stamps, positions, quaternions)
