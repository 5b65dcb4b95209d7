"""A PETS learning session on the UR5 peg-in-hole ([HDM20] Sect. IV): the agent (reference,
reward, dynamics ensemble, CEM planner, episodes of model-based RL) and the in-process world
(a :class:`~lff_sim_bridge.sim.Simulation` stepped in lockstep by a Cartesian servo).

ROS-free. The same :class:`PetsAgent` runs inside the ``pets`` node over DDS
(``lff_learner/nodes/pets.py``), so a session in process and one over DDS plan alike.

An episode: the robot starts at the task's start; every control period (``control_rate``,
[HDM20]: 5 Hz) the agent reads the state and plans a flange velocity ``u`` [mm/s] (|u_i| <=
``action_bound``); the servo maps it onto the UR5's joints every servo period
(``servo_rate``, 100 Hz, :meth:`~lff_sim_bridge.kinematics.ResolvedRate.for_arm`, the
flange's orientation held) until the next plan. It ends at the task monitor's verdict, after ``steps``
plans (10 s), or at the controller's own protective stop: the tool force, estimated from the
joints' efforts as a UR controller does (:class:`ToolForceLimit`), above ``force_limit``. Before the learning episodes, ``random_episodes`` (1) explore with
uniformly random actions, as PETS starts: a model needs data before it can plan.

State ``s`` [mm], shape (6,): the peg tip's offset from the hole's bottom (the tracked pose,
what [HDM20]'s motion capture measured) and the flange's offset from where it is when the tip
is at the bottom with the wrist at rest (the robot's own forward kinematics); their difference
is the compliant wrist's deflection, without which the state would not be Markov. With
``reference="pose"`` (:data:`~lff_learner.reference.REFERENCES`) the state is (9,): the tip,
the peg's top (:func:`~lff_learner.reference.peg_top`, the tracked orientation as a point),
the flange; the reference and the reward then follow the device's pose, the tip and the top
([HDM20]'s state is "position and orientation"; this project's default follows the tip alone).
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any, Callable, Sequence

import numpy as np
import torch

from lff_common import validation
from lff_learner.pets import CEMPlanner, CEMSettings, Ensemble, Eq15Reward
from lff_learner.reference import (CONDITIONS, REFERENCES, Reference, fit_reference,
                                   load_device_demos, peg_top)
from lff_sim_bridge.kinematics import ArmKinematics, ResolvedRate
from lff_sim_bridge.sim import Simulation
from lff_sim_bridge.task import Outcome
from lff_sim_bridge.tasks.peg_in_hole import (FLANGE_TO_TIP, HOLE_BOTTOM, WRIST_PREFIX,
                                              PegInHole)

TASK = "peg_in_hole"
PROTECTIVE_STOP = "protective_stop"
"""The failure mode of an episode the controller's force limit ended."""
PEG_BODY = WRIST_PREFIX + "peg"
ROBOT = "ur5"
MM = 1000.0


@dataclass(frozen=True)
class PetsSettings:
    """A session's settings ([HDM20] Sect. IV-A where it gives them).

    Attributes
    ----------
    episodes : learning episodes (10)
    random_episodes : exploration episodes before them (1; not in [HDM20])
    control_rate : plans per second [Hz] (5)
    servo_rate : Cartesian servo rate [Hz]: the sim's control rate
    steps : plans per episode (50: 10 s)
    action_bound : |u_i| [mm/s]
    eps : the x-y distance [mm] beyond which Eq. 15 penalises u_z
    members, epochs : the ensemble's size (3) and training passes per episode
    cem : the planner's settings (300, 5, 100, H = 3, beta 0.9)
    pcgmm_sweeps : Gibbs sweeps of the PC-GMM fit
    force_limit : the protective stop's tool force [N] (150: a UR5's default safety limit)
    reference : what the reference and the reward follow, one of
        :data:`~lff_learner.reference.REFERENCES` (``"tip"``; ``"pose"`` adds the peg's top)
    """

    episodes: int = 10
    random_episodes: int = 1
    control_rate: float = 5.0
    servo_rate: float = 100.0
    steps: int = 50
    action_bound: float = 20.0
    eps: float = 2.0
    members: int = 3
    epochs: int = 50
    cem: CEMSettings = field(default_factory=CEMSettings)
    pcgmm_sweeps: int = 30
    force_limit: float = 150.0
    reference: str = "tip"

    def __post_init__(self) -> None:
        validation.choice(self.reference, "reference", REFERENCES)
        validation.count(self.episodes, "episodes", minimum=1)
        validation.count(self.random_episodes, "random_episodes")
        validation.count(self.steps, "steps", minimum=1)
        validation.positive(self.action_bound, "action_bound")
        validation.positive(self.eps, "eps")
        validation.positive(self.force_limit, "force_limit")
        ratio = self.servo_rate / validation.positive(self.control_rate, "control_rate")
        if abs(ratio - round(ratio)) > 1e-9 or ratio < 1:
            raise ValueError(f"servo_rate must be a whole multiple of control_rate, got "
                             f"{self.servo_rate} and {self.control_rate} Hz")

    @property
    def servo_steps(self) -> int:
        """Servo periods per plan."""
        return int(round(self.servo_rate / self.control_rate))

    @property
    def state_dim(self) -> int:
        """The state's size: 6 (tip, flange), 9 with the pose (tip, top, flange)."""
        return 6 if self.reference == "tip" else 9


class ToolForceLimit:
    """The protective stop on the force at the flange, from the robot's own measurements.

    The force is :meth:`~lff_sim_bridge.kinematics.ArmKinematics.external_wrench` less its
    value at the tare (the episode's start, out of contact: what the wrist, gripper and peg
    weigh), so the robot's model need not know its payload.

    Parameters
    ----------
    kinematics : the arm at its flange
    limit : the largest force magnitude [N]
    """

    def __init__(self, kinematics: ArmKinematics, limit: float) -> None:
        self.kinematics = kinematics
        self.limit = validation.positive(limit, "limit")
        self._tare = np.zeros(3)

    def tare(self, q: np.ndarray, effort: np.ndarray) -> None:
        """Zero the estimate at joint positions ``q`` [rad] and efforts [N m] out of contact."""
        self._tare = self.kinematics.external_wrench(q, effort)[:3]

    def force(self, q: np.ndarray, effort: np.ndarray) -> np.ndarray:
        """The force on the flange [N], shape (3,), world frame."""
        return self.kinematics.external_wrench(q, effort)[:3] - self._tare

    def check(self, q: np.ndarray, effort: np.ndarray) -> str:
        """Why the robot must stop ("" when it need not)."""
        magnitude = float(np.linalg.norm(self.force(q, effort)))
        if magnitude > self.limit:
            return f"protective stop: tool force {magnitude:.0f} N over the {self.limit:g} N limit"
        return ""


def peg_state(tip: np.ndarray, quaternion: np.ndarray, flange: np.ndarray,
              reference: str) -> np.ndarray:
    """The state [mm] (module docstring) from the tracked tip [m] (3,) and its orientation
    (w, x, y, z), and the flange's position [m] (3,) by forward kinematics."""
    goal = np.asarray(HOLE_BOTTOM)
    points = [tip - goal]
    if reference == "pose":
        points.append(peg_top(np.asarray(tip)[None], np.asarray(quaternion)[None])[0] - goal)
    points.append(flange - goal - (0.0, 0.0, FLANGE_TO_TIP))
    return np.concatenate(points) * MM


@dataclass(frozen=True)
class EpisodeResult:
    """One episode: ``index`` (0-based; the exploration episodes first), ``explore``,
    ``success``, ``failure_mode``, ``error`` [mm], shape (3,) (tip minus the hole's bottom at
    the end), ``steps`` taken, the ensemble's training error after it, its wall time [s];
    and what the peg ended like: the monitor's ``note``, the peg's ``tilt`` from vertical
    [deg], the wrist's ``deflection`` [mm], shape (3,) (tip minus flange, less their offset at
    rest), and ``push``, the mean commanded u_z over the episode's last second [mm/s]
    (negative: down)."""

    index: int
    explore: bool
    success: bool
    failure_mode: str
    error: tuple[float, float, float]
    steps: int
    train_mse: float
    wall: float
    note: str = ""
    tilt: float = math.nan
    deflection: tuple[float, float, float] = (math.nan, math.nan, math.nan)
    push: float = math.nan


def reference_for(condition: str, demo_bags: Sequence[str], settings: PetsSettings,
                  seed: int) -> Reference:
    """X_ref [m] of a condition: GMR of the PC-GMM on both kinds of demonstrations, on the
    successful ones only, or (no demonstrations) the hole's bottom throughout (the tip alone
    whatever ``settings.reference``: [HDM20]'s no-demo reward is the hole position's error)."""
    validation.choice(condition, "condition", CONDITIONS)
    times = np.arange(settings.steps + 1) / settings.control_rate
    if condition == "no_demo":
        return Reference(times, np.tile(HOLE_BOTTOM, (times.size, 1)), None)
    demos = load_device_demos(demo_bags, task=TASK, robot=ROBOT)
    if condition == "success_only":
        demos = [d for d in demos if d.success]
    return fit_reference(demos, times, seed=seed, n_sweeps=settings.pcgmm_sweeps,
                         reference=settings.reference)


class PetsAgent:
    """Plans flange velocities for episodes and learns the dynamics between them.

    Parameters
    ----------
    reference : X_ref [m] (world frame), one row per step
    settings : the session's
    seed : the ensemble's, the planner's and the exploration's seed
    offset : delta of [HDM20] Sect. IV-A [m], shape (3,): the device-to-robot offset added to
        every point of the reference (0: the device's tip is the peg's tip by construction)
    """

    def __init__(self, reference: Reference, settings: PetsSettings, seed: int,
                 offset: Sequence[float] = (0.0, 0.0, 0.0)) -> None:
        self.settings = settings
        self.rng = np.random.default_rng(seed)
        torch.manual_seed(seed)
        points = reference.positions.shape[1] // 3
        ref_mm = (reference.positions + np.tile(np.asarray(offset) - np.asarray(HOLE_BOTTOM),
                                                points)) * MM
        self.reward = Eq15Reward(ref_mm, np.zeros(2), eps=settings.eps)
        self.model = Ensemble(settings.state_dim, 3, members=settings.members, seed=seed)
        self.planner = CEMPlanner(self.model, self.reward, settings.action_bound,
                                  settings.cem, seed=seed)
        self.data: list[tuple[np.ndarray, np.ndarray, np.ndarray]] = []
        self.episode = 0
        self.train_mse = math.nan

    @property
    def exploring(self) -> bool:
        """Whether the current episode explores with random actions."""
        return self.episode < self.settings.random_episodes

    def begin_episode(self) -> None:
        self.planner.reset()

    def act(self, state: np.ndarray, step: int) -> np.ndarray:
        """The flange velocity [mm/s], shape (3,), for ``state`` [mm] at ``step``.

        Raises
        ------
        ValueError
            A state that is not ``settings.state_dim`` finite values.
        """
        state = validation.float_array(state, "state", shape=(self.settings.state_dim,))
        if self.exploring:
            return self.rng.uniform(-1.0, 1.0, 3) * self.settings.action_bound
        return self.planner.plan(state, step)

    def end_episode(self, states: np.ndarray, actions: np.ndarray) -> float:
        """Add an episode's transitions (states (T+1, 6), actions (T, 3)) and retrain; the
        ensemble's training error."""
        if len(actions):
            self.data.append((states[:-1], actions, states[1:]))
        self.episode += 1
        s, u, s1 = (np.concatenate(parts) for parts in zip(*self.data))
        self.train_mse = self.model.fit(s, u, s1, epochs=self.settings.epochs, rng=self.rng)
        return self.train_mse


class PegWorld:
    """The in-process robot: a Simulation of the peg-in-hole stepped by the Cartesian servo.

    Parameters
    ----------
    settings : the session's (rates)
    seed : the Simulation's seed
    """

    def __init__(self, settings: PetsSettings, seed: int = 0) -> None:
        self.settings = settings
        self.task = PegInHole()
        self.sim = Simulation(ROBOT, self.task, seed=seed, control_rate=settings.servo_rate)
        self.kinematics = ArmKinematics(ROBOT, "tool0")
        _, rotation = self.kinematics.pose(self.sim.joint_state().position)
        self.servo = ResolvedRate.for_arm(self.kinematics, rotation,
                                          period=1.0 / settings.servo_rate)
        self.force_limit = ToolForceLimit(self.kinematics, settings.force_limit)
        self.stop = ""
        """The protective stop's reason in the current episode ("" none)."""

    def state(self) -> np.ndarray:
        """The state [mm], shape (settings.state_dim,) (module docstring)."""
        tip, quaternion = self.sim.tracked_pose()
        flange, _ = self.kinematics.pose(self.sim.joint_state().position)
        return peg_state(tip, quaternion, flange, self.settings.reference)

    def error(self) -> np.ndarray:
        """The tip's x-y-z error from the hole's bottom [mm], shape (3,)."""
        return self.task.error(self.sim.model, self.sim.data) * MM

    def tilt(self) -> float:
        """The peg's axis from vertical [deg]."""
        axis_z = self.sim.data.xmat[self.sim.model.body(PEG_BODY).id][8]
        return math.degrees(math.acos(min(1.0, abs(float(axis_z)))))

    def reset(self) -> np.ndarray:
        self.sim.reset()
        joints = self.sim.joint_state()
        self.force_limit.tare(joints.position, joints.effort)
        self.stop = ""
        return self.state()

    @property
    def ended(self) -> bool:
        """The episode is over: the monitor's verdict or the protective stop."""
        return bool(self.stop) or self.sim.outcome() is not None

    def step(self, action: np.ndarray) -> np.ndarray:
        """Hold the flange velocity ``action`` [mm/s] for one control period."""
        velocity = np.asarray(action, dtype=float) / MM
        for _ in range(self.settings.servo_steps):
            q = self.sim.joint_state().position
            joints = self.sim.step(self.servo.joint_velocity(q, velocity))
            self.stop = self.force_limit.check(joints.position, joints.effort)
            if self.ended:
                break
        return self.state()


def episode_verdict(outcome: Outcome | Any | None, stop: str) -> tuple[bool, str, str]:
    """(success, failure mode, note) of an episode from the task monitor's verdict (a sim
    :class:`~lff_sim_bridge.task.Outcome` or an lff_msgs/TrialOutcome: its ``success``,
    ``failure_mode`` and ``note``) and the protective stop's reason: the monitor's when it
    judged (an inserted peg is inserted), else ``protective_stop`` when the robot stopped, else
    not judged ("")."""
    if outcome is not None:
        return outcome.success, outcome.failure_mode, outcome.note
    return False, PROTECTIVE_STOP if stop else "", stop


def run_episode(agent: PetsAgent, world: PegWorld) -> tuple[np.ndarray, np.ndarray]:
    """One episode in process: (states (T+1, 6), actions (T, 3))."""
    agent.begin_episode()
    states = [world.reset()]
    actions = []
    for step in range(agent.settings.steps):
        action = agent.act(states[-1], step)
        actions.append(action)
        states.append(world.step(action))
        if world.ended:
            break
    return np.array(states), np.array(actions).reshape(-1, 3)


def run_session(condition: str, demo_bags: Sequence[str], *, seed: int,
                settings: PetsSettings = PetsSettings(),
                on_episode: Callable[[EpisodeResult], None] | None = None
                ) -> list[EpisodeResult]:
    """One learning session in process: the exploration episodes, then ``settings.episodes``.

    Parameters
    ----------
    condition : one of :data:`~lff_learner.reference.CONDITIONS`
    demo_bags : the device demonstration bags (ignored for ``no_demo``)
    seed : the session's seed (the PC-GMM, the ensemble, the planner, the exploration)
    on_episode : called with each episode's result as it ends
    """
    torch.set_num_threads(1)
    agent = PetsAgent(reference_for(condition, demo_bags, settings, seed), settings, seed)
    world = PegWorld(settings, seed)
    results = []
    for index in range(settings.random_episodes + settings.episodes):
        t0 = time.perf_counter()
        explore = agent.exploring
        states, actions = run_episode(agent, world)
        outcome = world.sim.outcome()
        success, failure_mode, note = episode_verdict(outcome, world.stop)
        error = world.error()
        mse = agent.end_episode(states, actions)
        last_second = actions[-int(settings.control_rate):, 2]
        result = EpisodeResult(index, explore, success, failure_mode,
                               tuple(float(v) for v in error), len(actions), mse,
                               time.perf_counter() - t0, note=note,
                               tilt=world.tilt(),
                               deflection=tuple(float(v)
                                                for v in states[-1, :3] - states[-1, -3:]),
                               push=float(last_second.mean()) if last_second.size else math.nan)
        results.append(result)
        if on_episode is not None:
            on_episode(result)
    return results
