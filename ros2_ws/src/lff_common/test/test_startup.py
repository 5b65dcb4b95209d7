"""Starting and spinning a node program: what start-up made is kept out of the garbage
collector's reach, and a spinning thread outlives the entities other threads destroy."""
import gc
import time

import rclpy
from rclpy.executors import SingleThreadedExecutor
from std_msgs.msg import Float64

from lff_common.ros.spinning import on_executor
from lff_common.ros.startup import spin_in_thread, start_node


def test_a_started_node_leaves_start_ups_heap_frozen_out_of_the_collector():
    gc.unfreeze()
    made = []

    def make_node():
        made.extend({"start-up": i} for i in range(1000))  # a heap of containers to freeze
        return made

    try:
        assert start_node("startup_test", make_node) is made
        # a full collection in a 500 Hz loop would otherwise scan all of it (tens of ms)
        assert gc.get_freeze_count() >= len(made)
    finally:
        gc.unfreeze()


def test_a_spin_outlives_entities_destroyed_by_another_thread():
    """rclpy's executor lists a node's waitables before it takes them; an entity destroyed in
    between raised InvalidHandle out of Executor.spin and ended the spinning thread (a test
    harness's, after which no later test was served). Destroying subscriptions of a node with
    many entities hit it within a second."""
    context = rclpy.Context()
    rclpy.init(context=context)
    try:
        node = rclpy.create_node("spin_race_test", context=context,
                                 start_parameter_services=False)
        # many entities: a slow wait-set build, a wide window for the race
        for i in range(600):
            node.create_subscription(Float64, f"/spin_race_test/kept{i}", lambda _m: None, 1)
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(node)
        thread = spin_in_thread(executor, "spin_race_test")
        deadline = time.monotonic() + 3.0
        while time.monotonic() < deadline and thread.is_alive():
            node.destroy_subscription(
                node.create_subscription(Float64, "/spin_race_test/brief", lambda _m: None, 1))
        assert thread.is_alive()
        assert on_executor(executor, lambda: "served", timeout=10.0) == "served"
        executor.shutdown()
        thread.join(10.0)
        assert not thread.is_alive()
    finally:
        context.try_shutdown()


REFUSING_NODE = r"""
import rclpy
from rclpy.exceptions import InvalidHandle
from rclpy.node import Node
from lff_common.ros.startup import start_node

made = []


class Refusing(Node):
    def __init__(self):
        super().__init__("refusing_probe")
        made.append(self)
        raise ValueError("parameter gain must be positive, got -1.0")


rclpy.init()
assert start_node("refusing_probe", Refusing) is None
try:
    with made[0].handle:
        print("the half-made node is alive")
except InvalidHandle:
    print("the half-made node is destroyed")
"""


def test_a_node_that_refuses_its_parameters_is_destroyed_before_shutdown():
    """Not left for the interpreter's finalisation, after rclpy's shutdown: a teach node that
    refused its parameters hung there once instead of exiting."""
    import subprocess
    import sys

    done = subprocess.run([sys.executable, "-c", REFUSING_NODE], capture_output=True,
                          text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    assert "the half-made node is destroyed" in done.stdout
    assert "cannot start: parameter gain must be positive, got -1.0" in done.stderr
