"""The batched maximisers against closed-form maxima and scipy.optimize."""
import numpy as np
import pytest
from numba import njit
from scipy.optimize import minimize, rosen, rosen_der

from lff_learner.optimize import bfgs_maximize, gradient_ascent


@njit
def concave_quadratics(X, params):
    """f_s(x) = -(x - c_s)^T A (x - c_s) / 2, one centre per start: params = (centres, A)."""
    centres, A = params
    diff = X - centres
    slope = diff @ A
    return -0.5 * (slope * diff).sum(1), -slope


def quadratics(centres, hessian_inv):
    """The objective and data of concave quadratics with inverse Hessian ``hessian_inv``."""
    return concave_quadratics, (np.asarray(centres, dtype=float), np.linalg.inv(hessian_inv))


@njit
def negative_rosenbrock(X, params):
    x, y = X[:, 0], X[:, 1]
    gradient = np.empty_like(X)
    gradient[:, 0] = 400.0 * x * (y - x * x) - 2.0 * (x - 1.0)
    gradient[:, 1] = -200.0 * (y - x * x)
    return -(100.0 * (y - x * x) ** 2 + (1.0 - x) ** 2), gradient


def test_bfgs_finds_the_maxima_of_a_batch_of_quadratics():
    rng = np.random.default_rng(0)
    factor = rng.normal(size=(4, 4))
    cov = factor @ factor.T + 0.1 * np.eye(4)
    centres = rng.normal(size=(6, 4))
    fun, params = quadratics(centres, cov)
    x0 = rng.normal(size=(6, 4))
    found = bfgs_maximize(fun, params, x0, *fun(x0, params), np.eye(4), ftol=1e-14,
                          max_iter=200)
    np.testing.assert_allclose(found.x, centres, atol=1e-5)
    assert found.iterations < 60


def test_bfgs_with_the_exact_metric_takes_one_newton_step():
    cov = np.array([[2.0, 0.5], [0.5, 1.0]])
    centres = np.array([[1.0, -1.0]])
    fun, params = quadratics(centres, cov)
    x0 = np.zeros((1, 2))
    found = bfgs_maximize(fun, params, x0, *fun(x0, params), cov, ftol=1e-12, max_iter=50)
    np.testing.assert_allclose(found.x, centres, atol=1e-12)
    assert found.iterations == 1


def test_bfgs_matches_scipy_on_the_rosenbrock_valley():
    starts = np.array([[-1.2, 1.0], [0.0, 0.0], [2.0, 2.5]])
    found = bfgs_maximize(negative_rosenbrock, (), starts, *negative_rosenbrock(starts, ()),
                          np.eye(2), ftol=1e-16, max_iter=500)
    for x0, x in zip(starts, found.x):
        reference = minimize(rosen, x0, jac=rosen_der, method="BFGS", options={"gtol": 1e-10}).x
        np.testing.assert_allclose(x, reference, atol=1e-5)


def test_finished_starts_stay_put_while_others_continue():
    fun, params = quadratics([[0.0], [5.0]], np.eye(1))
    x0 = np.array([[0.0], [-5.0]])  # the first start is already at its maximum
    found = bfgs_maximize(fun, params, x0, *fun(x0, params), np.eye(1) * 0.1, ftol=1e-14,
                          max_iter=100)
    assert found.x[0, 0] == 0.0
    assert found.x[1, 0] == pytest.approx(5.0, abs=1e-6)
    assert found.best() in (0, 1)


def test_gradient_ascent_converges_linearly_and_respects_its_cap():
    fun, params = quadratics([[3.0, -2.0]], np.diag([1.0, 0.5]))
    x0 = np.zeros((1, 2))
    found = gradient_ascent(fun, params, x0, *fun(x0, params), np.diag([1.0, 0.5]), step=0.1,
                            ftol=1e-14, max_iter=1000)
    np.testing.assert_allclose(found.x[0], [3.0, -2.0], atol=1e-6)
    # With the exact metric each step removes 10 % of the gap: about 150 steps to 1e-7 in value.
    assert 100 < found.iterations < 250
    capped = gradient_ascent(fun, params, x0, *fun(x0, params), np.eye(2), step=0.1, ftol=1e-14,
                             max_iter=7)
    assert capped.iterations == 7
