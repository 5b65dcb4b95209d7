"""Typestore messages (rosbags' own classes, no rclpy) built from plain data, and back.

Every builder validates its input and returns an instance of the type store's class for the
message type, ready for :meth:`lff_common.bags.BagRecorder.write_message`.
"""
from __future__ import annotations

import struct
from collections.abc import Sequence
from typing import Any

import numpy as np

from lff_common import validation
from lff_common.bags.layout import (DEMO_INFO_TYPE, FLOAT64_MULTI_ARRAY_TYPE, JOINT_STATE_TYPE,
                                   SKELETON_TYPE, TRIAL_OUTCOME_TYPE, TRIAL_PARAMETERS_TYPE)
from lff_common.bags.records import (DEFAULT_FRAME_ID, DemoInfoData, SkeletonFrame,
                                     TrialOutcomeData, TrialParametersData)
from lff_common.bags.typestore import typestore

NANOSECONDS = 1_000_000_000


def seconds_to_ns(seconds: float, name: str = "stamp") -> int:
    """``seconds`` [s] (finite, >= 0) as integer nanoseconds, rounded to the nearest."""
    value = validation.real(seconds, name)
    if value < 0.0:
        raise ValueError(f"{name} must be >= 0 s, got {value}")
    return int(round(value * NANOSECONDS))


def header_stamp_ns(cdr: bytes | bytearray | memoryview) -> int:
    """The header stamp [ns] of a serialized message whose first field is a std_msgs/Header
    (JointState, Skeleton, ...), read from its CDR bytes without decoding the rest: what a
    recorder on a 500 Hz topic needs of each message.

    Raises
    ------
    ValueError
        fewer bytes than an encapsulation header and a stamp
    """
    if len(cdr) < 12:
        raise ValueError(f"cdr: {len(cdr)} bytes cannot hold a header stamp (12 needed)")
    # encapsulation 0x0001 is CDR little endian, 0x0000 big endian
    sec, nanosec = struct.unpack_from("<iI" if cdr[1] & 1 else ">iI", cdr, 4)
    return sec * 1_000_000_000 + nanosec


def time_message(seconds: float) -> Any:
    """builtin_interfaces/Time for ``seconds`` [s] >= 0."""
    sec, nanosec = divmod(seconds_to_ns(seconds), NANOSECONDS)
    return message_type("builtin_interfaces/msg/Time")(sec=sec, nanosec=nanosec)


def time_seconds(stamp: Any) -> float:
    """A builtin_interfaces Time or Duration as seconds [s]."""
    return stamp.sec + stamp.nanosec / NANOSECONDS


def header_message(stamp: float, frame_id: str = "") -> Any:
    """std_msgs/Header with ``stamp`` [s] and ``frame_id``."""
    return message_type("std_msgs/msg/Header")(stamp=time_message(stamp),
                                        frame_id=validation.text(frame_id, "frame_id"))


def joint_state_message(names: Sequence[str], positions: Sequence[float], *,
                        velocities: Sequence[float] = (), efforts: Sequence[float] = (),
                        stamp: float = 0.0, frame_id: str = "") -> Any:
    """sensor_msgs/JointState.

    Parameters
    ----------
    names : joint names, distinct
    positions : (J,) [rad or m], finite
    velocities, efforts : (J,) or empty (not measured), finite
    stamp : header stamp [s]
    frame_id : header frame
    """
    joints = list(validation.names(names, "names"))
    arrays = {}
    for name, value, optional in (("positions", positions, False),
                                  ("velocities", velocities, True),
                                  ("efforts", efforts, True)):
        array = validation.float_array(value, name, ndim=1)
        if array.size != len(joints) and not (optional and array.size == 0):
            raise ValueError(f"{name} must hold one value per joint ({len(joints)})"
                             f"{' or none' if optional else ''}, got {array.size}")
        arrays[name] = array
    return message_type(JOINT_STATE_TYPE)(header=header_message(stamp, frame_id), name=joints,
                                   position=arrays["positions"],
                                   velocity=arrays["velocities"], effort=arrays["efforts"])


def demo_info_message(info: DemoInfoData) -> Any:
    """lff_msgs/DemoInfo from :class:`DemoInfoData` (its ``stamp`` goes into the header)."""
    if not isinstance(info, DemoInfoData):
        raise ValueError(f"info must be a DemoInfoData, got {type(info).__name__}")
    return message_type(DEMO_INFO_TYPE)(
        header=header_message(info.stamp), task=info.task, robot=info.robot,
        joints=list(info.joints), labelled=info.labelled, success=info.success,
        failure_mode=info.failure_mode, reward=info.reward, demonstrator=info.demonstrator,
        kind=info.kind, note=info.note)


def demo_info_data(message: Any) -> DemoInfoData:
    """:class:`DemoInfoData` from a decoded lff_msgs/DemoInfo (validated like any other)."""
    return DemoInfoData(
        task=message.task, robot=message.robot, joints=tuple(message.joints),
        labelled=bool(message.labelled), success=bool(message.success),
        failure_mode=message.failure_mode, reward=float(message.reward),
        demonstrator=message.demonstrator, kind=message.kind, note=message.note,
        stamp=time_seconds(message.header.stamp))


def trial_outcome_message(outcome: TrialOutcomeData) -> Any:
    """lff_msgs/TrialOutcome from :class:`TrialOutcomeData`."""
    if not isinstance(outcome, TrialOutcomeData):
        raise ValueError(f"outcome must be a TrialOutcomeData, got {type(outcome).__name__}")
    sec, nanosec = divmod(seconds_to_ns(outcome.duration, "duration"), NANOSECONDS)
    return message_type(TRIAL_OUTCOME_TYPE)(
        header=header_message(outcome.stamp), trial_id=outcome.trial_id, task=outcome.task,
        robot=outcome.robot, success=outcome.success, label_source=outcome.label_source,
        reward=outcome.reward, grade=outcome.grade,
        duration=message_type("builtin_interfaces/msg/Duration")(sec=sec, nanosec=nanosec),
        bag_path=outcome.bag_path, note=outcome.note, failure_mode=outcome.failure_mode)


def trial_outcome_data(message: Any) -> TrialOutcomeData:
    """:class:`TrialOutcomeData` from a decoded lff_msgs/TrialOutcome."""
    return TrialOutcomeData(
        trial_id=int(message.trial_id), task=message.task, robot=message.robot,
        success=bool(message.success), label_source=message.label_source,
        reward=float(message.reward), grade=int(message.grade),
        duration=time_seconds(message.duration), bag_path=message.bag_path,
        note=message.note, failure_mode=message.failure_mode,
        stamp=time_seconds(message.header.stamp))


def trial_parameters_message(parameters: TrialParametersData) -> Any:
    """lff_msgs/TrialParameters from :class:`TrialParametersData`."""
    if not isinstance(parameters, TrialParametersData):
        raise ValueError(f"parameters must be a TrialParametersData, got "
                         f"{type(parameters).__name__}")
    return message_type(TRIAL_PARAMETERS_TYPE)(
        header=header_message(parameters.stamp), trial_id=parameters.trial_id,
        task=parameters.task, names=list(parameters.names),
        values=np.array(parameters.values, dtype=np.float64), source=parameters.source,
        proposals=parameters.proposals)


def trial_parameters_data(message: Any) -> TrialParametersData:
    """:class:`TrialParametersData` from a decoded lff_msgs/TrialParameters."""
    return TrialParametersData(
        trial_id=int(message.trial_id), task=message.task, names=tuple(message.names),
        values=np.asarray(message.values, dtype=np.float64), source=message.source,
        proposals=int(message.proposals), stamp=time_seconds(message.header.stamp))


def skeleton_message(frame: SkeletonFrame) -> Any:
    """lff_msgs/Skeleton from a :class:`~lff_teach.skeleton.SkeletonFrame` (raw values kept)."""
    if not isinstance(frame, SkeletonFrame):
        raise ValueError(f"frame must be a SkeletonFrame, got {type(frame).__name__}")
    point = message_type("geometry_msgs/msg/Point")
    return message_type(SKELETON_TYPE)(
        header=header_message(frame.stamp, frame.frame_id),
        joint_names=list(frame.joint_names),
        positions=[point(x=float(x), y=float(y), z=float(z)) for x, y, z in frame.positions],
        confidence=frame.confidence.astype(np.float32))


def skeleton_frame(message: Any, log_time_ns: int = 0) -> SkeletonFrame:
    """:class:`~lff_teach.skeleton.SkeletonFrame` from a decoded lff_msgs/Skeleton.

    The header stamp gives the frame's stamp; a zero stamp falls back to ``log_time_ns``.
    """
    positions = np.array([(p.x, p.y, p.z) for p in message.positions], dtype=np.float64)
    stamp = time_seconds(message.header.stamp) or log_time_ns / NANOSECONDS
    return SkeletonFrame(stamp=stamp, joint_names=tuple(message.joint_names),
                         positions=positions.reshape(-1, 3),
                         confidence=np.asarray(message.confidence, dtype=np.float64),
                         frame_id=message.header.frame_id or DEFAULT_FRAME_ID)


def float64_multi_array_message(data: Sequence[float]) -> Any:
    """std_msgs/Float64MultiArray with an empty layout, as a JointGroupVelocityController
    command (finite values)."""
    layout = message_type("std_msgs/msg/MultiArrayLayout")(dim=[], data_offset=0)
    return message_type(FLOAT64_MULTI_ARRAY_TYPE)(
        layout=layout, data=validation.float_array(data, "data", ndim=1))


def message_type(msgtype: str) -> Any:
    """The type-store class of ``msgtype`` (e.g. ``"geometry_msgs/msg/Pose"``)."""
    return typestore().types[msgtype]

