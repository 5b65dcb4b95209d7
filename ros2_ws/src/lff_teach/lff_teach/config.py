"""The declared parameters of lff_teach's nodes (ROS-free): one table per node.

Each package config file (``config/<node>.yaml``) is generated from these tables and a test
keeps the two equal; ``TABLE.config({...})`` gives the frozen config a node runs with.
"""
from __future__ import annotations

from lff_common import interfaces, params
from lff_teach.device_person import DEVICE_KINDS
from lff_teach.hand import Variability
from lff_teach.refinement import NAO_RIGHT_ARM_LIMITS, THROW_JOINT, ThrowRefinement
from lff_teach.synthetic_skeleton import N_ACTORS, N_REPETITIONS

TEACH_MODES = ("kinesthetic", "skeleton", "device")

_REFINEMENT = ThrowRefinement()
_THROW_LIMITS = NAO_RIGHT_ARM_LIMITS[THROW_JOINT]

TEACH = params.ParameterTable(interfaces.TEACH_NODE, [
    params.string("mode", "kinesthetic", "what is recorded", choices=TEACH_MODES),
    params.strings("joints", "kinesthetic: the joints demonstrated, in the learner's order "
                   "(DemoInfo.joints); empty: every joint of the first /joint_states message. "
                   "Skeleton mode records RShoulderPitch"),
    params.string("output_dir", "demos", "bags go to <output_dir>/<task>_<YYYYmmdd-HHMMSS>_<n>; "
                  "~/label relabels only bags under it", allow_empty=False),
    params.string("task", "", "DemoInfo.task when StartDemo.task is empty (then one of the two "
                  "is needed)"),
    params.string("robot", "", "DemoInfo.robot; empty: wam (kinesthetic), nao (skeleton), ur5 "
                  "(device)"),
    params.string("demonstrator", "", "DemoInfo.demonstrator when StartDemo gives none"),
    params.string("state_topic", interfaces.JOINT_STATES,
                  "kinesthetic input (sensor_msgs/JointState)", allow_empty=False),
    params.string("action_topic", "", "kinesthetic: a teleoperator's actions "
                  "(sensor_msgs/JointState, e.g. /lff/grasp_action) recorded beside the states "
                  "under the same name; empty: none"),
    params.string("skeleton_topic", interfaces.SKELETON, "skeleton input (lff_msgs/Skeleton)",
                  allow_empty=False),
    params.string("pose_topic", interfaces.TRACKED_POSE, "device input: the teaching device "
                  "tip's tracked pose (geometry_msgs/PoseStamped)", allow_empty=False),
    params.double("sample_rate", 5.0, "device mode: the rate poses are recorded at ([HDM20]: "
                  "5 Hz); a pose is kept when its stamp is at least 1/sample_rate after the "
                  "last kept one", unit="Hz", above=0.0),
    params.double("stop_timeout", 10.0, "kinesthetic and device: longest wait of a ~/stop "
                  "with until_stamp_ns for the state (pose) at that stamp (wall time); then the "
                  "take is kept as incomplete", unit="s", above=0.0),
    params.string("view_topic", "~/nao_joint_states",
                  "skeleton mode: each usable frame mapped to NAO joints", allow_empty=False),
    params.double("start_angle", _REFINEMENT.start_angle,
                  "throw refinement: elbow roll where the kept extension starts", unit="rad"),
    params.double("end_angle", _REFINEMENT.end_angle, "throw refinement: elbow roll where it "
                  "ends", unit="rad"),
    params.double("target_min", _THROW_LIMITS[0], f"{THROW_JOINT} of the most bent elbow",
                  unit="rad"),
    params.double("target_max", _THROW_LIMITS[1], f"{THROW_JOINT} of the most extended elbow",
                  unit="rad"),
    params.double("resample_rate", _REFINEMENT.rate, "rate of the refined throw", unit="Hz",
                  above=0.0),
    params.double("max_gap", _REFINEMENT.max_gap, "longest gap between valid frames in the "
                  "extension", unit="s", above=0.0),
    params.integer("min_samples", _REFINEMENT.min_samples, "fewest valid frames in the "
                   "extension", minimum=2),
    params.double("min_confidence", _REFINEMENT.min_confidence, "lowest tracking confidence "
                  "of an arm joint used", minimum=0.0, maximum=1.0),
    params.flag("interactive", False, "read commands from stdin (s, x, l success|failure "
                "[mode], q)"),
])
"""The teach node (``ros2 run lff_teach teach``)."""

_VARIABILITY = Variability()

DEMONSTRATOR = params.ParameterTable("demonstrator", [
    params.string("task", "flipup", "task to demonstrate (a scripted 1-D task)"),
    params.string("kind", "too_little", "the attempt aimed at: one of the task's failure modes, "
                  "or success"),
    params.integer("seed", 0, "seed of this demonstration's variability", minimum=0),
    params.double("peak_spread", _VARIABILITY.peak_spread,
                  "relative half-width of the peak-velocity scale", minimum=0.0),
    params.double("amplitude_spread", _VARIABILITY.amplitude_spread,
                  "relative half-width of the motion's extent", minimum=0.0),
    params.double("onset", _VARIABILITY.onset, "rest before the motion starts", unit="s",
                  minimum=0.0),
    params.double("timing_jitter", _VARIABILITY.timing_jitter, "up to this much more rest",
                  unit="s", minimum=0.0),
    params.double("tremor_amplitude", _VARIABILITY.tremor_amplitude, "RMS tremor of the free "
                  "joint", unit="rad", minimum=0.0),
    params.double("tremor_low", _VARIABILITY.tremor_band[0], "lowest tremor frequency",
                  unit="Hz", above=0.0),
    params.double("tremor_high", _VARIABILITY.tremor_band[1], "highest tremor frequency",
                  unit="Hz", above=0.0),
    params.double("aim_scale", _VARIABILITY.aim_scale, "peak velocity aimed at, as a multiple "
                  "of the task's reference attempt of kind", above=0.0),
    params.double("hesitation", _VARIABILITY.hesitation, "depth of a slowdown on the way (0: "
                  "none)", minimum=0.0, maximum=0.9),
    params.double("hesitation_time", _VARIABILITY.hesitation_time, "length of the slowdown",
                  unit="s", above=0.0),
    params.double("hand_frequency", 4.0, "natural frequency of the hand's position loop",
                  unit="Hz", above=0.0),
    params.double("hand_damping_ratio", 0.9, "damping ratio of the hand's position loop",
                  above=0.0),
    params.string("sim_node", interfaces.SIM_NODE, "the sim bridge node's name",
                  allow_empty=False),
    params.string("state_topic", interfaces.JOINT_STATES, "the sim's sensor_msgs/JointState",
                  allow_empty=False),
    params.string("guide_topic", "", "guide torques (sensor_msgs/JointState); empty: "
                  "/<sim_node>/guide"),
    params.string("outcome_topic", interfaces.TRIAL_OUTCOME, "the sim's lff_msgs/TrialOutcome",
                  allow_empty=False),
    params.string("teach_node", interfaces.TEACH_NODE, "teach node to record with; empty: do "
                  "not record"),
    params.string("demonstrator", "", "DemoInfo.demonstrator; empty: scripted-hand-<seed>"),
    params.integer("trial_id", 1, "trial id the sim stamps on its verdict", minimum=0,
                   maximum=2 ** 32 - 1),
    params.double("tail", 0.2, "guiding after the verdict", unit="s", above=0.0),
    params.flag("lockstep", True, "the sim steps once per guide message (lockstep mode): "
                "anything else fails the demonstration"),
    params.double("max_rate", 1000.0, "most guides per second of wall time (lockstep: control "
                  "periods per second)", unit="1/s", above=0.0),
    params.double("timeout", 60.0, "wall time for each wait (services, the demonstration)",
                  unit="s", above=0.0),
])
"""The scripted kinesthetic demonstrator (``ros2 run lff_teach demonstrator``)."""

SKELETON_DEMONSTRATOR = params.ParameterTable("skeleton_demonstrator", [
    params.integer("seed", 0, "seed of the synthetic actors and throws", minimum=0),
    params.integer("actor", 0, f"actor 1-{N_ACTORS}; 0: every actor", minimum=0,
                   maximum=N_ACTORS),
    params.integer("repetition", 0, f"repetition 1-{N_REPETITIONS}; 0: every repetition",
                   minimum=0, maximum=N_REPETITIONS),
    params.string("topic", interfaces.SKELETON, "where the frames go", allow_empty=False),
    params.string("task", "nao_basket", "StartDemo.task"),
    params.string("teach_node", interfaces.TEACH_NODE, "teach node taking one take per throw; "
                  "empty: just stream"),
    params.string("view_topic", "", "the teach node's mapped frames; empty: "
                  "/<teach_node>/nao_joint_states"),
    params.double("stamp_origin", 0.0, "0: stamp frames with the clock; > 0: origin of the "
                  "throw's own time", unit="s", minimum=0.0),
    params.double("min_confidence", 0.5, "the teach node's: which frames it maps",
                  minimum=0.0, maximum=1.0),
    params.double("settle", 1.0, "longest wait for the teach node to map the last frame before "
                  "the stop", unit="s", above=0.0),
    params.double("timeout", 30.0, "wall time for each wait (subscribers, services)", unit="s",
                  above=0.0),
])
"""The synthetic skeleton stream (``ros2 run lff_teach skeleton_demonstrator``)."""

BAG_PLAYER = params.ParameterTable("bag_player", [
    params.string("bag", "", "the rosbag2 directory to play (required)"),
    params.double("rate", 1.0, "speed; 0: no timing, all at once", minimum=0.0),
    params.flag("loop", False, "play again until Ctrl-C"),
    params.strings("topics", "topics to play; empty: all"),
    params.flag("publish_clock", False, "publish /clock with each message's log time"),
    params.double("wait_for_subscribers", 2.0, "wait at most this long for every topic to have "
                  "a subscriber", unit="s", minimum=0.0),
    params.double("start_delay", 1.0, "then wait this long before the first message", unit="s",
                  minimum=0.0),
])
"""The bag player (``ros2 run lff_teach bag_player``, ``ros2 bag play``)."""

GRASP_TELEOP = params.ParameterTable("grasp_teleop", [
    params.string("object", "cuboid", "the grasp task's object", choices=("cuboid", "mug")),
    params.integer("seed", 0, "the first demonstration's operator seed", minimum=0),
    params.integer("count", 1, "demonstrations, one per seed from seed on", minimum=1,
                   maximum=10000),
    params.string("sim_node", interfaces.SIM_NODE, "the sim bridge node's name",
                  allow_empty=False),
    params.string("state_topic", interfaces.JOINT_STATES, "the sim's sensor_msgs/JointState",
                  allow_empty=False),
    params.string("command_topic", interfaces.VELOCITY_COMMANDS,
                  "std_msgs/Float64MultiArray joint velocities to the sim", allow_empty=False),
    params.string("outcome_topic", interfaces.TRIAL_OUTCOME, "the sim's lff_msgs/TrialOutcome",
                  allow_empty=False),
    params.string("teach_node", interfaces.TEACH_NODE, "teach node to record with (its "
                  "state_topic ~/joint_states of this node, its action_topic /lff/grasp_action)",
                  allow_empty=False),
    params.double("rate", 100.0, "the sim's control rate (its `rate` parameter)", unit="Hz",
                  above=0.0),
    params.double("timeout", 10.0, "wall time for each wait (a state, a service)", unit="s",
                  above=0.0),
])
"""The scripted grasp teleoperator (``ros2 run lff_teach grasp_teleop``)."""

DEVICE_TELEOP = params.ParameterTable("device_teleop", [
    params.string("kind", "success", "what the scripted person aims at", choices=DEVICE_KINDS),
    params.integer("seed", 0, "the first demonstration's person seed", minimum=0),
    params.integer("count", 1, "demonstrations, one per seed from seed on", minimum=1,
                   maximum=10000),
    params.string("sim_node", interfaces.SIM_NODE, "the sim bridge node's name (task "
                  "peg_in_hole_teach, lockstep)", allow_empty=False),
    params.string("pose_topic", interfaces.TRACKED_POSE, "the sim's tracked pose of the device "
                  "tip (geometry_msgs/PoseStamped): the person's eyes", allow_empty=False),
    params.string("mocap_topic", interfaces.MOCAP, "the sim's mocap_topic: the hand's pose "
                  "(geometry_msgs/PoseStamped, frame_id hand) once per state", allow_empty=False),
    params.string("outcome_topic", interfaces.TRIAL_OUTCOME, "the sim's lff_msgs/TrialOutcome",
                  allow_empty=False),
    params.string("teach_node", interfaces.TEACH_NODE, "teach node to record with (device mode, "
                  "its pose_topic the sim's tracked pose)", allow_empty=False),
    params.double("rate", 100.0, "the sim's control rate (its `rate` parameter)", unit="Hz",
                  above=0.0),
    params.double("sample_rate", 5.0, "the teach node's sample_rate: the poses each take must "
                  "hold", unit="Hz", above=0.0),
    params.double("timeout", 10.0, "wall time for each wait (a state, a service, the verdict)",
                  unit="s", above=0.0),
])
"""The scripted teaching-device person over DDS (``ros2 run lff_teach device_teleop``)."""
