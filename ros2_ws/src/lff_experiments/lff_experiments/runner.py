"""Run an experiment: skip the finished jobs, run the rest, store each result as it arrives,
report failures, and reduce to the table and figure once every job has finished."""
from __future__ import annotations

import hashlib
import io
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO, Any, Mapping, Sequence

from tqdm import tqdm

from .executors import Executor, Task
from .experiment import Experiment, JobResult
from .seeding import job_seed
from .store import FAILURES_FILE, ResultStore


@dataclass
class RunReport:
    """What a run did.

    Attributes
    ----------
    total : int
        Jobs of the experiment.
    skipped : int
        Jobs whose results were already stored (a resumed run).
    ran : int
        Jobs that finished in this run.
    failures : list of dict
        The jobs that failed in this run (as in ``failures.json``).
    interrupted : bool
        The run was stopped by Ctrl-C.
    table_files : list of Path
        ``table.md``, ``table.csv`` and ``figure.png`` where written (all jobs finished).
    markdown : str
        The table as Markdown ("" when it was not written).
    wall_seconds : float
        Wall time of the run [s].
    job_seconds : float
        The run's jobs' own time in their workers, added up [s] (wall x workers when the
        workers were never idle and the runner cost nothing).
    peak_rss_kib : dict of str to int
        Peak resident memory of each worker that ran a job [KiB], by ``host:pid``.
    """

    total: int
    skipped: int = 0
    ran: int = 0
    failures: list[dict[str, Any]] = field(default_factory=list)
    interrupted: bool = False
    table_files: list[Path] = field(default_factory=list)
    markdown: str = ""
    wall_seconds: float = 0.0
    job_seconds: float = 0.0
    peak_rss_kib: dict[str, int] = field(default_factory=dict)

    @property
    def finished(self) -> int:
        """Jobs with a stored result now."""
        return self.skipped + self.ran


def run_experiment(experiment: Experiment, executor: Executor, out: Path, *,
                   options: Mapping[str, Any], seeds: Sequence[int], experiment_seed: int = 0,
                   progress: IO[str] | None = sys.stderr,
                   started: float | None = None) -> RunReport:
    """Run every unfinished job of ``experiment`` on ``executor`` and reduce the results.

    Parameters
    ----------
    experiment : the experiment
    executor : where the jobs run; the caller closes it
    out : the output directory (``lff_experiments.store`` describes it)
    options : resolved options (``Experiment.resolve_options``)
    seeds : replication seeds (``--seeds``)
    experiment_seed : the experiment seed (``--seed``); job i's seed is ``job_seed(S, i)``
    progress : where the progress bar goes (None: no bar)
    started : ``time.perf_counter()`` when the wall time starts (default: now), e.g. before
        the executor connected to its cluster

    Returns
    -------
    RunReport
        Ctrl-C is not raised: the running jobs are stopped and the report says
        ``interrupted``; the results stored so far are kept for a rerun.
    """
    start = time.perf_counter() if started is None else started
    jobs = experiment.jobs(options, seeds)
    store = ResultStore(out, experiment.name)
    store.clear_failures()
    seeds_of = {job.key: job_seed(experiment_seed, job.index) for job in jobs}
    results: dict[str, dict] = {}
    for job in jobs:
        stored = store.load(job, seeds_of[job.key])
        if stored is not None:
            results[job.key] = stored
    report = RunReport(total=len(jobs), skipped=len(results))
    todo = [job for job in jobs if job.key not in results]
    by_key = {job.key: job for job in todo}
    bar = tqdm(total=len(jobs), initial=len(results), unit="job", desc=experiment.name,
               file=progress, disable=progress is None, dynamic_ncols=True)
    try:
        tasks = [Task(job.key, job.params, seeds_of[job.key]) for job in todo]
        for outcome in executor.run(experiment.job_function, tasks):
            job = by_key[outcome.key]
            report.job_seconds += outcome.seconds
            if outcome.worker:
                report.peak_rss_kib[outcome.worker] = max(
                    outcome.peak_rss_kib, report.peak_rss_kib.get(outcome.worker, 0))
            if outcome.ok:
                results[job.key] = store.save(job, seeds_of[job.key], outcome.payload,
                                              outcome.seconds, outcome.worker)
                report.ran += 1
            else:
                store.record_failure(job, seeds_of[job.key], outcome.error, outcome.payload,
                                     outcome.worker)
                if progress is not None:
                    bar.write(f"job {job.key} failed: {outcome.error}  params "
                              f"{dict(job.params)}", file=progress)
            bar.update(1)
            if store.failures:
                bar.set_postfix(failed=len(store.failures), refresh=False)
    except KeyboardInterrupt:
        executor.stop()
        report.interrupted = True
        # Ctrl-C can land between a result's rename into place and its count: count from disk.
        for job in todo:
            if job.key not in results:
                stored = store.load(job, seeds_of[job.key])
                if stored is not None:
                    results[job.key] = stored
        report.ran = len(results) - report.skipped
    finally:
        bar.close()
    report.failures = list(store.failures)
    if len(results) == len(jobs):
        ordered = [JobResult(job, results[job.key]) for job in jobs]
        reduction = experiment.reduce(ordered, dict(options))
        report.markdown = reduction.table.to_markdown()
        report.table_files.append(store.write_text("table.md", report.markdown))
        report.table_files.append(store.write_text("table.csv", reduction.table.to_csv()))
        if reduction.figure is not None:
            png = io.BytesIO()
            reduction.figure.savefig(png, format="png", dpi=110, metadata={"Software": None})
            report.table_files.append(store.write_bytes("figure.png", png.getvalue()))
    report.wall_seconds = time.perf_counter() - start
    return report


def describe(report: RunReport, experiment: Experiment, executor: Executor, out: Path) -> str:
    """The lines the command prints after a run (the table first, when there is one)."""
    lines: list[str] = []
    if report.markdown:
        lines += [report.markdown]
    lines.append(f"{experiment.name}: {report.total} jobs, {report.ran} run now, "
                 f"{report.skipped} already done, {len(report.failures)} failed; "
                 f"{executor.description}; wall time {report.wall_seconds:.1f} s, "
                 f"jobs' own time {report.job_seconds:.1f} s")
    if report.peak_rss_kib:
        peaks = sorted(report.peak_rss_kib.values())
        lines.append(f"peak resident memory per worker: max {peaks[-1] / 1024:.0f} MiB, "
                     f"median {peaks[len(peaks) // 2] / 1024:.0f} MiB over {len(peaks)} "
                     f"worker{'s' if len(peaks) > 1 else ''}")
    for failure in report.failures:
        last = failure["traceback"].strip().splitlines()[-1:] or [failure["error"]]
        lines.append(f"FAILED {failure['key']} (index {failure['index']}), params "
                     f"{failure['params']}: {last[0]}")
    if report.failures:
        lines.append(f"tracebacks: {out / FAILURES_FILE}; fix the cause and rerun the same "
                     "command (finished jobs are kept)")
    if report.interrupted:
        lines.append(f"interrupted: {report.finished} of {report.total} jobs finished "
                     f"(stored in {out / 'jobs'}); rerun the same command to resume")
    if report.table_files:
        csv_digest = hashlib.sha256((out / "table.csv").read_bytes()).hexdigest()[:16]
        lines.append("wrote " + ", ".join(str(p) for p in report.table_files)
                     + f" (table.csv sha256 {csv_digest})")
    elif not report.interrupted:
        lines.append(f"no table: {report.total - report.finished} of {report.total} jobs have "
                     "no result")
    return "\n".join(lines)

