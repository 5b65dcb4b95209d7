"""lff_common.realtime: a thread's SCHED_FIFO priority, set or refused with the reason."""
import os
import threading

import pytest

from lff_common.realtime import set_thread_priority


def in_a_thread(function):
    """``function()`` in a thread of its own (so this process's main thread keeps its policy),
    with the thread's scheduling policy afterwards."""
    out = {}

    def target():
        out["result"] = function()
        out["policy"] = os.sched_getscheduler(0)
    thread = threading.Thread(target=target)
    thread.start()
    thread.join()
    return out["result"], out["policy"]


def test_priority_zero_leaves_the_thread_alone():
    (done, message), policy = in_a_thread(lambda: set_thread_priority(0))
    assert done and message == "" and policy == os.SCHED_OTHER


def test_a_priority_is_set_or_refused_with_the_reason():
    (done, message), policy = in_a_thread(lambda: set_thread_priority(10))
    if done:        # allowed here (root, CAP_SYS_NICE or an rtprio limit)
        assert message == "SCHED_FIFO priority 10" and policy == os.SCHED_FIFO
    else:
        assert "not set" in message and "normal priority" in message
        assert policy == os.SCHED_OTHER


@pytest.mark.parametrize("priority", [-1, 100, 1.5, True, "50"])
def test_a_priority_outside_0_to_99_is_refused_by_name(priority):
    with pytest.raises(ValueError, match="priority must be an int in 0..99"):
        set_thread_priority(priority)


# A process of its own: the middleware's threads it raises would stay raised in this one.
STREAM_PRIORITY_PROBE = r"""
import json, os, threading
import numpy  # a numeric library's thread pool, started before the node: not the middleware's
import rclpy
from lff_common.realtime import native_threads, set_stream_priority

before = native_threads()
rclpy.init()
node = rclpy.create_node("stream_priority_probe")
middleware = native_threads() - before
services = threading.Event()
threading.Thread(target=services.wait, daemon=True).start()  # the node's other work
result = {}

def stream():
    result["set"] = set_stream_priority(10, middleware)
    result["stream"] = threading.get_native_id()
    result["policies"] = {int(t): [os.sched_getscheduler(int(t)),
                                   os.sched_getparam(int(t)).sched_priority]
                          for t in os.listdir("/proc/self/task")}

thread = threading.Thread(target=stream)
thread.start()
thread.join()
services.set()
print(json.dumps({**result, "middleware": sorted(middleware)}))
node.destroy_node()
rclpy.shutdown()
"""


def test_the_stream_priority_raises_the_calling_thread_and_the_middlewares_threads_alone():
    import json
    import subprocess
    import sys

    out = subprocess.run([sys.executable, "-c", STREAM_PRIORITY_PROBE], capture_output=True,
                         text=True, timeout=60, check=True).stdout
    probe = json.loads(out.splitlines()[-1])
    done, message = probe["set"]
    policies = {int(t): tuple(p) for t, p in probe["policies"].items()}
    middleware = set(probe["middleware"])
    assert middleware, "making a node started no thread: the probe sees no middleware"
    if not done:
        assert "not set" in message
        assert all(p == (os.SCHED_OTHER, 0) for p in policies.values()), policies
        return
    raised = {t for t, p in policies.items() if p == (os.SCHED_FIFO, 10)}
    alive = middleware & set(policies)
    assert message == f"SCHED_FIFO priority 10 (and {len(alive)} of the middleware's threads)"
    # the main thread, the other Python thread and the numeric pool keep normal priority
    assert raised == alive | {probe["stream"]}, policies
    assert all(p == (os.SCHED_OTHER, 0) for t, p in policies.items() if t not in raised)
