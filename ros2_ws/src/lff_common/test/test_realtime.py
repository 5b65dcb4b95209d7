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
