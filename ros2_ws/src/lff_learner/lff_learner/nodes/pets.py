"""``ros2 run lff_learner pets``: a PETS learning session on the UR5 peg-in-hole over DDS.

The node runs one session (``lff_learner.pets_session.PetsAgent``, the same agent as in
process) against the sim bridge in lockstep (``task:=peg_in_hole``, ``rate:=100``): per episode
it resets the sim (``~/reset``), answers every new /joint_states stamp once with joint velocities
on ``command_topic`` (the flange velocity it planned at the last control step, mapped by the
Cartesian servo from the measured joints), plans every ``servo_rate / control_rate`` states from
the tracked pose (``/lff/tracked_pose``, which the sim publishes before each joint state) and the
flange's forward kinematics, until the sim's /lff/trial_outcome for the episode or ``steps``
plans; then it trains the ensemble and publishes the episode's labelled outcome on
``~/episode_outcome`` (lff_msgs/TrialOutcome: trial id = episode, success, the tip's x-y-z error
in the note) and logs one line. Exit status: 0 when the last episode inserted the peg, 1 when
not, 2 when the session could not run (a refused reset, the sim missing, bad demonstrations or
parameters). Run the sim with a ``lockstep_timeout`` longer than an episode's training
(``lockstep_timeout:=60.0``), or it free-runs with the last command meanwhile (harmless: the
next reset puts the robot back, and the node waits for the reset's start state).

A state that cannot be used (a non-finite joint position or pose, a tip outside the task's
workspace) is not answered with a command: the episode ends there, logged, and the node goes on
with the next one. So does a state whose tool force, estimated from the joint efforts, exceeds
``force_limit`` (the protective stop, ``failure_mode`` ``protective_stop``). Plans that are not finite are replaced by zero velocity (logged).
"""
from __future__ import annotations

import math
import sys
import threading
from typing import Any

import numpy as np
from geometry_msgs.msg import PoseStamped
from rclpy.node import Node
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

from lff_common import interfaces
from lff_common.ros.calls import PeerError, call, stamp_ns
from lff_common.ros.parameters import declare_parameters
from lff_common.ros.qos import profile
from lff_common.ros.startup import run_once
from lff_learner.config import PETS
from lff_learner.pets import CEMSettings
from lff_learner.pets_session import (MM, PetsAgent, PetsSettings, ToolForceLimit,
                                      episode_verdict, peg_state, reference_for)
from lff_msgs.msg import TrialOutcome
from lff_msgs.srv import ResetSim
from lff_sim_bridge.kinematics import ArmKinematics, ResolvedRate
from lff_sim_bridge.robot import load_robot
from lff_sim_bridge.tasks.peg_in_hole import START_JOINTS, WORKSPACE

WAIT = 10.0
"""Seconds to wait for a state, a reset or an outcome before the session gives up."""


class PetsNode(Node):
    """The ``pets`` node: parameters, the sim's topics and services, the episode loop."""

    def __init__(self) -> None:
        super().__init__("pets")
        c = self.config = declare_parameters(self, PETS)
        self.settings = PetsSettings(
            episodes=c.episodes, random_episodes=c.random_episodes, control_rate=c.control_rate,
            servo_rate=c.servo_rate, steps=c.steps, action_bound=c.action_bound, eps=c.eps,
            epochs=c.epochs, pcgmm_sweeps=c.pcgmm_sweeps, reference=c.reference,
            force_limit=c.force_limit,
            cem=CEMSettings(candidates=c.candidates, iterations=c.iterations, elites=c.elites,
                            horizon=c.horizon))
        self.robot = load_robot("ur5")
        self.kinematics = ArmKinematics(self.robot, "tool0")
        q0 = np.array([START_JOINTS[j] for j in self.robot.joint_names])
        self.servo = ResolvedRate.for_arm(self.kinematics, self.kinematics.pose(q0)[1],
                                          period=1.0 / c.servo_rate)
        self.force_limit = ToolForceLimit(self.kinematics, c.force_limit)
        self._lock = threading.Condition()
        self._state: tuple[int, np.ndarray, np.ndarray] | None = None
        self._poses: dict[int, tuple[np.ndarray, np.ndarray]] = {}
        self._outcome: Any = None
        self._reset = self.create_client(ResetSim, interfaces.endpoint(c.sim_node, "reset"))
        self._command = self.create_publisher(Float64MultiArray, c.command_topic,
                                              profile(interfaces.SENSOR_DATA))
        self._episodes = self.create_publisher(TrialOutcome, "~/episode_outcome",
                                               profile(interfaces.EVENTS))
        self.create_subscription(JointState, c.state_topic, self._on_state,
                                 profile(interfaces.SENSOR_DATA))
        self.create_subscription(PoseStamped, c.pose_topic, self._on_pose,
                                 profile(interfaces.SENSOR_DATA))
        self.create_subscription(TrialOutcome, interfaces.TRIAL_OUTCOME, self._on_outcome,
                                 profile(interfaces.OUTCOME_QOS))

    # -- subscriptions (the executor's thread) ----------------------------------------------

    def _on_state(self, msg: JointState) -> None:
        try:
            index = [list(msg.name).index(j) for j in self.robot.joint_names]
            q = np.array([msg.position[i] for i in index])
            effort = np.array([msg.effort[i] for i in index])
        except (ValueError, IndexError):  # a joint or its effort missing: not this robot's
            return
        with self._lock:
            self._state = (stamp_ns(msg.header.stamp), q, effort)
            self._lock.notify_all()

    def _on_pose(self, msg: PoseStamped) -> None:
        p, o = msg.pose.position, msg.pose.orientation
        with self._lock:
            self._poses[stamp_ns(msg.header.stamp)] = (np.array([p.x, p.y, p.z]),
                                                       np.array([o.w, o.x, o.y, o.z]))
            if len(self._poses) > 100:
                self._poses.pop(next(iter(self._poses)))
            self._lock.notify_all()

    def _on_outcome(self, msg: TrialOutcome) -> None:
        with self._lock:
            self._outcome = msg
            self._lock.notify_all()

    # -- the session (run_once's thread) ----------------------------------------------------

    def _next_state(self, after: int, start: np.ndarray | None = None
                    ) -> tuple[int, np.ndarray, np.ndarray, tuple[np.ndarray, np.ndarray]]:
        """The first joint state newer than ``after`` with its pose: (stamp, q, effort, (tip,
        quaternion)); with
        ``start``, the first one at those joint positions (a reset's start state: states the
        sim published before it handled the reset are not it)."""
        def ready() -> bool:
            if self._state is None or self._state[0] <= after or self._state[0] not in \
                    self._poses:
                return False
            return start is None or bool(np.allclose(self._state[1], start, atol=1e-9))

        with self._lock:
            ok = self._lock.wait_for(ready, timeout=WAIT)
            if not ok:
                raise PeerError(f"no new state with its pose from the sim within {WAIT} s")
            stamp, q, effort = self._state
            return stamp, q, effort, self._poses[stamp]

    def _state_vector(self, q: np.ndarray, pose: tuple[np.ndarray, np.ndarray]) -> np.ndarray:
        flange, _ = self.kinematics.pose(q)
        return peg_state(*pose, flange, self.settings.reference)

    def _episode(self, agent: PetsAgent, episode: int
                 ) -> tuple[np.ndarray, np.ndarray, Any, str]:
        """One episode: (states, actions, the sim's outcome or None, the protective stop's
        reason or "")."""
        with self._lock:
            self._outcome = None
            last = self._state[0] if self._state is not None else -1
        reply = call(self._reset, ResetSim.Request(trial_id=episode), WAIT)
        if not reply.ok:
            raise PeerError(f"the sim refused the reset: {reply.message}")
        agent.begin_episode()
        states, actions = [], []
        velocity = np.zeros(3)
        servo_steps, step = self.settings.servo_steps, 0
        start = np.array(reply.position)
        while True:
            stamp, q, effort, pose = self._next_state(last, start if step == 0 else None)
            last = stamp
            if step == 0:
                self.force_limit.tare(q, effort)
            stop = self.force_limit.check(q, effort)
            with self._lock:
                outcome = self._outcome if (self._outcome is not None
                                            and self._outcome.trial_id == episode) else None
            state = self._state_vector(q, pose)
            if stop and outcome is None:  # the robot stops at once, between plans too
                self.get_logger().warning(f"episode {episode}: {stop}: episode ends")
                states.append(state)
                return np.array(states), np.array(actions).reshape(-1, 3), None, stop
            if step % servo_steps == 0:
                states.append(state)
                if outcome is not None or len(actions) == self.settings.steps:
                    return np.array(states), np.array(actions).reshape(-1, 3), outcome, ""
                if not (np.all(np.isfinite(state)) and np.all(np.abs(state[:2]) <= np.array(
                        WORKSPACE[:2]) * MM) and state[2] <= WORKSPACE[2] * MM):
                    self.get_logger().warning(f"episode {episode}: state {state.round(1)} mm "
                                              "outside the workspace or not finite: episode ends")
                    return np.array(states), np.array(actions).reshape(-1, 3), outcome, ""
                velocity = agent.act(state, len(actions))
                if not np.all(np.isfinite(velocity)):
                    self.get_logger().warning(f"episode {episode}: a non-finite plan "
                                              f"{velocity}: zero velocity instead")
                    velocity = np.zeros(3)
                actions.append(velocity)
            command = self.servo.joint_velocity(q, velocity / MM)
            self._command.publish(Float64MultiArray(data=[float(v) for v in command]))
            step += 1

    def run(self) -> bool:
        """The session; True when the last episode inserted the peg."""
        c = self.config
        try:
            reference = reference_for(c.condition, list(c.demo_bags), self.settings, c.seed)
        except ValueError as exc:  # BagError included: the message names the bag
            raise PeerError(f"cannot build the reference: {exc}") from None
        agent = PetsAgent(reference, self.settings, c.seed)
        self.get_logger().info(f"PETS session: {c.condition}, seed {c.seed}, "
                               f"{self.settings.random_episodes} + {self.settings.episodes} "
                               f"episodes")
        success = False
        for episode in range(1, self.settings.random_episodes + self.settings.episodes + 1):
            explore = agent.exploring
            states, actions, outcome, stop = self._episode(agent, episode)
            mse = agent.end_episode(states, actions)
            error = states[-1][:3]
            success, failure_mode, _ = episode_verdict(outcome, stop)
            self._publish(episode, success, failure_mode or "not_inserted", outcome, error)
            self.get_logger().info(
                f"episode {episode:2d}{' (random)' if explore else '         '}  "
                f"{'INSERTED' if success else 'not inserted':<13} x-y-z error "
                f"({', '.join(f'{v:+.1f}' for v in error)}) mm, {len(actions)} plans, "
                f"model mse {mse:.3f}{'  (' + stop + ')' if stop else ''}")
        return success

    def _publish(self, episode: int, success: bool, failure_mode: str, outcome: Any,
                 error: np.ndarray) -> None:
        msg = TrialOutcome(trial_id=episode, task="peg_in_hole", robot="ur5", success=success,
                           label_source="auto", reward=math.nan,
                           failure_mode="" if success else failure_mode,
                           note="tip x-y-z error (" + ", ".join(f"{v:+.2f}" for v in error)
                                + ") mm")
        if outcome is not None:
            msg.header, msg.duration = outcome.header, outcome.duration
        self._episodes.publish(msg)


def main(args: list[str] | None = None) -> None:
    sys.exit(run_once("pets", PetsNode, lambda node: node.run(), args))
