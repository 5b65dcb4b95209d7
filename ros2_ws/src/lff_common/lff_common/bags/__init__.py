"""Bag I/O: the one store of data.

One demonstration or trial is one rosbag2 directory (metadata.yaml version 9 and one .mcap
file), written with rosbags and readable by ``ros2 bag info/play`` (Jazzy, lff_msgs sourced) and
by the ``mcap`` + ``mcap-ros2-support`` readers. Topics: /joint_states (sensor_msgs/JointState)
as recorded; /skeleton (lff_msgs/Skeleton) raw for skeleton demonstrations; one message on
/lff/demo_info (lff_msgs/DemoInfo) with the label; any other topic as recorded.

Writing: :class:`BagRecorder` (incremental, for nodes; raw CDR bytes or type-store messages),
:func:`write_demo_bag` (arrays in, a complete bag out), :func:`write_attempts_bag`
(parameter-space attempts: a player's, or one robot trial's), :func:`rewrite_demo_info`
(relabel); :class:`StampWindow` (which states a recording holds, by their stamps).
Reading: :func:`read_bag` (every message, decoded), :func:`read_demo_bag` (arrays and the label)
and :func:`read_attempts_bag`. Every failure is a :class:`BagError` reading ``"<path>: <reason>"``.
:mod:`~lff_common.bags.typestore` knows the message types (Jazzy's and lff_msgs'),
:mod:`~lff_common.bags.info` summarises a bag like ``ros2 bag info``.
"""
from lff_common.bags.attempts import (AttemptsBag, ParameterAttempt, read_attempts_bag,
                                     write_attempts_bag)
from lff_common.bags.errors import BagError
from lff_common.bags.layout import (DEMO_INFO_TOPIC, DEMO_INFO_TYPE, DEMO_KINDS,
                                   FLOAT64_MULTI_ARRAY_TYPE, JOINT_STATE_TYPE,
                                   JOINT_STATES_TOPIC, POSE_STAMPED_TYPE, SKELETON_TOPIC,
                                   SKELETON_TYPE, TOPIC_TYPES, TRACKED_POSE_TOPIC,
                                   TRIAL_OUTCOME_TOPIC, TRIAL_OUTCOME_TYPE,
                                   TRIAL_PARAMETERS_TOPIC, TRIAL_PARAMETERS_TYPE)
from lff_common.bags.messages import (demo_info_data, demo_info_message,
                                     float64_multi_array_message, header_message,
                                     header_stamp_ns,
                                     joint_state_message, seconds_to_ns, skeleton_frame,
                                     skeleton_message, time_message, time_seconds,
                                     trial_outcome_data, trial_outcome_message,
                                     trial_parameters_data, trial_parameters_message)
from lff_common.bags.poses import (PoseBag, pose_arrays, pose_stamped_message,
                                   read_pose_bag)
from lff_common.bags.reader import BagContents, DemoBag, read_bag, read_demo_bag
from lff_common.bags.records import (DEFAULT_FRAME_ID, DemoInfoData, JointStates, SkeletonFrame,
                                     TrialOutcomeData, TrialParametersData)
from lff_common.bags.recorder import (PARTIAL_SUFFIX, QOS_LATCHED, QOS_RELIABLE, QOS_SENSOR_DATA,
                                     BagRecorder, offered_qos, write_demo_bag)
from lff_common.bags.relabel import label_bag, rewrite_demo_info
from lff_common.bags.stamps import StampWindow

__all__ = [
    "AttemptsBag", "ParameterAttempt", "TRIAL_PARAMETERS_TOPIC", "TRIAL_PARAMETERS_TYPE",
    "TrialParametersData", "read_attempts_bag", "trial_parameters_data",
    "trial_parameters_message", "write_attempts_bag",
    "BagContents", "BagError", "BagRecorder", "DEFAULT_FRAME_ID", "DEMO_INFO_TOPIC", "DEMO_INFO_TYPE", "DEMO_KINDS",
    "DemoInfoData", "DemoBag", "FLOAT64_MULTI_ARRAY_TYPE", "JOINT_STATES_TOPIC",
    "JOINT_STATE_TYPE", "JointStates", "PARTIAL_SUFFIX", "POSE_STAMPED_TYPE", "PoseBag",
    "TRACKED_POSE_TOPIC", "pose_arrays", "pose_stamped_message", "read_pose_bag", "QOS_LATCHED", "QOS_RELIABLE",
    "QOS_SENSOR_DATA", "SKELETON_TOPIC", "SKELETON_TYPE", "SkeletonFrame", "StampWindow",
    "TOPIC_TYPES", "TRIAL_OUTCOME_TOPIC",
    "TRIAL_OUTCOME_TYPE", "TrialOutcomeData", "demo_info_data", "demo_info_message",
    "float64_multi_array_message", "header_message", "header_stamp_ns", "joint_state_message",
    "offered_qos",
    "label_bag", "read_bag", "read_demo_bag", "rewrite_demo_info", "seconds_to_ns", "skeleton_frame",
    "skeleton_message", "time_message", "time_seconds", "trial_outcome_data",
    "trial_outcome_message", "write_demo_bag",
]
