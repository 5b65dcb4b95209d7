"""``ros2 run lff_teach grasp_teleop``: scripted teleoperated grasps recorded by the teach node.

    ros2 run lff_sim_bridge sim --ros-args -p robot:=baxter -p task:=grasp_cuboid -p rate:=100.0
    ros2 run lff_teach teach --ros-args -p robot:=baxter -p use_sim_time:=false \\
        -p state_topic:=/grasp_teleop/joint_states -p action_topic:=/lff/grasp_action \\
        -p output_dir:=demos
    ros2 run lff_teach grasp_teleop --ros-args -p object:=cuboid -p seed:=0 -p count:=3

Node ``grasp_teleop``; parameters ``GRASP_TELEOP`` (config/grasp_teleop.yaml). Per seed: reset
the sim, start a take of the teach node, then the grasp episode of :mod:`lff_sim_bridge.grasping`
over DDS (:class:`~lff_sim_bridge.ros.grasp_client.DdsGraspClient`) with the scripted operator of
:mod:`lff_teach.teleoperator` as the policy; at each decision instant it publishes the arm's and
fingers' joint state on ``~/joint_states`` and the action on ``/lff/grasp_action``
(sensor_msgs/JointState named ``a_x a_y a_z a_t``, the state's stamp), which the teach node
records; after the grasp check, it stops the take at its last state's stamp (the teach node
closes it once that state is in: ``until_stamp_ns``), checks every state was recorded and labels
the bag with the sim's verdict. Exit 0 when every demonstration was recorded, 2 otherwise.
"""
from __future__ import annotations


import numpy as np
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rclpy.time import Time
from sensor_msgs.msg import JointState

from lff_common.ros.calls import PeerError, call
from lff_common.ros.parameters import declare_parameters
from lff_common.ros.startup import run_once
from lff_msgs.srv import LabelDemo, StartDemo, StopDemo
from lff_sim_bridge.grasping import ACTION_NAMES
from lff_sim_bridge.ros.grasp_client import DdsGraspClient
from lff_sim_bridge.tasks.grasp import ARM, FINGERS, grasp_task
from lff_teach.config import GRASP_TELEOP
from lff_teach.grasp_demos import ACTION_TOPIC
from lff_teach.teleoperator import Teleoperator

OUT_QOS = QoSProfile(depth=200, reliability=ReliabilityPolicy.RELIABLE)


class GraspTeleop(Node):
    """Parameters, the sim client, the teach node's services (module docstring)."""

    def __init__(self) -> None:
        super().__init__(GRASP_TELEOP.node)
        c = self.config = declare_parameters(self, GRASP_TELEOP)
        self.task = grasp_task(c.object)
        self.sim = DdsGraspClient(self, self.task, c.rate, sim_node=c.sim_node,
                                  state_topic=c.state_topic, command_topic=c.command_topic,
                                  outcome_topic=c.outcome_topic, timeout=c.timeout)
        self._states = self.create_publisher(JointState, "~/joint_states", OUT_QOS)
        self._actions = self.create_publisher(JointState, ACTION_TOPIC, OUT_QOS)
        teach = f"/{c.teach_node.strip('/')}"
        self._start = self.create_client(StartDemo, f"{teach}/start")
        self._stop = self.create_client(StopDemo, f"{teach}/stop")
        self._label = self.create_client(LabelDemo, f"{teach}/label")
        self._joints = list(ARM + FINGERS)

    def _publish(self, publisher, names, values, stamp: float) -> None:
        msg = JointState(name=list(names), position=[float(v) for v in values])
        msg.header.stamp = Time(nanoseconds=round(stamp * 1e9)).to_msg()
        publisher.publish(msg)

    def demonstrate(self, seed: int) -> str:
        """One recorded, labelled demonstration; its bag path."""
        c = self.config
        operator = Teleoperator(c.object, seed)
        first = self.sim.reset(seed + 1)
        index = [first.names.index(j) for j in self._joints]
        start = call(self._start, StartDemo.Request(
            task=self.task.name, demonstrator=f"scripted-operator-{seed}",
            note=operator.plan.describe()), c.timeout)
        if not start.ok:
            raise PeerError(f"the teach node refused the take: {start.message}")

        def on_step(_k, sample, action):
            self._publish(self._states, self._joints, np.asarray(sample.position)[index],
                          sample.time)
            self._publish(self._actions, ACTION_NAMES, action, sample.time)

        record = self.sim.episode.run(operator, first, on_step=on_step)
        self._publish(self._states, self._joints, record.positions[-1][index],
                      record.stamps[-1])
        # the take ends at its last state: the teach node closes it once that state is in
        stop = call(self._stop, StopDemo.Request(until_stamp_ns=round(record.stamps[-1] * 1e9)),
                    c.timeout)
        if not stop.ok or stop.samples != len(record.actions) + 1:
            raise PeerError(f"the take {stop.bag_path} holds {stop.samples} of "
                            f"{len(record.actions) + 1} states ({stop.message})")
        outcome = record.outcome
        label = call(self._label, LabelDemo.Request(
            bag_path=start.bag_path, success=outcome.success,
            failure_mode=outcome.failure_mode, reward=float("nan"),
            note=f"{operator.plan.describe()}; the sim says "
                 f"{'success' if outcome.success else outcome.failure_mode}: {outcome.note}"),
            c.timeout)
        if not label.ok:
            raise PeerError(f"could not label {start.bag_path}: {label.message}")
        self.get_logger().info(f"seed {seed}: {len(record.actions)} steps, "
                               f"{'success' if outcome.success else outcome.failure_mode}; "
                               f"{start.bag_path}")
        return start.bag_path

    def run(self) -> bool:
        self.sim.wait_for_peers()
        for seed in range(self.config.seed, self.config.seed + self.config.count):
            self.demonstrate(seed)
        return True


def main(args: list[str] | None = None) -> int:
    return run_once(GRASP_TELEOP.node, GraspTeleop, GraspTeleop.run, args)
