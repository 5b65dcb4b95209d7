"""``ros2 run lff_teach device_teleop``: the scripted teaching-device person over DDS.

    ros2 run lff_sim_bridge sim --ros-args -p robot:=ur5 -p task:=peg_in_hole_teach \\
        -p rate:=100.0 -p lockstep_timeout:=2.0
    ros2 run lff_teach teach --ros-args -p mode:=device -p output_dir:=demos
    ros2 run lff_teach device_teleop --ros-args -p kind:=success -p seed:=2 -p count:=1

Node ``device_teleop``; parameters ``DEVICE_TELEOP`` (config/device_teleop.yaml). [HDM20]
Sect. IV-A: a person moves the hand-held teaching device, motion capture tracks its tip and the
teach node records the tip at 5 Hz. Per seed: pause the sim, reset it to the teaching scene,
start a take of the teach node from the reset's stamp, resume; then, for each state the sim
publishes on ``pose_topic`` (the tip's tracked pose), the person of
:class:`~lff_teach.device_demo.DeviceDemonstration` answers with the hand's next pose on
``mocap_topic`` (geometry_msgs/PoseStamped, frame_id ``hand``, stamped with the state it
answers), which in lockstep steps the sim one period (the sim's ``mocap_steps``; the UR5's one
controlled joint keeps its zero command). After the last state it pauses the sim, waits for the
sim's verdict, stops the take at the last state's stamp, checks the take holds every pose
``sample_rate`` keeps and labels it with the verdict, as the in-process
:func:`~lff_teach.device_demo.record_device_demonstration` does.

A state whose stamp is not the next period's (the sim free-ran after ``lockstep_timeout``
without a pose, or runs at another ``rate``) ends the run. Exit 0 when every demonstration was
recorded and judged as the person aimed, 1 when one was judged otherwise (it is still recorded
and labelled with the sim's verdict), 2 when one could not be recorded.
"""
from __future__ import annotations

import threading
import time

import numpy as np
from geometry_msgs.msg import PoseStamped
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy
from std_srvs.srv import SetBool

from lff_common import interfaces
from lff_common.ros.calls import PeerError, call, stamp_ns, wait_for_match
from lff_common.ros.parameters import declare_parameters
from lff_common.ros.qos import profile
from lff_common.ros.startup import run_once
from lff_msgs.msg import TrialOutcome
from lff_msgs.srv import LabelDemo, ResetSim, StartDemo, StopDemo
from lff_sim_bridge.task import Outcome
from lff_sim_bridge.tasks.peg_in_hole import PegInHoleTeach
from lff_teach.config import DEVICE_TELEOP
from lff_teach.device_demo import SCENE, TASK, DeviceDemonstration

#: The sim's tracked pose as it offers it (reliable), with room for a burst.
POSE_QOS = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)


class DeviceTeleop(Node):
    """Parameters, the sim's topics and services, the teach node's services (module
    docstring)."""

    def __init__(self) -> None:
        super().__init__(DEVICE_TELEOP.node)
        c = self.config = declare_parameters(self, DEVICE_TELEOP)
        self._cond = threading.Condition()
        self._pose: PoseStamped | None = None
        self._stamp = -1  # the newest state's stamp [ns]
        self._trial = 0
        self._outcome: TrialOutcome | None = None
        self._poses = self.create_subscription(PoseStamped, c.pose_topic, self._on_pose,
                                               POSE_QOS)
        self.create_subscription(TrialOutcome, c.outcome_topic, self._on_outcome,
                                 profile(interfaces.OUTCOME_QOS))
        self._mocap = self.create_publisher(PoseStamped, c.mocap_topic,
                                            profile(interfaces.EVENTS))
        self._hand = PoseStamped()
        self._hand.header.frame_id = PegInHoleTeach.hand_body
        sim = f"/{c.sim_node.strip('/')}"
        self._reset = self.create_client(ResetSim, f"{sim}/reset")
        self._pause = self.create_client(SetBool, f"{sim}/pause")
        teach = f"/{c.teach_node.strip('/')}"
        self._start = self.create_client(StartDemo, f"{teach}/start")
        self._stop = self.create_client(StopDemo, f"{teach}/stop")
        self._label = self.create_client(LabelDemo, f"{teach}/label")

    def _on_pose(self, msg: PoseStamped) -> None:
        with self._cond:
            stamp = stamp_ns(msg.header.stamp)
            if stamp > self._stamp:  # a waiting sim re-publishes its state
                self._stamp, self._pose = stamp, msg
                self._cond.notify_all()

    def _on_outcome(self, msg: TrialOutcome) -> None:
        with self._cond:
            if msg.trial_id == self._trial:
                self._outcome = msg
                self._cond.notify_all()

    def _wait(self, ready, what: str):
        with self._cond:
            if not self._cond.wait_for(ready, self.config.timeout):
                raise PeerError(f"no {what} within {self.config.timeout:g} s")

    def _paused(self, paused: bool) -> None:
        reply = call(self._pause, SetBool.Request(data=paused), self.config.timeout)
        if not reply.success:
            raise PeerError(f"the sim did not {'pause' if paused else 'resume'}: "
                            f"{reply.message}")

    def demonstrate(self, seed: int) -> bool:
        """One recorded, labelled demonstration; whether the sim judged it as aimed."""
        c = self.config
        demo = DeviceDemonstration(c.kind, seed, rate=c.rate)
        began = time.perf_counter()
        self._paused(True)
        with self._cond:
            self._trial, self._outcome = seed + 1, None
        reset = call(self._reset, ResetSim.Request(task=SCENE, trial_id=seed + 1), c.timeout)
        if not reset.ok:
            raise PeerError(f"the sim refused the reset: {reset.message}")
        first_ns = stamp_ns(reset.stamp)
        start = call(self._start, StartDemo.Request(
            task=TASK, demonstrator=demo.demonstrator, note=demo.note,
            from_stamp_ns=first_ns), c.timeout)
        if not start.ok:
            raise PeerError(f"the teach node refused the take: {start.message}")
        with self._cond:
            self._stamp = first_ns - 1  # the reset's state comes again when resumed
        self._paused(False)
        for k in range(demo.periods + 1):
            expected = first_ns + demo.stamp_ns(k)
            self._wait(lambda: self._stamp >= expected, f"state {k} on {c.pose_topic}")
            with self._cond:
                msg, stamp = self._pose, self._stamp
            if abs(stamp - expected) * c.rate * 2 >= 1e9:
                raise PeerError(
                    f"state {k} is stamped {stamp} ns, expected {expected} ns: the sim stepped "
                    f"without the person (no pose within its lockstep_timeout) or runs at "
                    f"another rate than {c.rate:g} Hz")
            if k == demo.periods:
                break
            p, q = msg.pose.position, msg.pose.orientation
            position, quaternion = demo.hand_pose(k, np.array([p.x, p.y, p.z]))
            hand = self._hand
            hand.header.stamp = msg.header.stamp
            hand.pose.position.x, hand.pose.position.y, hand.pose.position.z = (
                float(v) for v in position)
            o = hand.pose.orientation
            o.w, o.x, o.y, o.z = (float(v) for v in quaternion)
            self._mocap.publish(hand)
        self._paused(True)  # no free run after the last state
        self._wait(lambda: self._outcome is not None
                   and stamp_ns(self._outcome.header.stamp) > first_ns,  # not a latched old one
                   f"verdict on {c.outcome_topic} for trial {seed + 1}")
        with self._cond:
            verdict = self._outcome
        stop = call(self._stop, StopDemo.Request(until_stamp_ns=stamp), c.timeout)
        expected = demo.samples(c.sample_rate)
        if not stop.ok or stop.samples != expected:
            raise PeerError(f"the take {stop.bag_path} holds {stop.samples} of {expected} "
                            f"poses ({stop.message})")
        outcome = Outcome(success=bool(verdict.success), failure_mode=verdict.failure_mode,
                          time=verdict.duration.sec + verdict.duration.nanosec * 1e-9,
                          note=verdict.note)
        label = demo.label(outcome)
        labelled = call(self._label, LabelDemo.Request(
            bag_path=start.bag_path, success=label.success, failure_mode=label.failure_mode,
            reward=float("nan"), note=label.note), c.timeout)
        if not labelled.ok:
            raise PeerError(f"could not label {start.bag_path}: {labelled.message}")
        aimed = outcome.success == (c.kind == "success")
        (self.get_logger().info if aimed else self.get_logger().warning)(
            f"seed {seed}: {demo.periods} periods, {stop.samples} poses in "
            f"{time.perf_counter() - began:.2f} s wall time; aimed at {c.kind}, the sim says "
            f"{'success' if outcome.success else outcome.failure_mode}: {outcome.note}; "
            f"{start.bag_path}")
        return aimed

    def run(self) -> bool:
        c = self.config
        wait_for_match(self._poses.get_publisher_count, c.timeout,
                       f"publisher on {c.pose_topic} (the sim's)")
        wait_for_match(self._mocap.get_subscription_count, c.timeout,
                       f"subscription to {self._mocap.topic_name} (the sim's)")
        try:
            aimed = [self.demonstrate(seed) for seed in range(c.seed, c.seed + c.count)]
        finally:
            try:
                self._paused(False)  # hand the sim back running
            except PeerError as exc:
                self.get_logger().warning(str(exc))
        return all(aimed)


def main(args: list[str] | None = None) -> int:
    return run_once(DEVICE_TELEOP.node, DeviceTeleop, DeviceTeleop.run, args)
