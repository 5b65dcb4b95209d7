"""Calls that must run on the thread that spins a node's executor."""
from __future__ import annotations

import threading
from typing import Any, Callable

from rclpy.executors import Executor


def on_executor(executor: Executor, call: Callable[..., Any], *args: Any,
                timeout: float = 10.0, **kwargs: Any) -> Any:
    """Run ``call(*args, **kwargs)`` on the thread spinning ``executor`` and return its result.

    rclpy's ActionClient (Jazzy) sends a goal, cancel or result request first and registers the
    request's future afterwards, without a lock (ros2/rclpy#1123). Called from any thread other
    than the spinning one, a reply that arrives in between is taken, "ignored as unexpected", and
    the future never completes: the goal looks unanswered. On the spinning thread the send and
    the reply's handling cannot interleave.

    Parameters
    ----------
    executor : the executor that spins the client's node, in another thread
    call : e.g. ``client.send_goal_async`` or ``handle.get_result_async``
    timeout : seconds to wait for the executor to run the call

    Returns
    -------
    Whatever ``call`` returns (for the async calls, their future).
    """
    task = executor.create_task(call, *args, **kwargs)  # wakes the spinning thread
    done = threading.Event()
    task.add_done_callback(lambda _task: done.set())
    if not done.wait(timeout):
        task.cancel()
        raise TimeoutError(f"the executor did not run {getattr(call, '__name__', call)} "
                           f"in {timeout:g} s")
    return task.result()
