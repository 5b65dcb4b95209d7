"""The sim bridge node's parameters: names, defaults, descriptions and their validation.

ROS-free, so the table is the one source the node declares its parameters from, and
``config/sim.yaml`` (the installed defaults file) is checked against it by the tests. Values
arrive as rclpy gives them: numbers may be ints where floats are meant (``-p rate:=500``), and
an empty list is ``None`` or ``[]`` depending on where it came from.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Mapping

from lff_sim_bridge.robot import ROBOT_NAMES

MODES = ("lockstep", "realtime")
"""``lockstep``: one control period per command received; ``realtime``: wall-clock stepping."""


@dataclass(frozen=True)
class ParameterSpec:
    """One declared parameter: its default value and its description (units included)."""

    default: Any
    description: str


PARAMETERS: dict[str, ParameterSpec] = {
    "robot": ParameterSpec("wam", f"robot model: {' | '.join(ROBOT_NAMES)}"),
    "task": ParameterSpec("flipup", "task scene (a registered task name); empty: the robot alone"),
    "mode": ParameterSpec("lockstep", "lockstep (one control period per command) | realtime "
                                      "(steps at wall-clock rate with the latest command)"),
    "rate": ParameterSpec(500.0, "control rate [Hz]: one command / one /joint_states per period"),
    "timestep": ParameterSpec(0.002, "MuJoCo timestep [s]; 1/rate must be a whole multiple"),
    "controlled_joints": ParameterSpec([], "joints commanded by command_topic, in command order; "
                                           "empty: the task's but its teach joints (no task: "
                                           "every servoed joint that is not a teach joint)"),
    "command_topic": ParameterSpec("/velocity_controller/commands",
                                   "std_msgs/Float64MultiArray velocity commands [rad/s] in "
                                   "controlled_joints order"),
    "seed": ParameterSpec(0, "seed of the trials' randomness (an int >= 0)"),
    "initial_position": ParameterSpec([], "controlled joints' start positions [rad]; empty: the "
                                          "task's (else the robot's home pose)"),
    "teach_joints": ParameterSpec([], "passive, gravity-compensated joints moved by ~/guide "
                                      "torques (teach mode; in lockstep each guide message "
                                      "steps one period)"),
    "publish_clock": ParameterSpec(True, "publish /clock (sim time) at every control period"),
    "lockstep_timeout": ParameterSpec(0.2, "lockstep: wall time [s] without a command after "
                                           "which the sim re-publishes its waiting state, or "
                                           "steps in real time with the last command"),
    "gravity_compensation": ParameterSpec(True, "compensate the robot's weight in its motors"),
    "viewer": ParameterSpec(False, "open MuJoCo's viewer (needs a display)"),
}


@dataclass(frozen=True)
class SimConfig:
    """Validated parameter values of the sim bridge node (see :data:`PARAMETERS`).

    Attributes
    ----------
    robot, task, mode, command_topic : as declared; ``task`` empty for none
    rate : control rate [Hz]
    timestep : MuJoCo timestep [s]
    controlled_joints, teach_joints : joint names, empty for the default
    seed : seed of the node's random stream, >= 0
    initial_position : [rad], empty for the task's start pose
    publish_clock, gravity_compensation, viewer : switches
    lockstep_timeout : [s], > 0
    """

    robot: str
    task: str
    mode: str
    rate: float
    timestep: float
    controlled_joints: tuple[str, ...]
    command_topic: str
    seed: int
    initial_position: tuple[float, ...]
    teach_joints: tuple[str, ...]
    publish_clock: bool
    lockstep_timeout: float
    gravity_compensation: bool
    viewer: bool

    @classmethod
    def from_parameters(cls, values: Mapping[str, Any]) -> "SimConfig":
        """Check parameter values (missing ones take their default).

        Raises
        ------
        ValueError
            Naming the first parameter that is unknown or out of its domain, with the
            expected values.
        """
        unknown = sorted(set(values) - set(PARAMETERS))
        if unknown:
            raise ValueError(f"{unknown[0]}: not a parameter of the sim bridge; expected one of "
                             f"{', '.join(PARAMETERS)}")
        value = {name: values.get(name, spec.default) for name, spec in PARAMETERS.items()}
        return cls(
            robot=_choice("robot", value["robot"], ROBOT_NAMES),
            task=_text("task", value["task"], allow_empty=True),
            mode=_choice("mode", value["mode"], MODES),
            rate=_positive("rate", value["rate"], "Hz"),
            timestep=_positive("timestep", value["timestep"], "s"),
            controlled_joints=_names("controlled_joints", value["controlled_joints"]),
            command_topic=_text("command_topic", value["command_topic"], allow_empty=False),
            seed=_seed("seed", value["seed"]),
            initial_position=_numbers("initial_position", value["initial_position"]),
            teach_joints=_names("teach_joints", value["teach_joints"]),
            publish_clock=_flag("publish_clock", value["publish_clock"]),
            lockstep_timeout=_positive("lockstep_timeout", value["lockstep_timeout"], "s"),
            gravity_compensation=_flag("gravity_compensation", value["gravity_compensation"]),
            viewer=_flag("viewer", value["viewer"]),
        )


def _text(name: str, value: Any, allow_empty: bool) -> str:
    if not isinstance(value, str) or not (value or allow_empty):
        expected = "a string" if allow_empty else "a non-empty string"
        raise ValueError(f"{name}: expected {expected}, got {value!r}")
    return value


def _choice(name: str, value: Any, allowed: tuple[str, ...]) -> str:
    if value not in allowed:
        raise ValueError(f"{name}: expected one of {', '.join(allowed)}; got {value!r}")
    return value


def _is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _positive(name: str, value: Any, unit: str) -> float:
    if not (_is_number(value) and math.isfinite(value) and value > 0):
        raise ValueError(f"{name}: expected a positive number in {unit}, got {value!r}")
    return float(value)


def _seed(name: str, value: Any) -> int:
    if not (isinstance(value, int) and not isinstance(value, bool) and value >= 0):
        raise ValueError(f"{name}: expected an integer >= 0, got {value!r}")
    return value


def _flag(name: str, value: Any) -> bool:
    if not isinstance(value, bool):
        raise ValueError(f"{name}: expected true or false, got {value!r}")
    return value


def _sequence(name: str, value: Any, kind: str) -> tuple:
    # rcl hands an empty list over as None (command line, YAML) or as an empty byte array.
    if value is None:
        return ()
    if isinstance(value, (str, bytes)) or not hasattr(value, "__iter__"):
        raise ValueError(f"{name}: expected a list of {kind}, got {value!r}")
    return tuple(value)


def _names(name: str, value: Any) -> tuple[str, ...]:
    names = _sequence(name, value, "joint names")
    if not all(isinstance(n, str) and n for n in names):
        raise ValueError(f"{name}: expected a list of joint names, got {list(names)!r}")
    return names


def _numbers(name: str, value: Any) -> tuple[float, ...]:
    numbers = _sequence(name, value, "numbers")
    if not all(_is_number(x) for x in numbers):
        raise ValueError(f"{name}: expected a list of numbers in rad, got {list(numbers)!r}")
    return tuple(float(x) for x in numbers)
