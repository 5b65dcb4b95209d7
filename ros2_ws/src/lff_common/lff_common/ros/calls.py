"""Service calls and peer waits for node programs whose executor spins in another thread.

One :func:`call` serves every caller: the one-shot programs (demonstrators, prompts), the trial
manager's session thread and the integration tests. Fast DDS loses a request sent before the
server has discovered a client created a moment ago (its volatile reader skips what a writer it
did not know yet sent) and a reply the server cannot match within 100 ms ("failed to send
response (timeout)"), so a first call can go unanswered: requests that may safely be served twice
pass ``resend_after``.
"""
from __future__ import annotations

import threading
import time
from typing import Any, Callable, Hashable

GRAPH_POLL = 0.05
"""How often the ROS graph is looked at while waiting for a peer [s]."""
GONE_AFTER = 1.5
"""A server absent from the graph this long while a call waits has gone [s]: Fast DDS's graph
can miss a live node for a moment under load, and a killed one leaves it within its 3 s lease."""


IDENTITY_POLL = 0.25
"""How often a waiting call looks at its server node's identity [s]."""


def node_identity(node: Any, name: str) -> frozenset:
    """Who the node called ``name`` (e.g. "/learner") is now: the GIDs of its /rosout
    publishers in ``node``'s view of the graph. A restarted node has a new one (while the old
    one may linger for its lease); empty when no node of that name is there."""
    full = name if name.startswith("/") else f"/{name}"
    return frozenset(tuple(info.endpoint_gid) for info in
                     node.get_publishers_info_by_topic("/rosout")
                     if f"{info.node_namespace.rstrip('/')}/{info.node_name}" == full)


class PeerError(RuntimeError):
    """A peer node is missing, silent, went away or refused a request (the message says which)."""


class Cancelled(PeerError):
    """The caller gave up waiting (its ``cancelled`` callback said so)."""


def stamp_ns(stamp: Any) -> int:
    """A builtin_interfaces/Time as integer nanoseconds."""
    return stamp.sec * 1_000_000_000 + stamp.nanosec


def call(client: Any, request: Any, timeout: float, *, wait_for_service: float | None = None,
         resend_after: float | None = None,
         cancelled: Callable[[], bool] | None = None,
         server: Callable[[], Hashable] | None = None) -> Any:
    """Call a service once it is available and wait for the reply.

    The client's node must be spun by an executor in another thread.

    Parameters
    ----------
    client : an rclpy service client
    request : its request
    timeout : seconds to wait for the reply once sent
    wait_for_service : seconds to wait for the service to appear (default: ``timeout``)
    resend_after : send the request again after this many seconds without a reply, doubling
        (only for requests that may be served twice); None sends it once
    cancelled : polled while waiting; True abandons the call with :class:`Cancelled`
    server : the identity of the server's node now (:func:`node_identity`); when it changes
        while the call waits, the node was restarted and the call is abandoned at once (the new
        node never got the request; the caller decides whether sending it again is safe)

    Raises
    ------
    PeerError
        the service does not appear, its server goes away while the call waits (absent for
        :data:`GONE_AFTER`) or is restarted, or no reply comes in time
    """
    name = client.srv_name
    appear = timeout if wait_for_service is None else wait_for_service
    if not client.wait_for_service(timeout_sec=appear):
        raise PeerError(f"service {name} not available after {appear:g} s")
    done = threading.Event()
    futures: list[Any] = []

    def send() -> None:
        future = client.call_async(request)
        future.add_done_callback(lambda _f: done.set())
        futures.append(future)

    first = server() if server is not None else None
    send()
    now = time.monotonic()
    deadline = now + timeout
    resend_at = now + resend_after if resend_after else None
    absent_since = None
    looked = now
    try:
        while not done.wait(GRAPH_POLL):
            now = time.monotonic()
            if cancelled is not None and cancelled():
                raise Cancelled(f"cancelled while waiting for {name}")
            if now > deadline:
                raise PeerError(f"no reply from {name} in {timeout:g} s")
            if client.service_is_ready():
                absent_since = None
            elif absent_since is None:
                absent_since = now
            elif now - absent_since >= GONE_AFTER:
                raise PeerError(f"no reply from {name}: the server went away")
            if first and now - looked > IDENTITY_POLL:
                looked = now
                if server() != first:
                    raise PeerError(f"no reply from {name}: its node was restarted")
            if resend_at is not None and now >= resend_at:
                resend_after *= 2
                resend_at = now + resend_after
                send()
        return next(f.result() for f in futures if f.done())
    finally:
        for future in futures:
            if not future.done():
                client.remove_pending_request(future)


def wait_for_match(count: Callable[[], int], timeout: float, what: str) -> None:
    """Wait until ``count()`` (a publisher's subscriptions, a subscription's publishers) is
    positive; PeerError naming ``what`` after ``timeout`` [s]."""
    deadline = time.monotonic() + timeout
    while count() == 0:
        if time.monotonic() > deadline:
            raise PeerError(f"no {what} after {timeout:g} s")
        time.sleep(GRAPH_POLL)
