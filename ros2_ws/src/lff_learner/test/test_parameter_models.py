"""The seven models of [GB12] Sect. 7 (math.md §6.4): each model's density against a direct
evaluation from the attempts (weights, naught Gaussian, holes typed out here from the table in
lff_learner.paramspace.models), and how models 3 and 4 change with the robot's failures."""
import math

import numpy as np
import pytest
from scipy import stats

from lff_learner.paramspace.models import MODEL_NAMES, ModelOptions, ParameterModel
from lff_learner.paramspace.weights import attempt_weights

LOWER, UPPER = np.array([0.0, -1.0]), np.array([2.0, 1.0])
ATTEMPTS = np.array([[0.4, 0.5], [0.9, -0.2], [1.2, 0.1], [1.0, 0.3], [1.4, 0.0], [1.3, 0.2]])
H, FLOOR = 0.3, 0.05


def weights_of(model):
    s, n = np.arange(1, 7, dtype=float), 6
    linear, exponential = s / n, np.exp(-(n - s) / (0.25 * n))
    return {"weighted_linear": linear, "weighted_exponential": exponential, "last": linear,
            "variable": linear}.get(model, np.ones(n))


def direct(model, x):
    """Eq. 19 of the model, from the attempts, term by term."""
    w = weights_of(model)
    mean = sum(wi * a for wi, a in zip(w, ATTEMPTS)) / w.sum()
    cov = sum(wi * np.outer(a - mean, a - mean) for wi, a in zip(w, ATTEMPTS)) / w.sum()
    cov = cov + np.diag((FLOOR * (UPPER - LOWER)) ** 2)
    if model == "last":
        mean = ATTEMPTS[-1]
    holes = []
    if model in ("fixed", "incremental", "growing"):
        holes = [(a, H**2 * cov) for a in ATTEMPTS]
    if model == "variable":
        holes = [(a, min(max(w.mean() / wi, 0.25), 4.0) * H**2 * cov)
                 for wi, a in zip(w, ATTEMPTS)]
    out = []
    for point in x:
        value = stats.multivariate_normal(mean, cov).logpdf(point)
        for mu, s in holes:
            d = point - mu
            value += math.log(1.0 - math.exp(-0.5 * d @ np.linalg.solve(s, d)))
        inside = np.all((LOWER <= point) & (point <= UPPER))
        out.append(value if inside else -math.inf)
    return np.array(out)


@pytest.mark.parametrize("name", MODEL_NAMES)
def test_each_models_density_is_its_definition(name):
    model = ParameterModel(name, ATTEMPTS, LOWER, UPPER)
    x = np.random.default_rng(0).uniform([-0.2, -1.2], [2.2, 1.2], size=(300, 2))
    np.testing.assert_allclose(model.distribution().log_unnormalised(x), direct(name, x),
                               rtol=1e-9, atol=1e-9)
    assert model.distribution().n_holes == (6 if name in ("fixed", "incremental", "growing",
                                                          "variable") else 0)


def test_the_weights():
    np.testing.assert_allclose(attempt_weights(4, "linear"), [0.25, 0.5, 0.75, 1.0])
    np.testing.assert_allclose(attempt_weights(4, "exponential"),
                               np.exp(-np.array([3.0, 2.0, 1.0, 0.0])))
    np.testing.assert_array_equal(attempt_weights(3, "uniform"), np.ones(3))
    # later attempts weigh more under both, and the exponential puts more on the last quarter
    for kind in ("linear", "exponential"):
        assert np.all(np.diff(attempt_weights(20, kind)) > 0)
    tail = [attempt_weights(20, k)[15:].sum() / attempt_weights(20, k).sum()
            for k in ("linear", "exponential")]
    assert tail[1] > 0.6 > tail[0]


def test_model_3_adds_a_hole_at_each_failure_and_model_4_widens_the_near_ones():
    incremental = ParameterModel("incremental", ATTEMPTS, LOWER, UPPER)
    failure = np.array([0.8, 0.6])
    incremental.observe(failure)
    assert incremental.distribution().n_holes == 7
    assert incremental.distribution().acceptance(failure) == 0.0

    growing = ParameterModel("growing", ATTEMPTS, LOWER, UPPER)
    before = growing.distribution().acceptance(ATTEMPTS + 0.05)
    growing.observe(ATTEMPTS[2])          # a failure at hole 3's centre doubles its covariance
    assert growing.hole_scales[2] == pytest.approx(2.0)
    assert growing.distribution().n_holes == 6
    far = np.argmax(np.linalg.norm(ATTEMPTS - ATTEMPTS[2], axis=1))
    assert growing.hole_scales[far] < 1.01
    assert np.all(growing.distribution().acceptance(ATTEMPTS + 0.05) <= before + 1e-12)
    for _ in range(40):                   # never wider than the naught Gaussian
        growing.observe(ATTEMPTS[2])
    assert growing.hole_scales[2] == pytest.approx(1.0 / H**2)


@pytest.mark.parametrize("name", ["positive", "fixed", "weighted_linear",
                                  "weighted_exponential", "last", "variable"])
def test_the_other_models_do_not_learn_from_the_robot(name):
    model = ParameterModel(name, ATTEMPTS, LOWER, UPPER)
    x = np.random.default_rng(1).uniform(LOWER, UPPER, size=(50, 2))
    before = model.distribution().log_unnormalised(x)
    assert "unchanged" in model.observe(np.array([1.0, 0.0]))
    np.testing.assert_array_equal(model.distribution().log_unnormalised(x), before)


def test_model_6_searches_around_the_last_attempt():
    last = ParameterModel("last", ATTEMPTS, LOWER, UPPER).distribution()
    linear = ParameterModel("weighted_linear", ATTEMPTS, LOWER, UPPER).distribution()
    np.testing.assert_array_equal(last.mean, ATTEMPTS[-1])
    np.testing.assert_array_equal(last.covariance, linear.covariance)


def test_options_change_the_definition():
    wide = ParameterModel("fixed", ATTEMPTS, LOWER, UPPER, ModelOptions(hole_width=0.6))
    narrow = ParameterModel("fixed", ATTEMPTS, LOWER, UPPER)
    np.testing.assert_allclose(wide.distribution().hole_covariances,
                               4.0 * narrow.distribution().hole_covariances)
    exponential = ParameterModel("last", ATTEMPTS, LOWER, UPPER,
                                 ModelOptions(weights="exponential"))
    np.testing.assert_allclose(exponential.weights, weights_of("weighted_exponential"))


@pytest.mark.parametrize("args, message", [
    (("best", ATTEMPTS), "model must be one of positive, fixed, incremental"),
    (("fixed", np.zeros((0, 2))), "at least one failed attempt"),
    (("fixed", ATTEMPTS + [5.0, 0.0]), "attempt 1 lies outside the parameter box"),
    (("fixed", ATTEMPTS[:, :1]), "attempts must have shape"),
])
def test_bad_models_are_refused_by_name(args, message):
    with pytest.raises(ValueError, match=message):
        ParameterModel(*args, LOWER, UPPER)
    with pytest.raises(ValueError, match="weights must be one of linear, exponential"):
        ModelOptions(weights="uniform")
