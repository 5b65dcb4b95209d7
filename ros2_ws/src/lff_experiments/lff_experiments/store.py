"""The output directory of an experiment run (``--out DIR``, default ``results/<name>/``)::

    jobs/<key>.json    one file per finished job, written the moment its result arrives:
                       experiment, key, index, params, seed (entropy, spawn_key), result,
                       seconds (the job's own time) and worker (host:pid)
    failures.json      the jobs that failed in the latest run: key, index, params, seed, error,
                       traceback and worker; absent when none failed
    table.md           the reducer's table as Markdown     } written once every job has
    table.csv          the same table as CSV               } finished
    figure.png         the experiment's figure, if it has one

Every file is written atomically (a temporary file beside it, flushed, fsynced and renamed over
it): a reader, or a run that was killed, sees a whole file or the previous one, never part of
one. A rerun of the same command treats a job as finished when its file exists and records the
same experiment, key, index, params and seed; any other job file (missing, unreadable, or from
other options or another ``--seed``) is computed again and overwritten.
"""
from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from lff_common.atomic import atomic_write

from .experiment import Job
from .seeding import seed_record

JOBS_DIR = "jobs"
FAILURES_FILE = "failures.json"


class ResultStore:
    """The job results and failures of one experiment in one output directory.

    Parameters
    ----------
    root : Path
        The output directory; created when missing.
    experiment : str
        The experiment's name, recorded in and checked against every job file.
    """

    def __init__(self, root: Path, experiment: str) -> None:
        self.root = Path(root)
        self.experiment = experiment
        self.jobs_dir = self.root / JOBS_DIR
        self.jobs_dir.mkdir(parents=True, exist_ok=True)
        self.failures: list[dict[str, Any]] = []

    def job_file(self, job: Job) -> Path:
        """Where ``job``'s result is stored."""
        return self.jobs_dir / f"{job.key}.json"

    def _identity(self, job: Job, seed: np.random.SeedSequence) -> dict[str, Any]:
        return {"experiment": self.experiment, "key": job.key, "index": job.index,
                "params": dict(job.params), "seed": seed_record(seed)}

    def load(self, job: Job, seed: np.random.SeedSequence) -> dict | None:
        """The stored result of ``job`` computed with ``seed``, or None if there is none.

        A file that is unreadable or records another experiment, index, params or seed counts
        as none (the job runs again and overwrites it).
        """
        try:
            record = json.loads(self.job_file(job).read_text())
        except (OSError, ValueError):
            return None
        if not isinstance(record, dict) or "result" not in record:
            return None
        identity = self._identity(job, seed)
        if any(record.get(k) != v for k, v in identity.items()):
            return None
        return record["result"]

    def save(self, job: Job, seed: np.random.SeedSequence, result_json: str, seconds: float,
             worker: str) -> dict:
        """Store a finished job's result atomically; returns the result as read from JSON.

        Parameters
        ----------
        job, seed : the job and the seed it ran with
        result_json : str
            The job function's return value as JSON text (``json.dumps``).
        seconds : float
            The job's own run time in its worker [s].
        worker : str
            ``host:pid`` of the worker process that ran it.
        """
        result = json.loads(result_json)
        record = {**self._identity(job, seed), "result": result, "seconds": round(seconds, 6),
                  "worker": worker}
        with atomic_write(self.job_file(job)) as handle:
            json.dump(record, handle, indent=1)
            handle.write("\n")
        return result

    def record_failure(self, job: Job, seed: np.random.SeedSequence, error: str,
                       traceback: str, worker: str) -> None:
        """Add a failed job to this run's ``failures.json`` (rewritten atomically)."""
        self.failures.append({**self._identity(job, seed), "error": error,
                              "traceback": traceback, "worker": worker})
        self.write_text(FAILURES_FILE, json.dumps(self.failures, indent=1) + "\n")

    def clear_failures(self) -> None:
        """Forget the failures of a previous run (its ``failures.json``) at a run's start."""
        self.failures = []
        (self.root / FAILURES_FILE).unlink(missing_ok=True)

    def write_text(self, name: str, text: str) -> Path:
        """Write ``root/name`` atomically; returns its path."""
        path = self.root / name
        with atomic_write(path) as handle:
            handle.write(text)
        return path

    def write_bytes(self, name: str, data: bytes) -> Path:
        """Write ``root/name`` atomically; returns its path."""
        path = self.root / name
        with atomic_write(path, "wb") as handle:
            handle.write(data)
        return path
