"""Tasks: a scene around a robot, how a trial starts and how its outcome is judged.

A task is a :class:`Task` subclass registered with :func:`register_task`. Its scene is an MJCF
file in ``models/`` that includes the robot's model file and adds the task's objects::

    <mujoco model="flipup">
      <include file="wam.xml"/>          <!-- the robot, its floor, light and options -->
      <worldbody>
        <body name="table" pos="0.7 0 0.3"> ... </body>
        <body name="block" pos="0.7 0 0.65"><freejoint/> ... </body>
      </worldbody>
    </mujoco>

MuJoCo's ``<include>`` pastes the robot file in place, so the scene may refer to the robot's
bodies, sites and geoms by name (contact pairs and excludes, equality welds, sensors) and the
robot's keyframe is padded with the objects' initial poses. The Simulation reads the robot's
facts (limits, home pose) from the robot file itself, never from the scene.

Task modules live in the subpackage ``lff_sim_bridge.tasks`` (one module per task); the registry
imports them the first time a task is looked up.
"""
from __future__ import annotations

import abc
import functools
import importlib
import math
import pkgutil
from dataclasses import dataclass
from types import MappingProxyType
from typing import Mapping

import mujoco
import numpy as np

from lff_common import validation

TASKS_PACKAGE = f"{__package__}.tasks"


@dataclass(frozen=True, kw_only=True)
class Outcome:
    """The verdict on one trial.

    Attributes
    ----------
    success : whether the task was accomplished
    failure_mode : task-specific failure kind (e.g. ``"too_little"``, ``"timeout"``); empty on
        success
    reward : task reward in [0, 1]; NaN when the task defines none
    time : simulation time of the verdict since the reset [s]
    note : free-form details of the monitor
    """

    success: bool
    failure_mode: str = ""
    reward: float = math.nan
    time: float
    note: str = ""

    def __post_init__(self) -> None:
        validation.flag(self.success, "success")
        if validation.text(self.failure_mode, "failure_mode") and self.success:
            raise ValueError(f"failure_mode must be empty on success, got {self.failure_mode!r}")
        validation.unit_interval_or_nan(self.reward, "reward")
        validation.positive(self.time, "time", allow_zero=True)
        validation.text(self.note, "note")


class Task(abc.ABC):
    """A task the Simulation runs trials of (subclass it and register it).

    Class attributes (or instance attributes set in ``__init__``)
    ----------------------------------------------------------------
    name : registry name, e.g. ``"flipup"``
    robot : the robot's name, e.g. ``"wam"``
    scene : the scene's MJCF file name in ``models/`` (an absolute path also works)
    controlled_joints : the joints the learner commands, in command order
    initial_position : joint name -> start position [rad] for the joints that do not start at
        the robot's home pose (any of the robot's joints but mimic followers)
    timeout : a trial without a verdict after this long [s] ends with failure_mode "timeout"
    timestep : the MuJoCo timestep [s] the task's contacts need; None: the Simulation's default
    tracked_site : a site the motion capture measures (its pose is published with the joint
        states); ``""``: none

    The Simulation calls :meth:`edit_scene` once, before compiling the scene, :meth:`reset` at
    each reset, after the robot is placed in its start
    pose, and :meth:`update` once per control period until it returns an Outcome.
    """

    name: str
    robot: str
    scene: str
    controlled_joints: tuple[str, ...]
    initial_position: Mapping[str, float] = MappingProxyType({})
    timeout: float
    timestep: float | None = None
    tracked_site: str = ""

    def edit_scene(self, spec: mujoco.MjSpec) -> None:
        """Add to the scene what its MJCF file cannot say (an attachment to the robot's
        flange, generated geometry) before it is compiled; the default adds nothing.

        Parameters
        ----------
        spec : the scene as parsed from ``scene`` (robot included)
        """

    @abc.abstractmethod
    def reset(self, model: mujoco.MjModel, data: mujoco.MjData,
              rng: np.random.Generator) -> None:
        """Place the task's objects for a new trial and draw what the task randomises.

        Parameters
        ----------
        model, data : the scene (robot already in its start pose; ``mj_forward`` follows)
        rng : the Simulation's seeded generator: the only source of randomness allowed
        """

    @abc.abstractmethod
    def update(self, model: mujoco.MjModel, data: mujoco.MjData) -> Outcome | None:
        """The verdict once the trial is decided (``Outcome.time``: ``data.time``), else None."""


_REGISTRY: dict[str, type[Task]] = {}


def register_task(cls: type[Task]) -> type[Task]:
    """Add a Task subclass to the registry under ``cls.name`` (usable as a class decorator).

    The other attributes may be set per instance, so the Simulation checks them.

    Raises
    ------
    ValueError
        When ``cls`` is not a Task subclass, has no name, or its name is taken by another class.
    """
    if not (isinstance(cls, type) and issubclass(cls, Task)):
        raise ValueError(f"cls: expected a Task subclass, got {cls!r}")
    name = getattr(cls, "name", None)
    if not (isinstance(name, str) and name):
        raise ValueError(f"cls.name: {cls.__name__} needs a class attribute name (a non-empty "
                         f"str), got {name!r}")
    if _REGISTRY.get(cls.name, cls) is not cls:
        raise ValueError(f"cls.name: task {cls.name!r} is already registered by "
                         f"{_REGISTRY[cls.name].__qualname__}")
    _REGISTRY[cls.name] = cls
    return cls


def get_task(name: str) -> Task:
    """A new instance of the task registered as ``name``; ValueError for an unknown name."""
    _import_task_modules()
    try:
        return _REGISTRY[name]()
    except KeyError:
        raise ValueError(f"task: unknown task {name!r}; registered: "
                         f"{', '.join(task_names()) or 'none'}") from None


def task_names() -> tuple[str, ...]:
    """The registered task names, sorted."""
    _import_task_modules()
    return tuple(sorted(_REGISTRY))


@functools.cache
def _import_task_modules() -> None:
    try:
        package = importlib.import_module(TASKS_PACKAGE)
    except ModuleNotFoundError as err:
        if err.name != TASKS_PACKAGE:
            raise
        return
    for info in pkgutil.iter_modules(package.__path__):
        importlib.import_module(f"{TASKS_PACKAGE}.{info.name}")
