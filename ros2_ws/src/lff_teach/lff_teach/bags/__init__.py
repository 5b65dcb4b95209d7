"""Bag I/O: the one store of data.

One demonstration or trial is one rosbag2 directory (metadata.yaml version 9 and one .mcap
file), written with rosbags and readable by ``ros2 bag info/play`` (Jazzy, lff_msgs sourced) and
by the ``mcap`` + ``mcap-ros2-support`` readers. Topics: /joint_states (sensor_msgs/JointState)
as recorded; /skeleton (lff_msgs/Skeleton) raw for skeleton demonstrations; one message on
/lff/demo_info (lff_msgs/DemoInfo) with the label; any other topic as recorded.

Writing: :class:`BagRecorder` (incremental, for nodes; raw CDR bytes or type-store messages),
:func:`write_demonstration` (arrays in, a complete bag out), :func:`rewrite_demo_info`
(relabel). Reading: :func:`read_bag` (every message, decoded) and :func:`read_demonstration`
(arrays and the label). Every failure is a :class:`BagError` reading ``"<path>: <reason>"``.
"""
from lff_teach.bags.errors import BagError
from lff_teach.bags.layout import (DEMO_INFO_TOPIC, DEMO_INFO_TYPE, DEMO_KINDS,
                                   FLOAT64_MULTI_ARRAY_TYPE, JOINT_STATE_TYPE,
                                   JOINT_STATES_TOPIC, SKELETON_TOPIC, SKELETON_TYPE,
                                   TOPIC_TYPES, TRIAL_OUTCOME_TOPIC, TRIAL_OUTCOME_TYPE)
from lff_teach.bags.messages import (demo_info_data, demo_info_message,
                                     float64_multi_array_message, header_message,
                                     header_stamp_ns,
                                     joint_state_message, seconds_to_ns, skeleton_frame,
                                     skeleton_message, time_message, time_seconds,
                                     trial_outcome_data, trial_outcome_message)
from lff_teach.bags.reader import BagContents, Demonstration, read_bag, read_demonstration
from lff_teach.bags.records import DemoInfoData, JointStates, TrialOutcomeData
from lff_teach.bags.recorder import (PARTIAL_SUFFIX, QOS_LATCHED, QOS_RELIABLE, QOS_SENSOR_DATA,
                                     BagRecorder, offered_qos, write_demonstration)
from lff_teach.bags.relabel import rewrite_demo_info

__all__ = [
    "BagContents", "BagError", "BagRecorder", "DEMO_INFO_TOPIC", "DEMO_INFO_TYPE", "DEMO_KINDS",
    "DemoInfoData", "Demonstration", "FLOAT64_MULTI_ARRAY_TYPE", "JOINT_STATES_TOPIC",
    "JOINT_STATE_TYPE", "JointStates", "PARTIAL_SUFFIX", "QOS_LATCHED", "QOS_RELIABLE",
    "QOS_SENSOR_DATA", "SKELETON_TOPIC", "SKELETON_TYPE", "TOPIC_TYPES", "TRIAL_OUTCOME_TOPIC",
    "TRIAL_OUTCOME_TYPE", "TrialOutcomeData", "demo_info_data", "demo_info_message",
    "float64_multi_array_message", "header_message", "header_stamp_ns", "joint_state_message",
    "offered_qos",
    "read_bag", "read_demonstration", "rewrite_demo_info", "seconds_to_ns", "skeleton_frame",
    "skeleton_message", "time_message", "time_seconds", "trial_outcome_data",
    "trial_outcome_message", "write_demonstration",
]
