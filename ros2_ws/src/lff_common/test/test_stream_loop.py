"""The stream loop: one subscription and its services, served in one thread, messages first."""
import threading
import time

import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.qos import QoSProfile, ReliabilityPolicy, qos_profile_sensor_data
from std_msgs.msg import Float64
from std_srvs.srv import Trigger

from lff_common.ros.startup import spin_in_thread
from lff_common.ros.stream_loop import RequestSlot, StreamLoop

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


def serve(contexts, name, qos, on_message, on_request):
    """A stream loop (not spinning yet) on a node of the first context, and a peer node of the
    second (spinning) with a publisher and a client matched with it; returns (loop, publisher,
    client, the peer's executor)."""
    node = rclpy.create_node(name, context=contexts[0], start_parameter_services=False)
    peer = rclpy.create_node(f"{name}_peer", context=contexts[1],
                             start_parameter_services=False)
    loop = StreamLoop(node, Float64, f"/{name}/values", qos, on_message)
    loop.add_service(Trigger, f"/{name}/ask", on_request)
    publisher = peer.create_publisher(Float64, f"/{name}/values", qos)
    client = peer.create_client(Trigger, f"/{name}/ask")
    executor = SingleThreadedExecutor(context=contexts[1])
    executor.add_node(peer)
    spin_in_thread(executor)
    wait_until(lambda: publisher.get_subscription_count() >= 1, "the loop's subscription")
    wait_until(client.service_is_ready, "the loop's service")
    return loop, publisher, client, executor


def test_requests_are_answered_in_the_loop_after_the_messages_waiting(contexts):
    taken, seen = [], {}

    def on_message(msg, info):
        taken.append((msg.data, threading.get_ident(), "publication_sequence_number" in info))

    def on_request(request, response):
        seen["thread"], seen["taken before"] = threading.get_ident(), len(taken)
        response.success, response.message = True, "answered"
        return response

    loop, publisher, client, executor = serve(contexts, "stream_loop_test",
                                              qos_profile_sensor_data, on_message, on_request)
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


MS = 1_000_000  # [ns]


def test_a_request_is_answered_at_once_unless_it_would_be_in_front_of_the_next_message():
    slot = RequestSlot()
    assert slot.deadline(5 * MS) is None                 # no stream yet
    for k in range(5):
        slot.messages(k * 2 * MS)                        # 500 Hz, the last at 8 ms
    assert slot.deadline(8 * MS + MS // 2) is None       # nothing known to take long
    slot.answered(1_800_000)                             # an answer took 1.8 ms
    assert slot.deadline(8 * MS + MS // 10) is None      # done by 9.9 ms, before 10 ms
    assert slot.deadline(8 * MS + MS // 2) == 11 * MS    # wait for the next one, or 1.5 periods
    assert slot.deadline(12 * MS) is None                # the stream stopped
    slot.answered(100_000)                               # the longest recent one decays
    assert slot.busy == pytest.approx(0.95 * 1_800_000)


def test_a_slow_stream_does_not_hold_requests():
    slot = RequestSlot()
    slot.messages(0)
    slot.messages(100 * MS)                              # 10 Hz
    slot.answered(50 * MS)
    assert slot.deadline(101 * MS) is None


def test_requests_beside_a_steady_stream_are_all_answered_and_every_message_taken(contexts,
                                                                                monkeypatch):
    held = []
    deadline = RequestSlot.deadline

    def spied(self, now):
        held.append(deadline(self, now))
        return held[-1]
    monkeypatch.setattr(RequestSlot, "deadline", spied)
    taken = []

    def on_request(request, response):
        time.sleep(0.004)  # longer than most gaps between messages: many requests are held
        response.success = True
        return response

    reliable = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
    loop, publisher, client, executor = serve(contexts, "stream_loop_steady", reliable,
                                              lambda msg, info: taken.append(msg.data),
                                              on_request)
    spinner = threading.Thread(target=loop.spin)
    spinner.start()
    futures = []
    for k in range(200):  # 200 Hz for 1 s, a request between every fourth message and the next
        publisher.publish(Float64(data=float(k)))
        time.sleep(0.0025)
        if k % 4 == 1:
            futures.append(client.call_async(Trigger.Request()))
        time.sleep(0.0025)
    wait_until(lambda: all(f.done() for f in futures), "every answer")
    wait_until(lambda: len(taken) == 200, "every message")
    loop.stop()
    spinner.join(TIMEOUT)
    assert not spinner.is_alive()
    assert all(f.result().success for f in futures)
    assert taken == [float(k) for k in range(200)]
    assert any(h is not None for h in held), "no request was held for the next message"
    loop.destroy()
    executor.shutdown()
