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

Use it for a node that has nothing else to execute (no timers or other subscriptions);
publishers on that node are fine, and nothing else may spin the node.
"""
from __future__ import annotations

from contextlib import ExitStack
from typing import Any, Callable

from rclpy.guard_condition import GuardCondition
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.node import Node
from rclpy.qos import QoSProfile, qos_profile_services_default
from rclpy.service import Service

_WAKE_NS = 100_000_000
"""How often the loop looks at the context without a message [ns] (so Ctrl-C ends it)."""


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
            while not self._stopping and context.ok():
                wait_set.clear_entities()
                wait_set.add_subscription(handle)
                wait_set.add_guard_condition(self._guard.handle)
                for service in services:
                    wait_set.add_service(service.handle)
                wait_set.wait(_WAKE_NS)
                if wait_set.get_ready_entities("subscription"):
                    self._take_messages(handle)
                ready = wait_set.get_ready_entities("service") if services else ()
                for service in services:
                    if service.handle.pointer in ready and not self._stopping:
                        self._answer(service)
                        self._take_messages(handle)

    def _take_messages(self, handle: Any) -> None:
        while not self._stopping:
            taken = handle.take_message(self.msg_type, False)
            if taken is None:
                return
            self.callback(*taken)

    @staticmethod
    def _answer(service: Service) -> None:
        request, header = service.handle.service_take_request(service.srv_type.Request)
        if header is None:  # the request was taken elsewhere or withdrawn
            return
        service.send_response(service.callback(request, service.srv_type.Response()), header)

    def stop(self) -> None:
        """End :meth:`spin` (from any thread)."""
        self._stopping = True
        self._guard.trigger()

    def destroy(self) -> None:
        """Release the guard condition (after :meth:`spin` has returned)."""
        self._guard.destroy()
