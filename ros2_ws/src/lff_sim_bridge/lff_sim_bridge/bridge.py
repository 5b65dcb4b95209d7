"""The ROS-free half of the sim bridge node: when the Simulation steps, and what it reports.

:class:`SimBridge` owns the :class:`~lff_sim_bridge.sim.Simulation`, the node's sim clock, the
stepping policy (lockstep, free run after a command timeout, realtime), pause, reset with the
node's seed stream, teach-mode guide torques and the end of a trial. The node translates ROS
messages into its calls and hands it two publishing callbacks; everything it does happens
under one lock, from the caller's thread (a command, a service call) or from its wall-clock
thread (waiting re-publications, free run, realtime stepping).

Sim clock
---------
The node's clock counts control periods since start-up and never goes backwards: a reset
advances it by one period (so every distinct state has its own stamp) and starts the trial's
``Simulation.time`` from zero. Stamps are ``round(periods * control_period * 1e9)`` ns.

Lockstep
--------
After start-up and after each reset the bridge is *waiting*: it publishes the start state and
steps only when a command arrives, re-publishing the unchanged state every
``lockstep_timeout`` for late subscribers. Then each accepted command integrates one control
period and the new state is published, from inside the command's call. When commands stop for
``lockstep_timeout`` it warns once and free-runs at wall rate with the last command, until a
command arrives again. With teach joints, an accepted ``~/guide`` message counts as a command
(it steps one period with the controlled joints' last command), so a demonstrator answering
each state with its guide torques clocks the sim exactly as a controller does. Likewise an
accepted mocap pose (:meth:`SimBridge.mocap`, with ``mocap_steps``): a person answering each
state with the hand's next pose clocks the sim, and the pose is in before its step (a command on
another topic could overtake it).
"""
from __future__ import annotations

import copy
import enum
import threading
import time
from dataclasses import dataclass
from typing import Any, Callable, Hashable, Mapping, Protocol, Sequence, TypeVar

import numpy as np

from lff_sim_bridge.config import scene_task
from lff_sim_bridge.robot import load_robot
from lff_sim_bridge.sim import JointStateSample, Simulation
from lff_sim_bridge.task import Outcome


VIEWER_PERIOD = 1.0 / 60.0
"""Shortest wall time between two viewer updates [s]."""
RTF_REPORT_PERIOD = 5.0
"""Wall time between two real-time-factor reports in realtime mode [s]."""
MAX_LAG = 0.05
"""Wall-clock stepping that falls this far behind [s] drops the lost time and warns."""
WARNING_PERIOD = 2.0
"""Shortest wall time between two warnings of one kind [s]."""
PAUSED_WAKE = 1.0
"""How often the wall-clock thread looks at a paused bridge [s] (resume also wakes it)."""

# The Simulation names its own arguments in its errors; the node's user knows the parameter.
_PARAMETER_OF_ARGUMENT = {"control_rate": "rate"}
_T = TypeVar("_T")
# Simulation.set_mocap's arguments as the fields of the PoseStamped the node receives.
_MOCAP_FIELDS = {"body": "header.frame_id", "position": "pose.position",
                 "quaternion": "pose.orientation"}


class Logger(Protocol):
    """What the bridge logs through (an rclpy logger or a :class:`logging.Logger`)."""

    def info(self, message: str) -> object: ...

    def warning(self, message: str) -> object: ...

    def error(self, message: str) -> object: ...


class Phase(enum.Enum):
    """What drives the stepping."""

    WAITING = "waiting"    # lockstep: start state published, no command since the reset
    LOCKSTEP = "lockstep"  # lockstep: one period per command
    FREE_RUN = "free run"  # lockstep: commands stopped, wall-rate stepping with the last one
    REALTIME = "realtime"  # realtime mode: wall-rate stepping with the latest command


@dataclass(frozen=True)
class TrialEnd:
    """A finished trial, as the node publishes it (lff_msgs/TrialOutcome).

    Attributes
    ----------
    stamp_ns : sim clock at the end of the trial [ns]
    trial_id : the id the trial's reset gave (0: none)
    task, robot : names
    outcome : the task's verdict; ``outcome.time`` is the trial's duration [s]
    """

    stamp_ns: int
    trial_id: int
    task: str
    robot: str
    outcome: Outcome


class Throttle:
    """Lets a message of each kind through at most once per ``period`` seconds of wall time."""

    def __init__(self, period: float) -> None:
        self._period = period
        self._last: dict[Hashable, float] = {}

    def __call__(self, key: Hashable) -> bool:
        """True when a message of kind ``key`` may be logged now."""
        now = time.monotonic()
        if now - self._last.get(key, -np.inf) < self._period:
            return False
        self._last[key] = now
        return True


class SimBridge:
    """Steps a Simulation on commands or on the wall clock and publishes what happens.

    Parameters
    ----------
    config : the node's validated parameters, a config of
        :data:`lff_sim_bridge.config.PARAMETERS` (``command_topic`` and ``publish_clock`` are
        the node's business)
    publish_state : called with (stamp [ns], state) after every step and re-publication; it
        must copy what it keeps (the arrays are the Simulation's)
    publish_outcome : called once per trial, when the task's verdict is in
    logger : where warnings and reports go

    Raises
    ------
    ValueError
        Parameters the Simulation refuses (the message names the parameter).
    """

    def __init__(self, config: Any,
                 publish_state: Callable[[int, JointStateSample], None],
                 publish_outcome: Callable[[TrialEnd], None], logger: Logger) -> None:
        self._config = config
        self._publish_state = publish_state
        self._publish_outcome = publish_outcome
        self._log = logger
        self._throttle = Throttle(WARNING_PERIOD)
        self._rng = np.random.default_rng(config.seed)
        self._sim = self._simulation(scene_task(config), self._rng)
        self._cond = threading.Condition()
        self._thread = threading.Thread(target=self._run_wall_clock, name="sim_wall_clock",
                                        daemon=True)
        self._stopping = False
        self._paused = False
        self._periods = -1  # the start-up reset advances it to 0
        self.trial_start_ns = 0
        """The stamp of the current trial's start state [ns]."""
        self._trial_id = 0
        self._trial_ended = False
        self._pending: Sequence[float] | None = None
        self._phase = Phase.REALTIME if config.mode == "realtime" else Phase.WAITING
        self._published_at = 0.0
        self._deadline = 0.0
        self._rtf_window = (0.0, 0)
        self._viewer = None
        self._viewer_synced = 0.0

    # -- what the node reads -------------------------------------------------------------------

    def tracked_pose(self) -> tuple[np.ndarray, np.ndarray] | None:
        """The task's tracked site's pose (position [m], quaternion w, x, y, z), or None."""
        return self._sim.tracked_pose()

    @property
    def joint_names(self) -> tuple[str, ...]:
        """The reported joints (fixed by the robot, whatever the task)."""
        return self._sim.joint_names

    @property
    def controlled_joints(self) -> tuple[str, ...]:
        """The joints a command addresses, in command order (may change with the task)."""
        return self._sim.controlled_joints

    @property
    def task_name(self) -> str:
        """The current task's name; empty without a task."""
        return self._sim.task.name if self._sim.task is not None else ""

    @property
    def phase(self) -> Phase:
        """What drives the stepping now."""
        return self._phase

    # -- life cycle ----------------------------------------------------------------------------

    def start(self) -> np.ndarray:
        """Reset to the first trial (the parameters' seed and start position), publish its state,
        open the viewer if asked, and start the wall-clock thread.

        Returns
        -------
        np.ndarray
            The controlled joints' start positions [rad], shape (m,).

        Raises
        ------
        ValueError
            An ``initial_position`` the robot refuses.
        """
        position = self.reset("", self._config.seed, self._config.initial_position, 0)
        if self._config.viewer:
            self._open_viewer()
        self._thread.start()
        return position

    def stop(self) -> None:
        """Stop the wall-clock thread and close the viewer."""
        with self._cond:
            self._stopping = True
            self._cond.notify_all()
        if self._thread.is_alive():
            self._thread.join()
        if self._viewer is not None:
            self._viewer.close()
            self._viewer = None

    # -- inputs --------------------------------------------------------------------------------

    def command(self, velocity: Sequence[float]) -> None:
        """A velocity command [rad/s] in controlled_joints order.

        Lockstep: steps one period and publishes the new state, unless paused; a wrong length
        or a non-finite value is logged (throttled) and does not step. Realtime: becomes the
        command of the next wall-clock step.
        """
        with self._cond:
            if self._phase is Phase.REALTIME:
                self._pending = velocity
                return
            self._lockstep(velocity)

    def guide(self, names: Sequence[str], torques: Sequence[float]) -> None:
        """Teach mode: guide torques [N m] on teach joints, held until named again or reset.

        Names that are not teach joints are logged (throttled) and ignored, the others apply; a
        length mismatch or a non-finite torque is logged and the whole message ignored.
        Lockstep: an accepted message (teach joints exist, lengths match, torques finite) then
        steps one period, unless paused, as a command would; realtime: the torques act from the
        next wall-clock step.
        """
        if len(names) != len(torques):
            self._warn("guide-length", f"guide: expected one effort per name; got {len(names)} "
                       f"names and {len(torques)} efforts; ignored")
            return
        with self._cond:
            teach = self._sim.teach_joints
            ignored = [n for n in names if n not in teach]
            if ignored:
                self._warn("guide-names", f"guide: {', '.join(ignored)} not teach joints; "
                           f"ignored (teach joints: {', '.join(teach) or 'none'})")
            try:
                self._sim.set_guide({n: t for n, t in zip(names, torques) if n in teach})
            except ValueError as err:
                self._warn("guide-value", f"guide: {err}; ignored")
                return
            if teach and self._phase is not Phase.REALTIME:
                self._lockstep(None)

    def mocap(self, body: str, position: Sequence[float], quaternion: Sequence[float]) -> None:
        """Move the mocap body ``body`` (a hand holding a teaching device) to a pose [m],
        quaternion (w, x, y, z), held from the next step on (until the next pose or reset).

        A body that is not one of the scene's mocap bodies, a non-finite value or a zero
        quaternion is logged (throttled), naming the message's field (header.frame_id,
        pose.position, pose.orientation) and what it expects, and nothing moves. Lockstep with
        ``mocap_steps``: an accepted pose then steps one period with the controlled joints'
        last command, unless paused, as a command would; otherwise it waits for the next step.
        """
        with self._cond:
            try:
                self._sim.set_mocap(body, position, quaternion)
            except ValueError as err:
                field = str(err).split(" ", 1)[0].rstrip(":")
                message = _MOCAP_FIELDS.get(field, field) + str(err)[len(field):]
                self._warn(("mocap", field), f"mocap ignored ({message}); nothing moved")
                return
            if self._config.mocap_steps and self._phase is not Phase.REALTIME:
                self._lockstep(None)

    def set_paused(self, paused: bool) -> str:
        """Stop (True) or resume (False) stepping in both modes.

        Resuming re-publishes the current state and restarts the lockstep timeout, so a
        lockstep loop picks up where it stopped. Returns what happened, for the caller.
        """
        with self._cond:
            now = time.perf_counter()
            if paused == self._paused:
                return (f"already {'paused' if paused else 'running'} (sim time "
                        f"{self._sim.time:.3f} s)")
            self._paused = paused
            if not paused:
                self._publish_current(now)
                self._deadline = now
                self._rtf_window = (now, self._periods)
            self._cond.notify_all()
            return f"{'paused' if paused else 'resumed'} at sim time {self._sim.time:.3f} s"

    def reset(self, task: str, seed: int | None, initial_position: Sequence[float],
              trial_id: int, parameters: Sequence[float] = ()) -> np.ndarray:
        """Start a new trial and publish its start state (lockstep: then wait for a command).

        Parameters
        ----------
        task : task to load; empty keeps the current one (the robot is fixed)
        seed : reseed the node's stream with this; None continues the stream
        initial_position : controlled joints' start positions [rad]; empty for the task's
        trial_id : stamped on the trial's :class:`TrialEnd`
        parameters : a parameterised task's trial parameters theta; empty keeps the task's

        Returns
        -------
        np.ndarray
            The controlled joints' positions after the reset [rad], shape (m,).

        Raises
        ------
        ValueError
            Unknown task, a task of another robot, a wrong-length or out-of-range
            ``initial_position`` or ``parameters``, or parameters for a task that takes none
            (naming the field); the bridge is then unchanged.

        Notes
        -----
        :attr:`trial_start_ns` is the stamp of the start state it publishes.
        """
        with self._cond:
            sim, stream = self._sim, self._rng
            if task and task != self.task_name:
                # A copy, so that a refused reset leaves the node's stream where it was.
                stream = copy.deepcopy(self._rng)
                sim = self._simulation(task, stream)
            if seed is not None:
                stream = np.random.default_rng(seed)
            position = sim.reset(seed=stream, initial_position=(
                initial_position if len(initial_position) else None),
                parameters=parameters if len(parameters) else None)
            if sim is not self._sim:
                self._sim = sim
                if self._viewer is not None:
                    self._viewer.close()
                    self._open_viewer()
            self._rng = stream
            self._periods += 1
            self.trial_start_ns = self._stamp_ns()
            self._trial_id = trial_id
            self._trial_ended = False
            self._pending = None
            now = time.perf_counter()
            if self._phase is not Phase.REALTIME:
                self._phase = Phase.WAITING
            self._deadline = now
            self._rtf_window = (now, self._periods)
            self._publish_current(now)
            self._cond.notify_all()
            return position

    # -- stepping ------------------------------------------------------------------------------

    def _lockstep(self, velocity: Sequence[float] | None) -> None:
        """A command or a guide arrived in lockstep: step one period (None: the last command),
        unless paused or refused."""
        if self._paused or not self._step(velocity):
            return
        if self._phase is Phase.FREE_RUN:
            self._log.info("commands again: resuming lockstep")
        self._phase = Phase.LOCKSTEP

    def _stamp_ns(self) -> int:
        return round(self._periods * self._sim.control_period * 1e9)

    def _publish_current(self, now: float) -> None:
        self._publish_state(self._stamp_ns(), self._sim.joint_state())
        self._published_at = now

    def _step(self, velocity: Sequence[float] | None) -> bool:
        """One control period and its publication; False (logged) for a refused command."""
        try:
            state = self._sim.step(velocity)
        except ValueError as err:
            # Keyed by length: a wrong length and a bad value are throttled apart.
            self._warn(("command", len(velocity)), f"command ignored: {err}")
            return False
        self._periods += 1
        self._publish_state(self._stamp_ns(), state)
        now = time.perf_counter()
        self._published_at = now
        if not self._trial_ended and self._sim.outcome() is not None:
            self._trial_ended = True
            self._publish_outcome(TrialEnd(self._stamp_ns(), self._trial_id, self.task_name,
                                           self._config.robot, self._sim.outcome()))
        if self._viewer is not None and now - self._viewer_synced >= VIEWER_PERIOD:
            self._viewer_synced = now
            if not self._viewer.sync():
                self._log.info("viewer closed; continuing headless")
                self._viewer = None
        return True

    def _run_wall_clock(self) -> None:
        while True:
            # The lock is released between ticks, so commands and services get their turn
            # even when the stepping falls behind.
            with self._cond:
                if self._stopping:
                    return
                delay = self._wall_tick(time.perf_counter())
                if delay > 0.0:
                    self._cond.wait(delay)

    def _wall_tick(self, now: float) -> float:
        """Do what is due at wall time ``now`` [s]; returns the wait until the next due [s]."""
        if self._paused:
            return PAUSED_WAKE
        timeout = self._config.lockstep_timeout
        if self._phase is Phase.WAITING:
            if now - self._published_at >= timeout:
                self._publish_current(now)
            return self._published_at + timeout - now
        if self._phase is Phase.LOCKSTEP:
            if now - self._published_at < timeout:
                return self._published_at + timeout - now
            self._log.warning(f"no command for {timeout:g} s: holding the last command, "
                              "stepping in real time")
            self._phase = Phase.FREE_RUN
            self._deadline = now
        if now < self._deadline:
            return self._deadline - now
        velocity, self._pending = self._pending, None
        if velocity is None or not self._step(velocity):
            self._step(None)
        self._deadline += self._sim.control_period
        now = time.perf_counter()
        if now - self._deadline > MAX_LAG:
            self._warn("lag", f"cannot keep up with {self._config.rate:g} Hz in real time: "
                       f"{now - self._deadline:.3f} s behind, dropping the lost time")
            self._deadline = now
        if self._phase is Phase.REALTIME:
            self._report_rtf(now)
        return self._deadline - now

    def _report_rtf(self, now: float) -> None:
        start, periods = self._rtf_window
        if now - start < RTF_REPORT_PERIOD:
            return
        factor = (self._periods - periods) * self._sim.control_period / (now - start)
        self._log.info(f"real-time factor {factor:.2f} at {self._config.rate:g} Hz")
        self._rtf_window = (now, self._periods)

    # -- helpers -------------------------------------------------------------------------------

    def _warn(self, kind: Hashable, message: str) -> None:
        if self._throttle(kind):
            self._log.warning(message)

    def _simulation(self, task: str, stream: np.random.Generator) -> Simulation:
        """A Simulation of the parameters with ``task``; errors name the node's parameters."""
        c = self._config
        return _renamed(Simulation, _PARAMETER_OF_ARGUMENT)(
            load_robot(c.robot), task or None, seed=stream, control_rate=c.rate,
            timestep=c.timestep or None, controlled_joints=c.controlled_joints or None,
            gravity_compensation=c.gravity_compensation, teach_joints=c.teach_joints)

    def _open_viewer(self) -> None:
        """Open MuJoCo's viewer, or log why not (MuJoCo exits the process without a display)."""
        import glfw

        from lff_sim_bridge.viewer import SimulationViewer

        if not glfw.init():
            self._log.error("viewer: no display (GLFW cannot start); continuing headless")
            return
        self._viewer = SimulationViewer(self._sim)


def _renamed(function: Callable[..., _T], fields: Mapping[str, str]) -> Callable[..., _T]:
    """``function`` whose ValueErrors ("field: ...") name ``fields[field]`` instead."""
    def call(*args, **kwargs) -> _T:
        try:
            return function(*args, **kwargs)
        except ValueError as err:
            field, _, rest = str(err).partition(": ")
            if field not in fields:
                raise
            raise ValueError(f"{fields[field]}: {rest}") from None
    return call
