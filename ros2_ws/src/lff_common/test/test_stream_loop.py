"""The stream loop: one subscription and its services, served in one thread, messages first."""
import threading
import time

import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.qos import qos_profile_sensor_data
from std_msgs.msg import Float64
from std_srvs.srv import Trigger

from lff_common.ros.startup import spin_in_thread
from lff_common.ros.stream_loop import StreamLoop

TIMEOUT = 30.0  # [s] discovery on a loaded machine


@pytest.fixture
def contexts():
    """A context for the loop's node and one for its peer, shut down after the test."""
    made = [rclpy.Context(), rclpy.Context()]
    for context in made:
        rclpy.init(context=context)
    yield made
    for context in made:
        context.try_shutdown()


def wait_until(condition, what):
    deadline = time.monotonic() + TIMEOUT
    while not condition():
        if time.monotonic() > deadline:
            raise AssertionError(f"timed out waiting for {what}")
        time.sleep(0.005)


def both_ready(loop: StreamLoop) -> bool:
    """Whether a message and a request are both waiting, seen by a wait set of the test's own
    (the loop has not spun yet, so nothing has taken them)."""
    context = loop.node.context
    service = loop.services[0]
    with loop.subscription.handle, service.handle, context.handle:
        wait_set = _rclpy.WaitSet(1, 0, 0, 0, 1, 0, context.handle)
        wait_set.add_subscription(loop.subscription.handle)
        wait_set.add_service(service.handle)
        wait_set.wait(10_000_000)
        return bool(wait_set.get_ready_entities("subscription")) and bool(
            wait_set.get_ready_entities("service"))


def test_requests_are_answered_in_the_loop_after_the_messages_waiting(contexts):
    node = rclpy.create_node("stream_loop_test", context=contexts[0],
                             start_parameter_services=False)
    peer = rclpy.create_node("stream_loop_peer", context=contexts[1],
                             start_parameter_services=False)
    taken, seen = [], {}

    def on_message(msg, info):
        taken.append((msg.data, threading.get_ident(), "publication_sequence_number" in info))

    def on_request(request, response):
        seen["thread"], seen["taken before"] = threading.get_ident(), len(taken)
        response.success, response.message = True, "answered"
        return response

    loop = StreamLoop(node, Float64, "/stream_loop_test/values", qos_profile_sensor_data,
                      on_message)
    loop.add_service(Trigger, "/stream_loop_test/ask", on_request)
    publisher = peer.create_publisher(Float64, "/stream_loop_test/values",
                                      qos_profile_sensor_data)
    client = peer.create_client(Trigger, "/stream_loop_test/ask")
    executor = SingleThreadedExecutor(context=contexts[1])
    executor.add_node(peer)
    spin_in_thread(executor)
    wait_until(lambda: publisher.get_subscription_count() >= 1, "the loop's subscription")
    wait_until(client.service_is_ready, "the loop's service")
    for value in (1.0, 2.0, 3.0):
        publisher.publish(Float64(data=value))
    future = client.call_async(Trigger.Request())
    wait_until(lambda: both_ready(loop), "a message and the request to arrive")

    spinner = threading.Thread(target=loop.spin)
    spinner.start()
    wait_until(future.done, "the answer")
    wait_until(lambda: len(taken) == 3, "the three messages")
    loop.stop()
    spinner.join(TIMEOUT)

    assert not spinner.is_alive(), "stop() did not end spin()"
    assert future.result().success and future.result().message == "answered"
    assert [value for value, _, _ in taken] == [1.0, 2.0, 3.0]
    assert all(with_info for _, _, with_info in taken)
    # one thread serves both, so a request never makes a message wait for the interpreter's
    # lock, and what was there before the request went first
    assert {thread for _, thread, _ in taken} == {seen["thread"]} == {spinner.ident}
    assert seen["taken before"] >= 1
    loop.destroy()
    executor.shutdown()
