"""The names the nodes talk by and the QoS each stream needs, in one place. ROS-free.

Topic, service and action names are the defaults every node's parameters start from; a QoS is
described as plain data (:class:`Qos`) so the bag store can record it and
:func:`lff_common.ros.qos.profile` can make the rclpy profile of it.

Who publishes what (the defaults)::

    sim_bridge     /joint_states, /clock, /lff/trial_outcome, /lff/tracked_pose;
                   ~/reset, ~/pause, ~/guide, /lff/mocap (subscribed)
    learner        /velocity_controller/commands, ~/status, ~/trial_summary;
                   ~/fit, ~/query_velocity, ~/start_trial, ~/stop_trial, ~/update
    trial_manager  ~/trial_outcome, ~/pending_label;  ~/run_session (action), ~/label_trial
    teach          ~/nao_joint_states (skeleton mode);  ~/start, ~/stop, ~/label
"""
from __future__ import annotations

from dataclasses import dataclass

# -- topics ---------------------------------------------------------------------------------
JOINT_STATES = "/joint_states"
"""sensor_msgs/JointState of every reported joint, stamped with sim (or robot) time."""
VELOCITY_COMMANDS = "/velocity_controller/commands"
"""std_msgs/Float64MultiArray velocity commands [rad/s], in the learner's ``joints`` order (the
ros2_control JointGroupVelocityController convention)."""
CLOCK = "/clock"
TRIAL_OUTCOME = "/lff/trial_outcome"
"""lff_msgs/TrialOutcome of the sim's task monitor (label_source "auto")."""
TRIAL_PARAMETERS = "/lff/trial_parameters"
"""lff_msgs/TrialParameters: the parameter vector of a parameter-space trial (in its bag)."""
DEMO_INFO = "/lff/demo_info"
"""lff_msgs/DemoInfo: the label inside every demonstration and trial bag."""
SKELETON = "/skeleton"
"""lff_msgs/Skeleton frames of a skeleton tracker."""
#: geometry_msgs/PoseStamped: the motion capture's pose of the task's tracked site (the sim
#: bridge's, once per control period) and, in a teaching-device bag, the device tip's.
TRACKED_POSE = "/lff/tracked_pose"
#: geometry_msgs/PoseStamped targets of the sim's mocap bodies (header.frame_id: the body), e.g.
#: the hand holding a teaching device; QoS :data:`MOCAP_QOS`.
MOCAP = "/lff/mocap"

# -- nodes (default names) ------------------------------------------------------------------
SIM_NODE = "sim_bridge"
LEARNER_NODE = "learner"
TRIAL_MANAGER_NODE = "trial_manager"
TEACH_NODE = "teach"


def endpoint(node: str, name: str) -> str:
    """The absolute name of a node's private topic or service: ``/learner`` + ``fit``."""
    return f"/{node.strip('/')}/{name}"


# -- QoS ------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Qos:
    """A keep-last QoS profile as plain data.

    Attributes
    ----------
    reliable : reliable (True) or best effort (False)
    depth : history depth
    latched : transient local (a late subscriber gets the last ``depth`` messages)
    """

    reliable: bool
    depth: int
    latched: bool = False


SENSOR_DATA = Qos(reliable=False, depth=5)
"""rclpy's sensor-data profile: the 500 Hz control loop's states and commands, where a late
sample is worth nothing."""
STREAM = Qos(reliable=True, depth=10)
"""What publishers of /clock offer (and the offered QoS a bag records by default): reliable, so
a reliable recorder hears them and sensor-data subscribers match as well."""
STATE_STREAM = Qos(reliable=True, depth=500)
"""What the sim offers on its per-period streams, /joint_states and /lff/tracked_pose: reliable,
with a history of 1 s at the 500 Hz control rate (0.17 s at ~3000 lockstep states/s). A
reliable keep-last writer resends a sample a reader missed only while the sample is still in
its history, and depth 10 is 20 ms: less than a recorder's Python thread can stall on a loaded
machine. Keep-last never makes the writer wait for a slow reader, so the deeper history does
not slow the sim's loop."""
LATCHED = Qos(reliable=True, depth=1, latched=True)
"""The last value for late subscribers: model status, trial summaries, outcomes, labels."""
RECORD = Qos(reliable=False, depth=2000)
"""A recorder that must not lose a state while its Python thread is busy (a bag chunk being
compressed takes milliseconds against ~3000 lockstep states/s); best effort, so every
publisher matches."""
TEACH_STREAM = Qos(reliable=False, depth=1000)
"""The teach node's recording subscriptions: 2 s at 500 Hz, for a stalled executor (a bag being
closed or relabelled); best effort until the publishers are known, reliable when they all
offer it (:func:`lff_common.ros.qos.recording_qos`)."""
EVENTS = Qos(reliable=True, depth=10)
"""Ordinary reliable events (labelled trial outcomes, views)."""

MOCAP_QOS = SENSOR_DATA
"""The sim's mocap subscription: best effort, so that every publisher matches (a motion
capture streams sensor data; a person clocking the lockstep sim publishes reliable), like the
sim's command subscription."""

STATUS_QOS = LATCHED
OUTCOME_QOS = LATCHED
