"""The sim bridge node: the MuJoCo Simulation on ROS topics and services.

``ros2 run lff_sim_bridge sim --ros-args -p robot:=wam -p task:=flipup`` (node ``sim_bridge``;
parameters in :data:`~lff_sim_bridge.config.PARAMETERS` and config/sim.yaml).

- publishes ``/joint_states`` (sensor_msgs/JointState, every reported joint, position, velocity
  and effort, stamped with sim time) at every control period, ``/lff/tracked_pose``
  (geometry_msgs/PoseStamped, the motion capture of the task's tracked site, before each
  /joint_states, same stamp) when the task has one, ``/clock`` with it when
  ``publish_clock``, and ``/lff/trial_outcome`` (lff_msgs/TrialOutcome, label_source "auto",
  :data:`lff_common.interfaces.OUTCOME_QOS`) once per trial when the task's verdict is in;
- subscribes ``command_topic`` (std_msgs/Float64MultiArray [rad/s] in controlled_joints order),
  ``~/guide`` (sensor_msgs/JointState: name + effort [N m] on teach joints) and ``mocap_topic``
  (default ``/lff/mocap``, geometry_msgs/PoseStamped, :data:`lff_common.interfaces.MOCAP_QOS`:
  header.frame_id names a mocap body of the scene, e.g. ``hand`` holding the teaching device of
  ``peg_in_hole_teach``; the pose is the body's in the world frame, held from the next step on;
  in lockstep with ``mocap_steps`` each accepted pose steps one period, see
  :meth:`~.bridge.SimBridge.mocap`);
- serves ``~/reset`` (lff_msgs/ResetSim) and ``~/pause`` (std_srvs/SetBool).

The stepping policy (lockstep, free run, realtime) is :class:`~.bridge.SimBridge`'s; this file
only translates. In lockstep the command callback steps and publishes directly, with the
JointState preallocated and filled in place: it is the control loop's latency-critical path.
"""
from __future__ import annotations

import array
import sys

import numpy as np
from rclpy.node import Node
from rosgraph_msgs.msg import Clock
from geometry_msgs.msg import PoseStamped
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray
from std_srvs.srv import SetBool

from lff_msgs.msg import TrialOutcome
from lff_msgs.srv import ResetSim

from lff_common import interfaces
from lff_common.ros.parameters import declare_parameters
from lff_common.ros.qos import profile
from lff_common.ros.startup import run_node
from lff_sim_bridge.sim import JointStateSample
from lff_sim_bridge.bridge import SimBridge, TrialEnd
from lff_sim_bridge.config import PARAMETERS

NS_PER_S = 1_000_000_000


class SimBridgeNode(Node):
    """The ``sim_bridge`` node.

    Raises
    ------
    ValueError
        A parameter out of its domain (the message names it and the expected values).
    """

    def __init__(self) -> None:
        super().__init__(interfaces.SIM_NODE)
        config = declare_parameters(self, PARAMETERS)
        self._config = config
        self._bridge = SimBridge(config, self._publish_state, self._publish_outcome,
                                 self.get_logger())

        names = self._bridge.joint_names
        self._state = JointState(name=list(names))
        self._arrays = []
        for field in ("position", "velocity", "effort"):
            setattr(self._state, field, array.array("d", bytes(8 * len(names))))
            self._arrays.append(np.frombuffer(getattr(self._state, field), dtype=float))
        self._pose = PoseStamped()
        self._pose.header.frame_id = "world"
        self._pose_pub = self.create_publisher(PoseStamped, interfaces.TRACKED_POSE,
                                               profile(interfaces.STATE_STREAM))
        self._clock = Clock()
        self._state_pub = self.create_publisher(JointState, interfaces.JOINT_STATES,
                                                profile(interfaces.STATE_STREAM))
        self._clock_pub = (self.create_publisher(Clock, interfaces.CLOCK, profile(interfaces.STREAM))
                           if config.publish_clock else None)
        self._outcome_pub = self.create_publisher(TrialOutcome, interfaces.TRIAL_OUTCOME,
                                                  profile(interfaces.OUTCOME_QOS))
        # Best effort accepts every publisher, the learner's sensor-data commands included.
        self.create_subscription(Float64MultiArray, config.command_topic,
                                 lambda msg: self._bridge.command(msg.data),
                                 profile(interfaces.SENSOR_DATA))
        self.create_subscription(JointState, "~/guide",
                                 lambda msg: self._bridge.guide(msg.name, msg.effort),
                                 profile(interfaces.SENSOR_DATA))
        if config.mocap_topic:
            self.create_subscription(PoseStamped, config.mocap_topic, self._on_mocap,
                                     profile(interfaces.MOCAP_QOS))
        self.create_service(ResetSim, "~/reset", self._on_reset)
        self.create_service(SetBool, "~/pause", self._on_pause)

    def start(self) -> None:
        """Publish the first trial's start state and start stepping.

        Raises
        ------
        ValueError
            An ``initial_position`` parameter the robot refuses.
        """
        self._bridge.start()
        c = self._config
        self.get_logger().info(
            f"{c.robot} with task {self._bridge.task_name or '(none)'} in {c.mode} mode at "
            f"{c.rate:g} Hz; commands on {c.command_topic} for "
            f"{', '.join(self._bridge.controlled_joints) or 'no joint'}"
            + (f"; teach joints {', '.join(c.teach_joints)}" if c.teach_joints else ""))

    def close(self) -> None:
        """Stop stepping (the wall-clock thread and the viewer)."""
        self._bridge.stop()

    def _publish_state(self, stamp_ns: int, state: JointStateSample) -> None:
        sec, nanosec = divmod(stamp_ns, NS_PER_S)
        stamp = self._state.header.stamp
        stamp.sec, stamp.nanosec = sec, nanosec
        tracked = self._bridge.tracked_pose()
        if tracked is not None:  # before the joint state it goes with
            self._pose.header.stamp.sec, self._pose.header.stamp.nanosec = sec, nanosec
            p, q = self._pose.pose.position, self._pose.pose.orientation
            p.x, p.y, p.z = (float(v) for v in tracked[0])
            q.w, q.x, q.y, q.z = (float(v) for v in tracked[1])
            self._pose_pub.publish(self._pose)
        position, velocity, effort = self._arrays
        position[:] = state.position
        velocity[:] = state.velocity
        effort[:] = state.effort
        self._state_pub.publish(self._state)
        if self._clock_pub is not None:
            self._clock.clock.sec, self._clock.clock.nanosec = sec, nanosec
            self._clock_pub.publish(self._clock)

    def _publish_outcome(self, end: TrialEnd) -> None:
        msg = TrialOutcome()
        msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(end.stamp_ns, NS_PER_S)
        msg.trial_id = end.trial_id
        msg.task = end.task
        msg.robot = end.robot
        msg.success = bool(end.outcome.success)
        msg.label_source = "auto"
        msg.reward = float(end.outcome.reward)
        msg.grade = TrialOutcome.GRADE_NO_CHANGE
        msg.duration.sec, msg.duration.nanosec = divmod(round(end.outcome.time * NS_PER_S),
                                                        NS_PER_S)
        msg.failure_mode = end.outcome.failure_mode
        msg.note = end.outcome.note
        msg.bag_path = ""
        self._outcome_pub.publish(msg)
        verdict = "success" if end.outcome.success else f"failure ({end.outcome.failure_mode})"
        self.get_logger().info(f"trial {end.trial_id} of {end.task}: {verdict} after "
                               f"{end.outcome.time:.3f} s")

    def _on_mocap(self, msg: PoseStamped) -> None:
        p, q = msg.pose.position, msg.pose.orientation
        self._bridge.mocap(msg.header.frame_id, (p.x, p.y, p.z), (q.w, q.x, q.y, q.z))

    def _on_reset(self, request: ResetSim.Request,
                  response: ResetSim.Response) -> ResetSim.Response:
        before = self._bridge.controlled_joints
        try:
            position = self._bridge.reset(request.task, request.seed or None,
                                          request.initial_position, request.trial_id,
                                          request.parameters)
        except ValueError as err:
            response.ok = False
            response.message = f"not reset: {err}"
            return response
        joints = self._bridge.controlled_joints
        response.ok = True
        response.position = position.tolist()
        response.stamp.sec, response.stamp.nanosec = divmod(self._bridge.trial_start_ns,
                                                            NS_PER_S)
        response.message = (
            f"reset {self._bridge.task_name or 'the robot (no task)'} for trial "
            f"{request.trial_id}, seed {request.seed or 'continued'}"
            + (f", parameters [{', '.join(f'{v:g}' for v in request.parameters)}]"
               if len(request.parameters) else "")
            + (f"; controlled joints now {', '.join(joints)}" if joints != before else ""))
        return response

    def _on_pause(self, request: SetBool.Request, response: SetBool.Response) -> SetBool.Response:
        response.message = self._bridge.set_paused(request.data)
        response.success = True
        return response


def _make_node() -> SimBridgeNode:
    node = SimBridgeNode()
    try:
        node.start()
    except ValueError:
        node.destroy_node()
        raise
    return node


def main(args: list[str] | None = None) -> None:
    """Run the node until SIGINT; exit 2 when the parameters do not allow it to start."""
    sys.exit(run_node(interfaces.SIM_NODE, _make_node, args,
                      on_exit=SimBridgeNode.close))
