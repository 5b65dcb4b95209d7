"""Each job's seed, from the experiment seed and the job's index alone.

Job ``i`` of an experiment run with seed ``S`` (``--seed S``, default 0) gets::

    numpy.random.SeedSequence(entropy=S, spawn_key=(i,))

which is exactly ``numpy.random.SeedSequence(S).spawn(n)[i]`` for any ``n > i``: the i-th child
of the experiment's seed sequence. It depends on nothing else: not on the number of workers,
the machine, the executor or the order in which jobs finish, so one worker, N workers and a
Ray cluster compute the same results. A job turns it into a generator with
``numpy.random.default_rng(rng_seed)``, or into an int for an API that wants one with
``int(rng_seed.generate_state(1)[0])``.

Reordering or inserting jobs changes the indices, and so the seeds, of the jobs after them;
each stored result records the seed it was computed with, and a rerun recomputes a job whose
seed (or params) no longer match (:mod:`lff_experiments.store`).

Jobs that must see the same random draws (one training set for every method compared on it)
take a :func:`shared_seed` keyed on what they share, not on their index: the same whatever
jobs run beside them, so a run of some methods reproduces those methods' rows of a full run.
"""
from __future__ import annotations

import numpy as np


def job_seed(experiment_seed: int, index: int) -> np.random.SeedSequence:
    """The seed sequence of job ``index`` of an experiment run with ``experiment_seed``.

    Parameters
    ----------
    experiment_seed : int
        Non-negative experiment seed.
    index : int
        Non-negative position of the job in the experiment's job list.

    Returns
    -------
    numpy.random.SeedSequence
        ``SeedSequence(entropy=experiment_seed, spawn_key=(index,))``.
    """
    if isinstance(experiment_seed, bool) or not isinstance(experiment_seed, int) \
            or experiment_seed < 0:
        raise ValueError(f"experiment_seed must be a non-negative int, got {experiment_seed!r}")
    if isinstance(index, bool) or not isinstance(index, int) or index < 0:
        raise ValueError(f"index must be a non-negative int, got {index!r}")
    return np.random.SeedSequence(entropy=experiment_seed, spawn_key=(index,))


#: First element of a shared seed's spawn key: far above any job index, so a shared seed is
#: never a job's seed, nor a child a job spawns from its own.
SHARED_PREFIX = 2 ** 62


def shared_seed(rng_seed: np.random.SeedSequence, key: tuple[int, ...]) -> np.random.SeedSequence:
    """The seed that every job of one experiment run naming ``key`` gets, whatever its index.

    Parameters
    ----------
    rng_seed : numpy.random.SeedSequence
        The calling job's own seed (:func:`job_seed`); only its experiment seed is used.
    key : tuple of int
        Non-negative ints naming what the jobs share (e.g. object, ratio, replication seed).

    Returns
    -------
    numpy.random.SeedSequence
        ``SeedSequence(entropy=experiment_seed, spawn_key=(SHARED_PREFIX, *key))``.
    """
    if not key or any(isinstance(k, bool) or not isinstance(k, int) or k < 0 for k in key):
        raise ValueError(f"key must be a non-empty tuple of non-negative ints, got {key!r}")
    return np.random.SeedSequence(entropy=rng_seed.entropy, spawn_key=(SHARED_PREFIX, *key))


def seed_record(seed: np.random.SeedSequence) -> dict:
    """The JSON record of a job's seed, stored with its result: entropy and spawn key."""
    return {"entropy": int(seed.entropy), "spawn_key": [int(k) for k in seed.spawn_key]}
