"""What a demonstration or trial bag holds: its topics and their message types.

One demonstration or trial is one rosbag2 directory (metadata.yaml version 9 and one MCAP file).
"""
from __future__ import annotations

from lff_common import interfaces

#: metadata.yaml version written (ROS 2 Jazzy's) and the newest one read.
ROSBAG2_VERSION = 9

JOINT_STATES_TOPIC = interfaces.JOINT_STATES
SKELETON_TOPIC = interfaces.SKELETON
DEMO_INFO_TOPIC = interfaces.DEMO_INFO
TRIAL_OUTCOME_TOPIC = interfaces.TRIAL_OUTCOME
TRACKED_POSE_TOPIC = interfaces.TRACKED_POSE
TRIAL_PARAMETERS_TOPIC = interfaces.TRIAL_PARAMETERS

JOINT_STATE_TYPE = "sensor_msgs/msg/JointState"
SKELETON_TYPE = "lff_msgs/msg/Skeleton"
DEMO_INFO_TYPE = "lff_msgs/msg/DemoInfo"
TRIAL_OUTCOME_TYPE = "lff_msgs/msg/TrialOutcome"
TRIAL_PARAMETERS_TYPE = "lff_msgs/msg/TrialParameters"
FLOAT64_MULTI_ARRAY_TYPE = "std_msgs/msg/Float64MultiArray"
POSE_STAMPED_TYPE = "geometry_msgs/msg/PoseStamped"

#: The type each well-known topic must have; a bag holding another type there is rejected.
TOPIC_TYPES = {
    JOINT_STATES_TOPIC: JOINT_STATE_TYPE,
    SKELETON_TOPIC: SKELETON_TYPE,
    DEMO_INFO_TOPIC: DEMO_INFO_TYPE,
    TRIAL_OUTCOME_TOPIC: TRIAL_OUTCOME_TYPE,
    TRACKED_POSE_TOPIC: POSE_STAMPED_TYPE,
    TRIAL_PARAMETERS_TOPIC: TRIAL_PARAMETERS_TYPE,
}

#: DemoInfo.kind values: a person's kinesthetic or skeleton demonstration, a teaching device's
#: tracked poses ("device", [HDM20]), a teleoperator's actions ("teleoperated"), a robot trial of
#: a learning session (trial bags carry a DemoInfo too, so a model can be rebuilt from bags
#: alone), or a player's parameter-space attempts (one /lff/trial_parameters and one
#: /lff/trial_outcome message per attempt, no joint states: :mod:`lff_common.bags.attempts`).
DEMO_KINDS = ("kinesthetic", "skeleton", "device", "trial", "teleoperated", "attempts")
