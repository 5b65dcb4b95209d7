"""The grasp episode of [XLZ19] Sect. V-D on the simulated Baxter: 9-D states, 4-D actions.

State (:func:`grasp_state`): ``(x_w, y_w, z_w, x_t1, y_t1, z_t1, x_t2, y_t2, z_t2)`` [m], the
gripper's wrist (site ``right_gripper``) and its two finger pads (``right_gripper_l_tip``,
``right_gripper_r_tip``) in the world frame, computed from the joint positions alone by forward
kinematics (:class:`~lff_sim_bridge.kinematics.Kinematics`), as a controller reading
/joint_states would.

Action ``(a_x, a_y, a_z, a_t)`` in [-1, 1]^4: the wrist's normalised motion along the world's
axes (``a * WRIST_SPEED``) and the fingers' (``a_t * FINGER_SPEED`` each, > 0 opens), held for
one decision step of :data:`DECISION_PERIOD`. :class:`GraspController` maps it onto joint
velocities of the right arm and the fingers (the *command mode* of this task, documented in the
lff_sim_bridge README): a resolved-rate law on the arm's Jacobian that keeps the gripper
pointing down (:class:`~lff_sim_bridge.kinematics.ResolvedRate`), recomputed at every decision
step from the measured joints and held for its control periods, never beyond a joint's
velocity or position limit.

An episode ([XLZ19] Sect. V-D) runs at most :data:`MAX_STEPS` decision steps and ends early when
the grasp has closed (the fingers were told to close and have stopped: on the object, or shut
on nothing), or when the sim's task monitor judged the trial (a collision, the object tipped).
Then the *grasp check* (:meth:`GraspEpisode.validate`): the wrist rises 0.10 m in 1 s with the
fingers squeezing, and holds until the monitor's verdict (success: the object held 0.05 m up
for 1 s; see :mod:`lff_sim_bridge.tasks.grasp`).

:class:`GraspEpisode` is the ROS-free loop over any stepping function, :class:`GraspEnv` the
same on an in-process :class:`~lff_sim_bridge.sim.Simulation` (what IRL training rolls out).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Sequence

import numpy as np

from lff_common import validation

from .kinematics import Kinematics, ResolvedRate
from .sim import JointStateSample, Simulation
from .task import Outcome
from .tasks.grasp import ARM, FINGERS, START_POSE, WRIST_SITE, GraspTask, grasp_task

STATE_DIM = 9
ACTION_DIM = 4
DECISION_PERIOD = 0.1
"""[s] one action is held this long ([XLZ19]'s "action message" rate: 10 Hz)."""
CONTROL_RATE = 100.0
"""[Hz] the grasp task's control rate (sim node ``rate:=100``): commands change only once per
decision step, so a faster rate would only cost time; the servos still integrate every 2 ms
(MuJoCo's timestep)."""
MAX_STEPS = 100
"""[XLZ19] Sect. V-D: an episode ends after at most 100 actions."""
WRIST_SPEED = 0.15
"""[m/s] the wrist's speed along an axis at |a| = 1."""
FINGER_SPEED = 0.1
"""[m/s] each finger's speed at |a_t| = 1 (the fingers' velocity limit)."""
TIP_SITES = ("right_gripper_l_tip", "right_gripper_r_tip")
STALL_FRACTION = 0.3
"""Fingers told to close (a_t < -:data:`CLOSING`) that move slower than this fraction of the
speed they were told have stopped closing: the grasp has closed."""
CLOSING = 0.05
CHECK_LIFT = 0.10
"""[m] how far the grasp check raises the wrist, in :data:`CHECK_TIME`."""
CHECK_TIME = 1.0
STATE_NAMES = ("x_w", "y_w", "z_w", "x_t1", "y_t1", "z_t1", "x_t2", "y_t2", "z_t2")
ACTION_NAMES = ("a_x", "a_y", "a_z", "a_t")


def grasp_state(kinematics: Kinematics, position: Sequence[float] | np.ndarray) -> np.ndarray:
    """The 9-D state [m] of the module docstring from every joint's position."""
    kinematics.set_position(position)
    return np.concatenate([kinematics.site_position(WRIST_SITE),
                           *(kinematics.site_position(s) for s in TIP_SITES)])


def check_action(action: Sequence[float] | np.ndarray, name: str = "action") -> np.ndarray:
    """``action`` as a (4,) float array in [-1, 1]; ValueError naming the bad field (NaN,
    infinite, out of range, wrong shape)."""
    a = np.asarray(action, dtype=float)
    if a.shape != (ACTION_DIM,):
        raise ValueError(f"{name}: expected {ACTION_DIM} values ({', '.join(ACTION_NAMES)}), "
                         f"got shape {a.shape}")
    for field_name, value in zip(ACTION_NAMES, a):
        if not np.isfinite(value):
            raise ValueError(f"{name}: {field_name} = {value} is not finite")
        if not -1.0 <= value <= 1.0:
            raise ValueError(f"{name}: {field_name} = {value} is outside [-1, 1]")
    return a


class GraspController:
    """Joint velocities of the task's controlled joints for a 4-D action.

    Parameters
    ----------
    task : the grasp task (its controlled joints give the command order)
    kinematics : the robot's kinematics (default: a new one)
    """

    def __init__(self, task: GraspTask, kinematics: Kinematics | None = None) -> None:
        self.kinematics = kinematics or Kinematics(task.robot)
        robot = self.kinematics.robot
        self.joints = tuple(task.controlled_joints)
        start = robot.home.copy()
        start[robot.indices(list(START_POSE))] = list(START_POSE.values())
        self.kinematics.set_position(start)
        self.rate = ResolvedRate(self.kinematics, WRIST_SITE, ARM,
                                 self.kinematics.site_rotation(WRIST_SITE),
                                 [START_POSE[j] for j in ARM])
        self._arm = np.array([self.joints.index(j) for j in ARM])
        self._fingers = np.array([self.joints.index(j) for j in FINGERS])
        self._finger_sign = np.array([1.0, -1.0])  # l opens towards +, r towards -
        self._finger_index = robot.indices(FINGERS)
        self._lower = robot.lower[self._finger_index]
        self._upper = robot.upper[self._finger_index]

    def command(self, position: np.ndarray, action: np.ndarray,
                wrist_velocity: np.ndarray | None = None) -> np.ndarray:
        """Velocities [rad/s, m/s] in ``joints`` order for a checked ``action`` (4,) at the
        joints' ``position`` (every reported joint); ``wrist_velocity`` [m/s] replaces the
        action's wrist part (the grasp check's lift)."""
        out = np.zeros(len(self.joints))
        v = action[:3] * WRIST_SPEED if wrist_velocity is None else wrist_velocity
        out[self._arm] = self.rate.joint_velocity(position, v)
        out[self._fingers] = self._finger_sign * action[3] * FINGER_SPEED
        return out

    def finger_gap(self, position: np.ndarray) -> float:
        """How far the finger joints are open together [m] (0 closed, 0.08 open)."""
        q = np.asarray(position)[self._finger_index]
        return float(q[0] - q[1])

    def closed_on_nothing(self, position: np.ndarray) -> bool:
        q = np.asarray(position)[self._finger_index]
        return bool(q[0] <= self._lower[0] + 1e-3 and q[1] >= self._upper[1] - 1e-3)


StepFunction = Callable[[np.ndarray], JointStateSample]
"""Applies one control period's joint velocities and returns the state after it."""


@dataclass
class EpisodeRecord:
    """What one grasp episode did.

    Attributes
    ----------
    states : (T + 1, 9) [m], the state before each action and the last one
    actions : (T, 4) the actions, in [-1, 1]
    stamps : (T + 1,) [s] sim time of each state
    positions : (T + 1, n) every reported joint's position at each state [rad, m]
    end : why the action phase ended: ``"closed"`` (the grasp closed), ``"steps"``
        (:data:`MAX_STEPS` actions), ``"judged"`` (the monitor's verdict came first)
    outcome : the task's verdict, None until judged (training rollouts skip the grasp check)
    """

    states: list = field(default_factory=list)
    actions: list = field(default_factory=list)
    stamps: list = field(default_factory=list)
    positions: list = field(default_factory=list)
    end: str = ""
    outcome: Outcome | None = None


class GraspEpisode:
    """The episode loop of the module docstring over any stepping function.

    Parameters
    ----------
    task : the grasp task
    control_period : [s] of one step; :data:`DECISION_PERIOD` must be a whole number of them
    step : applies a velocity command for one control period, returns the new state
    outcome : the monitor's verdict so far (None while the trial runs)
    controller : the joint-velocity mapping (default: a new one)
    """

    def __init__(self, task: GraspTask, control_period: float, step: StepFunction,
                 outcome: Callable[[], Outcome | None],
                 controller: GraspController | None = None) -> None:
        self.task = task
        self.controller = controller or GraspController(task)
        periods = DECISION_PERIOD / control_period
        if abs(periods - round(periods)) > 1e-9 or round(periods) < 1:
            raise ValueError(f"control_period: {DECISION_PERIOD} s must be a whole number of "
                             f"control periods, got {control_period} s")
        self.periods = round(periods)
        self.control_period = control_period
        self._step = step
        self._outcome = outcome

    def run(self, policy: Callable[[np.ndarray, int], np.ndarray], first: JointStateSample,
            *, validate: bool = True, max_steps: int = MAX_STEPS,
            on_step: Callable[[int, JointStateSample, np.ndarray], None] | None = None
            ) -> EpisodeRecord:
        """One episode from the state ``first``.

        Parameters
        ----------
        policy : (state (9,), step index) -> action (4,) in [-1, 1]; a NaN or out-of-range
            action is a ValueError naming the step (nothing is commanded)
        first : the joint state the episode starts from
        validate : run the grasp check after the action phase (training rollouts do not)
        max_steps : the action budget (at most :data:`MAX_STEPS`)
        on_step : called with (step index, the joint state acted on, the action)
        """
        validation.count(max_steps, "max_steps", minimum=1, maximum=MAX_STEPS)
        kin = self.controller.kinematics
        record = EpisodeRecord()
        sample = first
        for k in range(max_steps):
            state = grasp_state(kin, sample.position)
            record.states.append(state)
            record.stamps.append(sample.time)
            record.positions.append(np.array(sample.position))
            try:
                action = check_action(policy(state, k), f"action of step {k}")
            except ValueError:
                record.end = "refused"
                raise
            if on_step is not None:
                on_step(k, sample, action)
            record.actions.append(action)
            command = self.controller.command(sample.position, action)
            for _ in range(self.periods):
                sample = self._step(command)
            if self._outcome() is not None:
                record.end = "judged"
                break
            if action[3] < -CLOSING and self._stalled(sample, action[3]):
                record.end = "closed"
                break
        else:
            record.end = "steps"
        record.states.append(grasp_state(kin, sample.position))
        record.stamps.append(sample.time)
        record.positions.append(np.array(sample.position))
        if validate:
            record.outcome = self.validate(sample)
        else:
            record.outcome = self._outcome()
        self.last_sample = sample
        return record

    def validate(self, sample: JointStateSample) -> Outcome:
        """The grasp check: raise the wrist :data:`CHECK_LIFT` in :data:`CHECK_TIME` with the
        fingers squeezing, then hold until the monitor's verdict (the task's timeout at the latest);
        returns the verdict."""
        squeeze = np.array([0.0, 0.0, 0.0, -1.0])
        lift = np.array([0.0, 0.0, CHECK_LIFT / CHECK_TIME])
        lifting = round(CHECK_TIME / DECISION_PERIOD)
        k = 0
        while self._outcome() is None:  # the task's timeout ends it at the latest
            wrist = lift if k < lifting else np.zeros(3)
            command = self.controller.command(sample.position, squeeze, wrist)
            for _ in range(self.periods):
                sample = self._step(command)
                if self._outcome() is not None:
                    break
            k += 1
        self.last_sample = sample
        return self._outcome()

    def _stalled(self, sample: JointStateSample, closing: float) -> bool:
        robot = self.controller.kinematics.robot
        speeds = np.abs(np.asarray(sample.velocity)[robot.indices(FINGERS)])
        return bool(np.all(speeds < STALL_FRACTION * abs(closing) * FINGER_SPEED))


class GraspEnv:
    """The grasp episode on an in-process Simulation (what IRL rollouts and the tests use).

    Parameters
    ----------
    object : ``"cuboid"`` or ``"mug"`` (another is a ValueError naming the scene's objects)
    seed : the Simulation's seed (the task randomises nothing)
    control_rate : [Hz] the Simulation's (:data:`CONTROL_RATE`); a decision step must be a whole
        number of its periods
    """

    def __init__(self, object: str = "cuboid", *, seed: int = 0,
                 control_rate: float = CONTROL_RATE) -> None:
        self.task = grasp_task(object)
        self.sim = Simulation(self.task.robot, self.task, seed=seed, control_rate=control_rate)
        self.controller = GraspController(self.task)
        self.episode = GraspEpisode(self.task, self.sim.control_period, self.sim.step,
                                    self.sim.outcome, self.controller)

    def rollout(self, policy: Callable[[np.ndarray, int], np.ndarray], *,
                validate: bool = True, max_steps: int = MAX_STEPS) -> EpisodeRecord:
        """Reset, then one episode of ``policy`` (see :meth:`GraspEpisode.run`)."""
        self.sim.reset()
        return self.episode.run(policy, self.sim.joint_state(), validate=validate,
                                max_steps=max_steps)

    def start_state(self) -> np.ndarray:
        """The 9-D state after a reset [m]."""
        self.sim.reset()
        return grasp_state(self.controller.kinematics, self.sim.joint_state().position)
