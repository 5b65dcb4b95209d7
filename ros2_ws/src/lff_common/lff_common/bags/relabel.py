"""Label or relabel a recorded demonstration: rewrite its bag with a new /lff/demo_info
message (:func:`rewrite_demo_info`), or label a plain bag that has none (:func:`label_bag`)."""
from __future__ import annotations

import math
from dataclasses import replace
from os import PathLike
from pathlib import Path

from rosbags.interfaces import ConnectionExtRosbag2

from lff_common.bags.layout import (DEMO_INFO_TOPIC, DEMO_INFO_TYPE, JOINT_STATES_TOPIC,
                                   TRACKED_POSE_TOPIC)
from lff_common.bags.messages import demo_info_message
from lff_common.bags.poses import DEVICE_COORDINATES, PoseBag, read_pose_bag
from lff_common.bags.reader import DemoBag, open_reader, read_bag, read_demo_bag
from lff_common.bags.records import DemoInfoData
from lff_common.bags.recorder import QOS_LATCHED, BagRecorder


def rewrite_demo_info(path: str | PathLike[str], info: DemoInfoData) -> Path:
    """Replace the label of the demonstration bag at ``path`` (LabelDemo's "rewrites its
    DemoInfo").

    Every other message is copied byte for byte with its log time and its topic's QoS; the old
    /lff/demo_info messages are dropped and ``info`` is written once, at the old label's log
    time (or after the last message when the bag had none). The new bag replaces the old one
    in one rename, so readers see either the old or the new label, never a half-written bag.

    Parameters
    ----------
    path : an existing demonstration bag (it must read as one: see ``read_demo_bag``)
    info : the new label; its joints must be in the bag's /joint_states

    Returns
    -------
    Path
        the bag directory

    Raises
    ------
    BagError
        the bag does not read as a demonstration, or lacks ``info.joints``
    """
    if not isinstance(info, DemoInfoData):
        raise ValueError(f"info must be a DemoInfoData, got {type(info).__name__}")
    if info.kind == "device":  # a teaching device's poses, no /joint_states
        bag_path = read_pose_bag(path).path
    else:
        demo = read_demo_bag(path)
        demo.select(info.joints)
        bag_path = demo.path
    with BagRecorder(bag_path, overwrite=True) as bag, open_reader(bag_path) as (reader, _):
        label_time = None
        end = 0
        for connection in reader.connections:
            if connection.topic == DEMO_INFO_TOPIC:
                continue
            ext = connection.ext
            qos = ext.offered_qos_profiles if isinstance(ext, ConnectionExtRosbag2) else []
            bag.add_topic(connection.topic, connection.msgtype, qos=qos)
        for connection, timestamp, data in reader.messages():
            end = max(end, timestamp)
            if connection.topic == DEMO_INFO_TOPIC:
                label_time = timestamp
            else:
                bag.write(connection.topic, timestamp, data)
        bag.add_topic(DEMO_INFO_TOPIC, DEMO_INFO_TYPE, qos=QOS_LATCHED)
        bag.write_message(DEMO_INFO_TOPIC, end if label_time is None else label_time,
                          demo_info_message(info))
    return bag_path


def _labelled_bag(path: str | PathLike[str]) -> DemoBag | PoseBag:
    """The bag as a device demonstration when it holds tracked poses and no joint states,
    else as a demonstration of joint states."""
    topics = read_bag(path, topics=[TRACKED_POSE_TOPIC, JOINT_STATES_TOPIC]).messages
    if topics.get(TRACKED_POSE_TOPIC) and not topics.get(JOINT_STATES_TOPIC):
        return read_pose_bag(path)
    return read_demo_bag(path)


UNKNOWN = "unknown"
"""DemoInfo.task and robot of a plain bag labelled without naming them."""


def label_bag(path: str | PathLike[str], *, success: bool, failure_mode: str = "",
              reward: float = math.nan, note: str = "", task: str = "", robot: str = "",
              joints: tuple[str, ...] = (), demonstrator: str = "", stamp: float = 0.0
              ) -> DemoInfoData:
    """Add a label to a bag, or replace the one it has (:func:`rewrite_demo_info`).

    A bag with a /lff/demo_info keeps its other fields unless given here; a plain bag (what
    ``ros2 bag record /joint_states`` gives) gets a new DemoInfo: task and robot
    :data:`UNKNOWN` unless given, every joint of its /joint_states unless ``joints`` names
    them, kind "kinesthetic".

    Returns
    -------
    DemoInfoData
        the label written

    Raises
    ------
    BagError, ValueError
        the bag does not read, lacks a joint, or the label is invalid
    """
    bag = _labelled_bag(path)
    fields = dict(labelled=True, success=success, failure_mode=failure_mode, reward=reward,
                  stamp=stamp)
    given = {"task": task, "robot": robot, "joints": tuple(joints), "demonstrator": demonstrator,
             "note": note}
    if bag.info is not None:
        info = replace(bag.info, **fields, **{k: v for k, v in given.items() if v})
    elif isinstance(bag, PoseBag):
        info = DemoInfoData(task=task or UNKNOWN, robot=robot or UNKNOWN,
                            joints=tuple(joints) or DEVICE_COORDINATES,
                            demonstrator=demonstrator, note=note, kind="device", **fields)
    else:
        info = DemoInfoData(task=task or UNKNOWN, robot=robot or UNKNOWN,
                            joints=tuple(joints) or tuple(bag.joint_states.names),
                            demonstrator=demonstrator, note=note, kind="kinesthetic", **fields)
    rewrite_demo_info(bag.path, info)
    return info
