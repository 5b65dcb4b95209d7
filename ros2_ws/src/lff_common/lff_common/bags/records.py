"""Plain-data views of what a bag holds: a demonstration's label, a trial's outcome and
parameters, the joint-state stream as arrays and tracked skeleton frames. No ROS types here;
:mod:`lff_common.bags.messages` converts."""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from lff_common import validation
from lff_common.bags.layout import DEMO_KINDS

LABEL_SOURCES = ("auto", "human")
GRADES = (-1, 0, 1)


@dataclass(frozen=True)
class DemoInfoData:
    """The fields of lff_msgs/DemoInfo: what was demonstrated and how it was labelled.

    Parameters
    ----------
    task : task name, e.g. ``"flipup"``, ``"basket"``, ``"nao_basket"``
    robot : robot model the joints belong to, e.g. ``"wam"``, ``"nao"``
    joints : joints demonstrated, in the order the learner should use
    labelled : False while nobody has labelled the demonstration
    success : the label; must be False while not labelled
    failure_mode : failure kind (the class label of Balanced Mean); "" on success or unknown
    reward : task reward in [0, 1]; NaN when unknown
    demonstrator : a person's name or a scripted demonstrator's id
    kind : ``"kinesthetic"``, ``"skeleton"`` or ``"trial"``
    note : free-form text
    stamp : when the label was written [s] (the message's header stamp)
    """

    task: str
    robot: str
    joints: tuple[str, ...]
    labelled: bool = False
    success: bool = False
    failure_mode: str = ""
    reward: float = math.nan
    demonstrator: str = ""
    kind: str = "kinesthetic"
    note: str = ""
    stamp: float = 0.0

    def __post_init__(self) -> None:
        validation.text(self.task, "task", allow_empty=False)
        validation.text(self.robot, "robot", allow_empty=False)
        object.__setattr__(self, "joints", validation.names(self.joints, "joints"))
        object.__setattr__(self, "labelled", validation.flag(self.labelled, "labelled"))
        object.__setattr__(self, "success", validation.flag(self.success, "success"))
        if self.success and not self.labelled:
            raise ValueError("success must be False while labelled is False (no label yet)")
        validation.text(self.failure_mode, "failure_mode")
        if self.success and self.failure_mode:
            raise ValueError(f"failure_mode must be empty on success, got {self.failure_mode!r}")
        object.__setattr__(self, "reward", validation.unit_interval_or_nan(self.reward, "reward"))
        validation.text(self.demonstrator, "demonstrator")
        validation.choice(self.kind, "kind", DEMO_KINDS)
        validation.text(self.note, "note")
        object.__setattr__(self, "stamp", _stamp(self.stamp))


@dataclass(frozen=True)
class TrialOutcomeData:
    """The fields of lff_msgs/TrialOutcome: how one robot trial ended.

    Parameters
    ----------
    trial_id : 1-based trial number within a session; 0 outside a session
    task, robot : as in :class:`DemoInfoData`
    success : True when the task was accomplished
    label_source : ``"auto"`` (the sim's task monitor) or ``"human"``
    reward : task reward in [0, 1]; NaN when none
    grade : tutelage grade against the previous trial: -1 worse, 0 no change, +1 better
    duration : trial length from reset to outcome [s]
    bag_path : rosbag2 directory holding the trial; "" when not recorded
    note : free-form text
    failure_mode : task-specific failure kind; "" on success or unknown
    stamp : when the trial ended [s]
    """

    trial_id: int
    task: str
    robot: str
    success: bool
    label_source: str = "auto"
    reward: float = math.nan
    grade: int = 0
    duration: float = 0.0
    bag_path: str = ""
    note: str = ""
    failure_mode: str = ""
    stamp: float = 0.0

    def __post_init__(self) -> None:
        validation.count(self.trial_id, "trial_id")
        validation.text(self.task, "task", allow_empty=False)
        validation.text(self.robot, "robot", allow_empty=False)
        object.__setattr__(self, "success", validation.flag(self.success, "success"))
        validation.choice(self.label_source, "label_source", LABEL_SOURCES)
        object.__setattr__(self, "reward", validation.unit_interval_or_nan(self.reward, "reward"))
        validation.choice(self.grade, "grade", GRADES)
        duration = validation.real(self.duration, "duration")
        if duration < 0.0:
            raise ValueError(f"duration must be >= 0 s, got {duration}")
        object.__setattr__(self, "duration", duration)
        validation.text(self.bag_path, "bag_path")
        validation.text(self.note, "note")
        validation.text(self.failure_mode, "failure_mode")
        if self.success and self.failure_mode:
            raise ValueError(f"failure_mode must be empty on success, got {self.failure_mode!r}")
        object.__setattr__(self, "stamp", _stamp(self.stamp))


@dataclass(frozen=True, eq=False)
class TrialParametersData:
    """The fields of lff_msgs/TrialParameters: the parameter vector of one parameter-space
    trial or a player's attempt.

    Parameters
    ----------
    trial_id : the 1-based trial (or attempt) it belongs to
    task : the parameterised task, e.g. ``"golf_wavy"``
    names : parameter names, distinct
    values : theta, shape (P,), finite, in ``names`` order
    source : who chose it (a player's id, or the learner's model)
    proposals : rejection-sampling proposals drawn for it (0: not sampled)
    stamp : when the trial started [s]
    """

    trial_id: int
    task: str
    names: tuple[str, ...]
    values: np.ndarray
    source: str = ""
    proposals: int = 0
    stamp: float = 0.0

    def __post_init__(self) -> None:
        validation.count(self.trial_id, "trial_id", minimum=1)
        validation.text(self.task, "task", allow_empty=False)
        object.__setattr__(self, "names", validation.names(self.names, "names"))
        values = validation.float_array(self.values, "values", shape=(len(self.names),))
        values.setflags(write=False)
        object.__setattr__(self, "values", values)
        validation.text(self.source, "source")
        validation.count(self.proposals, "proposals")
        object.__setattr__(self, "stamp", _stamp(self.stamp))


@dataclass(frozen=True, eq=False)
class JointStates:
    """A sensor_msgs/JointState stream as arrays, one row per message, sorted by stamp.

    Parameters
    ----------
    names : joint names, the column order of the arrays
    stamps : (T,) [s] message stamps, non-decreasing, T >= 1
    positions : (T, J) [rad or m], finite
    velocities : (T, J) [rad/s or m/s], finite; None when the stream carries no velocities
        (JointState allows empty velocity arrays; a bag counts as having velocities only when
        every message has a finite value for every joint)
    efforts : (T, J) [N m or N], finite; None when not recorded, as for ``velocities``
    """

    names: list[str]
    stamps: np.ndarray
    positions: np.ndarray
    velocities: np.ndarray | None = None
    efforts: np.ndarray | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "names", list(validation.names(self.names, "names")))
        stamps = validation.float_array(self.stamps, "stamps", ndim=1)
        if stamps.size == 0:
            raise ValueError("stamps must hold at least one sample")
        if np.any(np.diff(stamps) < 0.0):
            at = int(np.argmax(np.diff(stamps) < 0.0)) + 1
            raise ValueError(f"stamps must not decrease, got {stamps[at]} s after "
                             f"{stamps[at - 1]} s at sample {at}")
        object.__setattr__(self, "stamps", stamps)
        shape = (stamps.size, len(self.names))
        for name in ("positions", "velocities", "efforts"):
            value = getattr(self, name)
            if value is None and name != "positions":
                continue
            array = validation.float_array(value, name, ndim=2)
            if array.shape != shape:
                raise ValueError(f"{name} must have shape {shape} (samples, joints), "
                                 f"got {array.shape}")
            object.__setattr__(self, name, array)

    def __len__(self) -> int:
        return self.stamps.size


DEFAULT_FRAME_ID = "skeleton_sensor"


@dataclass(frozen=True, eq=False)
class SkeletonFrame:
    """One frame of a tracked skeleton, as lff_msgs/Skeleton carries it.

    Values are kept raw (a lost joint may hold NaN or zeros with confidence 0): judging them is
    :func:`track_right_arm`'s job.

    Parameters
    ----------
    stamp : capture time [s], >= 0
    joint_names : tracker joint names, distinct (may be empty when nobody is tracked)
    positions : (N, 3) joint positions [m] in the sensor frame, same order as ``joint_names``
    confidence : (N,) tracking confidence per joint, 0 (lost) .. 1 (certain)
    frame_id : the sensor frame's name
    """

    stamp: float
    joint_names: tuple[str, ...]
    positions: np.ndarray
    confidence: np.ndarray
    frame_id: str = DEFAULT_FRAME_ID

    def __post_init__(self) -> None:
        stamp = validation.real(self.stamp, "stamp")
        if stamp < 0.0:
            raise ValueError(f"stamp must be >= 0 s, got {stamp}")
        object.__setattr__(self, "stamp", stamp)
        names = tuple(self.joint_names)
        if names:
            validation.names(names, "joint_names")
        object.__setattr__(self, "joint_names", names)
        # A frame with nobody tracked may come with positions of shape (0,) rather than (0, 3).
        positions = (np.zeros((0, 3)) if len(self.positions) == 0 else
                     validation.float_array(self.positions, "positions", ndim=2, columns=3,
                                            finite=False))
        confidence = validation.float_array(self.confidence, "confidence", ndim=1, finite=False)
        if positions.shape[0] != len(names) or confidence.shape[0] != len(names):
            raise ValueError(f"positions {positions.shape} and confidence {confidence.shape} "
                             f"must have one row per joint name ({len(names)})")
        object.__setattr__(self, "positions", positions)
        object.__setattr__(self, "confidence", confidence)
        validation.text(self.frame_id, "frame_id")


def _stamp(value: float) -> float:
    stamp = validation.real(value, "stamp")
    if stamp < 0.0:
        raise ValueError(f"stamp must be >= 0 s, got {stamp}")
    return stamp
