"""Rejection sampling from a MultiDonut ([GB12] Sect. 6.3, Eq. 20; math.md §6.3).

The proposal is the naught Gaussian ``h(x) = N(x | mu_0, S_0)``; a proposal is accepted with
probability ``a(x) = prod_k (1 - exp(-q_k(x) / 2))`` (zero outside the box). Since
``P(x) = h(x) a(x) / Z`` and ``a <= 1``, the envelope ``h / Z`` covers P and the accepted
proposals are exact, independent draws from P. The acceptance rate is ``Z = E_h[a]`` itself:
the number of proposals per sample is geometric with mean ``1 / Z``; :func:`estimate_normaliser`
estimates it by Monte Carlo, and every :class:`Draw` says how many proposals it took.

Proposals are drawn in batches (vectorised) and the first accepted one in order is returned,
which is the same as drawing them one by one; a batch that accepts nothing doubles the next
one's size, so a low acceptance rate costs few Python iterations.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from lff_common import validation

from .multidonut import MultiDonut

BATCH = 32
"""Proposals in the first batch."""
MAX_BATCH = 8192
"""The largest batch."""
MAX_PROPOSALS = 2_000_000
"""Proposals drawn before giving up on one sample: an acceptance rate below 1e-6 means the
holes (or the box) leave the naught Gaussian almost no mass, which no trial budget can sample."""


class SamplingError(ValueError):
    """No proposal was accepted within the budget."""


@dataclass(frozen=True, eq=False)
class Draw:
    """One sample and what it cost.

    Attributes
    ----------
    value : the sample, shape (P,)
    proposals : proposals drawn for it (>= 1), the accepted one included
    """

    value: np.ndarray
    proposals: int


def _proposals(distribution: MultiDonut, rng: np.random.Generator, n: int,
               factor: np.ndarray) -> np.ndarray:
    return distribution.mean + rng.standard_normal((n, distribution.dimension)) @ factor.T


def sample(distribution: MultiDonut, rng: validation.RandomState = None, *,
           max_proposals: int = MAX_PROPOSALS) -> Draw:
    """One exact draw from ``distribution`` (module notes).

    Parameters
    ----------
    distribution : the MultiDonut
    rng : seed or Generator (:func:`lff_common.validation.random_state`)
    max_proposals : give up after this many

    Raises
    ------
    SamplingError
        no proposal accepted within ``max_proposals``
    """
    rng = validation.random_state(rng, "rng")
    budget = validation.count(max_proposals, "max_proposals", minimum=1)
    factor = distribution.naught_cholesky()
    drawn, batch = 0, BATCH
    while drawn < budget:
        n = min(batch, budget - drawn)
        x = _proposals(distribution, rng, n, factor)
        accepted = np.log(rng.random(n)) < distribution.log_acceptance(x)
        if accepted.any():
            first = int(np.argmax(accepted))
            return Draw(x[first], drawn + first + 1)
        drawn += n
        batch = min(2 * batch, MAX_BATCH)
    raise SamplingError(f"no proposal accepted in {budget} draws: the MultiDonut's "
                        f"{distribution.n_holes} holes and its box leave its naught Gaussian "
                        "almost no mass (acceptance rate below "
                        f"{1.0 / budget:.1g})")


def sample_many(distribution: MultiDonut, n: int, rng: validation.RandomState = None, *,
                max_proposals: int = 100 * MAX_PROPOSALS) -> tuple[np.ndarray, np.ndarray]:
    """``n`` independent exact draws, vectorised.

    Returns
    -------
    (values, proposals)
        the samples, shape (n, P), and the proposals each took, shape (n,) (geometric with
        mean 1 / Z)

    Raises
    ------
    SamplingError
        fewer than ``n`` accepted within ``max_proposals``
    """
    rng = validation.random_state(rng, "rng")
    wanted = validation.count(n, "n", minimum=1)
    factor = distribution.naught_cholesky()
    values, gaps = [], []
    drawn, pending, have = 0, 0, 0  # pending: proposals since the last accepted one
    while have < wanted:
        if drawn >= max_proposals:
            raise SamplingError(f"only {have} of {wanted} samples accepted in {drawn} "
                                "proposals")
        batch = min(MAX_BATCH * 8, max_proposals - drawn)
        x = _proposals(distribution, rng, batch, factor)
        accepted = np.flatnonzero(np.log(rng.random(batch)) < distribution.log_acceptance(x))
        accepted = accepted[:wanted - have]
        if accepted.size:
            gaps.append(np.diff(accepted, prepend=-1 - pending))
            values.append(x[accepted])
            have += accepted.size
            pending = batch - accepted[-1] - 1
        else:
            pending += batch
        drawn += batch
    return np.concatenate(values), np.concatenate(gaps)


def estimate_normaliser(distribution: MultiDonut, rng: validation.RandomState = None,
                        n: int = 200_000) -> tuple[float, float]:
    """Z, the expected acceptance rate, by Monte Carlo over ``n`` proposals.

    Returns
    -------
    (Z, standard error)
    """
    rng = validation.random_state(rng, "rng")
    draws = validation.count(n, "n", minimum=2)
    a = distribution.acceptance(_proposals(distribution, rng, draws,
                                           distribution.naught_cholesky()))
    return float(a.mean()), float(a.std(ddof=1) / math.sqrt(draws))
