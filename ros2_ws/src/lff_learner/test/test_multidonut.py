"""The MultiDonut density ([GB12] Eq. 19) against a direct evaluation, and its rejection sampler
([GB12] Eq. 20) against the distribution by goodness-of-fit tests (KS in 1-D, chi-square in
2-D), the acceptance rate against the normaliser Z, and the sampler's limits."""
import math

import numpy as np
import pytest
from scipy import stats

from lff_learner.paramspace.multidonut import MultiDonut
from lff_learner.paramspace.sampling import (SamplingError, estimate_normaliser, sample,
                                             sample_many)

ALPHA = 1e-3
"""Goodness-of-fit tests fail below this p-value (seeded, so a pass is reproducible)."""


def spd(rng, p, scale=1.0):
    a = rng.normal(size=(p, p))
    return scale * (a @ a.T / p + 0.3 * np.eye(p))


def direct_log_density(x, mean, cov, centres, covs, lower=None, upper=None):
    """Eq. 19 unnormalised, point by point and hole by hole, with scipy's Gaussian."""
    out = []
    for point in np.atleast_2d(x):
        value = stats.multivariate_normal(mean, cov).logpdf(point)
        for mu, s in zip(centres, covs):
            d = point - mu
            value += math.log(1.0 - math.exp(-0.5 * d @ np.linalg.solve(s, d))) \
                if d @ np.linalg.solve(s, d) > 0 else -math.inf
        if lower is not None and not np.all((lower <= point) & (point <= upper)):
            value = -math.inf
        out.append(value)
    return np.array(out)


@pytest.mark.parametrize("shared", [False, True], ids=["own covariances", "scaled covariances"])
def test_the_density_is_eq_19(shared):
    rng = np.random.default_rng(4)
    p, k = 3, 7
    mean, cov = rng.normal(size=p), spd(rng, p)
    centres = rng.normal(size=(k, p))
    covs = (rng.uniform(0.05, 1.5, k)[:, None, None] * spd(rng, p, 0.3) if shared else
            np.array([spd(rng, p, 0.3) for _ in range(k)]))
    lower, upper = mean - 2.0, mean + 2.0
    md = MultiDonut(mean, cov, centres, covs, lower, upper)
    x = np.vstack([rng.normal(size=(200, p)) * 1.5 + mean, centres[:2] + 1e-3])
    np.testing.assert_allclose(md.log_unnormalised(x),
                               direct_log_density(x, mean, cov, centres, covs, lower, upper),
                               rtol=1e-9, atol=1e-9)
    assert np.all(md.acceptance(centres) == 0.0)          # a hole is exactly 0 at its centre
    assert md.log_acceptance(mean + 10.0) == -np.inf      # outside the box
    np.testing.assert_allclose(md.log_density(x, -1.5), md.log_unnormalised(x) + 1.5)


def test_without_holes_it_is_the_naught_gaussian():
    rng = np.random.default_rng(1)
    mean, cov = rng.normal(size=2), spd(rng, 2)
    md = MultiDonut(mean, cov, np.zeros((0, 2)), np.zeros((0, 2, 2)))
    x = rng.normal(size=(50, 2))
    np.testing.assert_allclose(md.log_unnormalised(x),
                               stats.multivariate_normal(mean, cov).logpdf(x), rtol=1e-12)
    assert np.all(md.acceptance(x) == 1.0)


@pytest.mark.parametrize("kwargs, message", [
    (dict(covariance=[[1.0, 2.0], [2.0, 1.0]]), "covariance must be symmetric positive"),
    (dict(hole_covariances=np.zeros((1, 2, 2))), "hole_covariances must be symmetric"),
    (dict(hole_centres=np.zeros((2, 2))), r"hole_covariances must have shape \(2, 2, 2\)"),
    (dict(mean=[0.0, np.inf]), "mean must be finite"),
    (dict(lower=[0.0, 0.0]), "lower and upper must be given together"),
])
def test_bad_definitions_are_refused_by_name(kwargs, message):
    fields = dict(mean=[0.0, 0.0], covariance=np.eye(2), hole_centres=np.zeros((1, 2)),
                  hole_covariances=np.eye(2)[None])
    with pytest.raises(ValueError, match=message):
        MultiDonut(**{**fields, **kwargs})


def one_dimensional():
    """A 1-D MultiDonut with a narrow and a wide hole, truncated to [-2.5, 3]."""
    return MultiDonut([0.3], [[1.0]], [[0.0], [1.2]], [[[0.05]], [[0.3]]], [-2.5], [3.0])


def grid_density(md, lower, upper, n):
    """The normalised density on a midpoint grid of each axis, and Z."""
    axes = [np.linspace(lo, hi, n + 1) for lo, hi in zip(lower, upper)]
    mids = [0.5 * (a[1:] + a[:-1]) for a in axes]
    cell = np.prod([a[1] - a[0] for a in axes])
    points = np.stack(np.meshgrid(*mids, indexing="ij"), axis=-1)
    unnormalised = np.exp(md.log_unnormalised(points))
    z = unnormalised.sum() * cell
    return mids, unnormalised / z, z, cell


def test_rejection_samples_follow_the_distribution_in_1d():
    md = one_dimensional()
    (mids,), density, z, cell = grid_density(md, [-2.5], [3.0], 20000)
    cdf_values = np.cumsum(density) * cell

    def cdf(x):
        return np.interp(x, mids + 0.5 * cell, cdf_values, left=0.0, right=1.0)

    many, proposals = sample_many(md, 20000, rng=11)
    assert stats.kstest(many[:, 0], cdf).pvalue > ALPHA
    rng = np.random.default_rng(12)
    singles = np.array([sample(md, rng).value[0] for _ in range(3000)])
    assert stats.kstest(singles, cdf).pvalue > ALPHA
    # The acceptance rate is Z: proposals per sample are geometric with mean 1 / Z.
    assert proposals.mean() == pytest.approx(1.0 / z, rel=0.03)
    assert np.mean(proposals == 1) == pytest.approx(z, abs=0.015)
    estimate, error = estimate_normaliser(md, rng=13)
    assert abs(estimate - z) < 4 * error


def test_rejection_samples_follow_the_distribution_in_2d():
    rng = np.random.default_rng(5)
    mean = np.array([0.5, 0.4])
    cov = np.array([[0.04, 0.01], [0.01, 0.03]])
    centres = mean + rng.normal(size=(6, 2)) * 0.15
    md = MultiDonut(mean, cov, centres, 0.3**2 * np.broadcast_to(cov, (6, 2, 2)), [0.0, 0.0],
                    [1.0, 1.0])
    cells = 8
    _, fine, _, _ = grid_density(md, [0, 0], [1, 1], 40 * cells)
    expected = fine.reshape(cells, 40, cells, 40).sum(axis=(1, 3))
    expected /= expected.sum()
    values, _ = sample_many(md, 20000, rng=6)
    observed = np.histogram2d(values[:, 0], values[:, 1], bins=cells, range=[[0, 1], [0, 1]])[0]
    keep = expected.ravel() * 20000 >= 5     # chi-square needs 5 expected per cell
    statistic = (((observed.ravel() - 20000 * expected.ravel()) ** 2)
                 / (20000 * expected.ravel()))[keep].sum()
    assert stats.chi2.sf(statistic, keep.sum() - 1) > ALPHA
    assert np.all(observed.ravel()[~keep] <= 15)


def test_a_distribution_the_holes_leave_no_mass_cannot_be_sampled():
    md = MultiDonut([0.0], [[1.0]], [[0.0]], [[[100.0]]], [-0.01], [0.01])
    with pytest.raises(SamplingError, match="no proposal accepted in 1000 draws"):
        sample(md, 0, max_proposals=1000)
