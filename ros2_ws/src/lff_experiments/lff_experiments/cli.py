"""The ``experiments`` command::

    experiments list
    experiments show NAME [--seeds S] [--seed N] [--option KEY=VALUE ...]
    experiments run NAME [--workers N | --ray ADDRESS|auto] [--seeds S] [--seed N]
                         [--out DIR] [--option KEY=VALUE ...]

Exit status of ``run``: 0 when every job finished and the table was written, 1 when a job
failed (the others finish; a rerun retries only what has no result) or no Ray cluster
answered, 2 for a bad command line, 130 after Ctrl-C.
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import Sequence

from . import registry
from .executors import ExecutorError, make_executor
from .experiment import Experiment, ExperimentError, Job
from .runner import describe, run_experiment
from .seeding import job_seed


def parse_seeds(text: str) -> list[int]:
    """The replication seeds of ``--seeds``.

    A single number N means seeds 1..N; otherwise a comma-separated list of seeds and
    inclusive ranges A-B, e.g. ``1-5,9`` (seeds are non-negative and listed once).

    Raises
    ------
    argparse.ArgumentTypeError
        A malformed list, an empty range, a repeated seed or N < 1.
    """
    parts = [p.strip() for p in text.split(",")]
    try:
        if len(parts) == 1 and parts[0].isdigit():
            count = int(parts[0])
            if count < 1:
                raise argparse.ArgumentTypeError(f"--seeds {text!r}: N must be >= 1")
            return list(range(1, count + 1))
        seeds: list[int] = []
        for part in parts:
            low, dash, high = part.partition("-")
            first, last = int(low), int(high) if dash else int(low)
            if first > last:
                raise argparse.ArgumentTypeError(f"--seeds {text!r}: empty range {part!r}")
            seeds += range(first, last + 1)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"--seeds {text!r}: give N (seeds 1..N) or a list like 1-5,9") from None
    if len(set(seeds)) != len(seeds):
        raise argparse.ArgumentTypeError(f"--seeds {text!r}: a seed is listed twice")
    return seeds


def _option(text: str) -> tuple[str, str]:
    name, eq, value = text.partition("=")
    if not eq or not name.strip():
        raise argparse.ArgumentTypeError(f"--option {text!r}: expected KEY=VALUE")
    return name.strip(), value


def _non_negative(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        value = -1
    if value < 0:
        raise argparse.ArgumentTypeError(f"expected a non-negative integer, got {text!r}")
    return value


def _positive(text: str) -> int:
    value = _non_negative(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {text!r}")
    return value


def build_parser() -> argparse.ArgumentParser:
    """The command's argument parser."""
    parser = argparse.ArgumentParser(
        prog="experiments", description="Run the project's experiments: sweeps of seeded "
        "jobs on a local process pool or a Ray cluster, resumable, reduced to tables.")
    commands = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    commands.add_parser("list", help="the registered experiments")

    def selection(sub: argparse.ArgumentParser) -> None:
        sub.add_argument("name", metavar="NAME", help="a registered experiment")
        sub.add_argument("--seeds", type=parse_seeds, metavar="S",
                         help="replication seeds: N (1..N) or a list like 1-5,9 "
                              "(default: the experiment's)")
        sub.add_argument("--seed", type=_non_negative, default=0, metavar="N",
                         help="experiment seed; job i's seed is SeedSequence(N, "
                              "spawn_key=(i,)) (default 0)")
        sub.add_argument("--option", type=_option, action="append", default=[],
                         metavar="KEY=VALUE", help="an experiment option (see show)")

    show = commands.add_parser("show", help="an experiment's options and jobs")
    selection(show)
    run = commands.add_parser("run", help="run an experiment's unfinished jobs, write its table")
    selection(run)
    where = run.add_mutually_exclusive_group()
    where.add_argument("--workers", type=_positive, metavar="N",
                       help="local worker processes (default: one per core)")
    where.add_argument("--ray", metavar="ADDRESS",
                       help="run on a Ray cluster: auto (the one started on this machine with "
                            "`ray start --head`) or the head's HOST:PORT")
    run.add_argument("--out", type=Path, metavar="DIR",
                     help="output directory (default: results/NAME)")
    return parser


def _show(experiment: Experiment, options: dict, seeds: list[int], seed: int,
          jobs: list[Job]) -> str:
    lines = [f"{experiment.name}: {experiment.description}", "", "options (--option KEY=VALUE):"]
    for key, option in experiment.options.items():
        lines.append(f"  {key} = {options[key]!r}  (default {option.default!r}; {option.help})")
    if not experiment.options:
        lines.append("  none")
    lines += ["", f"seeds: {seeds} (default: 1..{experiment.default_seeds}); experiment seed "
              f"{seed}", f"{len(jobs)} jobs (index, key, seed spawn key, params):"]
    width = max(len(job.key) for job in jobs)
    for job in jobs:
        spawn_key = job_seed(seed, job.index).spawn_key
        lines.append(f"  {job.index:5d}  {job.key:<{width}}  {spawn_key}  {dict(job.params)}")
    return "\n".join(lines)


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``experiments`` console script; returns the exit status."""
    started = time.perf_counter()
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command == "list":
        for name in registry.names():
            print(f"{name:<16} {registry.get(name).summary}")
        return 0
    try:
        experiment = registry.get(args.name)
        given = dict(args.option)
        if len(given) != len(args.option):
            raise ExperimentError("an --option is given twice")
        options = experiment.resolve_options(given)
        seeds = args.seeds or list(range(1, experiment.default_seeds + 1))
        jobs = experiment.jobs(options, seeds)
    except (registry.UnknownExperiment, ExperimentError) as exc:
        parser.exit(2, f"{parser.prog} {args.command}: error: {exc}\n")
    if args.command == "show":
        print(_show(experiment, options, seeds, args.seed, jobs))
        return 0
    out = args.out or Path("results") / experiment.name
    try:
        executor = make_executor(args.workers, args.ray)
    except ExecutorError as exc:
        print(f"experiments: error: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("experiments: interrupted before any job started", file=sys.stderr)
        return 130
    with executor:
        report = run_experiment(experiment, executor, out, options=options, seeds=seeds,
                                experiment_seed=args.seed, started=started)
        print(describe(report, experiment, executor, out), flush=True)
    if report.interrupted:
        return 130
    return 1 if report.failures else 0


if __name__ == "__main__":
    sys.exit(main())
