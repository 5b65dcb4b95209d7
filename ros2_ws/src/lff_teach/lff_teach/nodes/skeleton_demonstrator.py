"""The skeleton demonstrator: synthetic throw-over-head actors as a 30 fps Skeleton stream.

    ros2 run lff_teach teach --ros-args -p mode:=skeleton -p task:=nao_basket \\
        -p target_min:=-2.0 -p target_max:=-0.9
    ros2 run lff_teach skeleton_demonstrator --ros-args -p actor:=3 -p repetition:=1

Node ``skeleton_demonstrator``; parameters in config/skeleton_demonstrator.yaml. It publishes
the throws of :func:`lff_teach.synthetic_skeleton.throw_over_head` (``actor`` 1-12,
``repetition`` 1-3, 0 for all of them, in order) as lff_msgs/Skeleton on ``topic``, each frame
at its own time after the throw's start against absolute deadlines (30 fps; the frames the
synthetic tracker skipped are not sent), then exits: 0 when done, 1 when the teach node refused
to start a take (the other throws are still sent), 2 when nobody subscribes, a teach service is
missing or silent, or a parameter is invalid.

With ``teach_node`` set, each throw is one take: ``~/start`` before its first frame (task,
demonstrator ``synthetic-actorNN``, no label: the robot's execution labels it later), ``~/stop``
once the teach node has mapped the throw's last usable frame (its ``view_topic`` shows it; at
most ``settle`` seconds). A throw the refinement rejects is logged as the teach node reports it.

Stamps: ``stamp_origin`` 0 stamps each frame with the node's clock when it is sent, as a live
tracker would; ``stamp_origin`` > 0 stamps it ``stamp_origin`` + the throw's own time, the same
on every run, so the refined throws are reproducible.
"""
from __future__ import annotations

import threading
import time
from typing import Any

from rclpy.node import Node
from rclpy.qos import QoSProfile
from sensor_msgs.msg import JointState

from lff_msgs.msg import Skeleton
from lff_msgs.srv import StartDemo, StopDemo
from lff_common.bags import SKELETON_TYPE, skeleton_message
from lff_common.bags import SkeletonFrame
from lff_common.ros.calls import call, stamp_ns, wait_for_match
from lff_common.ros.parameters import declare_parameters
from lff_common.ros.startup import run_once
from lff_teach.config import SKELETON_DEMONSTRATOR
from lff_teach.skeleton import track_right_arm
from lff_teach.synthetic_skeleton import N_ACTORS, N_REPETITIONS, throw_over_head
from lff_common.bags.typestore import typestore

SKELETON_QOS = QoSProfile(depth=100)
VIEW_QOS = QoSProfile(depth=100)
VIEW_TOLERANCE_NS = 1000
"""The teach node's view stamps went through float seconds: equal within this [ns]."""


class SkeletonDemonstrator(Node):
    """Parameters, the paced stream and the teach node's takes (module docstring).

    Raises
    ------
    ValueError, rclpy.exceptions.ParameterException
        an invalid parameter (the message names it)
    """

    def __init__(self) -> None:
        super().__init__(SKELETON_DEMONSTRATOR.node)
        c = self.config = declare_parameters(self, SKELETON_DEMONSTRATOR)
        self.seed, self.topic, self.task, self.teach_node = c.seed, c.topic, c.task, \
            c.teach_node
        self.stamp_origin, self.min_confidence = c.stamp_origin, c.min_confidence
        self.settle, self.timeout = c.settle, c.timeout
        actor, repetition, view_topic = c.actor, c.repetition, c.view_topic
        self.throws = [(a, r) for a in ([actor] if actor else range(1, N_ACTORS + 1))
                       for r in ([repetition] if repetition else range(1, N_REPETITIONS + 1))]

        self._publisher = self.create_publisher(Skeleton, self.topic, SKELETON_QOS)
        self._cond = threading.Condition()
        self._viewed = -1  # newest stamp the teach node has shown mapped [ns]
        if self.teach_node:
            teach = f"/{self.teach_node.strip('/')}"
            self._start = self.create_client(StartDemo, f"{teach}/start")
            self._stop = self.create_client(StopDemo, f"{teach}/stop")
            self.create_subscription(JointState, view_topic or f"{teach}/nao_joint_states",
                                     self._on_view, VIEW_QOS)

    def _on_view(self, msg: JointState) -> None:
        with self._cond:
            self._viewed = max(self._viewed, stamp_ns(msg.header.stamp))
            self._cond.notify_all()

    def call(self, client: Any, request: Any) -> Any:
        """Call a service and wait for its reply (``timeout``)."""
        return call(client, request, self.timeout)

    def run(self) -> bool:
        """Stream every selected throw; False when the teach node refused a take.

        Raises
        ------
        PeerError
            nobody subscribes to ``topic``, a teach service is missing or silent
        """
        wait_for_match(self._publisher.get_subscription_count, self.timeout,
                       f"subscription to {self.topic}")
        ok = True
        for actor, repetition in self.throws:
            ok = self.demonstrate(actor, repetition) and ok
        return ok

    def demonstrate(self, actor: int, repetition: int) -> bool:
        """One throw (one take when recording); False when the teach node refused to start."""
        frames = throw_over_head(actor - 1, repetition - 1, seed=self.seed)
        name = f"actor {actor:02d} repetition {repetition} (seed {self.seed})"
        if self.teach_node:
            start = self.call(self._start, StartDemo.Request(
                task=self.task, demonstrator=f"synthetic-actor{actor:02d}",
                note=f"synthetic throw over head: {name}"))
            if not start.ok:
                self.get_logger().error(f"{name}: the teach node refused to start: "
                                        f"{start.message}")
                return False
        with self._cond:
            self._viewed = -1
        stamps = self.stream(frames)
        if not self.teach_node:
            self.get_logger().info(f"{name}: sent {len(frames)} frames")
            return True
        usable = track_right_arm(frames, min_confidence=self.min_confidence).kept
        last = next((stamps[i] for i in reversed(range(len(frames))) if usable[i]), None)
        with self._cond:
            if last is not None and not self._cond.wait_for(
                    lambda: self._viewed >= last - VIEW_TOLERANCE_NS, self.settle):
                self.get_logger().warning(f"{name}: the teach node has not mapped the last "
                                          f"frame after {self.settle:g} s; stopping anyway")
        stop = self.call(self._stop, StopDemo.Request())
        self.get_logger().info(f"{name}: sent {len(frames)} frames; teach: {stop.message}")
        return True

    def stream(self, frames: list[SkeletonFrame]) -> list[int]:
        """Publish the frames at their times (absolute deadlines); their header stamps [ns]."""
        store = typestore()
        start = time.perf_counter()
        first = frames[0].stamp
        stamps = []
        for frame in frames:
            delay = start + (frame.stamp - first) - time.perf_counter()
            if delay > 0.0:
                time.sleep(delay)
            stamp = (self.stamp_origin + frame.stamp if self.stamp_origin > 0.0
                     else self.get_clock().now().nanoseconds / 1e9)
            message = skeleton_message(SkeletonFrame(
                stamp=stamp, joint_names=frame.joint_names, positions=frame.positions,
                confidence=frame.confidence, frame_id=frame.frame_id))
            stamps.append(stamp_ns(message.header.stamp))
            self._publisher.publish(bytes(store.serialize_cdr(message, SKELETON_TYPE)))
        return stamps


def main(args: list[str] | None = None) -> int:
    """Stream the selected throws; the exit status of the module docstring."""
    return run_once(SKELETON_DEMONSTRATOR.node, SkeletonDemonstrator, SkeletonDemonstrator.run, args)
