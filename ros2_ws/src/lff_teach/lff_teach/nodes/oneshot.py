"""What the demonstrator nodes share: run one job beside a spinning executor, wait for peers.

A demonstrator is a one-shot program: its main thread runs a sequence (service calls, waits)
while a single-threaded executor, in a thread of its own, serves the subscriptions the sequence
depends on (the 500 Hz closed loop runs in those callbacks).
"""
from __future__ import annotations

import threading
import time
from typing import Any, Callable, TypeVar

import rclpy
from rclpy.exceptions import ParameterException
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.logging import get_logger
from rclpy.node import Node

GRAPH_POLL = 0.05
"""How often the ROS graph is looked at while waiting for a peer [s]."""
DONE = 0
"""Exit status: the job was done as intended."""
NOT_AS_INTENDED = 1
"""Exit status: the job ran, but its result is not the intended one (the log says how)."""
NOT_DONE = 2
"""Exit status: the job could not be done (a peer missing or refusing, invalid parameters)."""

_N = TypeVar("_N", bound=Node)


class PeerError(RuntimeError):
    """A peer node is missing, silent or refused a request (the message says which)."""


def stamp_ns(stamp: Any) -> int:
    """A builtin_interfaces/Time as integer nanoseconds."""
    return stamp.sec * 1_000_000_000 + stamp.nanosec


def call(client: Any, request: Any, timeout: float) -> Any:
    """Call a service once it is available and wait for the reply (``timeout`` [s] each).

    The node's executor must spin in another thread (:func:`run_once`).

    Raises
    ------
    PeerError
        the service does not appear or does not answer in time
    """
    if not client.wait_for_service(timeout_sec=timeout):
        raise PeerError(f"service {client.srv_name} not available after {timeout:g} s")
    future = client.call_async(request)
    done = threading.Event()
    future.add_done_callback(lambda _f: done.set())
    if not done.wait(timeout):
        client.remove_pending_request(future)
        raise PeerError(f"no reply from {client.srv_name} in {timeout:g} s")
    return future.result()


def wait_for_match(count: Callable[[], int], timeout: float, what: str) -> None:
    """Wait until ``count()`` (a publisher's subscriptions, a subscription's publishers) is
    positive; PeerError naming ``what`` after ``timeout`` [s]."""
    deadline = time.monotonic() + timeout
    while count() == 0:
        if time.monotonic() > deadline:
            raise PeerError(f"no {what} after {timeout:g} s")
        time.sleep(GRAPH_POLL)


def start_node(name: str, make_node: Callable[[], _N]) -> _N | None:
    """``make_node()`` after ``rclpy.init``; None when its parameters are invalid (ValueError
    or ParameterException: logged as "invalid parameter: ...", rclpy shut down)."""
    try:
        return make_node()
    except (ValueError, ParameterException) as exc:
        get_logger(name).error(f"invalid parameter: {exc}")
        rclpy.try_shutdown()
        return None


def run_once(name: str, make_node: Callable[[], _N], job: Callable[[_N], bool],
             args: list[str] | None = None) -> int:
    """Make the node, spin it in a thread, run ``job(node)`` and shut down.

    Returns
    -------
    int
        :data:`DONE` when the job returned True, :data:`NOT_AS_INTENDED` when it returned
        False, :data:`NOT_DONE` when it raised :class:`PeerError` (logged) or the node's
        parameters are invalid (ValueError or ParameterException from ``make_node``, logged as
        "invalid parameter: ...")
    """
    rclpy.init(args=args)
    node = start_node(name, make_node)
    if node is None:
        return NOT_DONE
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    spinner = threading.Thread(target=executor.spin, daemon=True)
    spinner.start()
    status = NOT_DONE
    try:
        status = DONE if job(node) else NOT_AS_INTENDED
    except PeerError as exc:
        node.get_logger().error(str(exc))
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        executor.shutdown()
        spinner.join()
        node.destroy_node()
        rclpy.try_shutdown()
    return status
