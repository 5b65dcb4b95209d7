"""``ros2 run lff_learner grasp_policy``: a learnt grasp policy executing grasps in the sim over DDS.

    ros2 run lff_sim_bridge sim --ros-args -p robot:=baxter -p task:=grasp_cuboid -p rate:=100.0
    ros2 run lff_learner grasp_policy --ros-args -p policy:=policy.pt -p episodes:=5

Node ``grasp_policy``; parameters in config/grasp_policy.yaml (``GRASP_POLICY``). Per episode:
reset the sim (``~/reset``, trial id = the episode's number), then the grasp episode of
:mod:`lff_sim_bridge.grasping` over DDS, lockstep: each command on ``command_topic`` (the
controlled joints' velocities from the policy's 4-D action) is answered by the sim with the next
/joint_states, which the node waits for; the sim's verdict comes on ``outcome_topic``. One line
per episode (steps, how the action phase ended, the verdict); the exit status is 0 when at
least one grasp succeeded, 1 when none did, 2 when it could not run (no policy file, a peer
missing, a state not arriving within ``timeout``, a NaN action: the episode is refused and
nothing is commanded).
"""
from __future__ import annotations

import threading
from pathlib import Path

import numpy as np
import rclpy
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

from lff_common import interfaces
from lff_common.ros.calls import PeerError, call, stamp_ns, wait_for_match
from lff_common.ros.parameters import declare_parameters
from lff_common.ros.qos import profile
from lff_common.ros.startup import run_once
from lff_learner.config import GRASP_POLICY
from lff_learner.irl.agent import SavedPolicy
from lff_msgs.msg import TrialOutcome
from lff_msgs.srv import ResetSim
from lff_sim_bridge.grasping import GraspEpisode
from lff_sim_bridge.sim import JointStateSample
from lff_sim_bridge.task import Outcome
from lff_sim_bridge.tasks.grasp import grasp_task

STATE_QOS = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)


class GraspPolicyNode(Node):
    """Parameters, the lockstep step function and the episodes (module docstring)."""

    def __init__(self) -> None:
        super().__init__(GRASP_POLICY.node)
        c = self.config = declare_parameters(self, GRASP_POLICY)
        if not c.policy or not Path(c.policy).is_file():
            raise ValueError(f"parameter policy must name a policy file, got {c.policy!r}")
        self.policy = SavedPolicy(c.policy)
        self.task = grasp_task(c.object)
        self._cond = threading.Condition()
        self._state: JointStateSample | None = None
        self._stamp = -1
        self._outcome: TrialOutcome | None = None
        self._trial = 0
        prefix = f"/{c.sim_node.strip('/')}"
        self._command = self.create_publisher(Float64MultiArray, c.command_topic,
                                              profile(interfaces.EVENTS))
        self.create_subscription(TrialOutcome, c.outcome_topic, self._on_outcome,
                                 profile(interfaces.OUTCOME_QOS))
        self._states = self.create_subscription(JointState, c.state_topic, self._on_state,
                                                STATE_QOS)
        self._reset = self.create_client(ResetSim, f"{prefix}/reset")
        self.episode = GraspEpisode(self.task, 1.0 / c.rate, self.step, self.outcome)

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
            if not self._cond.wait_for(lambda: self._stamp > after, self.config.timeout):
                raise PeerError(f"no new state on {self.config.state_topic} within "
                                f"{self.config.timeout:g} s")
            return self._state

    def step(self, command: np.ndarray) -> JointStateSample:
        """Publish one command, return the state the sim answers it with (lockstep)."""
        with self._cond:
            before = self._stamp
        self._command.publish(Float64MultiArray(data=[float(v) for v in command]))
        return self._next_state(before)

    def outcome(self) -> Outcome | None:
        with self._cond:
            msg = self._outcome
        if msg is None:
            return None
        return Outcome(success=bool(msg.success), failure_mode=msg.failure_mode,
                       time=msg.duration.sec + msg.duration.nanosec * 1e-9, note=msg.note)

    def run(self) -> bool:
        """Every episode; True when a grasp succeeded."""
        c = self.config
        wait_for_match(self._states.get_publisher_count, c.timeout,
                       f"publisher on {c.state_topic}")
        wait_for_match(self._command.get_subscription_count, c.timeout,
                       f"subscription to {c.command_topic} (the sim's)")
        successes = 0
        for episode in range(1, c.episodes + 1):
            with self._cond:
                before, self._trial, self._outcome = self._stamp, episode, None
            reply = call(self._reset, ResetSim.Request(task=self.task.name, trial_id=episode),
                         c.timeout)
            if not reply.ok:
                raise PeerError(f"the sim refused the reset: {reply.message}")
            first = self._next_state(before)
            try:
                record = self.episode.run(self.policy, first)
            except ValueError as exc:
                raise PeerError(f"episode {episode} refused: {exc}") from None
            outcome = record.outcome
            successes += outcome.success
            verdict = "SUCCESS" if outcome.success else f"failure ({outcome.failure_mode})"
            self.get_logger().info(
                f"episode {episode:2d}  {len(record.actions):3d} steps  ended {record.end:<7} "
                f"{verdict:<22} {outcome.note}")
        self.get_logger().info(f"{successes} of {c.episodes} grasps succeeded")
        return successes > 0


def main(args: list[str] | None = None) -> int:
    return run_once(GRASP_POLICY.node, GraspPolicyNode, GraspPolicyNode.run, args)
