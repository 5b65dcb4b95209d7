"""The teach node: records demonstrations into bags (``ros2 run lff_teach teach``).

Node ``teach``; parameters in config/teach.yaml. Services ``~/start`` (lff_msgs/StartDemo),
``~/stop`` (StopDemo) and ``~/label`` (LabelDemo); ``teach_ctl`` calls them from the shell and
``interactive:=true`` reads commands from stdin (:mod:`lff_teach.teach_prompt`).

A take's bounds are stamps, not the moments its requests are handled: the node takes a request
before the states still queued for it, so under load a stop could come before the take's last
states and a start before the last states of the trial before. ``StartDemo.from_stamp_ns``
(the sim's reset stamp) leaves out states stamped earlier (kinesthetic and device takes; a
device take's states are the tracked poses); ``StopDemo.until_stamp_ns`` (the
take's last state) makes the stop wait until that state is recorded, at most ``stop_timeout``
seconds, before it closes the bag. The wait does not block the executor (the stop's callback is
a coroutine), so the states go on being recorded meanwhile; a take that misses its first or last
state, or has a stamp gap, is kept and the reply says so (:mod:`lff_teach.teach_session`).

- kinesthetic: subscribes ``state_topic`` (sensor_msgs/JointState, raw CDR, depth 1000: 2 s at
  500 Hz) and records every message byte for byte.
- skeleton: subscribes ``skeleton_topic`` (lff_msgs/Skeleton), publishes each usable frame
  mapped to NAO right-arm joints on ``view_topic`` (JointState), and records raw frames, mapped
  angles and, at stop, the refined RShoulderPitch throw.

The recording subscriptions (``state_topic`` and ``action_topic``, or ``pose_topic`` in device
mode) are reliable when every publisher on the topic offers reliable, so that a sample lost
under load is resent, and best effort otherwise, so that a best-effort publisher still matches
(:func:`~lff_common.ros.qos.recording_qos`, like rosbag2's adaptive QoS). The choice is made
again once a second between takes, never at ``~/start`` nor during a take: a subscription made
anew drops what the old one still held and hears nothing until the publishers have matched it,
so a sim started after this node is heard reliably from well before the take; the log says what
was chosen and why ("recording /joint_states reliable: 1 publisher, all reliable"). With no
publisher on the topic it stays best effort. A take that lost its first states to a change just
before it (a sim that came up within a second of the start) is incomplete by its stamps, and
the stop says so.

What goes into a bag, how takes are named and when one is kept:
:mod:`lff_teach.teach_session`.
"""
from __future__ import annotations

import sys
import threading
from typing import Any, Callable

import rclpy
from rclpy.callback_groups import MutuallyExclusiveCallbackGroup
from rclpy.clock import Clock, ClockType
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rclpy.subscription import Subscription
from rclpy.task import Future
from rclpy.time import Time
from geometry_msgs.msg import PoseStamped
from sensor_msgs.msg import JointState

from lff_msgs.msg import Skeleton
from lff_msgs.srv import LabelDemo, StartDemo, StopDemo
from lff_common.bags import seconds_to_ns
from lff_common import interfaces
from lff_common.outcome import ExitCode
from lff_common.ros.parameters import declare_parameters
from lff_common.ros.qos import profile, recording_qos
from lff_common.ros.startup import spin, start_node
from lff_teach.config import TEACH
from lff_teach.teach_prompt import HELP, PROMPT, parse_command
from lff_teach.teach_session import NAO_ARM_JOINTS, Reply, TeachSession

#: How often [s] an idle node matches its recording subscriptions to the publishers, on the
#: steady clock (sim time stands still while the sim is paused).
ADAPT_PERIOD = 1.0
SKELETON_QOS = QoSProfile(depth=100, reliability=ReliabilityPolicy.BEST_EFFORT)
VIEW_QOS = profile(interfaces.EVENTS)


class RecordingSubscription:
    """A raw subscription of a recorded topic, reliable while every publisher on it offers
    reliable (:func:`~lff_common.ros.qos.recording_qos`); best effort until :meth:`adapt`
    finds it so.

    Parameters
    ----------
    node : the node it belongs to
    msg_type, topic, callback : as for ``Node.create_subscription`` (``raw=True``)
    """

    def __init__(self, node: Node, msg_type: Any, topic: str,
                 callback: Callable[[bytes], None]) -> None:
        self._node, self._type, self._callback = node, msg_type, callback
        self.qos, why = recording_qos(interfaces.TEACH_STREAM, [])  # no publisher known yet
        self.subscription = self._subscribe(topic)
        self.topic: str = self.subscription.topic_name  # resolved, as the graph lists it
        self.choice = self._describe(why)  # the last one adapt gave

    def _subscribe(self, topic: str) -> Subscription:
        return self._node.create_subscription(self._type, topic, self._callback,
                                              profile(self.qos), raw=True)

    def adapt(self) -> tuple[bool, str]:
        """Choose the reliability from the topic's publishers now; call it between takes only
        (a new subscription hears nothing until the publishers have matched it), from the
        executor's thread.

        Returns
        -------
        bool
            whether the choice or its reason changed (the subscription is made anew when the
            reliability did)
        str
            the choice and why, for the log
        """
        qos, why = recording_qos(interfaces.TEACH_STREAM,
                                 self._node.get_publishers_info_by_topic(self.topic))
        if qos != self.qos:
            old, self.qos = self.subscription, qos
            self.subscription = self._subscribe(self.topic)
            self._node.destroy_subscription(old)
        choice, previous = self._describe(why), self.choice
        self.choice = choice
        return choice != previous, choice

    def _describe(self, why: str) -> str:
        reliability = "reliable" if self.qos.reliable else "best effort"
        return f"recording {self.topic} {reliability}: {why}"


class TeachNode(Node):
    """Parameters, subscriptions and services around a :class:`TeachSession`.

    Raises
    ------
    ValueError, rclpy.exceptions.ParameterException
        an invalid parameter (the message names it)
    """

    def __init__(self) -> None:
        super().__init__(TEACH.node)
        c = self.config = declare_parameters(self, TEACH)
        state_topic, skeleton_topic, view_topic = c.state_topic, c.skeleton_topic, c.view_topic
        self.interactive = c.interactive
        self.session = TeachSession(self.config, log_error=self.get_logger().error)
        self.create_service(StartDemo, "~/start", self._on_start)
        # Its own group: while a stop waits, the default group's states and timers go on, and
        # a second stop waits for the first.
        self.create_service(StopDemo, "~/stop", self._on_stop,
                            callback_group=MutuallyExclusiveCallbackGroup())
        self.create_service(LabelDemo, "~/label", self._on_label)
        self.recording: list[RecordingSubscription] = []
        # The stop waiting for the take's state at its stamp [ns], done once that is recorded.
        self._stopping: tuple[int, Future] | None = None
        if self.config.mode == "kinesthetic":
            self.recording.append(RecordingSubscription(self, JointState, state_topic,
                                                        self._on_state))
            if c.action_topic:
                self.recording.append(RecordingSubscription(self, JointState, c.action_topic,
                                                            self._on_action))
            source = state_topic
        elif self.config.mode == "device":
            self.recording.append(RecordingSubscription(self, PoseStamped, c.pose_topic,
                                                        self._on_pose))
            source = c.pose_topic
        else:
            self._view = self.create_publisher(JointState, view_topic, VIEW_QOS)
            self.create_subscription(Skeleton, skeleton_topic, self._on_skeleton, SKELETON_QOS,
                                     raw=True)
            source = skeleton_topic
        if self.recording:
            self.create_timer(ADAPT_PERIOD, self._adapt_between_takes,
                              clock=Clock(clock_type=ClockType.STEADY_TIME))
        self.get_logger().info(f"teach ready: {self.config.mode} from {source} into "
                               f"{self.config.output_dir}/; call ~/start")

    def now_ns(self) -> int:
        """The node's time [ns] (sim time under use_sim_time)."""
        return self.get_clock().now().nanoseconds

    def start(self, request: StartDemo.Request) -> Reply:
        return self._logged(self.session.start(
            task=request.task, demonstrator=request.demonstrator, label=request.label,
            failure_mode=request.failure_mode, note=request.note,
            from_stamp_ns=request.from_stamp_ns))

    def stop(self, until_ns: int = 0) -> Reply:
        """Close the take now; ``until_ns``: the stamp of its last state, for the check."""
        return self._logged(self.session.stop(self.now_ns(), until_ns))

    async def stop_when_recorded(self, until_ns: int) -> Reply:
        """Close the take once its state stamped ``until_ns`` [ns] is recorded (0: now), or
        after ``stop_timeout`` s without it (the take is then kept as incomplete).

        A coroutine, served in a callback group of its own: the executor goes on with the
        states while it waits.
        """
        if until_ns and not self.session.recorded(until_ns):
            arrived = Future()
            self._stopping = (until_ns, arrived)
            timer = self.create_timer(self.config.stop_timeout,
                                      lambda: arrived.done() or arrived.set_result(False),
                                      clock=Clock(clock_type=ClockType.STEADY_TIME))
            try:
                if not await arrived:
                    self.get_logger().warning(
                        f"no state stamped {until_ns} ns within stop_timeout "
                        f"{self.config.stop_timeout:g} s: the take is closed without it")
            finally:
                self.destroy_timer(timer)
                self._stopping = None
        return self.stop(until_ns)

    def label(self, request: LabelDemo.Request) -> Reply:
        return self._logged(self.session.label(
            bag_path=request.bag_path, success=request.success,
            failure_mode=request.failure_mode, reward=request.reward, note=request.note,
            now=self.now_ns() / 1e9))

    def _logged(self, reply: Reply) -> Reply:
        # rclpy fixes a call site's severity at its first call: one call site per severity.
        if reply.ok:
            self.get_logger().info(reply.message)
        else:
            self.get_logger().warning(reply.message)
        return reply

    def _on_start(self, request: StartDemo.Request,
                  response: StartDemo.Response) -> StartDemo.Response:
        reply = self.start(request)
        response.ok, response.message, response.bag_path = reply.ok, reply.message, reply.bag_path
        return response

    async def _on_stop(self, request: StopDemo.Request,
                       response: StopDemo.Response) -> StopDemo.Response:
        reply = await self.stop_when_recorded(request.until_stamp_ns)
        response.ok, response.message, response.bag_path = reply.ok, reply.message, reply.bag_path
        response.duration, response.samples = reply.duration, reply.samples
        return response

    def _on_label(self, request: LabelDemo.Request,
                  response: LabelDemo.Response) -> LabelDemo.Response:
        reply = self.label(request)
        response.ok, response.message = reply.ok, reply.message
        return response

    def _adapt_between_takes(self) -> None:
        # Never during a take: the new subscription would miss samples until matched.
        if self.session.recording:
            return
        for subscription in self.recording:
            changed, why = subscription.adapt()
            if changed:
                self.get_logger().info(why)

    def _on_state(self, data: bytes) -> None:
        self.session.on_joint_state(data, self.now_ns())
        self._stop_if_recorded()

    def _on_pose(self, data: bytes) -> None:
        self.session.on_pose(data, self.now_ns())
        self._stop_if_recorded()

    def _stop_if_recorded(self) -> None:
        """Let a waiting stop go on once its last state (pose) is in."""
        stopping = self._stopping
        if stopping is not None and not stopping[1].done() and \
                self.session.recorded(stopping[0]):
            stopping[1].set_result(True)

    def _on_action(self, data: bytes) -> None:
        self.session.on_action(data, self.now_ns())

    def _on_skeleton(self, data: bytes) -> None:
        mapped = self.session.on_skeleton(data, self.now_ns())
        if mapped is not None:
            view = JointState(name=list(NAO_ARM_JOINTS), position=mapped.positions.tolist())
            view.header.stamp = Time(nanoseconds=seconds_to_ns(mapped.stamp)).to_msg()
            self._view.publish(view)


def run_prompt(node: TeachNode) -> None:
    """Read commands from stdin until ``q`` or the end of input, printing each outcome."""
    print(HELP, flush=True)
    while rclpy.ok():
        print(PROMPT, end="", flush=True)
        line = sys.stdin.readline()
        if not line:
            print("\nend of input: the prompt stops, the node keeps running", flush=True)
            return
        try:
            command = parse_command(line)
        except ValueError as exc:
            print(exc, flush=True)
            continue
        if command.action == "start":
            reply = node.start(StartDemo.Request(label=command.label,
                                                 failure_mode=command.failure_mode))
        elif command.action == "stop":
            reply = node.stop()
        elif command.action == "label":
            reply = node.label(LabelDemo.Request(success=command.label == "success",
                                                 failure_mode=command.failure_mode,
                                                 reward=float("nan")))
        elif command.action == "help":
            print(HELP, flush=True)
            continue
        elif command.action == "quit":
            rclpy.try_shutdown()
            return
        else:
            continue
        print(("" if reply.ok else "FAILED: ") + reply.message, flush=True)


def main(args: list[str] | None = None) -> int:
    rclpy.init(args=args)
    node = start_node(TEACH.node, TeachNode)
    if node is None:
        return ExitCode.NOT_DONE
    # Single-threaded: rclpy's multi-threaded executor spent more than a core on a 300 Hz
    # stream and fell behind it (measured); this one takes it at a few percent.
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    if node.interactive:
        threading.Thread(target=run_prompt, args=(node,), daemon=True).start()
    try:
        spin(executor)
    finally:
        if node.session.recording:
            # Ctrl-C ends a take like a stop: the demonstration is closed and kept.
            reply = node.session.stop(node.now_ns())
            print(f"teach: stopped on exit: {reply.message}", file=sys.stderr, flush=True)
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown()
    return ExitCode.DONE
