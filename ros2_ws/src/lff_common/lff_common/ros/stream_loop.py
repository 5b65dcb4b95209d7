"""Serving one high-rate subscription, and the services that must not delay it, in one thread
without an rclpy executor.

rclpy's executors rebuild their wait set from every entity of their nodes, allocate it anew and
wrap each message's callback in a task, for every message: on this project's 2-core machine
that cost the learner's 500 Hz stream more than its own work at 1 kHz (measured: a state waited
0.27 ms at the median and 5 ms at the 99th percentile between its arrival and its callback).
:class:`StreamLoop` keeps one wait set with the one subscription, its services and a guard
condition, waits on it, and takes every message that is there in a row.

A service that a thread of its own would serve beside the stream makes the stream wait for the
interpreter's lock (measured: two ~/query_velocity clients at 100 Hz took the learner's p99 from
0.8-1.0 ms to 2.4-2.6 ms at 500 Hz). Served in the loop, a request waits for the states that are
there, and a state arriving during a request waits for that one request only.

It need not wait for any: while messages stream in at a steady rate, a request is answered at
once only when it will be done before the next message is due (:class:`RequestSlot`, from the
messages' recent interval and the longest recent answer), else right after the next message
(or, should that be late, at 1.5 intervals). A request then waits up to one message interval
longer, and the stream does not wait for it (measured: a DMM query took 0.5-0.9 ms in the loop
beside a fit, and the load's queries kept the loop busy about a tenth of the time).

Use it for a node that has nothing else to execute (no timers or other subscriptions);
publishers on that node are fine, and nothing else may spin the node.
"""
from __future__ import annotations

import time
from contextlib import ExitStack
from typing import Any, Callable

from rclpy.guard_condition import GuardCondition
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.node import Node
from rclpy.qos import QoSProfile, qos_profile_services_default
from rclpy.service import Service

_WAKE_NS = 100_000_000
"""How often the loop looks at the context without a message [ns] (so Ctrl-C ends it)."""


class RequestSlot:
    """When a request is answered beside a stream of messages (module notes). ROS-free; times
    in ns of one monotonic clock.

    The stream counts as steady while the last two wake-ups with messages were at most
    :attr:`MAX_INTERVAL_NS` apart and the last is less than two such intervals old.
    """

    MAX_INTERVAL_NS = 50_000_000
    """Slower than 20 Hz a stream leaves gaps long enough that a request need not wait."""
    HOLD = 1.5
    """A deferred request is answered at the latest this many intervals after the last
    message."""
    FORGET = 0.95
    """The longest recent answer decays by this factor at every answer."""

    def __init__(self) -> None:
        self.last: int | None = None      # the last wake-up with messages
        self.interval: int | None = None  # between the last two
        self.busy = 0.0                   # the longest recent answer, decaying

    def messages(self, now: int) -> None:
        """Messages were taken at ``now``."""
        if self.last is not None:
            self.interval = now - self.last
        self.last = now

    def deadline(self, now: int) -> int | None:
        """None: answer a request that is waiting now; else the time until which it waits for
        the next message."""
        last, interval = self.last, self.interval
        if last is None or interval is None or interval > self.MAX_INTERVAL_NS \
                or now - last >= 2 * interval or now + self.busy <= last + interval:
            return None
        return last + round(self.HOLD * interval)

    def answered(self, duration: int) -> None:
        """A request took ``duration`` to answer."""
        self.busy = max(float(duration), self.FORGET * self.busy)


class StreamLoop:
    """One subscription of ``node``, and the services added with :meth:`add_service`, served by
    :meth:`spin` in the calling thread.

    Parameters
    ----------
    node : a node nothing else spins
    msg_type, topic, qos : the subscription's
    callback : called with (message, message info) for every message, in arrival order; the
        info holds ``publication_sequence_number`` and the time stamps rmw gives

    Notes
    -----
    The messages go first: every message waiting is taken before each request, and one
    request is answered per wake-up.
    """

    def __init__(self, node: Node, msg_type: Any, topic: str, qos: QoSProfile,
                 callback: Callable[[Any, dict], None]) -> None:
        self.node, self.msg_type, self.callback = node, msg_type, callback
        # The subscription is the node's (the graph lists it); its own callback is never used.
        self.subscription = node.create_subscription(msg_type, topic, callback, qos)
        self.services: list[Service] = []
        self._guard = GuardCondition(None, None, node.context)
        self._stopping = False

    def add_service(self, srv_type: Any, name: str, callback: Callable[[Any, Any], Any],
                    qos: QoSProfile = qos_profile_services_default) -> Service:
        """A service of ``node`` answered in the loop, between messages (before :meth:`spin`).

        ``callback(request, response)`` returns the response, as for ``Node.create_service``.
        """
        service = self.node.create_service(srv_type, name, callback, qos_profile=qos)
        self.services.append(service)
        return service

    def spin(self) -> None:
        """Serve the subscription and the services until :meth:`stop` or the context shuts
        down."""
        context = self.node.context
        handle = self.subscription.handle
        services = list(self.services)
        with ExitStack() as held:
            for entity in (handle, self._guard.handle, context.handle,
                           *(s.handle for s in services)):
                held.enter_context(entity)
            wait_set = _rclpy.WaitSet(1, 1, 0, 0, len(services), 0, context.handle)
            slot = RequestSlot()
            held_until: int | None = None  # requests wait for the next message until then
            while not self._stopping and context.ok():
                wait_set.clear_entities()
                wait_set.add_subscription(handle)
                wait_set.add_guard_condition(self._guard.handle)
                if held_until is None:  # a held request would wake the loop at once
                    for service in services:
                        wait_set.add_service(service.handle)
                    wait_set.wait(_WAKE_NS)
                else:
                    wait_set.wait(max(held_until - time.monotonic_ns(), 0))
                now = time.monotonic_ns()
                took = bool(wait_set.get_ready_entities("subscription")) \
                    and self._take_messages(handle)
                if took:
                    slot.messages(now)
                if held_until is None:
                    ready = wait_set.get_ready_entities("service") if services else ()
                    if not ready:
                        continue
                    if not took:
                        held_until = slot.deadline(now)
                        if held_until is not None:
                            continue
                    answering = [s for s in services if s.handle.pointer in ready]
                elif took or now >= held_until:
                    held_until, answering = None, services
                else:
                    continue
                for service in answering:
                    if not self._stopping:
                        start = time.monotonic_ns()
                        if self._answer(service):
                            slot.answered(time.monotonic_ns() - start)
                        self._take_messages(handle)

    def _take_messages(self, handle: Any) -> bool:
        """Every message waiting, in order; whether there was one."""
        took = False
        while not self._stopping:
            taken = handle.take_message(self.msg_type, False)
            if taken is None:
                break
            took = True
            self.callback(*taken)
        return took

    @staticmethod
    def _answer(service: Service) -> bool:
        """One request of ``service`` answered, if one is waiting; whether one was."""
        request, header = service.handle.service_take_request(service.srv_type.Request)
        if header is None:  # none waiting, or the request was taken elsewhere or withdrawn
            return False
        service.send_response(service.callback(request, service.srv_type.Response()), header)
        return True

    def stop(self) -> None:
        """End :meth:`spin` (from any thread)."""
        self._stopping = True
        self._guard.trigger()

    def destroy(self) -> None:
        """Release the guard condition (after :meth:`spin` has returned)."""
        self._guard.destroy()
