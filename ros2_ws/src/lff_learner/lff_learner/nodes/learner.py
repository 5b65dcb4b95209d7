"""The learner node: serves velocities from the learned model.

``ros2 run lff_learner learner`` (node name ``learner``). Until a model is fitted it answers
``~/query_velocity`` with ok=false and says so, and publishes ``~/status`` (transient local) with
fitted=false.
"""
from __future__ import annotations

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

from lff_msgs.msg import ModelStatus
from lff_msgs.srv import QueryVelocity

STATUS_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                        durability=DurabilityPolicy.TRANSIENT_LOCAL)


class LearnerNode(Node):
    def __init__(self) -> None:
        super().__init__("learner")
        self.declare_parameter("method", "dmm")
        self._status_pub = self.create_publisher(ModelStatus, "~/status", STATUS_QOS)
        self.create_service(QueryVelocity, "~/query_velocity", self._on_query)
        self._publish_status("no model fitted yet: call ~/fit with demonstration bags")
        self.get_logger().info("learner ready; no model fitted yet")

    def _publish_status(self, message: str) -> None:
        status = ModelStatus()
        status.header.stamp = self.get_clock().now().to_msg()
        status.method = self.get_parameter("method").value
        status.fitted = False
        status.log_likelihood = float("nan")
        status.bic = float("nan")
        status.message = message
        self._status_pub.publish(status)

    def _on_query(self, request: QueryVelocity.Request,
                  response: QueryVelocity.Response) -> QueryVelocity.Response:
        response.ok = False
        response.message = "no model is fitted: call ~/fit with demonstration bags first"
        return response


def main(args: list[str] | None = None) -> None:
    rclpy.init(args=args)
    node = LearnerNode()
    try:
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
