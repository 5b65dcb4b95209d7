"""The learner node: fits the model from demonstration bags and serves velocities at control rate.

``ros2 run lff_learner learner`` (node name ``learner``; parameters in
:data:`lff_learner.config.LEARNER` and config/learner.yaml). Interface:

- ``~/fit`` (lff_msgs/FitModel): read demonstration bags, select K by BIC, checkpoint, report.
- ``~/query_velocity`` (lff_msgs/QueryVelocity): one velocity for one state.
- ``~/start_trial`` / ``~/stop_trial`` (std_srvs/Trigger): while a trial is active and ``stream``
  is true, every JointState on ``state_topic`` yields one Float64MultiArray on ``command_topic``
  in ``joints`` order (:class:`lff_learner.stream.TrialStream`), until the end rule fires or
  ``~/stop_trial``. The stream's end publishes one zero command and a ``~/trial_summary``
  (lff_msgs/TrialSummary) with the reason.
- ``~/update`` (lff_msgs/UpdateModel): sample-and-merge with a trial bag or an inline trajectory.
- ``~/status`` (lff_msgs/ModelStatus, reliable, transient local): after every change.

What the learner does is :class:`lff_learner.server.ModelServer`'s; this file translates
messages.

Threads and processes: the 500 Hz stream has a node of its own (``_learner_stream``, hidden by
its underscore) served in the main thread by a lean wait loop instead of an executor
(:class:`lff_common.ros.stream_loop.StreamLoop`: rclpy's executors spend more per message
than the stream's own work at 1 kHz). ``~/query_velocity`` is that node's too, under the
learner's name, and is answered in the same loop between states (after the next state when
it would otherwise still be computing when that state is due:
:class:`lff_common.ros.stream_loop.RequestSlot`): a query computing in another
thread would make each state wait for the interpreter's lock. The other services run on the
``learner`` node in two other threads, fits and updates in one (they take up to seconds) and
starting and stopping trials in the other; the work of a fit or an update runs in a worker
process, so that its seconds of EM never hold the interpreter's lock the stream needs.
The interpreter hands its lock between threads every 0.5 ms (instead of 5 ms), which bounds
what the services' threads can delay a command by. ``stream_priority`` > 0 runs the
stream's thread (states and queries) under SCHED_FIFO, and with it the middleware's threads
that receive the states and wake it (:func:`lff_common.realtime.set_stream_priority`); the
other services' threads and the worker keep normal priority.
"""
from __future__ import annotations

import sys
import time
from array import array
from functools import partial
from typing import Callable

from rclpy.callback_groups import MutuallyExclusiveCallbackGroup
from rclpy.executors import MultiThreadedExecutor
from rclpy.node import Node
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray
from std_srvs.srv import Trigger

from lff_common import interfaces
from lff_common.ros.parameters import declare_parameters
from lff_common.ros.qos import profile
from lff_common.ros.startup import run_node, spin_in_thread
from lff_common.realtime import native_threads, set_stream_priority
from lff_common.ros.stream_loop import StreamLoop
from lff_common.worker import Worker
from lff_learner import kernels
from lff_learner.config import LEARNER
from lff_learner.server import Answer, ModelServer, ModelSummary
from lff_learner.stream import StreamSummary
from lff_msgs.msg import ModelStatus, TrialSummary
from lff_msgs.srv import FitModel, QueryVelocity, UpdateModel

_SKIP_LOG_PERIOD = 2.0  # [s] between warnings about joint states that get no command
SWITCH_INTERVAL = 5e-4
"""How often the interpreter hands its lock to another thread [s] (Python's default is 5 ms, a
quarter of a 500 Hz control period)."""


class LearnerNode(Node):
    def __init__(self) -> None:
        super().__init__(LEARNER.node)
        config = declare_parameters(self, LEARNER)
        self.stream_priority: int = config.stream_priority
        # Fits and updates run in a worker process: seconds of EM in a thread of this one
        # would hold the interpreter's lock against the stream (measured: commands seconds late).
        self.worker = Worker()
        self.server = ModelServer(config, self.get_logger(), self.worker.run)
        # The first call of a compiled kernel loads it (0.5 s): not on a trial's first state.
        kernels.warm_up()
        self._last_skip_log = -float("inf")
        self._command = Float64MultiArray()
        self._status_pub = self.create_publisher(ModelStatus, "~/status",
                                                 profile(interfaces.STATUS_QOS))
        self._summary_pub = self.create_publisher(TrialSummary, "~/trial_summary",
                                                  profile(interfaces.STATUS_QOS))
        self.stream_node = Node(f"_{LEARNER.node}_stream", namespace=self.get_namespace(),
                                start_parameter_services=False)
        self._command_pub = self.stream_node.create_publisher(
            Float64MultiArray, config.command_topic, profile(interfaces.SENSOR_DATA))
        self.stream_loop = StreamLoop(self.stream_node, JointState, config.state_topic,
                                      profile(interfaces.SENSOR_DATA), self._on_state)
        self.stream_loop.add_service(QueryVelocity,
                                     f"{self.get_fully_qualified_name()}/query_velocity",
                                     self._on_query)
        self._sequence: int | None = None  # the last state's publication sequence number
        self._trial_dropped = 0
        self._answered = self._dropped = 0
        models, trials = MutuallyExclusiveCallbackGroup(), MutuallyExclusiveCallbackGroup()
        self.create_service(FitModel, "~/fit", self._on_fit, callback_group=models)
        self.create_service(UpdateModel, "~/update", self._on_update, callback_group=models)
        self.create_service(Trigger, "~/start_trial", self._on_start_trial,
                            callback_group=trials)
        self.create_service(Trigger, "~/stop_trial", self._on_stop_trial,
                            callback_group=trials)
        answer = self.server.start_up()
        self._log(answer)
        self._publish_status(answer.message)

    # -- status --------------------------------------------------------------------------------

    def _log(self, answer: Answer) -> None:
        # Two call sites: rclpy refuses one call site logging at two severities.
        if answer.ok:
            self.get_logger().info(answer.message)
        else:
            self.get_logger().error(answer.message)

    def _status(self, message: str) -> ModelStatus:
        s: ModelSummary = self.server.summary(message)
        status = ModelStatus(method=s.method, joints=list(s.joints), fitted=s.fitted,
                             n_components=s.n_components, n_points=s.n_points,
                             total_weight=s.total_weight, log_likelihood=s.log_likelihood,
                             bic=s.bic, n_updates=s.n_updates, message=s.message,
                             checkpoint=s.checkpoint, max_trial_duration=s.max_trial_duration,
                             reward_weighted=s.reward_weighted, merged_bags=list(s.sources),
                             answered_states=self._answered, dropped_states=self._dropped)
        status.header.stamp = self.get_clock().now().to_msg()
        return status

    def _publish_status(self, message: str) -> ModelStatus:
        status = self._status(message)
        self._status_pub.publish(status)
        return status

    def _respond(self, answer: Answer, response):
        """Log, publish the status of a changed model, and fill ok/message/status."""
        self._log(answer)
        response.ok, response.message = answer.ok, answer.message
        response.result = (response.RESULT_DONE if answer.ok else response.RESULT_FAILED
                           if answer.failed else response.RESULT_REFUSED)
        response.status = self._publish_status(answer.message) if answer.ok \
            else self._status(answer.message)
        return response

    # -- services ------------------------------------------------------------------------------

    def _on_fit(self, request: FitModel.Request, response: FitModel.Response
                ) -> FitModel.Response:
        c = self.server.config
        answer = self.server.fit(
            list(request.bag_paths), request.method or c.method,
            list(request.joints) or list(c.joints), request.k_min or c.k_min,
            request.k_max or c.k_max, request.restarts or c.restarts, request.seed,
            request.reward_weighted, list(request.failure_modes) or None)
        return self._respond(answer, response)

    def _on_update(self, request: UpdateModel.Request, response: UpdateModel.Response
                   ) -> UpdateModel.Response:
        answer = self.server.update(
            bag_path=request.bag_path, positions=request.positions, n_joints=request.n_joints,
            dt=request.dt, success=request.success, failure_mode=request.failure_mode,
            reward=request.reward, weight=request.weight)
        return self._respond(answer, response)

    def _on_query(self, request: QueryVelocity.Request,
                  response: QueryVelocity.Response) -> QueryVelocity.Response:
        answer, velocity, info = self.server.query(request.position, request.previous)
        response.ok, response.message = answer.ok, answer.message
        if answer.ok:
            response.velocity = velocity.tolist()
            response.mean_velocity = info.mean_velocity.tolist()
            response.exploration = float(info.exploration)
            response.iterations = int(info.iterations)
        return response

    def _on_start_trial(self, request: Trigger.Request, response: Trigger.Response
                        ) -> Trigger.Response:
        answer = self.server.start_trial(self._skip)
        response.success, response.message = answer.ok, answer.message
        self.get_logger().info(answer.message)
        return response

    def _on_stop_trial(self, request: Trigger.Request, response: Trigger.Response
                       ) -> Trigger.Response:
        with self.server.lock:  # no command of the stream may follow its zero command
            stream = self.server.stream
            running = stream is not None and stream.ended is None
            answer, summary = self.server.stop_trial()
            if running:  # the end rule has not ended it: end it here
                self._end_stream(summary)
        response.success, response.message = answer.ok, answer.message
        self.get_logger().info(answer.message)
        return response

    # -- the 500 Hz path -----------------------------------------------------------------------

    def _on_state(self, msg: JointState, info: dict) -> None:
        server = self.server
        if server.stream is None or not server.config.stream:
            self._sequence = None
            return  # between trials: no lock, nothing to do
        # A gap in the publisher's sequence numbers is states DDS dropped before this
        # callback saw them (a full queue): they got no command and are counted.
        sequence = info.get("publication_sequence_number")
        if sequence is not None and self._sequence is not None and sequence > self._sequence:
            self._trial_dropped += sequence - self._sequence - 1
        self._sequence = sequence
        with server.lock:
            stream = server.stream
            if stream is None or stream.ended is not None:
                return
            stamp = msg.header.stamp
            velocity = stream.command(msg.name, msg.position, stamp.sec * 1_000_000_000
                                      + stamp.nanosec)
            if velocity is not None:
                command = array("d")
                command.frombytes(velocity.tobytes())
                self._command.data = command
                self._command_pub.publish(self._command)
                self._answered += 1
            if stream.ended is not None:
                self._end_stream(stream.summary)
                self.get_logger().info(f"trial stream ended: {stream.ended}")

    def _end_stream(self, summary: StreamSummary) -> None:
        """Leave the robot still (the last command a controller holds is zero) and say what
        the trial's stream did."""
        model = self.server.model
        self._command.data = array("d", bytes(8 * model.n_dims))
        self._command_pub.publish(self._command)
        dropped, self._trial_dropped = self._trial_dropped, 0
        self._dropped += dropped
        msg = TrialSummary(commands=summary.commands, skipped_states=summary.skipped_states,
                           dropped_states=dropped, stop_reason=summary.stop_reason,
                           duration=summary.duration,
                           mean_exploration=summary.mean_exploration,
                           max_exploration=summary.max_exploration,
                           mean_iterations=summary.mean_iterations,
                           peak_speed=summary.peak_speed,
                           peak_limit_fraction=summary.peak_limit_fraction,
                           bounded_commands=summary.bounded_commands,
                           max_excursion=summary.max_excursion,
                           resent_commands=summary.resent_commands,
                           fingerprint=summary.fingerprint)
        msg.header.stamp = self.get_clock().now().to_msg()
        self._summary_pub.publish(msg)
        self._publish_status(f"trial ended: {summary.stop_reason}")

    def _skip(self, describe: Callable[[], str]) -> None:
        """A joint state that got no command: logged at most every 2 s."""
        now = time.monotonic()
        if now - self._last_skip_log > _SKIP_LOG_PERIOD:
            self._last_skip_log = now
            stream = self.server.stream
            self.get_logger().warning(
                f"joint state {describe()} (expected joints {', '.join(stream.joints)}): no "
                f"command sent ({stream.skipped} skipped so far)")


def _spin(node: LearnerNode, threads_before: set[int]) -> None:
    """Serve the stream in this thread and the other services in two others.

    ``threads_before``: :func:`lff_common.realtime.native_threads` before the node was made;
    the native threads that are new since are the middleware's.
    """
    middleware = native_threads() - threads_before
    services = MultiThreadedExecutor(num_threads=2)
    services.add_node(node)
    thread = spin_in_thread(services, "learner_services")
    # After the services' thread has started (it and the threads it starts stay at normal
    # priority), the stream's thread and the middleware's.
    done, scheduling = set_stream_priority(node.stream_priority, middleware)
    if scheduling:
        (node.get_logger().info if done else node.get_logger().warning)(
            f"stream thread: {scheduling}")
    try:
        node.stream_loop.spin()
    except KeyboardInterrupt:
        pass
    finally:
        services.shutdown()
        thread.join(5.0)
        node.worker.close()
        node.stream_loop.destroy()
        node.stream_node.destroy_node()


def main(args: list[str] | None = None) -> None:
    sys.setswitchinterval(SWITCH_INTERVAL)
    sys.exit(run_node(LEARNER.node, LearnerNode, args,
                      spinner=partial(_spin, threads_before=native_threads())))
