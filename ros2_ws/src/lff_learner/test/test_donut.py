"""The Donut distribution (math.md §3) against scipy: densities, integrals, maxima, gradients."""
import math

import numpy as np
import pytest
from scipy import integrate, optimize
from scipy.special import gammaln
from scipy.stats import multivariate_normal

from lff_learner.donut import (donut_grad, donut_height, donut_logpdf, donut_pdf, donut_radii,
                               donut_width)

DIMS = range(1, 15)
EPS = np.linspace(0.0, 1.0, 11)


def reference_pdf(x, mean, cov, eps, lambda_max=3.0):
    """2 N(x | mean, cov / r_a^2) - N(x | mean, cov / r_b^2) from scipy's Gaussians."""
    r_a, r_b = donut_radii(len(mean), eps, lambda_max=lambda_max)
    return (2.0 * multivariate_normal(mean, cov / r_a ** 2).pdf(x)
            - multivariate_normal(mean, cov / r_b ** 2).pdf(x))


def radial_pdf(r, d, eps):
    """The density at Mahalanobis radius r for mean 0, cov I (scipy-free closed form)."""
    r_a, r_b = donut_radii(d, eps)
    norm = (2.0 * math.pi) ** (-d / 2)
    return norm * (2.0 * r_a ** d * np.exp(-0.5 * (r_a * r) ** 2)
                   - r_b ** d * np.exp(-0.5 * (r_b * r) ** 2))


def test_radii_for_one_dimension_are_the_printed_values():
    assert donut_radii(1, 0.0) == pytest.approx((1.3512, 1.7024), abs=5e-5)
    assert donut_radii(1, 1.0) == pytest.approx((0.3205, 0.6409), abs=5e-5)


@pytest.mark.parametrize("d", DIMS)
def test_height_and_width_at_the_ends_of_the_exploration_line(d):
    """eta from the density at the centre, lambda from the numerical maximum."""
    mean, cov = np.zeros(d), np.eye(d)
    base = multivariate_normal(mean, cov).pdf(mean)
    assert donut_pdf(mean, mean, cov, 0.0) / base == pytest.approx(1.0, rel=1e-9)
    assert donut_pdf(mean, mean, cov, 1.0) / base == pytest.approx(0.0, abs=1e-9)
    assert donut_height(d, *donut_radii(d, 0.0)) == pytest.approx(1.0, rel=1e-9)
    assert donut_width(d, *donut_radii(d, 0.0)) == pytest.approx(0.0, abs=1e-6)
    peak = optimize.minimize_scalar(lambda r: -radial_pdf(r, d, 1.0), bounds=(0.0, 10.0),
                                    method="bounded", options={"xatol": 1e-9}).x
    assert peak == pytest.approx(3.0, rel=1e-6)
    assert donut_width(d, *donut_radii(d, 1.0)) == pytest.approx(3.0, rel=1e-9)


@pytest.mark.parametrize("d", DIMS)
def test_density_is_positive_everywhere(d):
    radii = np.r_[0.0, np.geomspace(1e-6, 30.0, 400)]
    for eps in EPS:
        r_a, r_b = donut_radii(d, eps)
        assert r_a < r_b
        # 2 N_a > N_b  <=>  log 2 + D log r_a + (r_b^2 - r_a^2) r^2 / 2 > D log r_b (no underflow)
        margin = math.log(2.0) + d * math.log(r_a / r_b) + 0.5 * (r_b ** 2 - r_a ** 2) * radii ** 2
        assert (margin[1:] > 0).all()
        assert margin[0] >= -1e-12          # zero only at the centre at eps = 1 (eta = 0)
        log_density = donut_logpdf(radii[:, None] * np.eye(d)[0], np.zeros(d), np.eye(d), eps)
        assert np.isfinite(log_density).all()


@pytest.mark.parametrize("d", DIMS)
def test_density_integrates_to_one_radially(d):
    log_area = math.log(2.0) + 0.5 * d * math.log(math.pi) - gammaln(0.5 * d)  # unit sphere
    for eps in EPS:
        total, _ = integrate.quad(
            lambda r: math.exp(log_area) * r ** (d - 1) * radial_pdf(r, d, eps), 0.0, np.inf,
            limit=200)
        assert total == pytest.approx(1.0, abs=1e-7)


@pytest.mark.parametrize("eps", [0.0, 0.3, 0.8, 1.0])
def test_density_integrates_to_one_in_one_two_and_three_dimensions(eps):
    one, _ = integrate.quad(lambda x: donut_pdf([x], [0.4], [[2.5]], eps), -np.inf, np.inf)
    assert one == pytest.approx(1.0, abs=1e-8)
    cov2 = np.array([[1.0, 0.6], [0.6, 2.0]])
    # two dimensions: the trapezoid rule on a wide grid (spectrally accurate for such tails)
    axis = np.linspace(-30.0, 30.0, 601)
    grid = np.stack(np.meshgrid(axis, axis + 1.0, indexing="ij"), axis=-1)
    two = np.trapezoid(np.trapezoid(donut_pdf(grid, [0.0, 1.0], cov2, eps), axis, axis=1), axis)
    assert two == pytest.approx(1.0, abs=1e-8)
    # three dimensions: importance sampling from a wide Gaussian
    cov3 = np.array([[1.0, 0.2, 0.0], [0.2, 0.5, 0.1], [0.0, 0.1, 2.0]])
    proposal = multivariate_normal(np.zeros(3), 4.0 * cov3)
    draws = proposal.rvs(200000, random_state=np.random.default_rng(0))
    ratio = donut_pdf(draws, np.zeros(3), cov3, eps) / proposal.pdf(draws)
    assert ratio.mean() == pytest.approx(1.0, abs=4.0 * ratio.std() / math.sqrt(len(ratio)))


@pytest.mark.parametrize("d", DIMS)
@pytest.mark.parametrize("eps", [0.1, 0.5, 0.9])
def test_single_donut_peaks_at_mahalanobis_radius_lambda(d, eps):
    peak = optimize.minimize_scalar(lambda r: -radial_pdf(r, d, eps), bounds=(0.0, 10.0),
                                    method="bounded", options={"xatol": 1e-10}).x
    assert peak == pytest.approx(donut_width(d, *donut_radii(d, eps)), rel=1e-5)


def test_the_peak_lies_on_the_ellipsoid_of_the_covariance():
    mean, cov = np.array([1.0, -2.0]), np.array([[2.0, 0.8], [0.8, 1.0]])
    lam = donut_width(2, *donut_radii(2, 0.6))
    direction = np.array([0.3, 1.0])
    scale = optimize.minimize_scalar(
        lambda s: -donut_pdf(mean + s * direction, mean, cov, 0.6), bounds=(0.0, 10.0),
        method="bounded", options={"xatol": 1e-10}).x
    offset = scale * direction
    assert math.sqrt(offset @ np.linalg.solve(cov, offset)) == pytest.approx(lam, rel=1e-5)


def test_log_density_matches_scipy_in_three_dimensions():
    rng = np.random.default_rng(0)
    mean, cov = rng.normal(size=3), np.array([[1.0, 0.2, 0.0], [0.2, 0.5, 0.1], [0.0, 0.1, 2.0]])
    x = mean + rng.normal(size=(50, 3))
    for eps in (0.0, 0.4, 1.0):
        np.testing.assert_allclose(donut_pdf(x, mean, cov, eps), reference_pdf(x, mean, cov, eps),
                                   rtol=1e-9)


@pytest.mark.parametrize("d", [1, 2, 5])
@pytest.mark.parametrize("eps", [0.0, 0.5, 1.0])
def test_gradient_matches_finite_differences(d, eps):
    rng = np.random.default_rng(d)
    factor = rng.normal(size=(d, d))
    cov = factor @ factor.T + np.eye(d)
    mean = rng.normal(size=d)
    x = mean + rng.normal(size=(6, d))
    h = 1e-6
    numeric = np.stack([(donut_pdf(x + h * e, mean, cov, eps)
                         - donut_pdf(x - h * e, mean, cov, eps)) / (2 * h) for e in np.eye(d)],
                       axis=-1)
    np.testing.assert_allclose(donut_grad(x, mean, cov, eps), numeric, rtol=1e-5,
                               atol=1e-9 * np.abs(numeric).max())


@pytest.mark.parametrize("call, message", [
    (lambda: donut_radii(1, 1.5), "eps"),
    (lambda: donut_radii(0, 0.5), "n_dims"),
    (lambda: donut_radii(2, 0.5, gamma=1.0), "gamma"),
    (lambda: donut_radii(2, 0.5, lambda_max=0.0), "lambda_max"),
    (lambda: donut_pdf([0.0, 0.0], [0.0], [[1.0]], 0.5), "shape"),
    (lambda: donut_pdf([0.0], [0.0], [[-1.0]], 0.5), "positive definite"),
    (lambda: donut_pdf([np.nan], [0.0], [[1.0]], 0.5), "NaN"),
])
def test_bad_input_is_refused(call, message):
    with pytest.raises(ValueError, match=message):
        call()


@pytest.mark.parametrize("eps", [0.2, 0.9])
def test_draws_from_a_donut_mixture_follow_its_density(eps):
    from scipy import stats
    from lff_learner.donut import DonutFamily
    family = DonutFamily(1)
    weights = np.array([0.3, 0.7])
    means = np.array([[-1.0], [2.0]])
    covs = np.array([[[0.25]], [[1.0]]])
    r_a, r_b = family.radii(eps)
    rng = np.random.default_rng(3)
    draws = np.array([family.sample(weights, means, np.linalg.cholesky(covs), r_a, r_b, rng)[0]
                      for _ in range(4000)])

    grid = np.linspace(-12.0, 14.0, 20001)
    density = sum(w * donut_pdf(grid[:, None], m, c, eps) for w, m, c in
                  zip(weights, means, covs))
    table = integrate.cumulative_trapezoid(density, grid, initial=0.0)
    assert table[-1] == pytest.approx(1.0, abs=1e-6)
    result = stats.kstest(draws, lambda x: np.interp(x, grid, table))
    assert result.pvalue > 0.01, result
