"""Conditioning a mixture (GMR, math.md §2): hand-computed cases, a textbook Schur complement via
explicit inverses, and regression of a known function."""
import numpy as np
import pytest
from scipy.stats import multivariate_normal

from lff_learner.conditional import mixture_moments
from lff_learner.gmm import GaussianMixture, select_by_bic


def test_analytic_two_dimensional_case():
    model = GaussianMixture.from_parameters([1.0], [[0.0, 1.0]], [[[0.5, -1.0], [-1.0, 5.0]]])
    cond = model.condition([1], [1.0])
    assert cond.weights == pytest.approx([1.0])
    assert cond.mean() == pytest.approx([0.0], abs=1e-15)
    assert cond.covariance()[0, 0] == pytest.approx(0.3, rel=1e-12)


def test_conditioning_matches_explicit_inverses_and_scipy_marginals():
    rng = np.random.default_rng(0)
    d, k = 5, 3
    factors = rng.normal(size=(k, d, d))
    covs = factors @ np.swapaxes(factors, 1, 2) + 0.5 * np.eye(d)
    means = rng.normal(size=(k, d))
    weights = np.array([0.2, 0.5, 0.3])
    model = GaussianMixture.from_parameters(weights, means, covs)
    x_dims, y_dims = np.array([3, 0]), np.array([1, 2, 4])
    x = np.array([0.4, -1.1])
    cond = model.condition(x_dims, x)
    prior = np.array([w * multivariate_normal(m[x_dims], c[np.ix_(x_dims, x_dims)]).pdf(x)
                      for w, m, c in zip(weights, means, covs)])
    np.testing.assert_allclose(cond.weights, prior / prior.sum(), rtol=1e-10)
    for j in range(k):
        sxx = covs[j][np.ix_(x_dims, x_dims)]
        syx = covs[j][np.ix_(y_dims, x_dims)]
        gain = syx @ np.linalg.inv(sxx)
        np.testing.assert_allclose(cond.means[j], means[j][y_dims] + gain @ (x - means[j][x_dims]),
                                   rtol=1e-10)
        np.testing.assert_allclose(cond.covariances[j],
                                   covs[j][np.ix_(y_dims, y_dims)] - gain @ syx.T, rtol=1e-10)


def test_batched_queries_equal_single_queries():
    model = GaussianMixture(3, random_state=0).fit(np.random.default_rng(1).normal(size=(300, 3)))
    xs = np.random.default_rng(2).normal(size=(4, 2))
    batch = model.condition([0, 2], xs)
    for i, x in enumerate(xs):
        one = model.condition([0, 2], x)
        np.testing.assert_allclose(batch.weights[i], one.weights, rtol=1e-12)
        np.testing.assert_allclose(batch.mean()[i], one.mean(), rtol=1e-12)
        np.testing.assert_allclose(batch.covariance()[i], one.covariance(), rtol=1e-12)


def test_mixture_moments_match_monte_carlo():
    weights = np.array([0.25, 0.75])
    means = np.array([[0.0, 2.0], [1.0, -1.0]])
    covs = np.array([[[0.5, 0.1], [0.1, 0.3]], [[0.2, 0.0], [0.0, 1.0]]])
    mean, cov = mixture_moments(weights, means, covs)
    draws, _ = GaussianMixture.from_parameters(weights, means, covs).sample(100000, 0)
    np.testing.assert_allclose(mean, draws.mean(0), atol=0.02)
    np.testing.assert_allclose(cov, np.cov(draws.T), atol=0.03)


def test_gmr_recovers_a_piecewise_linear_function():
    rng = np.random.default_rng(0)
    x = rng.uniform(0.0, 3.0, 1500)

    def f(t):
        return np.interp(t, [0.0, 1.0, 2.0, 3.0], [0.0, 1.0, -0.5, 0.5])

    y = f(x) + rng.normal(0.0, 0.05, len(x))
    model, _ = select_by_bic(np.c_[x, y], k_range=range(2, 9), n_init=2, random_state=0)
    grid = np.linspace(0.1, 2.9, 200)
    predicted = model.condition([0], grid[:, None]).mean()[:, 0]
    assert np.mean((predicted - f(grid)) ** 2) < 0.01


@pytest.mark.parametrize("in_dims", [[], [0, 1, 2], [0, 0], [3], [-1]])
def test_bad_input_dims_are_refused(in_dims):
    model = GaussianMixture.from_parameters([1.0], [[0.0, 0.0, 0.0]], [np.eye(3)])
    with pytest.raises(ValueError, match="in_dims"):
        model.condition(in_dims, [0.0])


def test_bad_query_shape_is_refused():
    model = GaussianMixture.from_parameters([1.0], [[0.0, 0.0, 0.0]], [np.eye(3)])
    with pytest.raises(ValueError, match=r"x must have shape \(2,\)"):
        model.condition([0, 1], [0.0])
    with pytest.raises(ValueError, match="NaN"):
        model.condition([0, 1], [0.0, np.inf])
