"""Heavy work of a control node in a process of its own, at low priority. ROS-free.

A node that streams at 500 Hz cannot compute seconds of EM in one of its threads: the
interpreter's lock would go to the computation for milliseconds at a time. :class:`Worker`
runs such work in one child process (started once, with the ``spawn`` method, so it holds no
copy of the node's DDS state), niced so that the machine's scheduler prefers the stream, and
deaf to Ctrl-C (the node decides when it ends).
"""
from __future__ import annotations

import multiprocessing
import os
import signal
from concurrent.futures import ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool
from typing import Any, Callable

NICENESS = 10
"""How much lower the worker's priority is than the node's (Linux nice increment)."""


class WorkerError(RuntimeError):
    """The worker process died while working (killed, out of memory); a new one is started
    for the next job."""


def _init_worker() -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    os.nice(NICENESS)


class Worker:
    """Runs module-level functions in a child process, one at a time.

    The arguments and the result travel by pickling; an exception the function raises is
    raised by :meth:`run` as it was.
    """

    def __init__(self) -> None:
        self._pool: ProcessPoolExecutor | None = None

    def run(self, function: Callable[..., Any], *args: Any) -> Any:
        """``function(*args)`` in the worker process; blocks the calling thread only.

        Raises
        ------
        WorkerError
            the worker process died before it answered
        """
        if self._pool is None:
            self._pool = ProcessPoolExecutor(max_workers=1, initializer=_init_worker,
                                             mp_context=multiprocessing.get_context("spawn"))
        try:
            return self._pool.submit(function, *args).result()
        except BrokenProcessPool as exc:
            self._pool = None
            raise WorkerError(f"the worker process died: {exc}") from None

    def close(self) -> None:
        """Stop the worker process (a job still running is abandoned)."""
        if self._pool is not None:
            self._pool.shutdown(wait=False, cancel_futures=True)
            self._pool = None
