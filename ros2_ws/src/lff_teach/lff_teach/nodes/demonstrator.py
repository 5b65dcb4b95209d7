"""The kinesthetic demonstrator: a scripted human hand pushing the simulated arm in teach mode.

    ros2 run lff_sim_bridge sim --ros-args -p task:=flipup \\
        -p 'teach_joints:=["wam/shoulder_pitch_joint"]' -p lockstep_timeout:=2.0
    ros2 run lff_teach teach --ros-args -p task:=flipup -p use_sim_time:=true \\
        -p 'joints:=["wam/shoulder_pitch_joint"]'
    ros2 run lff_teach demonstrator --ros-args -p task:=flipup -p kind:=too_little -p seed:=3

Node ``demonstrator``; parameters in config/demonstrator.yaml. One demonstration:

1. wait for the sim's ``~/reset`` and ``~/pause``, its ``~/guide`` subscription and its
   ``state_topic``, and (``teach_node`` not empty) the teach node's services;
2. pause the sim, reset it (``trial_id``), start the teach node's take from the reset's stamp
   (``from_stamp_ns``; label failure with the intended failure mode, or success), resume the
   sim: it re-publishes the start state once, which is the take's first sample;
3. answer every new state of the take (stamped from the reset's stamp on: a state still queued
   from before the reset is not answered) on ``state_topic`` with the hand's torque on ``~/guide``
   (:class:`~lff_teach.hand.GuidingHand`, :class:`~lff_teach.guiding.GuidingLoop`): closed loop,
   one guide per control period; in lockstep each guide steps the sim once, so the run is
   reproducible from ``seed``;
4. ``tail`` seconds after the sim's verdict (``/lff/trial_outcome`` of this trial), pause the
   sim, stop the take at its last state's stamp (``until_stamp_ns``: the teach node closes the
   bag once that state is in), check the teach node recorded every state of the demonstration,
   label the bag with the sim's verdict and reward (``~/label``), let go of the arm (zero
   torque) and resume the sim.

The take's bounds are stamps, not the order in which the peers handle messages: under load the
teach node takes a request before the states still queued for it, and this node's stream lags.

Exit status 0 when the sim judged the demonstration as the intended ``kind`` (and the take is
complete); 1 when the sim judged it otherwise: the bag is kept, labelled with what the sim
said, and the log says so; the caller decides (tools/make_bags.py deletes it and tries the next
seed); 2 when no usable demonstration was made: a peer missing or refusing a call, the loop
broken (not lockstep), a take the teach node did not record whole (kept, named in the log), or
an invalid parameter.
"""
from __future__ import annotations

import math
import threading
import time
from typing import Any

import rclpy
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState
from std_srvs.srv import SetBool

from lff_msgs.msg import TrialOutcome
from lff_msgs.srv import LabelDemo, ResetSim, StartDemo, StopDemo
from lff_sim_bridge.sim import Simulation
from lff_sim_bridge.task import get_task
from lff_sim_bridge.tasks.scripted import ScriptedTask
from lff_teach.guiding import GuidingLoop
from lff_teach.hand import (GuidingHand, HandGains, HandMotion, Variability, joint_inertia,
                            plan_motion)
from lff_common import interfaces
from lff_common.ros.calls import PeerError, call, stamp_ns, wait_for_match
from lff_common.ros.parameters import declare_parameters
from lff_common.ros.qos import profile
from lff_common.ros.startup import run_once
from lff_teach.config import DEMONSTRATOR

#: /joint_states as the sim publishes it (reliable; depth for a burst while the loop is busy).
STATE_QOS = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
#: ~/guide: the sim subscribes best effort; reliable publishing matches it.
GUIDE_QOS = profile(interfaces.EVENTS)


class DemonstrationFailed(PeerError):
    """The demonstration could not be made or recorded (the message says why)."""


class Demonstrator(Node):
    """Parameters, the closed loop and the sequence of one demonstration (module docstring).

    Raises
    ------
    ValueError, rclpy.exceptions.ParameterException
        an invalid parameter (the message names it)
    """

    def __init__(self) -> None:
        super().__init__(DEMONSTRATOR.node)
        c = self.config = declare_parameters(self, DEMONSTRATOR)
        self.kind, self.seed, self.state_topic = c.kind, c.seed, c.state_topic
        self.teach_node, self.demonstrator, self.trial_id = c.teach_node, c.demonstrator, \
            c.trial_id
        self.tail, self.lockstep, self.max_rate = c.tail, c.lockstep, c.max_rate
        self.timeout = c.timeout
        self.variability = Variability(
            peak_spread=c.peak_spread, amplitude_spread=c.amplitude_spread, onset=c.onset,
            timing_jitter=c.timing_jitter, tremor_amplitude=c.tremor_amplitude,
            tremor_band=(c.tremor_low, c.tremor_high), aim_scale=c.aim_scale,
            hesitation=c.hesitation, hesitation_time=c.hesitation_time)
        task_name, sim_node, guide_topic = c.task, c.sim_node, c.guide_topic
        frequency, damping_ratio = c.hand_frequency, c.hand_damping_ratio
        self.task = get_task(task_name)
        if not isinstance(self.task, ScriptedTask):
            raise ValueError(f"parameter task: {task_name} has no scripted reference attempts")
        self.motion = plan_motion(self.task, self.kind, self.variability, self.seed)
        # The hand feels the arm as the sim builds it: teach joint passive, the rest held.
        sim = Simulation(self.task.robot, self.task, teach_joints=(self.task.joint,))
        self.period = sim.control_period
        self.hand = GuidingHand(self.motion, HandGains(joint_inertia(sim, self.task.joint),
                                                       frequency, damping_ratio),
                                self.period, self.task.timeout + self.tail + 1.0,
                                self.variability)

        self._cond = threading.Condition()
        self._loop: GuidingLoop | None = None
        self._joint_index: int | None = None
        self._outcome: TrialOutcome | None = None
        self._paced_from = 0.0  # perf_counter of the first guide [s]
        prefix = f"/{sim_node.strip('/')}"
        # Topics before services: the sim learns of the guide publisher no later than of the
        # clients whose answered calls precede the first guide. The verdict's subscription
        # comes first: when both are ready the executor takes it first.
        self._guide = self.create_publisher(JointState, guide_topic or f"{prefix}/guide",
                                            GUIDE_QOS)
        self._guide_msg = JointState(name=[self.task.joint], effort=[0.0])
        self.create_subscription(TrialOutcome, c.outcome_topic, self._on_outcome,
                                 profile(interfaces.OUTCOME_QOS))
        self._states = self.create_subscription(JointState, self.state_topic, self._on_state,
                                                STATE_QOS)
        self._reset = self.create_client(ResetSim, f"{prefix}/reset")
        self._pause = self.create_client(SetBool, f"{prefix}/pause")
        if self.teach_node:
            teach = f"/{self.teach_node.strip('/')}"
            self._start = self.create_client(StartDemo, f"{teach}/start")
            self._stop = self.create_client(StopDemo, f"{teach}/stop")
            self._label = self.create_client(LabelDemo, f"{teach}/label")

    # -- the 500 Hz path -----------------------------------------------------------------------

    def _on_state(self, msg: JointState) -> None:
        stamp = stamp_ns(msg.header.stamp)
        with self._cond:
            loop = self._loop
            if loop is None or loop.done:
                return
            if self._joint_index is None:
                if self.task.joint not in msg.name:
                    loop.fail(f"{self.state_topic} has no {self.task.joint}")
                    self._cond.notify_all()
                    return
                self._joint_index = list(msg.name).index(self.task.joint)
            i = self._joint_index
            torque = loop.on_state(stamp, msg.position[i], msg.velocity[i])
            if loop.done:
                self._cond.notify_all()
            if torque is None:
                return
            if loop.last_period == 0:
                self._paced_from = time.perf_counter()
            deadline = self._paced_from + loop.last_period / self.max_rate
        # Paced (absolute deadlines), so that the teach node, which shares the CPU with the sim
        # and this loop, keeps up with the stream it records.
        delay = deadline - time.perf_counter()
        if delay > 0.0:
            time.sleep(delay)
        self._guide_msg.effort[0] = torque
        self._guide.publish(self._guide_msg)

    def _on_outcome(self, msg: TrialOutcome) -> None:
        stamp = stamp_ns(msg.header.stamp)
        with self._cond:
            loop = self._loop
            # A latched verdict of an earlier trial is older than this one's start.
            if loop is None or msg.trial_id != self.trial_id or stamp < loop.start_ns:
                return
            self._outcome = msg
            loop.on_outcome(stamp)
            self._cond.notify_all()

    # -- the sequence (main thread) ------------------------------------------------------------

    def call(self, client: Any, request: Any) -> Any:
        """Call a service and wait for its reply (``timeout``)."""
        return call(client, request, self.timeout)

    def wait_for_peers(self) -> None:
        """The sim's state publisher and its guide subscription (the services are waited for
        by :meth:`call`)."""
        wait_for_match(self._states.get_publisher_count, self.timeout,
                       f"publisher on {self.state_topic}")
        wait_for_match(self._guide.get_subscription_count, self.timeout,
                       f"subscription to {self._guide.topic_name} (the sim's)")

    def demonstrate(self) -> bool:
        """One demonstration (module docstring); True when the sim judged it as ``kind``.

        Raises
        ------
        DemonstrationFailed
            a peer missing, a refused service call, a broken loop or an incomplete take
        """
        self.wait_for_peers()
        self._expect(self.call(self._pause, SetBool.Request(data=True)), "pause the sim")
        reset = self.call(self._reset, ResetSim.Request(trial_id=self.trial_id))
        self._expect(reset, "reset the sim")
        start_ns = stamp_ns(reset.stamp)
        bag = ""
        if self.teach_node:
            label = "success" if self.kind == "success" else "failure"
            start = self.call(self._start, StartDemo.Request(
                task=self.task.name, demonstrator=self.demonstrator or f"scripted-hand-{self.seed}",
                label=label, failure_mode="" if label == "success" else self.kind,
                note=describe(self.motion, self.seed), from_stamp_ns=start_ns))
            self._expect(start, "start the take")
            bag = start.bag_path
        loop = GuidingLoop(self.hand, round(self.period * 1e9), start_ns,
                           round(self.tail / self.period), self.lockstep)
        with self._cond:
            self._loop, self._outcome = loop, None
        self._expect(self.call(self._pause, SetBool.Request(data=False)), "resume the sim")
        with self._cond:
            finished = self._cond.wait_for(lambda: loop.done or not rclpy.ok(),
                                           self.hand.periods * self.period + self.timeout)
            if not finished:
                loop.fail(f"the demonstration did not end within {self.timeout:g} s of the "
                          f"hand's horizon")
        try:
            self.call(self._pause, SetBool.Request(data=True))
            if self.teach_node:
                self._record(loop, bag)
            if loop.problem:
                raise DemonstrationFailed(loop.problem)
        finally:
            self.release()
        outcome = self._outcome
        wanted = outcome.success if self.kind == "success" else (
            not outcome.success and outcome.failure_mode == self.kind)
        (self.get_logger().info if wanted else self.get_logger().error)(
            f"demonstration of {self.task.name} aiming at {self.kind} (seed {self.seed}): the "
            f"sim says {describe_outcome(outcome)}"
            + ("" if wanted else f"; not the intended {self.kind}")
            + (f"; bag {bag}" if bag else ""))
        return wanted

    def _record(self, loop: GuidingLoop, bag: str) -> None:
        """Stop the take; label it with the sim's verdict when the demonstration is whole."""
        # The teach node takes a stop request before the states still queued for it: it closes
        # the bag once the last state is in (a broken loop has none to name: close it now).
        stop = self.call(self._stop, StopDemo.Request(until_stamp_ns=loop.end_ns))
        if loop.problem:
            loop.problem += f" (the teach node's stop: {stop.message}; unlabelled by the sim)"
            return
        self._expect(stop, "stop the take")
        if stop.samples != loop.expected_states:
            raise DemonstrationFailed(
                f"the teach node recorded {stop.samples} of the demonstration's "
                f"{loop.expected_states} states into {stop.bag_path}: the take is incomplete")
        outcome = self._outcome
        label = self.call(self._label, LabelDemo.Request(
            bag_path=bag, success=outcome.success, failure_mode=outcome.failure_mode,
            reward=outcome.reward, note=f"{describe(self.motion, self.seed)}; the sim says "
                                        f"{describe_outcome(outcome)}"))
        self._expect(label, "label the bag")

    def release(self) -> None:
        """Let go of the arm (zero torque; applied while paused, so it does not step) and resume
        the sim."""
        with self._cond:
            self._loop = None
            self._guide_msg.effort[0] = 0.0
            self._guide.publish(self._guide_msg)
        self.call(self._pause, SetBool.Request(data=False))

    @staticmethod
    def _expect(reply: Any, what: str) -> None:
        ok = reply.ok if hasattr(reply, "ok") else reply.success
        if not ok:
            raise DemonstrationFailed(f"could not {what}: {reply.message}")


def describe(motion: HandMotion, seed: int) -> str:
    """A one-line account of a planned demonstration, for DemoInfo.note."""
    return (f"scripted hand, seed {seed}: aiming at {motion.kind}, peak {motion.peak_velocity:.3f}"
            f" rad/s (x{motion.peak_scale:.3f}), {motion.start:.3f} -> {motion.end:.3f} rad in "
            f"{motion.duration:.3f} s after {motion.onset:.3f} s")


def describe_outcome(outcome: TrialOutcome) -> str:
    """"success" or "failure (mode), reward r: note"."""
    verdict = "success" if outcome.success else f"failure ({outcome.failure_mode})"
    reward = "" if math.isnan(outcome.reward) else f", reward {outcome.reward:.3g}"
    return f"{verdict}{reward}: {outcome.note}"


def main(args: list[str] | None = None) -> int:
    """One demonstration; the exit status of the module docstring."""
    return run_once(DEMONSTRATOR.node, Demonstrator, Demonstrator.demonstrate, args)
