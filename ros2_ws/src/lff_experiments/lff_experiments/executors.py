"""Where jobs run: a local process pool (the default) or a Ray cluster.

Both run the same worker-side call, :func:`execute`, which never raises: a job's exception
comes back as a failed :class:`Outcome` with its traceback, so one failing job does not stop
the others. An executor yields outcomes as jobs finish, in any order; the runner orders results
by job index, so where and in which order jobs ran does not change a table.

Ctrl-C: the runner calls :meth:`Executor.stop`, which cancels every job not started yet and
stops the running ones: the pool's workers are terminated (they ignore SIGINT themselves, so
the driver alone decides), Ray's tasks are cancelled with ``ray.cancel(ref, force=True)``.
"""
from __future__ import annotations

import json
import logging
import multiprocessing
import os
import resource
import signal
import socket
import time
import traceback
from abc import ABC, abstractmethod
from concurrent.futures import Future, ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from typing import Any, Iterator, Mapping, MutableMapping, Sequence

import numpy as np

from .experiment import JobFunction

#: The environment that keeps Ray quiet and on this machine (also in env.sh and the tests'
#: conftest.py): no usage statistics sent, and the node's address is 127.0.0.1 (Ray otherwise
#: replaces a loopback --node-ip-address by the machine's network address and binds there).
#: For a multi-node cluster set RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER=1 (README, "stays on this
#: machine").
RAY_ENVIRONMENT = {"RAY_USAGE_STATS_ENABLED": "0", "RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER": "0"}


class ExecutorError(RuntimeError):
    """An executor could not be set up (bad worker count, no Ray cluster at the address)."""


def apply_ray_environment(env: MutableMapping[str, str]) -> MutableMapping[str, str]:
    """Set :data:`RAY_ENVIRONMENT` in ``env``: usage statistics always off; the loopback-only
    setting unless ``env`` already chooses otherwise. Returns ``env``."""
    env["RAY_USAGE_STATS_ENABLED"] = "0"
    env.setdefault("RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER",
                   RAY_ENVIRONMENT["RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER"])
    return env


@dataclass(frozen=True)
class Task:
    """What a worker needs to run one job: its key, params and seed."""

    key: str
    params: Mapping[str, Any]
    seed: np.random.SeedSequence


@dataclass(frozen=True)
class Outcome:
    """One job's outcome, as a worker reports it.

    Parameters
    ----------
    key : str
        The job's key.
    ok : bool
        The job function returned a JSON-serialisable dict.
    payload : str
        The result as JSON text if ``ok``, else the traceback.
    error : str
        ``"ExceptionType: message"`` if not ``ok``, else ``""``.
    seconds : float
        The job's own run time in the worker [s].
    worker : str
        ``host:pid`` of the worker process ("" when the job never reached one).
    peak_rss_kib : int
        The worker process's peak resident memory so far [KiB] (0 when unknown).
    """

    key: str
    ok: bool
    payload: str
    error: str
    seconds: float
    worker: str
    peak_rss_kib: int

    @classmethod
    def lost(cls, key: str, exc: BaseException) -> Outcome:
        """A job whose worker never reported (it died, or the job could not be sent)."""
        text = "".join(traceback.format_exception(exc))
        return cls(key, False, text, f"{type(exc).__name__}: {exc}".strip(), 0.0, "", 0)


def execute(fn: JobFunction, key: str, params: Mapping[str, Any],
            seed: np.random.SeedSequence) -> Outcome:
    """Run one job in a worker and report its outcome; never raises for the job's errors.

    Parameters
    ----------
    fn : the experiment's job function
    key : the job's key
    params : the job's plain-JSON params
    seed : the job's seed sequence
    """
    start = time.perf_counter()
    try:
        result = fn(dict(params), seed)
        if not isinstance(result, dict):
            raise TypeError(f"the job function returned a {type(result).__name__}, not a dict")
        payload, error, ok = json.dumps(result), "", True
    except Exception as exc:  # reported with its traceback; the other jobs go on
        payload, error, ok = traceback.format_exc(), f"{type(exc).__name__}: {exc}", False
    seconds = time.perf_counter() - start
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss  # KiB on Linux
    return Outcome(key, ok, payload, error, seconds, f"{socket.gethostname()}:{os.getpid()}",
                   int(peak))


class Executor(ABC):
    """Runs tasks and yields their outcomes as they finish; a context manager."""

    #: One line saying where the jobs run, for the run's summary.
    description: str

    @abstractmethod
    def run(self, fn: JobFunction, tasks: Sequence[Task]) -> Iterator[Outcome]:
        """Start every task and yield one :class:`Outcome` per task as each finishes."""

    @abstractmethod
    def stop(self) -> None:
        """Cancel the tasks not started and stop the running ones (Ctrl-C)."""

    @abstractmethod
    def close(self) -> None:
        """Release the workers (or the cluster connection) after a run."""

    def __enter__(self) -> Executor:
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.close()


def _ignore_sigint() -> None:
    """Pool worker initializer: Ctrl-C is the driver's to handle (it terminates workers)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


class LocalPool(Executor):
    """A ``concurrent.futures.ProcessPoolExecutor`` with the spawn start method.

    Parameters
    ----------
    workers : int or None
        Worker processes; None is ``os.cpu_count()``. No more are started than there are tasks.
    """

    def __init__(self, workers: int | None = None) -> None:
        if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int)
                                    or workers < 1):
            raise ExecutorError(f"workers must be a positive int, got {workers!r}")
        self.workers = workers or os.cpu_count() or 1
        self.description = (f"local process pool, {self.workers} "
                            f"worker{'s' if self.workers > 1 else ''}")
        self._pool: ProcessPoolExecutor | None = None
        self._children_before: set[multiprocessing.process.BaseProcess] = set()

    def run(self, fn: JobFunction, tasks: Sequence[Task]) -> Iterator[Outcome]:
        if not tasks:
            return
        self._children_before = set(multiprocessing.active_children())
        self._pool = ProcessPoolExecutor(max_workers=min(self.workers, len(tasks)),
                                         mp_context=multiprocessing.get_context("spawn"),
                                         initializer=_ignore_sigint)
        futures: dict[Future, str] = {
            self._pool.submit(execute, fn, t.key, t.params, t.seed): t.key for t in tasks}
        for future in as_completed(futures):
            exc = future.exception()
            yield future.result() if exc is None else Outcome.lost(futures[future], exc)

    def stop(self) -> None:
        if self._pool is None:
            return
        self._pool.shutdown(wait=False, cancel_futures=True)
        # ProcessPoolExecutor cannot stop a running call (terminate_workers() is Python 3.14):
        # terminate the worker processes, the children this pool started.
        workers = set(multiprocessing.active_children()) - self._children_before
        for process in workers:
            process.terminate()
        for process in workers:
            process.join(timeout=10.0)
            if process.is_alive():
                process.kill()
                process.join()

    def close(self) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)
            self._pool = None


class RayCluster(Executor):
    """Jobs as Ray tasks (one CPU each) on a running Ray cluster.

    Parameters
    ----------
    address : str
        ``auto`` (the cluster ``ray start --head`` started on this machine) or ``HOST:PORT``
        of a cluster's head (its GCS); this process must run on a node of that cluster.

    Raises
    ------
    ExecutorError
        No cluster answers at ``address``.
    """

    def __init__(self, address: str) -> None:
        apply_ray_environment(os.environ)  # before ray is imported
        import ray

        self._ray = ray
        try:
            ray.init(address=address, include_dashboard=False, logging_level=logging.WARNING,
                     log_to_driver=True)
        except (ConnectionError, ValueError, RuntimeError) as exc:
            raise ExecutorError(
                f"--ray {address}: cannot connect to a Ray cluster ({exc}). Start one on this "
                "machine with `ray start --head --num-cpus=N`, or give the head's HOST:PORT"
            ) from None
        cpus = ray.cluster_resources().get("CPU", 0)
        where = ray.get_runtime_context().gcs_address
        self.description = (f"Ray cluster at {where}"
                            f"{'' if where == address else f' (--ray {address})'}, {cpus:g} CPUs")
        self._refs: dict[Any, str] = {}

    def run(self, fn: JobFunction, tasks: Sequence[Task]) -> Iterator[Outcome]:
        ray = self._ray
        remote = ray.remote(num_cpus=1)(execute)
        self._refs = {remote.remote(fn, t.key, t.params, t.seed): t.key for t in tasks}
        pending = list(self._refs)
        while pending:
            ready, pending = ray.wait(pending, num_returns=1)
            if pending:  # and whatever else has finished meanwhile, without waiting
                more, pending = ray.wait(pending, num_returns=len(pending), timeout=0)
                ready += more
            for ref in ready:
                key = self._refs.pop(ref)
                try:
                    outcome = ray.get(ref)
                except ray.exceptions.RayError as exc:  # the worker died, the node was lost
                    outcome = Outcome.lost(key, exc)
                yield outcome

    def stop(self) -> None:
        for ref in self._refs:
            self._ray.cancel(ref, force=True)
        self._refs = {}

    def close(self) -> None:
        self._ray.shutdown()


def make_executor(workers: int | None = None, ray_address: str | None = None) -> Executor:
    """The executor the command line asks for: Ray if ``ray_address``, else a local pool.

    Raises
    ------
    ExecutorError
        Both are given (a Ray cluster runs as many jobs at once as it has CPUs), a bad worker
        count, or no Ray cluster at the address.
    """
    if ray_address is not None:
        if workers is not None:
            raise ExecutorError("--workers is for the local pool; a Ray cluster runs as many "
                                "jobs at once as it has CPUs (ray start --num-cpus=N)")
        return RayCluster(ray_address)
    return LocalPool(workers)
