"""The grasp episode (:mod:`lff_sim_bridge.grasping`) against a sim bridge node over DDS.

:class:`DdsGraspClient` gives :class:`~lff_sim_bridge.grasping.GraspEpisode` its two functions:
``step(command)`` publishes one joint-velocity command on ``command_topic`` and waits for the
state the lockstep sim answers with (the next, newer-stamped /joint_states), and ``outcome()``
is the sim's latest verdict for the current trial id on ``outcome_topic``. :meth:`reset` starts
an episode (``~/reset`` with the trial id) and returns its first state. Used by the grasp
policy executor (lff_learner) and the grasp teleoperator (lff_teach).
"""
from __future__ import annotations

import threading

import numpy as np
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

from lff_common import interfaces
from lff_common.ros.calls import PeerError, call, stamp_ns, wait_for_match
from lff_common.ros.qos import profile
from lff_msgs.msg import TrialOutcome
from lff_msgs.srv import ResetSim
from lff_sim_bridge.grasping import GraspEpisode
from lff_sim_bridge.sim import JointStateSample
from lff_sim_bridge.task import Outcome
from lff_sim_bridge.tasks.grasp import GraspTask

STATE_QOS = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)


class DdsGraspClient:
    """Lockstep stepping of a sim bridge node for grasp episodes.

    Parameters
    ----------
    node : the node to create the endpoints on
    task : the grasp task the sim runs
    rate : the sim's control rate [Hz]
    sim_node, state_topic, command_topic, outcome_topic : the sim's names
    timeout : wall time for each wait [s]
    """

    def __init__(self, node: Node, task: GraspTask, rate: float, *, sim_node: str,
                 state_topic: str, command_topic: str, outcome_topic: str,
                 timeout: float) -> None:
        self.task, self.timeout, self.state_topic = task, timeout, state_topic
        self._cond = threading.Condition()
        self._state: JointStateSample | None = None
        self._stamp = -1
        self._outcome: TrialOutcome | None = None
        self._trial = 0
        self._command = node.create_publisher(Float64MultiArray, command_topic,
                                              profile(interfaces.EVENTS))
        node.create_subscription(TrialOutcome, outcome_topic, self._on_outcome,
                                 profile(interfaces.OUTCOME_QOS))
        self._states = node.create_subscription(JointState, state_topic, self._on_state,
                                                STATE_QOS)
        self._reset = node.create_client(ResetSim, f"/{sim_node.strip('/')}/reset")
        self.episode = GraspEpisode(task, 1.0 / rate, self.step, self.outcome)

    def _on_state(self, msg: JointState) -> None:
        with self._cond:
            stamp = stamp_ns(msg.header.stamp)
            if stamp <= self._stamp:
                return
            self._stamp = stamp
            self._state = JointStateSample(
                time=stamp * 1e-9, names=tuple(msg.name), position=np.array(msg.position),
                velocity=np.array(msg.velocity), effort=np.array(msg.effort))
            self._cond.notify_all()

    def _on_outcome(self, msg: TrialOutcome) -> None:
        with self._cond:
            if msg.trial_id == self._trial:
                self._outcome = msg
                self._cond.notify_all()

    def _next_state(self, after: int) -> JointStateSample:
        with self._cond:
            if not self._cond.wait_for(lambda: self._stamp > after, self.timeout):
                raise PeerError(f"no new state on {self.state_topic} within {self.timeout:g} s")
            return self._state

    def wait_for_peers(self) -> None:
        """The sim's state publisher and its command subscription."""
        wait_for_match(self._states.get_publisher_count, self.timeout,
                       f"publisher on {self.state_topic}")
        wait_for_match(self._command.get_subscription_count, self.timeout,
                       f"subscription to {self._command.topic_name} (the sim's)")

    def step(self, command: np.ndarray) -> JointStateSample:
        """Publish one command; the state the sim answers it with (lockstep)."""
        with self._cond:
            before = self._stamp
        self._command.publish(Float64MultiArray(data=[float(v) for v in command]))
        return self._next_state(before)

    def outcome(self) -> Outcome | None:
        """The sim's verdict on the current trial, None while it runs."""
        with self._cond:
            msg = self._outcome
        if msg is None:
            return None
        return Outcome(success=bool(msg.success), failure_mode=msg.failure_mode,
                       time=msg.duration.sec + msg.duration.nanosec * 1e-9, note=msg.note)

    def reset(self, trial_id: int) -> JointStateSample:
        """Reset the sim for trial ``trial_id``; its first state. PeerError when refused."""
        with self._cond:
            before, self._trial, self._outcome = self._stamp, trial_id, None
        reply = call(self._reset, ResetSim.Request(task=self.task.name, trial_id=trial_id),
                     self.timeout)
        if not reply.ok:
            raise PeerError(f"the sim refused the reset: {reply.message}")
        return self._next_state(before)
