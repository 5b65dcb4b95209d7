"""``selfcheck``: does this installation, or this Ray cluster, compute what it should, and the
same table every time? Run it first on a new machine or cluster::

    experiments run selfcheck                     # local pool, one worker per core
    experiments run selfcheck --ray auto          # the same jobs on the local Ray cluster

Each job estimates the volume of the unit ball in ``dim`` dimensions by Monte Carlo: ``samples``
points uniform in the cube [-1, 1]^dim from the job's own seed, the volume being 2^dim times
the fraction that falls inside. The table has one row per dimension: the exact volume
pi^(d/2) / Gamma(d/2 + 1), the pooled estimate over the seeds' jobs, the spread of the jobs'
estimates, and z, the pooled estimate's error in binomial standard errors; ``ok`` is |z| < 4
(a correct installation fails that about once in 16,000 rows). The figure shows every job's
estimate relative to the exact volume, by seed.

Reproducibility: with the same ``--seed``, ``--seeds`` and options, ``table.csv`` is the same
byte for byte (the run prints its sha256) for 1 worker, N workers or a Ray cluster, given the
same numpy version (its generators define the random streams).

Options: ``dims`` (comma-separated dimensions, default 2,3,5), ``samples`` (points per job;
200,000 take about 10 ms), ``sleep`` (seconds each job idles after its work: measures the
runner's speed-up and overhead without load) and ``fail`` (comma-separated job keys that
raise on purpose: checks that a failure is reported with its params and traceback while the
other jobs finish). Job keys are ``d<dim>-s<seed>``.
"""
from __future__ import annotations

import math
import time
from typing import Any, Iterator

import numpy as np

from .experiment import Experiment, ExperimentError, JobResult, Option, Reduction
from .registry import register
from .table import Table

#: Points drawn per block, so that memory stays small whatever ``samples`` is.
BLOCK = 1 << 18


def ball_volume(dim: int) -> float:
    """The volume of the unit ball in ``dim`` dimensions, pi^(d/2) / Gamma(d/2 + 1)."""
    return math.pi ** (dim / 2) / math.gamma(dim / 2 + 1)


def run_job(params: dict, rng_seed: np.random.SeedSequence) -> dict:
    """Estimate the unit ball's volume in ``params["dim"]`` dimensions.

    Parameters
    ----------
    params : dict
        ``dim`` (int), ``samples`` (int), ``sleep`` [s] (float), ``seed`` (the replication,
        for the table only) and, for a deliberately failing job, ``fail: true``.
    rng_seed : numpy.random.SeedSequence
        The job's seed; the only source of randomness.

    Returns
    -------
    dict
        ``dim``, ``samples``, ``inside`` (points inside the ball) and ``estimate``.
    """
    if params.get("fail"):
        raise RuntimeError(f"selfcheck job d{params['dim']}-s{params['seed']} fails on "
                           "purpose (--option fail=...)")
    dim, samples = params["dim"], params["samples"]
    rng = np.random.default_rng(rng_seed)
    inside = 0
    for start in range(0, samples, BLOCK):
        x = rng.random((min(BLOCK, samples - start), dim)) * 2.0 - 1.0
        inside += int(np.count_nonzero(np.einsum("ij,ij->i", x, x) <= 1.0))
    if params["sleep"] > 0:
        time.sleep(params["sleep"])  # the load option, not a wait for anything
    return {"dim": dim, "samples": samples, "inside": inside,
            "estimate": 2.0 ** dim * inside / samples}


def _dims(text: str) -> list[int]:
    try:
        dims = [int(part) for part in text.split(",") if part.strip()]
    except ValueError:
        raise ExperimentError(f"option 'dims' must be comma-separated integers, got {text!r}") \
            from None
    if not dims or any(not 1 <= d <= 20 for d in dims) or len(set(dims)) != len(dims):
        raise ExperimentError(f"option 'dims' must list distinct dimensions in 1..20, "
                              f"got {text!r}")
    return dims


def make_jobs(options: dict[str, Any], seeds: list[int]) -> Iterator[tuple[str, dict]]:
    """One job per dimension and seed, dimension-major: keys ``d<dim>-s<seed>``."""
    if options["samples"] < 1:
        raise ExperimentError(f"option 'samples' must be >= 1, got {options['samples']}")
    if options["sleep"] < 0:
        raise ExperimentError(f"option 'sleep' must be >= 0 s, got {options['sleep']}")
    keys = {f"d{d}-s{s}": (d, s) for d in _dims(options["dims"]) for s in seeds}
    failing = {k.strip() for k in options["fail"].split(",") if k.strip()}
    unknown = sorted(failing - set(keys))
    if unknown:
        raise ExperimentError(f"option 'fail': no job {', '.join(map(repr, unknown))}; the "
                              f"keys are {', '.join(list(keys)[:4])}, ...")
    for key, (dim, seed) in keys.items():
        params = {"dim": dim, "seed": seed, "samples": options["samples"],
                  "sleep": options["sleep"]}
        if key in failing:
            params["fail"] = True
        yield key, params


def reduce(results: list[JobResult], options: dict[str, Any]) -> Reduction:
    """Per dimension: exact volume, pooled estimate, spread over jobs, z and ok; the figure."""
    from matplotlib.figure import Figure  # here: the job workers never need matplotlib

    by_dim: dict[int, list[dict]] = {}
    seeds: dict[int, list[int]] = {}
    for r in results:
        by_dim.setdefault(r.result["dim"], []).append(r.result)
        seeds.setdefault(r.result["dim"], []).append(r.job.params["seed"])
    rows = []
    figure = Figure(figsize=(6.4, 3.6), layout="constrained")
    ax = figure.add_subplot()
    for dim, items in by_dim.items():
        exact = ball_volume(dim)
        samples = sum(i["samples"] for i in items)
        p = sum(i["inside"] for i in items) / samples
        pooled = 2.0 ** dim * p
        stderr = 2.0 ** dim * math.sqrt(max(p * (1 - p), 1e-300) / samples)
        estimates = np.array([i["estimate"] for i in items])
        spread = float(estimates.std(ddof=1)) if len(items) > 1 else float("nan")
        z = (pooled - exact) / stderr
        rows.append([dim, len(items), samples, exact, pooled, spread, z, abs(z) < 4.0])
        ax.plot(seeds[dim], estimates / exact - 1.0, "o", ms=4, label=f"d = {dim}")
    ax.axhline(0.0, color="0.3", lw=0.8)
    ax.set_xlabel("seed (--seeds)")
    ax.set_ylabel("estimate / exact volume - 1")
    ax.set_title("selfcheck: Monte Carlo volume of the unit ball")
    ax.legend(fontsize="small")
    table = Table(["dim", "jobs", "samples", "exact volume", "estimate", "std over jobs", "z",
                   "ok"], rows)
    return Reduction(table, figure)


EXPERIMENT = register(Experiment(
    name="selfcheck",
    description="Monte Carlo volumes of unit balls: does this installation or Ray cluster "
                "compute the right table, and the same one every time? Run it first.",
    job_function=run_job,
    make_jobs=make_jobs,
    reduce=reduce,
    options={
        "dims": Option("2,3,5", "comma-separated dimensions of the unit ball"),
        "samples": Option(200_000, "Monte Carlo points per job (200,000: about 10 ms)"),
        "sleep": Option(0.0, "seconds each job idles after its work (speed-up, overhead)"),
        "fail": Option("", "comma-separated job keys that fail on purpose"),
    },
    default_seeds=8,
))
