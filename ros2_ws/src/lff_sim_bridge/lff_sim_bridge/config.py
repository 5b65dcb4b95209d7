"""The sim bridge node's declared parameters (ROS-free): :data:`PARAMETERS` and its config.

``config/sim.yaml``, the installed defaults file, is generated from this table and checked
against it by the tests. ``PARAMETERS.config({...})`` gives the frozen config
:class:`~lff_sim_bridge.bridge.SimBridge` runs with, in the node and in process alike.
"""
from __future__ import annotations

from lff_common import interfaces, params
from lff_sim_bridge.robot import ROBOT_NAMES

MODES = ("lockstep", "realtime")
"""``lockstep``: one control period per command received; ``realtime``: wall-clock stepping."""
DEFAULT_TASKS = {"wam": "flipup", "nao": "nao_basket", "putter": "golf_wavy"}
"""The task scene a robot starts in when the ``task`` parameter is empty (the others: none)."""
NO_TASK = "none"
"""The ``task`` value for the robot alone on a floor."""


def scene_task(config: object) -> str:
    """The task a sim config runs: its ``task``, the robot's default task when that is empty,
    "" for the robot alone (``task`` "none")."""
    if config.task == NO_TASK:
        return ""
    return config.task or DEFAULT_TASKS.get(config.robot, "")

PARAMETERS = params.ParameterTable(interfaces.SIM_NODE, [
    params.string("robot", "wam", "robot model", choices=ROBOT_NAMES),
    params.string("task", "", "task scene (a registered task name); empty: the robot's "
                  f"default ({', '.join(f'{r} {t}' for r, t in DEFAULT_TASKS.items())}, the "
                  f"others none); {NO_TASK}: the robot alone"),
    params.string("mode", "lockstep", "lockstep (one control period per command) | realtime "
                  "(steps at wall-clock rate with the latest command)", choices=MODES),
    params.double("rate", 500.0, "control rate: one command / one /joint_states per period",
                  unit="Hz", above=0.0),
    params.double("timestep", 0.0, "MuJoCo timestep; 1/rate must be a whole multiple; 0: the "
                  "task's (peg_in_hole 0.0005), else 0.002", unit="s", minimum=0.0),
    params.strings("controlled_joints", "joints commanded by command_topic, in command order; "
                   "empty: the task's but its teach joints (no task: every servoed joint that "
                   "is not a teach joint)"),
    params.string("command_topic", interfaces.VELOCITY_COMMANDS,
                  "std_msgs/Float64MultiArray velocity commands [rad/s] in controlled_joints "
                  "order", allow_empty=False),
    params.integer("seed", 0, "seed of the trials' randomness", minimum=0),
    params.doubles("initial_position", "controlled joints' start positions; empty: the "
                   "task's (else the robot's home pose)", unit="rad"),
    params.strings("teach_joints", "passive, gravity-compensated joints moved by ~/guide "
                   "torques (teach mode; in lockstep each guide message steps one period)"),
    params.flag("publish_clock", True, "publish /clock (sim time) at every control period"),
    params.double("lockstep_timeout", 0.2, "lockstep: wall time without a command after which "
                  "the sim re-publishes its waiting state, or steps in real time with the last "
                  "command", unit="s", above=0.0),
    params.string("mocap_topic", interfaces.MOCAP, "geometry_msgs/PoseStamped poses of the "
                  "scene's mocap bodies (header.frame_id: the body, e.g. the teaching device's "
                  "hand; quaternion w, x, y, z), each held from the next step on; empty: no "
                  "subscription"),
    params.flag("mocap_steps", True, "lockstep: an accepted mocap pose steps one period with "
                "the controlled joints' last command, as a command does (a person clocks the "
                "sim); false: it only moves the body"),
    params.flag("gravity_compensation", True, "compensate the robot's weight in its motors"),
    params.flag("viewer", False, "open MuJoCo's viewer (needs a display)"),
])
"""Every parameter of the sim bridge node."""
