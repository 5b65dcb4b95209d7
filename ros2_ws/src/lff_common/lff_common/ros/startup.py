"""Starting, spinning and ending a node program, with the project's exit codes.

Every executable ends with an :class:`~lff_common.outcome.ExitCode`: a node that cannot start
(an invalid parameter) logs ``cannot start: ...`` and exits :attr:`~ExitCode.NOT_DONE`; one
stopped by Ctrl-C exits :attr:`~ExitCode.DONE` after cleaning up.
"""
from __future__ import annotations

import gc
import threading
from typing import Callable, TypeVar

import rclpy
from rclpy.exceptions import InvalidHandle, ParameterException
from rclpy.executors import Executor, ExternalShutdownException, SingleThreadedExecutor
from rclpy.logging import get_logger
from rclpy.node import Node

from lff_common.outcome import ExitCode
from lff_common.ros.calls import PeerError

_N = TypeVar("_N", bound=Node)


def start_node(name: str, make_node: Callable[[], _N]) -> _N | None:
    """``make_node()`` after ``rclpy.init``; None when it refuses its parameters (ValueError or
    ParameterException: logged as "cannot start: ...", rclpy shut down).

    What start-up made (modules, the node, a sim model, a fitted model) lives as long as the
    process, and is frozen out of the garbage collector's reach: a full collection at control
    rate then takes ~0.01 ms instead of 28 ms (the learner) or 46 ms (the sim bridge). Frozen
    objects are still freed when their last reference goes (a replaced model); only reference
    cycles among them outlive it."""
    try:
        node = make_node()
    except (ValueError, ParameterException) as exc:
        get_logger(name).error(f"cannot start: {exc}")
        _destroy_half_made(exc)
        rclpy.try_shutdown()
        return None
    gc.freeze()
    return node


def _destroy_half_made(exc: BaseException) -> None:
    """Destroy the node whose constructor raised ``exc`` (its ``self`` in the traceback), if
    it got as far as being a node: left to the collector, its middleware entities (a DDS
    participant and its threads) were torn down in the interpreter's finalisation, after
    rclpy's shutdown, and a refusing node program once hung there instead of exiting."""
    tb = exc.__traceback__
    while tb is not None:
        half_made = tb.tb_frame.f_locals.get("self")
        if isinstance(half_made, Node):
            try:
                half_made.destroy_node()
            except Exception:  # a constructor that failed inside Node's own: nothing to free
                pass
            return
        tb = tb.tb_next


def spin(executor: Executor) -> None:
    """Spin until the executor or the context shuts down (Ctrl-C shuts the context).

    An entity that another thread destroys while the executor builds its wait set raises
    ``InvalidHandle`` in the executor (rclpy of Jazzy, ros2/rclpy#1284: the executor lists the
    node's waitables before it takes them). Out of ``Executor.spin`` that ends the spinning
    thread, and the node never runs a callback again. The entity is gone from the node by the
    next round, so the spin goes on instead."""
    while True:
        try:
            executor.spin()
            return
        except InvalidHandle:
            continue
        except (KeyboardInterrupt, ExternalShutdownException):
            return


def spin_in_thread(executor: Executor, name: str = "spin") -> threading.Thread:
    """Spin ``executor`` in a daemon thread (started) and return the thread."""
    thread = threading.Thread(target=spin, args=(executor,), name=name, daemon=True)
    thread.start()
    return thread


def run_node(name: str, make_node: Callable[[], _N], args: list[str] | None = None, *,
             spinner: Callable[[_N], None] | None = None,
             on_exit: Callable[[_N], None] | None = None) -> ExitCode:
    """Make the node and spin it until Ctrl-C or shutdown.

    Parameters
    ----------
    name : the node's name (for the start-up error)
    make_node : builds the node (after ``rclpy.init``)
    args : command line (None: sys.argv)
    spinner : spins the node until shutdown (default: one single-threaded executor, which keeps
        a 500 Hz topic's latency lowest)
    on_exit : called with the node before it is destroyed (close files, stop threads)
    """
    rclpy.init(args=args)
    node = start_node(name, make_node)
    if node is None:
        return ExitCode.NOT_DONE
    try:
        (spinner or _spin_alone)(node)
    finally:
        if on_exit is not None:
            on_exit(node)
        node.destroy_node()
        rclpy.try_shutdown()
    return ExitCode.DONE


def _spin_alone(node: Node) -> None:
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    try:
        spin(executor)
    finally:
        executor.shutdown()


def run_once(name: str, make_node: Callable[[], _N], job: Callable[[_N], bool],
             args: list[str] | None = None) -> ExitCode:
    """Make the node, spin it in a thread, run ``job(node)`` and shut down.

    Returns
    -------
    ExitCode
        DONE when the job returned True, NOT_AS_INTENDED when it returned False, NOT_DONE when
        it raised :class:`~lff_common.ros.calls.PeerError` (logged) or the node refused its
        parameters, INTERRUPTED on Ctrl-C
    """
    rclpy.init(args=args)
    node = start_node(name, make_node)
    if node is None:
        return ExitCode.NOT_DONE
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    spinner = spin_in_thread(executor)
    status = ExitCode.NOT_DONE
    try:
        status = ExitCode.DONE if job(node) else ExitCode.NOT_AS_INTENDED
    except PeerError as exc:
        node.get_logger().error(str(exc))
    except (KeyboardInterrupt, ExternalShutdownException):
        status = ExitCode.INTERRUPTED
    finally:
        executor.shutdown()
        spinner.join()
        node.destroy_node()
        rclpy.try_shutdown()
    return status

