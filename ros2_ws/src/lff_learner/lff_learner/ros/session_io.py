"""The session runner's adapters over DDS: the learner node, the sim bridge node with a trial
recorder, and a person labelling trials through the trial manager's ``~/label_trial``.

They live on an internal node (``_trial_manager_io``, hidden by its leading underscore) spun by
its own single-threaded executor in a thread of its own: the 500 Hz recording, the sim's
verdicts and the learner's status arrive there (rclpy's multi-threaded executor cannot keep up
with 500 Hz topics), while the session runs in the calling thread and blocks on their events.
"""
from __future__ import annotations

import math
import threading
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray
from std_srvs.srv import Trigger

from lff_common import interfaces
from lff_common.bags import (DEMO_INFO_TOPIC, DEMO_INFO_TYPE, FLOAT64_MULTI_ARRAY_TYPE,
                             JOINT_STATE_TYPE, JOINT_STATES_TOPIC, QOS_LATCHED,
                             QOS_SENSOR_DATA, TRIAL_OUTCOME_TOPIC, TRIAL_OUTCOME_TYPE,
                             BagRecorder, DemoInfoData, StampWindow, TrialOutcomeData,
                             demo_info_message, header_stamp_ns, trial_outcome_message)
from lff_common.ros.calls import GONE_AFTER, GRAPH_POLL, PeerError, call, node_identity
from lff_common.ros.qos import profile
from lff_common.ros.startup import spin_in_thread
from lff_learner.runner import (Label, SessionError, TrialLost, Unmergeable, Verdict)
from lff_learner.server import ModelSummary
from lff_learner.session import SessionSettings, TrialRecord
from lff_learner.stream import StreamSummary
from lff_msgs.msg import ModelStatus, TrialOutcome, TrialSummary
from lff_msgs.srv import FitModel, LabelTrial, ResetSim, UpdateModel


class SessionIo:
    """The internal node: recording, verdicts, the learner's status and the service clients.

    Parameters
    ----------
    config : the trial manager's config (topics, node names, timeouts)
    cancelled : the running session's cancellation, polled by every wait
    """

    def __init__(self, config: Any, cancelled: Callable[[], bool]) -> None:
        self.config = config
        self.cancelled = cancelled
        self.node = Node("_trial_manager_io")
        self.lock = threading.Lock()
        self.recorder: BagRecorder | None = None
        self.sim_time = 0.0
        self.outcomes: dict[int, TrialOutcome] = {}
        self.status: ModelStatus | None = None
        self.summary: TrialSummary | None = None
        self.wake = threading.Event()
        self.controller: Callable[[int, bytes], None] | None = None
        """Called (under ``lock``) with (stamp [ns], the raw state) for every state while a
        parameter-space trial's controller answers them (:mod:`lff_learner.ros.parameter_world`)."""
        self.window = StampWindow()
        """The states recorded since the recorder was set: a trial's bag starts at its start
        state (``window.start_ns``, the reset's stamp), whatever of the trial before is still
        on its way here."""
        n = self.node
        n.create_subscription(JointState, config.state_topic, self._on_state,
                              profile(interfaces.RECORD), raw=True)
        n.create_subscription(Float64MultiArray, config.command_topic, self._on_command,
                              profile(interfaces.RECORD), raw=True)
        self._commands: Any = None
        n.create_subscription(TrialOutcome, config.outcome_topic, self._on_outcome,
                              profile(interfaces.EVENTS))
        learner, sim = config.learner.rstrip("/"), config.sim.rstrip("/")
        self.learner_name, self.sim_name = learner, sim
        self._status_topic = f"{learner}/status"
        self._status_sub = n.create_subscription(ModelStatus, self._status_topic,
                                                 self._on_status, profile(interfaces.STATUS_QOS))
        n.create_subscription(TrialSummary, f"{learner}/trial_summary", self._on_summary,
                              profile(interfaces.STATUS_QOS))
        self.fit = n.create_client(FitModel, f"{learner}/fit")
        self.update = n.create_client(UpdateModel, f"{learner}/update")
        self.start_trial = n.create_client(Trigger, f"{learner}/start_trial")
        self.stop_trial = n.create_client(Trigger, f"{learner}/stop_trial")
        self.reset = n.create_client(ResetSim, f"{sim}/reset")
        self.executor = SingleThreadedExecutor()
        self.executor.add_node(n)
        self._thread = spin_in_thread(self.executor, "trial_manager_io")

    def close(self) -> None:
        self.executor.shutdown()
        self._thread.join(5.0)
        self.node.destroy_node()

    # -- callbacks (the io thread) -------------------------------------------------------------

    def _on_state(self, data: bytes) -> None:
        stamp = header_stamp_ns(data)  # ~3000 states/s in lockstep: no decoding
        with self.lock:
            self.sim_time = 1e-9 * stamp
            if self.recorder is not None and self.window.accept(stamp):
                self.recorder.write(JOINT_STATES_TOPIC, stamp, data)
            if self.controller is not None:
                self.controller(stamp, data)

    def record(self, recorder: BagRecorder | None, record_from: int = 0) -> None:
        """Record the states stamped from ``record_from`` [ns] on into ``recorder`` (None:
        stop recording)."""
        with self.lock:
            self.recorder, self.window = recorder, StampWindow(record_from)

    def recorded(self, until: float) -> bool:
        """Whether the state stamped ``until`` [s] (or a later one) has been recorded."""
        with self.lock:
            return self.window.reached(_ns(until))

    def recording_gap(self, until: float) -> str:
        """Why the states recorded up to ``until`` [s] are not every state the sim published
        (best-effort delivery lost some under load), or "" when none is missing."""
        with self.lock:
            gap = self.window.gap(_ns(until))
        return f"the recording {gap} before the verdict" if gap else ""

    def _on_command(self, data: bytes) -> None:
        with self.lock:
            if self.recorder is not None:
                self.recorder.write(self.config.command_topic, _ns(self.sim_time), data)

    def _on_outcome(self, msg: TrialOutcome) -> None:
        with self.lock:
            self.outcomes[msg.trial_id] = msg
        self.wake.set()

    def _on_status(self, msg: ModelStatus) -> None:
        self.status = msg

    def _on_summary(self, msg: TrialSummary) -> None:
        self.summary = msg
        self.wake.set()

    def command_publisher(self) -> Any:
        """The publisher of a parameter-space trial's commands on ``command_topic`` (made on
        first use: velocity sessions leave the commands to the learner)."""
        if self._commands is None:
            self._commands = self.node.create_publisher(Float64MultiArray,
                                                        self.config.command_topic,
                                                        profile(interfaces.SENSOR_DATA))
        return self._commands

    # -- calls and waits (the session thread) --------------------------------------------------

    def call(self, client: Any, request: Any, timeout: float = 30.0) -> Any:
        """A service call from the session thread; TrialLost when the server is missing,
        goes away, is restarted or does not answer (the session waits for it, brings the
        learner up to date and runs the trial again)."""
        owner = self.sim_name if client is self.reset else self.learner_name
        try:
            return call(client, request, timeout, wait_for_service=self.config.node_timeout,
                        cancelled=self.cancelled,
                        server=lambda: node_identity(self.node, owner))
        except PeerError as exc:
            raise TrialLost(str(exc)) from None

    def wait(self, done: Callable[[], bool], timeout: float, what: str,
             watch_learner: bool = True) -> None:
        """Wait until ``done()``; TrialLost on a timeout, a cancellation, or the sim (or the
        learner) leaving the graph for :data:`~lff_common.ros.calls.GONE_AFTER`."""
        deadline = time.monotonic() + timeout
        last_check = 0.0
        watched = {self.sim_name: "sim"}
        if watch_learner:
            watched[self.learner_name] = "learner"
        missing_since: dict[str, float] = {}
        while not done():
            now = time.monotonic()
            if now > deadline:
                raise TrialLost(f"timed out waiting for {what}")
            if self.cancelled():
                raise TrialLost("the session was cancelled")
            if now - last_check > 0.25:
                last_check = now
                present = self.node_names()
                for name, role in watched.items():
                    if name in present:
                        missing_since.pop(name, None)
                    elif now - missing_since.setdefault(name, now) >= GONE_AFTER:
                        raise TrialLost(f"the {role} {name} went away")
            self.wake.wait(GRAPH_POLL)
            self.wake.clear()

    def learner_status(self, timeout: float = 30.0) -> ModelStatus | None:
        deadline = time.monotonic() + timeout
        while self.status is None and time.monotonic() < deadline:
            time.sleep(GRAPH_POLL)
        return self.status

    def refresh_status(self) -> None:
        """Subscribe to the learner's status afresh: transient local hands a new subscription
        the current status, e.g. that of a learner that restarted and resumed."""
        self.status = None
        self.node.destroy_subscription(self._status_sub)
        self._status_sub = self.node.create_subscription(
            ModelStatus, self._status_topic, self._on_status, profile(interfaces.STATUS_QOS))

    def node_names(self) -> set[str]:
        """The fully qualified names of the nodes in the graph now."""
        return {f"{ns.rstrip('/')}/{node}" for node, ns in
                self.node.get_node_names_and_namespaces()}


def model_summary(status: ModelStatus) -> ModelSummary:
    """A ModelStatus message as the runner's :class:`~lff_learner.server.ModelSummary`."""
    return ModelSummary(status.fitted, status.method, tuple(status.joints),
                        status.n_components, status.n_points, status.total_weight,
                        status.log_likelihood, status.bic, status.n_updates, status.checkpoint,
                        status.max_trial_duration, status.reward_weighted,
                        tuple(status.merged_bags), status.message)


class DdsLearner:
    """The runner's Learner: the learner node's services and status."""

    def __init__(self, io: SessionIo) -> None:
        self.io = io

    def status(self) -> ModelSummary | None:
        status = self.io.learner_status()
        return None if status is None else model_summary(status)

    def fit(self, settings: SessionSettings) -> ModelSummary:
        io = self.io
        reply = io.call(io.fit, FitModel.Request(
            bag_paths=list(settings.demo_bags), method=settings.method, seed=settings.seed,
            reward_weighted=settings.reward_mode), timeout=300.0)
        if not reply.ok:
            raise SessionError(reply.message)
        io.status = reply.status
        return model_summary(reply.status)

    def update(self, record: TrialRecord, reward: float) -> ModelSummary:
        io = self.io
        reply = io.call(io.update, UpdateModel.Request(
            bag_path=record.bag_path, success=record.success, failure_mode=record.failure_mode,
            reward=reward, weight=record.weight))
        if reply.result == UpdateModel.Response.RESULT_FAILED:  # never spend trials on it
            raise SessionError(f"the learner cannot store its model: {reply.message}")
        if not reply.ok:  # the learner keeps its model; the trial stays recorded
            raise Unmergeable(reply.message)
        io.status = reply.status
        return model_summary(reply.status)


@dataclass
class DdsTrialRun:
    """A trial the sim has judged, its bag still open."""

    verdict: Verdict
    summary: StreamSummary
    stop_reason: str
    recorder: BagRecorder
    io: SessionIo
    publish: Callable[[TrialOutcome], None]

    def keep(self, info: DemoInfoData, outcome: TrialOutcomeData) -> TrialRecord:
        end_ns = _ns(self.io.sim_time)
        self.recorder.write_message(DEMO_INFO_TOPIC, end_ns, demo_info_message(info))
        self.recorder.write_message(TRIAL_OUTCOME_TOPIC, end_ns, trial_outcome_message(outcome))
        self.recorder.close()
        self.publish(outcome_message(outcome))
        return TrialRecord(trial_id=outcome.trial_id, bag_path=outcome.bag_path,
                           success=outcome.success, failure_mode=outcome.failure_mode,
                           reward=outcome.reward, grade=outcome.grade,
                           label_source=outcome.label_source, duration=outcome.duration,
                           note=outcome.note)

    def discard(self) -> None:
        self.recorder.abort()


class DdsWorld:
    """The runner's World: the sim bridge node, the learner's stream and a trial recorder.

    Parameters
    ----------
    io : the internal node
    robot : the robot stored in trial bags ("" : the sim's report)
    publish : publishes a labelled outcome on the trial manager's ``~/trial_outcome``
    """

    def __init__(self, io: SessionIo, robot: str,
                 publish: Callable[[TrialOutcome], None]) -> None:
        self.io, self.robot, self.publish = io, robot, publish

    def run_trial(self, trial_id: int, settings: SessionSettings, model: ModelSummary,
                  bag: Path | None) -> DdsTrialRun:
        io = self.io
        reset = io.call(io.reset, ResetSim.Request(
            task=settings.task, seed=settings.seed * 1000 + trial_id, trial_id=trial_id))
        if not reset.ok:
            raise SessionError(f"the sim refused the reset: {reset.message}")
        recorder = BagRecorder(bag, overwrite=False)
        recorder.add_topic(JOINT_STATES_TOPIC, JOINT_STATE_TYPE, qos=QOS_SENSOR_DATA)
        recorder.add_topic(io.config.command_topic, FLOAT64_MULTI_ARRAY_TYPE,
                           qos=QOS_SENSOR_DATA)
        recorder.add_topic(DEMO_INFO_TOPIC, DEMO_INFO_TYPE, qos=QOS_LATCHED)
        recorder.add_topic(TRIAL_OUTCOME_TOPIC, TRIAL_OUTCOME_TYPE, qos=QOS_LATCHED)
        try:
            outcome, summary, reason = self._stream(trial_id, model.max_trial_duration,
                                                    recorder, _stamp_ns(reset.stamp))
        except BaseException:
            io.record(None)
            recorder.abort()
            raise
        gap = io.recording_gap(_seconds(outcome.header.stamp))
        if gap:
            recorder.abort()
            raise TrialLost(f"trial {trial_id}: {gap}")
        verdict = Verdict(success=outcome.success, failure_mode=outcome.failure_mode,
                          reward=outcome.reward, note=outcome.note,
                          duration=_seconds(outcome.duration),
                          stamp=_seconds(outcome.header.stamp),
                          robot=self.robot or outcome.robot or "unknown")
        return DdsTrialRun(verdict, stream_summary(summary), reason, recorder, io, self.publish)

    def _stream(self, trial_id: int, max_duration: float, recorder: BagRecorder,
                start_ns: int) -> tuple[TrialOutcome, TrialSummary, str]:
        """Stream one trial and wait for its outcome; the recorder stays open.

        The learner ends its own stream by the end rule, in the states' time, so a lockstep
        trial is deterministic; the manager stops it early when the task has already decided."""
        io = self.io
        with io.lock:
            io.outcomes.pop(trial_id, None)
        io.record(recorder, start_ns)
        io.summary = None
        io.wake.clear()
        started = io.call(io.start_trial, Trigger.Request())
        if not started.success:
            raise TrialLost(f"the learner refused to start: {started.message}")
        io.wait(lambda: trial_id in io.outcomes or io.summary is not None,
                60.0 + 20.0 * max_duration, "the trial to end")  # a watchdog, in wall time
        reason = "the task ended the trial" if trial_id in io.outcomes else \
            io.summary.stop_reason
        stopped = io.call(io.stop_trial, Trigger.Request())
        if not stopped.success:
            raise TrialLost(f"the learner did not stop: {stopped.message}")
        # The world goes on (a block in flight) until the task monitor decides.
        io.wait(lambda: trial_id in io.outcomes, io.config.outcome_timeout, "the sim's outcome",
                watch_learner=False)
        io.wait(lambda: io.summary is not None, 10.0, "the learner's trial summary")
        # The verdict can overtake the last states on their way here: the bag is complete,
        # and the same as in process, only with every state up to the verdict's stamp.
        decided = _seconds(io.outcomes[trial_id].header.stamp)
        io.wait(lambda: io.recorded(decided), 10.0,
                "the trial's joint states up to its verdict", watch_learner=False)
        with io.lock:
            io.recorder = None
        return io.outcomes[trial_id], io.summary, reason

    def recover(self) -> None:
        """Stop a stream the learner may still run for a lost trial, then wait for both nodes
        to be back (SessionError when they stay away for ``node_timeout``)."""
        io = self.io
        with io.lock:
            io.recorder = None
        if io.stop_trial.service_is_ready():
            try:
                call(io.stop_trial, Trigger.Request(), 5.0)
            except PeerError:
                pass
        timeout = io.config.node_timeout
        for client in (io.start_trial, io.reset):
            if not client.wait_for_service(timeout_sec=timeout):
                raise SessionError(f"{client.srv_name} did not come back in {timeout:g} s")
        io.refresh_status()
        io.learner_status(timeout)


class HumanLabeller:
    """The runner's Labeller in human label mode: publishes the trial on ``~/pending_label``
    and waits for ``~/label_trial`` (:meth:`answer`, called from the node's service)."""

    def __init__(self, node: Node, cancelled: Callable[[], bool]) -> None:
        self.node = node
        self.cancelled = cancelled
        self.waiting: int | None = None
        self._label: LabelTrial.Request | None = None
        self._event = threading.Event()
        self._pending = node.create_publisher(TrialOutcome, "~/pending_label",
                                              profile(interfaces.STATUS_QOS))

    def label(self, trial_id: int, verdict: Verdict, settings: SessionSettings) -> Label:
        self._label = None
        self._event.clear()
        self.waiting = trial_id
        pending = TrialOutcome(trial_id=trial_id, task=settings.task, robot=verdict.robot,
                               success=verdict.success, label_source="auto",
                               reward=verdict.reward, failure_mode=verdict.failure_mode,
                               note=f"the sim's verdict: {verdict.note}")
        pending.header.stamp = self.node.get_clock().now().to_msg()
        _set_duration(pending, verdict.duration)
        self._pending.publish(pending)
        self.node.get_logger().info(
            f"trial {trial_id} waits for a label on ~/label_trial (the sim says "
            f"{'success' if verdict.success else 'failure'}: {verdict.note})")
        try:
            while not self._event.wait(GRAPH_POLL):
                if self.cancelled():
                    raise TrialLost("the session was cancelled")
        finally:
            self.waiting = None
        label = self._label
        reward = verdict.reward if math.isnan(label.reward) else label.reward
        note = label.note or f"labelled by a person; the sim said: {verdict.note}"
        return Label(label.success, int(label.grade), reward, note, "human")

    def answer(self, request: LabelTrial.Request) -> tuple[bool, str]:
        """A person's label for the waiting trial: (accepted, what happened)."""
        waiting = self.waiting
        if waiting is None:
            return False, "no trial is waiting for a label"
        if request.trial_id != waiting:
            return False, (f"unknown trial id {request.trial_id}: trial {waiting} is the one "
                           "waiting for a label")
        if request.grade not in (-1, 0, 1):
            return False, (f"grade must be -1 (worse), 0 (no change) or +1 (better), got "
                           f"{request.grade}")
        if not (math.isnan(request.reward) or 0.0 <= request.reward <= 1.0):
            return False, f"reward must be in [0, 1] or NaN, got {request.reward}"
        self._label = request
        self.waiting = None
        self._event.set()
        return True, (f"trial {waiting} labelled {'success' if request.success else 'failure'}"
                      f", grade {request.grade:+d}")


def stream_summary(msg: TrialSummary) -> StreamSummary:
    """A TrialSummary message as the runner's :class:`~lff_learner.stream.StreamSummary`."""
    return StreamSummary(msg.commands, msg.skipped_states, msg.duration, msg.mean_exploration,
                         msg.max_exploration, msg.mean_iterations, msg.peak_speed,
                         msg.stop_reason, msg.peak_limit_fraction, msg.bounded_commands,
                         msg.max_excursion, msg.resent_commands, msg.fingerprint)


def outcome_message(data: TrialOutcomeData) -> TrialOutcome:
    """The lff_msgs/TrialOutcome of a labelled trial."""
    msg = TrialOutcome(trial_id=data.trial_id, task=data.task, robot=data.robot,
                       success=data.success, label_source=data.label_source, reward=data.reward,
                       grade=data.grade, bag_path=data.bag_path, note=data.note,
                       failure_mode=data.failure_mode)
    _set_duration(msg, data.duration)
    return msg


def _set_duration(msg: TrialOutcome, seconds: float) -> None:
    msg.duration.sec, msg.duration.nanosec = divmod(_ns(seconds), 1_000_000_000)


def _ns(seconds: float) -> int:
    return int(round(seconds * 1e9))


def _stamp_ns(stamp: Any) -> int:
    return stamp.sec * 1_000_000_000 + stamp.nanosec


def _seconds(duration: Any) -> float:
    return duration.sec + 1e-9 * duration.nanosec
