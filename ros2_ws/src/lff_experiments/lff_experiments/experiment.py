"""The experiment model: an experiment is a list of independent jobs and a reducer.

A *job* is one call of the experiment's job function, a module-level pure function::

    def run_job(params: dict, rng_seed: numpy.random.SeedSequence) -> dict: ...

``params`` is a plain-JSON dict holding everything the result depends on; ``rng_seed`` is the
job's own seed (:func:`lff_experiments.seeding.job_seed`), the only source of its randomness.
The returned dict must be JSON-serialisable (``json.dumps``; NaN and infinities are allowed).
Being module-level, the function is pickled by reference, so a pool worker or a Ray worker
imports it from the installed package.

The *reducer* turns the finished jobs' results, in job order, into a :class:`Table` and an
optional matplotlib figure (:class:`Reduction`).
"""
from __future__ import annotations

import json
import math
import re
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Callable, Iterable, Mapping, Sequence

import numpy as np

from .table import Table

if TYPE_CHECKING:
    from matplotlib.figure import Figure

#: A job key names the job's result file: letters, digits and ``._=+-``, at most 120 of them.
KEY_PATTERN = re.compile(r"[A-Za-z0-9][A-Za-z0-9._=+-]{0,119}")

JobFunction = Callable[[dict, np.random.SeedSequence], dict]


class ExperimentError(ValueError):
    """A bad experiment definition, option or seed list; the message names the bad field."""


@dataclass(frozen=True)
class Option:
    """One option of an experiment, set on the command line as ``--option NAME=VALUE``.

    Parameters
    ----------
    default : int, float, str or bool
        The value when not given; its type is the option's type.
    help : str
        One line for ``experiments show``.
    """

    default: int | float | str | bool
    help: str

    def parse(self, name: str, text: str) -> int | float | str | bool:
        """The value of ``text`` as this option's type.

        Raises
        ------
        ExperimentError
            ``text`` is not a value of the option's type (the message names ``name``).
        """
        kind = type(self.default)
        if kind is bool:
            lowered = text.strip().lower()
            if lowered in ("1", "true", "yes", "on"):
                return True
            if lowered in ("0", "false", "no", "off"):
                return False
            raise ExperimentError(f"option {name!r} is a boolean (true/false), got {text!r}")
        try:
            value = kind(text)
        except ValueError:
            raise ExperimentError(
                f"option {name!r} must be {'an' if kind is int else 'a'} {kind.__name__}, "
                f"got {text!r}") from None
        if isinstance(value, float) and not math.isfinite(value):
            raise ExperimentError(f"option {name!r} must be finite, got {text!r}")
        return value


@dataclass(frozen=True)
class Job:
    """One job of an experiment.

    Parameters
    ----------
    key : str
        Stable name of the job, unique within the experiment (``KEY_PATTERN``); its result is
        stored as ``jobs/<key>.json``.
    params : dict
        Plain-JSON parameters, the job function's first argument.
    index : int
        Position in the experiment's job list; with the experiment seed it fixes the job's seed.
    """

    key: str
    params: Mapping[str, Any]
    index: int


@dataclass(frozen=True)
class JobResult:
    """A finished job and what its function returned (as read back from its JSON file)."""

    job: Job
    result: dict


@dataclass(frozen=True)
class Reduction:
    """What a reducer returns: the results table and, optionally, a figure for ``figure.png``.

    Parameters
    ----------
    table : Table
    figure : matplotlib.figure.Figure or None
        Build it with ``matplotlib.figure.Figure()`` (not pyplot): it is saved with Agg.
    """

    table: Table
    figure: Figure | None = None


@dataclass(frozen=True)
class Experiment:
    """A registered experiment.

    Parameters
    ----------
    name : str
        The name ``experiments run NAME`` takes.
    description : str
        What it measures; the first line is what ``experiments list`` shows.
    job_function : callable ``(params: dict, rng_seed: SeedSequence) -> dict``
        Module-level and pure: the result depends on ``params`` and ``rng_seed`` alone.
    make_jobs : callable ``(options: dict, seeds: list[int]) -> iterable of (key, params)``
        The job list for resolved options and the replication seeds (``--seeds``); the
        position of each pair is the job's index.
    reduce : callable ``(results: list[JobResult], options: dict) -> Reduction``
        Called with every job's result, in job order, once all jobs have finished.
    options : dict of str to Option
        The experiment's options and their defaults.
    default_seeds : int
        ``--seeds`` when not given: seeds 1..default_seeds.
    """

    name: str
    description: str
    job_function: JobFunction
    make_jobs: Callable[[dict[str, Any], list[int]], Iterable[tuple[str, Mapping[str, Any]]]]
    reduce: Callable[[list[JobResult], dict[str, Any]], Reduction]
    options: Mapping[str, Option] = field(default_factory=dict)
    default_seeds: int = 3

    def __post_init__(self) -> None:
        if not re.fullmatch(r"[a-z][a-z0-9_]*", self.name):
            raise ExperimentError(f"experiment name {self.name!r}: use lower-case letters, "
                                  "digits and underscores, starting with a letter")
        qualname = getattr(self.job_function, "__qualname__", "")
        if not callable(self.job_function) or "<" in qualname or "." in qualname:
            raise ExperimentError(f"experiment {self.name!r}: job_function must be a "
                                  f"module-level function (got {self.job_function!r}), so "
                                  "that workers can import it")
        if self.default_seeds < 1:
            raise ExperimentError(f"experiment {self.name!r}: default_seeds must be >= 1")

    @property
    def summary(self) -> str:
        """The first line of the description."""
        return self.description.strip().splitlines()[0] if self.description.strip() else ""

    def resolve_options(self, given: Mapping[str, str]) -> dict[str, Any]:
        """The experiment's options: the defaults, with ``given`` (name -> text) parsed in.

        Raises
        ------
        ExperimentError
            A name the experiment does not have (the message lists its options), or a value
            that does not parse as the option's type.
        """
        unknown = sorted(set(given) - set(self.options))
        if unknown:
            known = ", ".join(sorted(self.options)) or "none"
            raise ExperimentError(f"experiment {self.name!r} has no option "
                                  f"{', '.join(map(repr, unknown))}; its options: {known}")
        values = {name: option.default for name, option in self.options.items()}
        for name, text in given.items():
            values[name] = self.options[name].parse(name, text)
        return values

    def jobs(self, options: Mapping[str, Any], seeds: Sequence[int]) -> list[Job]:
        """The validated job list for resolved ``options`` and replication ``seeds``.

        Raises
        ------
        ExperimentError
            A key that is malformed or repeated, params that are not a plain-JSON dict, or an
            empty list; the message names the job.
        """
        jobs: list[Job] = []
        seen: set[str] = set()
        for index, (key, params) in enumerate(self.make_jobs(dict(options), list(seeds))):
            if not isinstance(key, str) or not KEY_PATTERN.fullmatch(key):
                raise ExperimentError(f"experiment {self.name!r}, job {index}: key {key!r} is "
                                      f"not of the form {KEY_PATTERN.pattern}")
            if key in seen:
                raise ExperimentError(f"experiment {self.name!r}: job key {key!r} is repeated")
            seen.add(key)
            jobs.append(Job(key, plain_json_params(self.name, key, params), index))
        if not jobs:
            raise ExperimentError(f"experiment {self.name!r} made no jobs for options "
                                  f"{dict(options)} and seeds {list(seeds)}")
        return jobs


def plain_json_params(experiment: str, key: str, params: Any) -> dict[str, Any]:
    """``params`` as it reads back from JSON, which must give the same value.

    Raises
    ------
    ExperimentError
        ``params`` is not a dict, holds values JSON cannot carry (NaN, numpy scalars, objects)
        or changes on the way (tuples, non-string keys).
    """
    where = f"experiment {experiment!r}, job {key!r}: params"
    if not isinstance(params, dict):
        raise ExperimentError(f"{where} must be a dict, got {type(params).__name__}")
    try:
        text = json.dumps(params, allow_nan=False, sort_keys=True)
    except (TypeError, ValueError) as exc:
        raise ExperimentError(f"{where} are not plain JSON: {exc}") from None
    back = json.loads(text)
    if back != params or not _same_types(back, params):
        raise ExperimentError(f"{where} change through JSON (tuples or non-string keys?): "
                              f"{params!r}")
    return back


def _same_types(a: Any, b: Any) -> bool:
    if type(a) is not type(b):
        return False
    if isinstance(a, dict):
        return all(_same_types(a[k], b[k]) for k in a)
    if isinstance(a, list):
        return all(_same_types(x, y) for x, y in zip(a, b))
    return True
