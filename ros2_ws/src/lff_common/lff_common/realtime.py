"""Real-time scheduling of a control thread (Linux ``SCHED_FIFO``). ROS-free.

A 500 Hz stream shares the machine with fits, service calls and whatever else runs there; at
normal priority the kernel may give the core to any of them for milliseconds while a state
waits. Under ``SCHED_FIFO`` the stream's thread runs as soon as its state arrives, ahead of every
normal thread, as the control threads of ros2_control run. It needs the right to do so:
``CAP_SYS_NICE`` or an ``rtprio`` limit (``/etc/security/limits.conf``, ``ulimit -r``); without
it the thread stays at normal priority and the caller is told why. Only a thread that blocks
between its pieces of work may have it: a busy loop at real-time priority would starve the
rest of its core.

The thread is not all that serves a stream: the middleware's own threads (a DDS
implementation's receive and event threads) take each state off the wire and wake it. At
normal priority they wait behind the same fits and service calls, so
:func:`set_stream_priority` raises them with it: the native threads that appeared while the
node was made (:func:`native_threads` before and after), which are the middleware's and
nobody else's, since the node's own threads start later and a numeric library's pool (BLAS)
before.
"""
from __future__ import annotations

import os
import threading

PRIORITY_MAX = 99
"""The largest SCHED_FIFO priority on Linux."""


def set_thread_priority(priority: int, thread: int = 0) -> tuple[bool, str]:
    """Run a thread (and the threads it starts afterwards) under ``SCHED_FIFO``.

    Parameters
    ----------
    priority : 1..99 (ros2_control's controller manager uses 50); 0 leaves the thread at
        normal priority
    thread : the thread's native id (:func:`threading.get_native_id`); 0: the calling thread

    Returns
    -------
    bool
        whether the thread runs as asked (True for priority 0)
    str
        what was done, for the log: ``""`` for priority 0, else ``"SCHED_FIFO priority N"``
        or why the thread stays at normal priority (no permission, no such policy here)

    Raises
    ------
    ValueError
        a priority outside 0..99
    """
    if isinstance(priority, bool) or not isinstance(priority, int) \
            or not 0 <= priority <= PRIORITY_MAX:
        raise ValueError(f"priority must be an int in 0..{PRIORITY_MAX}, got {priority!r}")
    if priority == 0:
        return True, ""
    if not hasattr(os, "sched_setscheduler"):
        return False, f"SCHED_FIFO priority {priority} not set: this platform has no SCHED_FIFO"
    try:
        os.sched_setscheduler(thread, os.SCHED_FIFO, os.sched_param(priority))
    except PermissionError:
        return False, (f"SCHED_FIFO priority {priority} not set: no permission (needs "
                       f"CAP_SYS_NICE or an rtprio limit of at least {priority}); running at "
                       f"normal priority")
    except OSError as exc:
        return False, (f"SCHED_FIFO priority {priority} not set: {exc}; running at normal "
                       f"priority")
    return True, f"SCHED_FIFO priority {priority}"


def native_threads() -> set[int]:
    """Native ids of this process's threads that Python's :mod:`threading` did not start
    (empty where the platform lists none: no ``/proc``)."""
    try:
        every = {int(tid) for tid in os.listdir("/proc/self/task")}
    except OSError:
        return set()
    return every - {t.native_id for t in threading.enumerate()}


def set_stream_priority(priority: int, middleware: set[int]) -> tuple[bool, str]:
    """Run the calling thread and the middleware's threads under ``SCHED_FIFO``.

    Parameters
    ----------
    priority : as for :func:`set_thread_priority`
    middleware : native ids of the middleware's threads: :func:`native_threads` after the
        node was made, less :func:`native_threads` before (a thread among them that has ended
        since is passed over)

    Returns
    -------
    bool, str
        as :func:`set_thread_priority` for the calling thread; the message says how many of
        the middleware's threads run at the priority too
    """
    done, message = set_thread_priority(priority)
    if not done or priority == 0:
        return done, message
    raised = sum(set_thread_priority(priority, thread)[0] for thread in sorted(middleware))
    return True, f"{message} (and {raised} of the middleware's threads)"
