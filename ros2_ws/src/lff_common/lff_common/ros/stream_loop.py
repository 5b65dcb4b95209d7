"""Serving one high-rate subscription in a thread of its own, without an rclpy executor.

rclpy's executors rebuild their wait set from every entity of their nodes, allocate it anew and
wrap each message's callback in a task, for every message: on this project's 2-core machine
that cost the learner's 500 Hz stream more than its own work at 1 kHz (measured: a state waited
0.27 ms at the median and 5 ms at the 99th percentile between its arrival and its callback).
:class:`SubscriptionLoop` keeps one wait set with the one subscription and a guard condition,
waits on it, and takes every message that is there in a row.

Use it for a node that has nothing else to execute (no services, timers or other
subscriptions); publishers on that node are fine, and nothing else may spin the node.
"""
from __future__ import annotations

from typing import Any, Callable

from rclpy.guard_condition import GuardCondition
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.node import Node
from rclpy.qos import QoSProfile

_WAKE_NS = 100_000_000
"""How often the loop looks at the context without a message [ns] (so Ctrl-C ends it)."""


class SubscriptionLoop:
    """One subscription of ``node``, served by :meth:`spin` in the calling thread.

    Parameters
    ----------
    node : a node nothing else spins
    msg_type, topic, qos : the subscription's
    callback : called with (message, message info) for every message, in arrival order; the
        info holds ``publication_sequence_number`` and the time stamps rmw gives
    """

    def __init__(self, node: Node, msg_type: Any, topic: str, qos: QoSProfile,
                 callback: Callable[[Any, dict], None]) -> None:
        self.node, self.msg_type, self.callback = node, msg_type, callback
        # The subscription is the node's (the graph lists it); its own callback is never used.
        self.subscription = node.create_subscription(msg_type, topic, callback, qos)
        self._guard = GuardCondition(None, None, node.context)
        self._stopping = False

    def spin(self) -> None:
        """Serve the subscription until :meth:`stop` or the context shuts down."""
        context = self.node.context
        handle = self.subscription.handle
        with handle, self._guard.handle, context.handle:
            wait_set = _rclpy.WaitSet(1, 1, 0, 0, 0, 0, context.handle)
            while not self._stopping and context.ok():
                wait_set.clear_entities()
                wait_set.add_subscription(handle)
                wait_set.add_guard_condition(self._guard.handle)
                wait_set.wait(_WAKE_NS)
                if not wait_set.get_ready_entities("subscription"):
                    continue
                while not self._stopping:
                    taken = handle.take_message(self.msg_type, False)
                    if taken is None:
                        break
                    self.callback(*taken)

    def stop(self) -> None:
        """End :meth:`spin` (from any thread)."""
        self._stopping = True
        self._guard.trigger()

    def destroy(self) -> None:
        """Release the guard condition (after :meth:`spin` has returned)."""
        self._guard.destroy()
