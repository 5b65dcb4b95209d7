"""The simulation core: a robot (and optionally a task scene) stepped one control period at a time.

ROS-free, so experiments can run thousands of trials in-process; the sim bridge node only
translates between this class and ROS messages.

Servo law
---------
Each servoed joint has a MuJoCo ``<velocity>`` actuator (force ``kv (u - qdot)``, clipped to the
effort limit) and a reference position ``q_ref`` that integrates the commanded velocity, clipped
to the joint range and to at most :data:`MAX_REFERENCE_LEAD` ahead of the measured position
(anti-windup when the arm is blocked or effort-saturated). Once per control period the servo
input is

    u = v_ff + hold_gain * (q_ref - q),    clipped by MuJoCo to the velocity limit,

where ``v_ff`` is the command (zero for the held joints), reduced where ``q_ref`` meets a joint
limit. A velocity servo alone drifts under load; the position term holds a pose without drift
and still tracks a velocity command (README.md, "Servo law", has the measured numbers).

Gravity compensation is MuJoCo's own (body ``gravcomp`` with ``actuatorgravcomp`` joints), so it
is exact at every substep, costs no Python work, and counts against the effort limit like a
real motor's. Teach joints have their servo gain set to zero: they are passive, gravity
compensated and moved by the guide torques (``qfrc_applied``), as by a hand guiding the arm.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Mapping, Sequence

import mujoco
import numpy as np

from lff_common import validation

from .assets import model_path
from .robot import Robot, load_robot
from .parameter_task import ParameterTask
from .task import Outcome, Task, get_task

DEFAULT_TIMESTEP = 0.002
"""The MuJoCo timestep [s] of scenes whose task asks for none."""

MAX_REFERENCE_LEAD = 0.1
"""How far the servo reference may run ahead of the measured position [rad]."""

_IMPLICIT = (mujoco.mjtIntegrator.mjINT_IMPLICIT, mujoco.mjtIntegrator.mjINT_IMPLICITFAST)


@dataclass(frozen=True, eq=False)
class JointStateSample:
    """The reported joints' state at one instant (the content of a sensor_msgs/JointState).

    Attributes
    ----------
    time : simulation time since the reset [s]
    names : joint names (ROS), shape (n,)
    position : [rad], shape (n,)
    velocity : [rad/s], shape (n,)
    effort : motor torque incl. gravity compensation [N m], shape (n,)
    """

    time: float
    names: tuple[str, ...]
    position: np.ndarray
    velocity: np.ndarray
    effort: np.ndarray


class Simulation:
    """One robot, optionally in a task scene, stepped at a fixed control rate.

    Parameters
    ----------
    robot : robot name (``"wam"``, ``"ur5"``, ``"baxter"``, ``"nao"``) or a loaded Robot
    task : a Task instance, a registered task name, or None (the robot alone on a floor)
    seed : int or numpy Generator seeding the task's randomness (see :meth:`reset`)
    control_rate : control periods per second [Hz]; :meth:`step` advances one period
    timestep : MuJoCo timestep [s]; the control period must be a whole number of timesteps;
        None: the task's (:attr:`Task.timestep`), else :data:`DEFAULT_TIMESTEP`
    controlled_joints : the joints :meth:`step` commands, in command order (default: the
        task's, else every servoed joint, less the teach joints)
    gravity_compensation : compensate the robot's weight in its motors
    teach_joints : passive, gravity-compensated joints moved by :meth:`set_guide`
    hold_gain : position-correction gain of the servo law [1/s], 0 <= hold_gain <
        control_rate

    Raises
    ------
    ValueError
        For any argument out of its domain (the message names it).
    """

    def __init__(self, robot: str | Robot, task: Task | str | None = None, *,
                 seed: int | np.random.Generator = 0, control_rate: float = 500.0,
                 timestep: float | None = None, controlled_joints: Sequence[str] | None = None,
                 gravity_compensation: bool = True, teach_joints: Sequence[str] = (),
                 hold_gain: float = 20.0) -> None:
        self.robot = robot if isinstance(robot, Robot) else load_robot(robot)
        self.task = _checked_task(task, self.robot)
        if timestep is None:
            timestep = (self.task.timestep if self.task is not None and self.task.timestep
                        else DEFAULT_TIMESTEP)
        self.timestep, self.control_period, self._substeps = _periods(control_rate, timestep)
        self.teach_joints = self._servoed(teach_joints, "teach_joints")
        if controlled_joints is None:
            # Teaching a task's own joint by hand leaves the task's other joints commanded.
            controlled_joints = [j for j in (self.task.controlled_joints if self.task is not None
                                             else self.robot.actuated_joints)
                                 if j not in self.teach_joints]
        self.controlled_joints = self._servoed(controlled_joints, "controlled_joints")
        both = set(self.teach_joints) & set(self.controlled_joints)
        if both:
            raise ValueError(f"teach_joints: {', '.join(sorted(both))} cannot be teach joints "
                             "and controlled joints at once")
        if self.teach_joints and not gravity_compensation:
            raise ValueError("gravity_compensation: teach joints are gravity compensated; "
                             "gravity_compensation=False contradicts teach_joints")
        if not (math.isfinite(hold_gain) and 0.0 <= hold_gain * self.control_period < 1.0):
            raise ValueError(f"hold_gain: expected 0 <= hold_gain < control_rate "
                             f"({1.0 / self.control_period} Hz), got {hold_gain}")
        self._hold_gain = float(hold_gain)
        self._start = self._start_pose()

        path = model_path(self.task.scene) if self.task is not None else self.robot.path
        spec = mujoco.MjSpec.from_file(str(path))
        if self.task is not None:
            self.task.edit_scene(spec)
        self._model = spec.compile()
        self._data = mujoco.MjData(self._model)
        self._model.opt.timestep = self.timestep
        if self._model.opt.integrator not in _IMPLICIT:
            raise ValueError(f"{path}: the velocity servos need integrator=\"implicitfast\" "
                             "(or \"implicit\")")
        self._index_model(path, gravity_compensation)
        self._rng = np.random.default_rng(seed)
        self._outcome: Outcome | None = None
        self.reset()

    # -- public interface ----------------------------------------------------------------------

    @property
    def joint_names(self) -> tuple[str, ...]:
        """All reported joints (ROS names), the order of every JointStateSample."""
        return self.robot.joint_names

    @property
    def model(self) -> mujoco.MjModel:
        """The compiled MuJoCo model (for rendering, viewing and task code)."""
        return self._model

    @property
    def data(self) -> mujoco.MjData:
        """The MuJoCo data the Simulation steps."""
        return self._data

    @property
    def time(self) -> float:
        """Simulation time since the last reset [s]."""
        return float(self._data.time)

    def reset(self, seed: int | np.random.Generator | None = None,
              initial_position: Sequence[float] | np.ndarray | None = None,
              parameters: Sequence[float] | np.ndarray | None = None) -> np.ndarray:
        """Start a new trial: robot in its start pose, task objects re-placed, time 0.

        Parameters
        ----------
        seed : reseed the generator with this; None continues the generator's stream, so
            successive resets of one Simulation draw different, reproducible trials
        initial_position : controlled joints' start positions [rad], in controlled_joints
            order; default: the task's initial position, else the home pose
        parameters : a :class:`~lff_sim_bridge.parameter_task.ParameterTask`'s trial
            parameters theta, in its space's order (the task places its objects and the robot
            from them); None keeps the task's current ones

        Returns
        -------
        np.ndarray
            The controlled joints' positions after the reset [rad], shape (m,).

        Raises
        ------
        ValueError
            Wrong length, non-finite or out-of-range ``initial_position`` (naming the joint) or
            ``parameters`` (naming the parameter and its range), or parameters for a task that
            takes none; nothing changes then.

        Notes
        -----
        Commands, guide torques and the outcome are cleared.
        """
        start = self._start.copy()
        if parameters is not None:
            if not isinstance(self.task, ParameterTask):
                raise ValueError(f"parameters: the task "
                                 f"{self.task.name if self.task else '(none)'} takes no "
                                 "parameters; give none")
            theta = self.task.space.check(parameters)
        if initial_position is not None:
            start[self._cmd_joint] = self.robot.check_position(
                self.controlled_joints, initial_position, field="initial_position")
        if seed is not None:
            self._rng = np.random.default_rng(seed)
        if parameters is not None:
            self.task.set_parameters(theta)
        start[self._followers] = start[self._leaders]
        model, data = self._model, self._data
        mujoco.mj_resetData(model, data)
        data.qpos[self._qadr] = start
        if self.task is not None:
            self.task.reset(model, data, self._rng)
        mujoco.mj_forward(model, data)
        self._ref = data.qpos[self._servo_qadr].copy()
        self._command = np.zeros(len(self.controlled_joints))
        self._outcome = None
        return data.qpos[self._qadr[self._cmd_joint]].copy()

    def step(self, velocity_command: Sequence[float] | np.ndarray | None = None
             ) -> JointStateSample:
        """Integrate one control period with a velocity command.

        Parameters
        ----------
        velocity_command : [rad/s], shape (m,), in controlled_joints order, clipped to the
            velocity limits; None repeats the last command (zero after a reset)

        Returns
        -------
        JointStateSample
            The state at the end of the period.

        Raises
        ------
        ValueError
            Wrong length or a non-finite value (the Simulation is left unchanged).
        """
        if velocity_command is not None:
            self._command = self._checked_command(velocity_command)
        data = self._data
        q = data.qpos[self._servo_qadr]
        target = self._ref.copy()
        target[self._cmd_servo] += self._command * self.control_period
        np.clip(target, self._servo_lower, self._servo_upper, out=target)
        feedforward = (target - self._ref) / self.control_period
        data.ctrl[self._servo_actuators] = feedforward + self._hold_gain * (self._ref - q)
        self._ref = q + np.clip(target - q, -MAX_REFERENCE_LEAD, MAX_REFERENCE_LEAD)
        mujoco.mj_step(self._model, data, nstep=self._substeps)
        if self.task is not None and self._outcome is None:
            self._outcome = self._judge()
        return self.joint_state()

    def joint_state(self) -> JointStateSample:
        """The reported joints' current state."""
        data = self._data
        return JointStateSample(time=float(data.time), names=self.robot.joint_names,
                                position=data.qpos[self._qadr], velocity=data.qvel[self._dadr],
                                effort=data.qfrc_actuator[self._dadr])

    def set_guide(self, torques: Mapping[str, float]) -> None:
        """Teach mode: the torques a guiding hand applies to teach joints [N m].

        Each named joint keeps its torque until it is named again (or the next reset); joints
        not named keep theirs.

        Raises
        ------
        ValueError
            A joint that is not a teach joint, or a non-finite torque (nothing is applied).
        """
        checked = {}
        for joint, torque in torques.items():
            if joint not in self._teach_dof:
                raise ValueError(f"torques: {joint!r} is not a teach joint; teach joints: "
                                 f"{', '.join(self.teach_joints) or 'none'}")
            value = float(torque)
            if not math.isfinite(value):
                raise ValueError(f"torques: {joint} = {torque} N m is not finite")
            checked[self._teach_dof[joint]] = value
        for dof, value in checked.items():
            self._data.qfrc_applied[dof] = value

    def outcome(self) -> Outcome | None:
        """The trial's verdict: None without a task or while the trial runs."""
        return self._outcome

    def site_pose(self, site: str) -> tuple[np.ndarray, np.ndarray]:
        """A site's position [m], shape (3,), and orientation (unit quaternion w, x, y, z),
        shape (4,), in the world frame, as a motion capture system measures a marker body.

        Raises
        ------
        ValueError
            The scene has no such site.
        """
        index = mujoco.mj_name2id(self._model, mujoco.mjtObj.mjOBJ_SITE, site)
        if index < 0:
            raise ValueError(f"site: the scene has no site {site!r}")
        quaternion = np.empty(4)
        mujoco.mju_mat2Quat(quaternion, self._data.site_xmat[index])
        return self._data.site_xpos[index].copy(), quaternion

    def tracked_pose(self) -> tuple[np.ndarray, np.ndarray] | None:
        """The pose of the task's tracked site (:meth:`site_pose`), None without one."""
        if self.task is None or not self.task.tracked_site:
            return None
        return self.site_pose(self.task.tracked_site)

    @property
    def mocap_bodies(self) -> tuple[str, ...]:
        """The scene's mocap bodies (what :meth:`set_mocap` moves), in model order."""
        return tuple(self._model.body(i).name for i in range(self._model.nbody)
                     if self._model.body_mocapid[i] >= 0)

    def set_mocap(self, body: str, position: Sequence[float] | np.ndarray,
                  quaternion: Sequence[float] | np.ndarray | None = None) -> None:
        """Move a mocap body (a hand holding a teaching device) to a pose, held until the
        next call or reset (which puts it back where the scene has it).

        Parameters
        ----------
        body : a mocap body of the scene
        position : [m], shape (3,), world frame
        quaternion : (w, x, y, z), shape (4,), normalised here; None keeps the current one

        Raises
        ------
        ValueError
            Not a mocap body, wrong shapes or non-finite values (nothing is moved).
        """
        index = mujoco.mj_name2id(self._model, mujoco.mjtObj.mjOBJ_BODY, body)
        mocap = int(self._model.body_mocapid[index]) if index >= 0 else -1
        if mocap < 0:
            raise ValueError(f"body: {body!r} is not a mocap body of the scene; expected one "
                             f"of: {', '.join(self.mocap_bodies) or 'none (it has none)'}")
        position = validation.float_array(position, "position", shape=(3,))
        if quaternion is not None:
            quaternion = validation.float_array(quaternion, "quaternion", shape=(4,))
            norm = float(np.linalg.norm(quaternion))
            if norm < 1e-9:
                raise ValueError("quaternion: expected a unit quaternion (w, x, y, z), got zero")
            self._data.mocap_quat[mocap] = quaternion / norm
        self._data.mocap_pos[mocap] = position

    # -- internals -----------------------------------------------------------------------------

    def _servoed(self, joints: Sequence[str], field: str) -> tuple[str, ...]:
        """``joints`` checked to be distinct joints with a servo."""
        if isinstance(joints, str):
            raise ValueError(f"{field}: expected a sequence of joint names, got the str {joints!r}")
        names = tuple(joints)
        for joint in names:
            if joint in self.robot.mimic:
                raise ValueError(f"{field}: {joint} follows {self.robot.mimic[joint]} and has "
                                 "no servo of its own")
            try:
                self.robot.index(joint)
            except ValueError as err:  # the robot says "joint: ..."; the caller passed field
                raise ValueError(f"{field}: {str(err).partition(': ')[2]}") from None
        if len(set(names)) != len(names):
            raise ValueError(f"{field}: joints listed twice in {', '.join(names)}")
        return names

    def _start_pose(self) -> np.ndarray:
        """Home pose overridden by the task's initial position, shape (n,)."""
        start = self.robot.home.copy()
        if self.task is not None and self.task.initial_position:
            joints = list(self.task.initial_position)
            for joint in joints:
                if joint in self.robot.mimic:
                    raise ValueError(f"task.initial_position: {joint} follows "
                                     f"{self.robot.mimic[joint]}; give that joint instead")
            start[self.robot.indices(joints)] = self.robot.check_position(
                joints, [self.task.initial_position[j] for j in joints],
                field="task.initial_position")
        return start

    def _index_model(self, path: Path, gravity_compensation: bool) -> None:
        """Addresses of the robot's joints and servos in the compiled (scene) model."""
        model, robot = self._model, self.robot
        joint_ids = np.array([mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, j)
                              for j in robot.joint_names])
        if np.any(joint_ids < 0):
            raise ValueError(f"{path}: the scene does not include the {robot.name} model")
        self._qadr = model.jnt_qposadr[joint_ids]
        self._dadr = model.jnt_dofadr[joint_ids]
        servoed = [j for j in robot.actuated_joints if j not in self.teach_joints]
        self._servo_qadr = self._qadr[robot.indices(servoed)]
        self._servo_actuators = self._actuators(servoed)
        self._servo_lower = robot.lower[robot.indices(servoed)]
        self._servo_upper = robot.upper[robot.indices(servoed)]
        self._cmd_joint = robot.indices(self.controlled_joints)
        self._cmd_servo = np.array([servoed.index(j) for j in self.controlled_joints], dtype=int)
        self._cmd_velocity_limit = robot.velocity_limit[self._cmd_joint]
        self._followers = robot.indices(list(robot.mimic))
        self._leaders = robot.indices(list(robot.mimic.values()))
        teach = self._actuators(self.teach_joints)
        # A velocity servo's force is gain * ctrl + bias * qdot: both zero make the motor
        # passive while actuatorgravcomp still routes the gravity compensation through it.
        model.actuator_gainprm[teach, 0] = 0.0
        model.actuator_biasprm[teach, 2] = 0.0
        self._teach_dof = {j: int(self._dadr[robot.index(j)]) for j in self.teach_joints}
        if not gravity_compensation:
            model.body_gravcomp[model.jnt_bodyid[joint_ids]] = 0.0

    def _actuators(self, joints: Sequence[str]) -> np.ndarray:
        return np.array([mujoco.mj_name2id(self._model, mujoco.mjtObj.mjOBJ_ACTUATOR, j)
                         for j in joints], dtype=int)

    def _checked_command(self, velocity_command: Sequence[float] | np.ndarray) -> np.ndarray:
        command = np.asarray(velocity_command, dtype=float)
        if command.shape != self._command.shape:
            raise ValueError(f"velocity_command: expected {len(self.controlled_joints)} values "
                             f"in the order {', '.join(self.controlled_joints)}; got shape "
                             f"{command.shape}")
        finite = np.isfinite(command)
        if not finite.all():
            joint = self.controlled_joints[int(np.argmin(finite))]
            raise ValueError(f"velocity_command: {joint} = {command[~finite][0]} rad/s is not "
                             "finite")
        return np.clip(command, -self._cmd_velocity_limit, self._cmd_velocity_limit)

    def _judge(self) -> Outcome | None:
        """The task's verdict after a period, or the timeout's."""
        task, data = self.task, self._data
        outcome = task.update(self._model, data)
        if outcome is not None and not isinstance(outcome, Outcome):
            raise ValueError(f"task {task.name!r}: update() must return an Outcome or None, "
                             f"got {outcome!r}")
        if outcome is None and data.time >= task.timeout - 0.5 * self.timestep:
            outcome = Outcome(success=False, failure_mode="timeout", time=float(data.time),
                              note=f"no verdict within the {task.timeout} s timeout")
        return outcome


def _checked_task(task: Task | str | None, robot: Robot) -> Task | None:
    """The task instance (made from its name if need be), checked against the robot."""
    made = get_task(task) if isinstance(task, str) else task
    if made is None:
        return None
    if not isinstance(made, Task):
        raise ValueError(f"task: expected a Task, a task name or None, got {task!r}")
    if made.robot != robot.name:
        raise ValueError(f"task: {made.name!r} is a task for {made.robot!r}, not "
                         f"{robot.name!r}")
    if not (math.isfinite(made.timeout) and made.timeout > 0.0):
        raise ValueError(f"task.timeout: expected a positive time in s, got {made.timeout}")
    return made


def period_times(periods: int, control_rate: float, timestep: float) -> np.ndarray:
    """:attr:`Simulation.time` at each of the first ``periods`` + 1 control periods after a
    reset [s], shape (periods + 1,), to the bit: MuJoCo adds its timestep once per timestep, and
    so does this (``k / control_rate`` is off by up to ~1e-12 s after 10 s, which a contact-rich
    scene turns into millimetres). For whoever counts a Simulation's periods without it: a
    client over DDS sees only the sim node's stamps.

    Raises
    ------
    ValueError
        a control period that is not a whole number of timesteps (naming the field)
    """
    timestep, _, substeps = _periods(control_rate, timestep)
    summed = np.cumsum(np.full(int(periods) * substeps, timestep))  # in order, as MuJoCo
    return np.concatenate([[0.0], summed[substeps - 1::substeps]])


def _periods(control_rate: float, timestep: float) -> tuple[float, float, int]:
    """(timestep, control period, substeps per period), checked."""
    validation.positive(timestep, "timestep")
    validation.positive(control_rate, "control_rate")
    period = 1.0 / control_rate
    substeps = round(period / timestep)
    if substeps < 1 or abs(substeps * timestep - period) > 1e-9 * period:
        raise ValueError(f"control_rate: the period 1/{control_rate} s must be a whole number "
                         f"of timesteps ({timestep} s)")
    return float(timestep), period, int(substeps)
