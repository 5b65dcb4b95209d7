"""The trial manager: runs learning sessions over DDS (000 Algorithm 1).

``ros2 run lff_learner trial_manager`` (node name ``trial_manager``). A session fits the learner
from demonstration bags, then per trial: resets the sim, starts the learner's stream, lets the
sim run until its task monitor ends the trial, the commanded speed falls to near zero or 1.5 x the
longest demonstration passes, stops the stream, waits for the sim's outcome, records the trial
(joint states, commands, label, outcome) into its own bag in the session directory, labels it
(the sim's verdict, or a person through ``~/label_trial``), updates the learner (sample-and-merge)
and publishes the labelled lff_msgs/TrialOutcome on ``~/trial_outcome``; until the first success
or the trial budget is spent. Sessions come from the ``~/run_session`` action
(lff_msgs/action/RunSession) or, with ``autostart:=true``, from the parameters alone.

Resumable: a trial's bag is complete only once it holds its label and outcome. Restarting a
session on its directory discards a trial that was in progress, brings the learner up to date
(its checkpoint, or a fit plus the updates of every completed trial) and continues with the next
trial. A learner or sim that goes away mid-trial costs that trial only: it is discarded, the
manager waits for the node to come back and runs the trial again.

Threads: the session runs in the action's execute callback (a multi-threaded executor serving
the user-facing node: action, ``~/label_trial``); the 500 Hz recording, the outcome and the
learner's status arrive on a second, internal node spun by its own single-threaded executor
(rclpy's multi-threaded executor cannot keep up with 500 Hz topics).
"""
from __future__ import annotations

import math
import os
import sys
import threading
import time
from pathlib import Path
from typing import Any, Callable

import rclpy
from rclpy.action import ActionServer, CancelResponse, GoalResponse
from rclpy.callback_groups import ReentrantCallbackGroup
from rclpy.executors import ExternalShutdownException, MultiThreadedExecutor, \
    SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray
from std_srvs.srv import Trigger

from lff_msgs.action import RunSession
from lff_msgs.msg import ModelStatus, TrialOutcome, TrialSummary
from lff_msgs.srv import FitModel, LabelTrial, ResetSim, UpdateModel
from lff_teach.bags import (DEMO_INFO_TOPIC, DEMO_INFO_TYPE, FLOAT64_MULTI_ARRAY_TYPE,
                            JOINT_STATE_TYPE, JOINT_STATES_TOPIC, QOS_LATCHED,
                            QOS_SENSOR_DATA, TRIAL_OUTCOME_TOPIC, TRIAL_OUTCOME_TYPE,
                            BagError, BagRecorder, DemoInfoData, TrialOutcomeData,
                            demo_info_message, header_stamp_ns, trial_outcome_message)
from lff_teach.nodes.oneshot import start_node
from lff_teach.nodes.parameters import declare_table, parameter_value

from lff_learner.model import METHODS
from lff_learner.nodes.learner import STATUS_QOS
from lff_learner.session import (LABEL_MODES, SessionDirectory, SessionSettings, TrialRecord,
                                 update_reward)

PARAMETERS: dict[str, tuple[Any, str]] = {
    "task": ("flipup", "task of the sessions run from parameters: flipup | basket | nao_basket"),
    "robot": ("", "robot of the task, stored in trial bags; empty: the sim's report"),
    "demo_bags": (Parameter.Type.STRING_ARRAY,
                  "demonstration bags; empty: every bag under <bags_dir>/<task>/"),
    "bags_dir": ("", "where the shipped demonstrations are; empty: $LFF_ROOT/bags"),
    "method": ("dmm", "learner method: dmm | mean | balanced"),
    "max_trials": (20, "trial budget of a session"),
    "label_mode": ("auto", "auto (the sim's task monitor) | human (~/label_trial)"),
    "reward_mode": (False, "reward-weighted fit and updates (000 Sect. 4.3)"),
    "seed": (0, "session seed: the learner's fit and the sim's trial resets"),
    "session_dir": ("", "directory of the trial bags; an existing session there is resumed; "
                        "empty: ~/.ros/lff_sessions/<task>_<method>_seed<seed>"),
    "autostart": (False, "run one session from these parameters at start-up, then exit "
                         "(status 0 on success, 1 on failure, 2 when it could not run)"),
    "learner": ("/learner", "the learner node's name"),
    "sim": ("/sim_bridge", "the sim bridge node's name"),
    "state_topic": ("/joint_states", "joint states recorded into the trial bags"),
    "command_topic": ("/velocity_controller/commands", "commands recorded and watched"),
    "outcome_topic": ("/lff/trial_outcome", "the sim's automatic TrialOutcome"),
    "outcome_timeout": (30.0, "wall time to wait for the sim's outcome after the stream [s]"),
    "node_timeout": (120.0, "wall time to wait for a learner or sim that went away [s]"),
}
# What a trial bag records must be every state: the update learns from it, and one state
# missing makes a DDS session differ from the same session in process. DDS threads queue the
# samples while this node's Python is busy (a bag chunk being compressed takes milliseconds, a
# lockstep sim publishes ~3000 states/s), so the queue is deep; best effort, so that any
# /joint_states publisher matches (a reliable reader would not hear a sensor-data publisher).
# A bag is closed only once the state at the verdict is in (TrialManager._stream).
RECORD_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=2000,
                        reliability=ReliabilityPolicy.BEST_EFFORT)
_POLL = 0.05  # [s] how often a waiting session checks for cancellation and lost nodes
# [s] a node absent from the graph this long has gone: Fast DDS's graph can miss a live node
# for a moment under load, and a killed one leaves it within its 3 s lease
_GONE_AFTER = 1.5
_MAX_LOSSES = 10  # the same trial lost this many times in a row ends the session


class TrialLost(Exception):
    """A trial could not finish (a node went away, a reset failed); it is run again."""


class SessionError(Exception):
    """A session cannot go on (bad goal, demonstrations that do not fit, ...)."""


class _Io:
    """The internal node: recording, outcomes, learner status and the service clients."""

    def __init__(self, manager: "TrialManager") -> None:
        self.node = Node("_trial_manager_io")  # hidden: a leading underscore
        self.lock = threading.Lock()
        self.recorder: BagRecorder | None = None
        self.recorded_until: float | None = None  # stamp of the last state recorded
        self.sim_time = 0.0
        self.outcomes: dict[int, TrialOutcome] = {}
        self.status: ModelStatus | None = None
        self.summary: TrialSummary | None = None
        self.wake = threading.Event()
        p = manager.param
        n = self.node
        self.command_topic = p("command_topic")
        n.create_subscription(JointState, p("state_topic"), self._on_state, RECORD_QOS,
                              raw=True)
        n.create_subscription(Float64MultiArray, p("command_topic"), self._on_command,
                              RECORD_QOS, raw=True)
        n.create_subscription(TrialOutcome, p("outcome_topic"), self._on_outcome, 10)
        learner, sim = p("learner").rstrip("/"), p("sim").rstrip("/")
        self._status_topic = f"{learner}/status"
        self._status_sub = n.create_subscription(ModelStatus, self._status_topic,
                                                 self._on_status, STATUS_QOS)
        n.create_subscription(TrialSummary, f"{learner}/trial_summary", self._on_summary,
                              STATUS_QOS)
        self.fit = n.create_client(FitModel, f"{learner}/fit")
        self.update = n.create_client(UpdateModel, f"{learner}/update")
        self.start_trial = n.create_client(Trigger, f"{learner}/start_trial")
        self.stop_trial = n.create_client(Trigger, f"{learner}/stop_trial")
        self.reset = n.create_client(ResetSim, f"{sim}/reset")
        self.learner_name, self.sim_name = learner, sim

    # callbacks (the io executor's thread)

    def _on_state(self, data: bytes) -> None:
        stamp = header_stamp_ns(data)  # ~3000 states/s in lockstep: no decoding
        t = 1e-9 * stamp
        with self.lock:
            self.sim_time = t
            # A lockstep sim waiting for its first command publishes its state again.
            if self.recorder is not None and t != self.recorded_until:
                self.recorder.write(JOINT_STATES_TOPIC, stamp, data)
                self.recorded_until = t

    def _on_command(self, data: bytes) -> None:
        with self.lock:
            if self.recorder is not None:
                self.recorder.write(self.command_topic, _ns(self.sim_time), data)

    def _on_outcome(self, msg: TrialOutcome) -> None:
        with self.lock:
            self.outcomes[msg.trial_id] = msg
        self.wake.set()

    def _on_status(self, msg: ModelStatus) -> None:
        self.status = msg

    def _on_summary(self, msg: TrialSummary) -> None:
        self.summary = msg
        self.wake.set()

    def refresh_status(self) -> None:
        """Subscribe to the learner's status afresh: transient local hands a new subscription
        the current status, e.g. that of a learner that restarted and resumed."""
        self.status = None
        self.node.destroy_subscription(self._status_sub)
        self._status_sub = self.node.create_subscription(ModelStatus, self._status_topic,
                                                         self._on_status, STATUS_QOS)

    def node_names(self) -> set[str]:
        """The fully qualified names of the nodes in the graph now."""
        return {f"{ns.rstrip('/')}/{node}" for node, ns in
                self.node.get_node_names_and_namespaces()}


class TrialManager(Node):
    def __init__(self) -> None:
        super().__init__("trial_manager")
        declare_table(self, PARAMETERS)
        self.io = _Io(self)
        self._io_executor = SingleThreadedExecutor()
        self._io_executor.add_node(self.io.node)
        self._io_thread = threading.Thread(target=_spin, args=(self._io_executor,), daemon=True)
        self._io_thread.start()
        group = ReentrantCallbackGroup()
        self._outcome_pub = self.create_publisher(TrialOutcome, "~/trial_outcome", 10)
        self._pending_pub = self.create_publisher(TrialOutcome, "~/pending_label", STATUS_QOS)
        self.create_service(LabelTrial, "~/label_trial", self._on_label, callback_group=group)
        self._busy = threading.Lock()
        self._waiting_label: int | None = None
        self._label: LabelTrial.Request | None = None
        self._label_event = threading.Event()
        self._cancel: Callable[[], bool] = lambda: False
        # trials the learner refused to merge (one that never moved, say): recorded, skipped
        self._unmergeable: set[str] = set()
        ActionServer(self, RunSession, "~/run_session", execute_callback=self._execute,
                     goal_callback=self._on_goal, cancel_callback=lambda _g: CancelResponse.ACCEPT,
                     callback_group=group)
        self.get_logger().info("trial manager ready: send a ~/run_session goal"
                               if not self.param("autostart") else
                               "trial manager: running a session from parameters")

    def param(self, name: str) -> Any:
        return parameter_value(self, name)

    def shutdown(self) -> None:
        self._io_executor.shutdown()
        self._io_thread.join(5.0)
        self.io.node.destroy_node()

    # -- the action ----------------------------------------------------------------------

    def _on_goal(self, goal: RunSession.Goal) -> GoalResponse:
        if self._busy.locked():
            self.get_logger().warning("a session is already running: goal rejected")
            return GoalResponse.REJECT
        return GoalResponse.ACCEPT

    def _execute(self, goal_handle) -> RunSession.Result:
        self._cancel = lambda: goal_handle.is_cancel_requested
        result = self.run(goal_handle.request, goal_handle.publish_feedback)
        if goal_handle.is_cancel_requested:
            goal_handle.canceled()
        elif result.message.startswith("session failed"):
            goal_handle.abort()
        else:
            goal_handle.succeed()
        return result

    # -- ~/label_trial -------------------------------------------------------------------

    def _on_label(self, request: LabelTrial.Request, response: LabelTrial.Response
                  ) -> LabelTrial.Response:
        waiting = self._waiting_label
        if waiting is None:
            response.ok, response.message = False, "no trial is waiting for a label"
        elif request.trial_id != waiting:
            response.ok = False
            response.message = (f"unknown trial id {request.trial_id}: trial {waiting} is the "
                                "one waiting for a label")
        elif request.grade not in (-1, 0, 1):
            response.ok = False
            response.message = (f"grade must be -1 (worse), 0 (no change) or +1 (better), got "
                                f"{request.grade}")
        elif not (math.isnan(request.reward) or 0.0 <= request.reward <= 1.0):
            response.ok = False
            response.message = f"reward must be in [0, 1] or NaN, got {request.reward}"
        else:
            self._label = request
            self._waiting_label = None
            self._label_event.set()
            response.ok = True
            response.message = (f"trial {waiting} labelled "
                                f"{'success' if request.success else 'failure'}, grade "
                                f"{request.grade:+d}")
        self.get_logger().info(f"~/label_trial: {response.message}")
        return response

    # -- sessions ------------------------------------------------------------------------

    def settings_for(self, goal: RunSession.Goal) -> tuple[SessionSettings, SessionDirectory,
                                                           int]:
        task = goal.task or self.param("task")
        method = goal.method or self.param("method")
        if method not in METHODS:
            raise SessionError(f"method must be one of {', '.join(METHODS)}, got {method!r}")
        label_mode = goal.label_mode or self.param("label_mode")
        if label_mode not in LABEL_MODES:
            raise SessionError(f"label_mode must be one of {', '.join(LABEL_MODES)}, got "
                               f"{label_mode!r}")
        seed = goal.seed or self.param("seed")
        bags = list(goal.demo_bags) or list(self.param("demo_bags")) or self._shipped(task)
        bags = [str(Path(b).expanduser().resolve()) for b in bags]
        missing = [b for b in bags if not Path(b).exists()]
        if missing:
            raise SessionError(f"demonstration bag(s) not found: {', '.join(missing)}")
        directory = goal.session_dir or self.param("session_dir") or \
            f"~/.ros/lff_sessions/{task}_{method}_seed{seed}"
        max_trials = goal.max_trials or self.param("max_trials")
        settings = SessionSettings(task=task, method=method, demo_bags=tuple(bags), seed=seed,
                                   label_mode=label_mode,
                                   reward_mode=bool(goal.reward_mode or
                                                    self.param("reward_mode")))
        return settings, SessionDirectory(Path(directory)), max_trials

    def _shipped(self, task: str) -> list[str]:
        root = self.param("bags_dir") or (Path(os.environ["LFF_ROOT"]) / "bags"
                                          if "LFF_ROOT" in os.environ else None)
        if root is None:
            raise SessionError("no demo_bags given and neither bags_dir nor $LFF_ROOT is set")
        bags = sorted(str(p.parent) for p in (Path(root) / task).glob("*/metadata.yaml"))
        if not bags:
            raise SessionError(f"no demonstration bags under {Path(root) / task}")
        return bags

    def run(self, goal: RunSession.Goal, feedback: Callable[[Any], None]) -> RunSession.Result:
        """Run (or resume) one session; never raises."""
        result = RunSession.Result()
        if not self._busy.acquire(blocking=False):
            result.message = "session failed: another session is running"
            return result
        try:
            settings, directory, max_trials = self.settings_for(goal)
            self._session(settings, directory, max_trials, result, feedback)
        except (SessionError, ValueError, OSError, BagError) as exc:
            result.message = f"session failed: {exc}"
            self.get_logger().error(result.message)
        finally:
            self._busy.release()
        return result

    def _session(self, settings: SessionSettings, directory: SessionDirectory, max_trials: int,
                 result: RunSession.Result, feedback: Callable[[Any], None]) -> None:
        log = self.get_logger()
        resumed = directory.open(settings)
        for partial in directory.discard_partials():
            log.warning(f"{partial.name}: a trial was interrupted there; discarded, it runs "
                        "again")
        records = directory.completed()
        log.info(f"{'resuming' if resumed else 'starting'} session {directory.path}: "
                 f"{settings.task}, {settings.method}, {len(settings.demo_bags)} demonstrations,"
                 f" {len(records)} trials done, budget {max_trials}")
        trial_id = len(records) + 1
        losses = 0
        while not any(r.success for r in records) and trial_id <= max_trials:
            if self._cancel():
                break
            try:
                self._sync_learner(settings, records)
                record, exploration = self._trial(trial_id, settings, directory)
            except TrialLost as exc:
                losses += 1
                if losses >= _MAX_LOSSES:
                    raise SessionError(f"trial {trial_id} was lost {losses} times in a row, "
                                       f"last: {exc}") from exc
                log.warning(f"{exc}: trial {trial_id} is discarded if it had started, and runs "
                            "(again) once the nodes are back")
                self._end_lost_trial()
                self._wait_for_nodes()
                continue
            losses = 0
            records.append(record)
            fb = RunSession.Feedback(trial_id=trial_id, success=record.success,
                                     reward=record.reward, exploration=exploration,
                                     duration=record.duration, failure_mode=record.failure_mode,
                                     bag_path=record.bag_path, state="trial done")
            feedback(fb)
            trial_id += 1
        if not any(r.success for r in records) and records and not self._cancel():
            try:
                self._sync_learner(settings, records)  # the last failure is merged too
            except TrialLost as exc:
                log.warning(f"the last trial is not merged yet ({exc}); a resumed session "
                            "merges it")
        self._plot(settings, directory, records)
        first = next((r.trial_id for r in records if r.success), 0)
        result.success = first > 0
        result.trials = len(records)
        result.first_success = first
        result.bag_paths = [r.bag_path for r in records]
        result.message = (f"success at trial {first} of {settings.task} ({settings.method}); "
                          f"bags in {directory.path}" if first else
                          f"no success in {len(records)} trials of {settings.task} "
                          f"({settings.method}); bags in {directory.path}")
        if self._cancel():
            result.message = f"cancelled after {len(records)} trials; bags in {directory.path}"
        log.info(result.message)

    # -- the learner's model -------------------------------------------------------------

    def _sync_learner(self, settings: SessionSettings, records: list[TrialRecord]) -> None:
        """Bring the learner to "demos + every completed failed trial merged", by updates from
        its current model when it holds a prefix of that, else by a fit and the updates."""
        io = self.io
        status = self._learner_status()
        wanted = list(settings.demo_bags) + [r.bag_path for r in records if not r.success
                                             and r.bag_path not in self._unmergeable]
        have = list(status.merged_bags) if status is not None and status.fitted else []
        n_demos = len(settings.demo_bags)
        if not (status is not None and status.fitted and status.method == settings.method
                and len(have) >= n_demos and have == wanted[:len(have)]
                and status.reward_weighted == settings.reward_mode):
            reply = self._call(io.fit, FitModel.Request(
                bag_paths=list(settings.demo_bags), method=settings.method, seed=settings.seed,
                reward_weighted=settings.reward_mode), timeout=300.0)
            if not reply.ok:
                raise SessionError(reply.message)
            self.get_logger().info(reply.message)
            io.status = reply.status
            have = list(reply.status.merged_bags)
        todo = [r for r in records if not r.success and r.bag_path not in self._unmergeable
                ][len(have) - n_demos:]
        for record in todo:
            reply = self._call(io.update, UpdateModel.Request(
                bag_path=record.bag_path, success=record.success,
                failure_mode=record.failure_mode,
                reward=update_reward(record.reward) if settings.reward_mode else math.nan,
                weight=record.weight))
            if not reply.ok:  # the learner keeps its model; the trial stays recorded
                self._unmergeable.add(record.bag_path)
                self.get_logger().warning(f"trial {record.trial_id} is not merged: "
                                          f"{reply.message}")
                continue
            self.get_logger().info(reply.message)
            io.status = reply.status

    def _learner_status(self, timeout: float = 30.0) -> ModelStatus | None:
        deadline = time.monotonic() + timeout
        while self.io.status is None and time.monotonic() < deadline:
            time.sleep(_POLL)
        return self.io.status

    # -- one trial -----------------------------------------------------------------------

    def _trial(self, trial_id: int, settings: SessionSettings, directory: SessionDirectory
               ) -> tuple[TrialRecord, float]:
        io, log = self.io, self.get_logger()
        status = self._learner_status()
        if status is None or not status.fitted:
            raise TrialLost("the learner has no model")
        reset = self._call(io.reset, ResetSim.Request(
            task=settings.task, seed=settings.seed * 1000 + trial_id, trial_id=trial_id))
        if not reset.ok:
            raise SessionError(f"the sim refused the reset: {reset.message}")
        bag = directory.trial_bag(trial_id)
        recorder = BagRecorder(bag, overwrite=False)
        recorder.add_topic(JOINT_STATES_TOPIC, JOINT_STATE_TYPE, qos=QOS_SENSOR_DATA)
        recorder.add_topic(self.param("command_topic"), FLOAT64_MULTI_ARRAY_TYPE,
                           qos=QOS_SENSOR_DATA)
        recorder.add_topic(DEMO_INFO_TOPIC, DEMO_INFO_TYPE, qos=QOS_LATCHED)
        recorder.add_topic(TRIAL_OUTCOME_TOPIC, TRIAL_OUTCOME_TYPE, qos=QOS_LATCHED)
        try:
            outcome, summary, reason = self._stream(trial_id, status.max_trial_duration,
                                                    recorder)
            label = self._label_trial(trial_id, outcome, settings)
        except BaseException:
            with io.lock:
                io.recorder = None
            recorder.abort()
            raise
        success, grade, reward, note, source = label
        duration = _seconds(outcome.duration)
        robot = self.param("robot") or outcome.robot or "unknown"
        joints = tuple(status.joints)
        info = DemoInfoData(task=settings.task, robot=robot, joints=joints, labelled=True,
                            success=success,
                            failure_mode="" if success else outcome.failure_mode,
                            reward=reward, demonstrator=f"{settings.method} learner",
                            kind="trial", note=note)
        final = TrialOutcomeData(trial_id=trial_id, task=settings.task, robot=robot,
                                 success=success, label_source=source, reward=reward,
                                 grade=grade, duration=duration, bag_path=str(bag), note=note,
                                 failure_mode=info.failure_mode,
                                 # the sim time of the verdict: what the trial's motion is
                                 # up to (lff_learner.demos reads no state after it)
                                 stamp=_seconds(outcome.header.stamp))
        end_ns = _ns(io.sim_time)
        recorder.write_message(DEMO_INFO_TOPIC, end_ns, demo_info_message(info))
        recorder.write_message(TRIAL_OUTCOME_TOPIC, end_ns, trial_outcome_message(final))
        recorder.close()
        self._outcome_pub.publish(_outcome_msg(final))
        record = TrialRecord(trial_id=trial_id, bag_path=str(bag), success=success,
                             failure_mode=info.failure_mode, reward=reward, grade=grade,
                             label_source=source, duration=duration, note=note)
        log.info(f"trial {trial_id}: {'SUCCESS' if success else 'failure'}"
                 f"{' (' + info.failure_mode + ')' if info.failure_mode else ''}, reward "
                 f"{reward:.3f}, exploration {summary.mean_exploration:.3f}, {duration:.2f} s; "
                 f"stream stopped: {reason}; bag {bag}")
        return record, summary.mean_exploration

    def _stream(self, trial_id: int, max_duration: float, recorder: BagRecorder
                ) -> tuple[TrialOutcome, TrialSummary, str]:
        """Stream one trial and wait for its outcome; the recorder stays open.

        The learner ends its own stream by the end rule (001: the commanded speed near zero,
        or 1.5 x the longest demonstration), in the states' time, so a lockstep trial is
        deterministic; the manager stops it early when the task has already decided."""
        io = self.io
        with io.lock:
            io.outcomes.pop(trial_id, None)
            io.recorder, io.recorded_until = recorder, None
        io.summary = None
        io.wake.clear()
        started = self._call(io.start_trial, Trigger.Request())
        if not started.success:
            raise TrialLost(f"the learner refused to start: {started.message}")
        limit = time.monotonic() + 60.0 + 20.0 * max_duration  # a watchdog, in wall time
        self._wait(lambda: trial_id in io.outcomes or io.summary is not None, limit,
                   "the trial to end")
        reason = "the task ended the trial" if trial_id in io.outcomes else \
            io.summary.stop_reason
        stopped = self._call(io.stop_trial, Trigger.Request())
        if not stopped.success:
            raise TrialLost(f"the learner did not stop: {stopped.message}")
        # The world goes on (a block in flight) until the task monitor decides.
        self._wait(lambda: trial_id in io.outcomes,
                   time.monotonic() + self.param("outcome_timeout"), "the sim's outcome",
                   watch_learner=False)
        self._wait(lambda: io.summary is not None, time.monotonic() + 10.0,
                   "the learner's trial summary")
        # The verdict can overtake the last states on their way here: the bag is complete,
        # and the same as in process, only with every state up to the verdict's stamp.
        decided = _seconds(io.outcomes[trial_id].header.stamp)
        self._wait(lambda: (io.recorded_until or 0.0) >= decided - 1e-9,
                   time.monotonic() + 10.0, "the trial's joint states up to its verdict",
                   watch_learner=False)
        with io.lock:
            io.recorder = None
        return io.outcomes[trial_id], io.summary, reason

    def _wait(self, done: Callable[[], bool], deadline: float, what: str,
              watch_learner: bool = True) -> None:
        io = self.io
        last_check = 0.0
        watched = {io.sim_name: "sim"}
        if watch_learner:
            watched[io.learner_name] = "learner"
        missing_since: dict[str, float] = {}
        while not done():
            now = time.monotonic()
            if now > deadline:
                raise TrialLost(f"timed out waiting for {what}")
            if self._cancel():
                raise TrialLost("the session was cancelled")
            if now - last_check > 0.25:
                last_check = now
                present = io.node_names()
                for name, role in watched.items():
                    if name in present:
                        missing_since.pop(name, None)
                    elif now - missing_since.setdefault(name, now) >= _GONE_AFTER:
                        raise TrialLost(f"the {role} {name} went away")
            io.wake.wait(_POLL)
            io.wake.clear()

    def _label_trial(self, trial_id: int, outcome: TrialOutcome, settings: SessionSettings
                     ) -> tuple[bool, int, float, str, str]:
        """(success, grade, reward, note, label source) of a finished trial."""
        sim_reward = outcome.reward
        if settings.label_mode == "auto":
            return outcome.success, 0, sim_reward, outcome.note, "auto"
        self._label = None
        self._label_event.clear()
        self._waiting_label = trial_id
        pending = TrialOutcome()
        pending.header.stamp = self.get_clock().now().to_msg()
        pending.trial_id, pending.task, pending.robot = trial_id, outcome.task, outcome.robot
        pending.success, pending.label_source = outcome.success, "auto"
        pending.reward, pending.failure_mode = sim_reward, outcome.failure_mode
        pending.note = f"the sim's verdict: {outcome.note}"
        pending.duration = outcome.duration
        self._pending_pub.publish(pending)
        self.get_logger().info(f"trial {trial_id} waits for a label on ~/label_trial (the sim "
                               f"says {'success' if outcome.success else 'failure'}: "
                               f"{outcome.note})")
        try:
            while not self._label_event.wait(_POLL):
                if self._cancel():
                    raise TrialLost("the session was cancelled")
        finally:
            self._waiting_label = None
        label = self._label
        reward = sim_reward if math.isnan(label.reward) else label.reward
        note = label.note or f"labelled by a person; the sim said: {outcome.note}"
        return label.success, int(label.grade), reward, note, "human"

    # -- helpers -------------------------------------------------------------------------

    def _call(self, client: Any, request: Any, timeout: float = 30.0) -> Any:
        """A blocking service call from the session thread (the io executor answers).

        A server that is not there within ``node_timeout``, goes away while the call is in
        flight (its participant's lease ends) or does not answer in ``timeout`` raises
        TrialLost: the session waits for the node and runs the trial again.
        """
        if not client.wait_for_service(timeout_sec=self.param("node_timeout")):
            raise TrialLost(f"service {client.srv_name} is not available")
        done = threading.Event()
        future = client.call_async(request)
        future.add_done_callback(lambda _f: done.set())
        deadline = time.monotonic() + timeout
        while not done.wait(_POLL):
            if time.monotonic() > deadline or not client.service_is_ready():
                client.remove_pending_request(future)
                raise TrialLost(f"no reply from {client.srv_name}" +
                                ("" if client.service_is_ready() else ": the server went away"))
        if future.result() is None:
            raise TrialLost(f"no reply from {client.srv_name}")
        return future.result()

    def _end_lost_trial(self) -> None:
        """Stop a stream the learner may still run for a lost trial, so that the trial can
        start again; a learner that is gone has none."""
        io = self.io
        with io.lock:
            io.recorder = None
        if io.stop_trial.service_is_ready():
            try:
                self._call(io.stop_trial, Trigger.Request(), timeout=5.0)
            except TrialLost:
                pass

    def _wait_for_nodes(self) -> None:
        io = self.io
        for client in (io.start_trial, io.reset):
            if not client.wait_for_service(timeout_sec=self.param("node_timeout")):
                raise SessionError(f"{client.srv_name} did not come back in "
                                   f"{self.param('node_timeout'):g} s")
        io.refresh_status()
        self._learner_status(self.param("node_timeout"))

    def _plot(self, settings: SessionSettings, directory: SessionDirectory,
              records: list[TrialRecord]) -> None:
        from lff_learner.plotting import plot_session
        try:
            plot_session(list(settings.demo_bags), records, directory.plot_path,
                         title=f"{settings.task}, {settings.method}")
            self.get_logger().info(f"plot of the session: {directory.plot_path}")
        except (BagError, ValueError, OSError) as exc:
            self.get_logger().warning(f"no plot of the session: {exc}")


def _spin(executor: Any) -> None:
    """Spin until the executor or the context shuts down (Ctrl-C shuts the context)."""
    try:
        executor.spin()
    except ExternalShutdownException:
        pass


def _ns(seconds: float) -> int:
    return int(round(seconds * 1e9))


def _seconds(duration: Any) -> float:
    return duration.sec + 1e-9 * duration.nanosec


def _outcome_msg(data: TrialOutcomeData) -> TrialOutcome:
    msg = TrialOutcome(trial_id=data.trial_id, task=data.task, robot=data.robot,
                       success=data.success, label_source=data.label_source, reward=data.reward,
                       grade=data.grade, bag_path=data.bag_path, note=data.note,
                       failure_mode=data.failure_mode)
    msg.duration.sec = int(data.duration)
    msg.duration.nanosec = int(round((data.duration - int(data.duration)) * 1e9))
    return msg


def main(args: list[str] | None = None) -> None:
    rclpy.init(args=args)
    node = start_node("trial_manager", TrialManager)
    if node is None:
        sys.exit(2)
    executor = MultiThreadedExecutor(num_threads=3)
    executor.add_node(node)
    spinner = threading.Thread(target=_spin, args=(executor,), daemon=True)
    spinner.start()
    status = 0
    try:
        if node.param("autostart"):
            result = node.run(RunSession.Goal(), lambda fb: None)
            print(result.message, flush=True)
            status = 0 if result.success else (2 if result.message.startswith(
                "session failed") else 1)
        else:
            spinner.join()
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        executor.shutdown()
        spinner.join(5.0)
        node.shutdown()
        node.destroy_node()
        rclpy.try_shutdown()
    sys.exit(status)
