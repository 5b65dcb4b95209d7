"""Weighted EM, BIC and sampling of lff_learner.gmm against independent references
(duplicated data, scipy densities, scikit-learn)."""
import numpy as np
import pytest
from scipy.stats import multivariate_normal
from sklearn.mixture import GaussianMixture as SkGaussianMixture

from lff_learner.gmm import GaussianMixture, n_parameters, select_by_bic
from lff_learner.kmeans import weighted_kmeans


def three_clusters(rng, n=150):
    centres = np.array([[0.0, 0.0], [4.0, 1.0], [1.0, 5.0]])
    scales = np.array([[1.0, 0.4], [0.5, 1.2], [0.8, 0.8]])
    return np.vstack([rng.normal(c, s, (n, 2)) for c, s in zip(centres, scales)])


def scipy_log_likelihood(model, X, weights=None):
    """sum_n w_n log p(x_n) from scipy's Gaussian densities (independent of our code)."""
    dens = sum(w * multivariate_normal(m, c).pdf(X)
               for w, m, c in zip(model.weights_, model.means_, model.covariances_))
    weights = np.ones(len(X)) if weights is None else weights
    return float(weights @ np.log(dens))


@pytest.fixture
def data():
    return three_clusters(np.random.default_rng(1))


@pytest.fixture
def start(data):
    """A deliberately poor starting model shared by the fits being compared."""
    return GaussianMixture.from_parameters([0.5, 0.3, 0.2], data[[0, 200, 400]],
                                           np.stack([np.eye(2)] * 3))


def test_integer_weights_give_the_fit_of_duplicated_samples(data, start):
    counts = np.random.default_rng(2).integers(1, 4, len(data))
    weighted = GaussianMixture(3, init=start, tol=1e-10, max_iter=500).fit(data, counts)
    duplicated = GaussianMixture(3, init=start, tol=1e-10, max_iter=500).fit(
        np.repeat(data, counts, axis=0))
    np.testing.assert_allclose(weighted.weights_, duplicated.weights_, rtol=1e-9)
    np.testing.assert_allclose(weighted.means_, duplicated.means_, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(weighted.covariances_, duplicated.covariances_, rtol=1e-9)
    assert weighted.log_likelihood_ == pytest.approx(duplicated.log_likelihood_, rel=1e-10)
    assert weighted.total_weight_ == counts.sum()


def test_zero_weight_samples_change_nothing(data):
    junk = np.random.default_rng(3).normal(20.0, 5.0, (60, 2))
    plain = GaussianMixture(3, n_init=2, random_state=7).fit(data)
    padded = GaussianMixture(3, n_init=2, random_state=7).fit(
        np.vstack([data, junk]), np.r_[np.ones(len(data)), np.zeros(len(junk))])
    np.testing.assert_allclose(padded.means_, plain.means_, rtol=1e-12)
    np.testing.assert_allclose(padded.covariances_, plain.covariances_, rtol=1e-12)
    assert padded.log_likelihood_ == pytest.approx(plain.log_likelihood_, rel=1e-12)
    assert padded.n_points_ == len(data)


def test_uniform_weights_match_the_unweighted_fit(data):
    plain = GaussianMixture(3, random_state=5).fit(data)
    uniform = GaussianMixture(3, random_state=5).fit(data, np.full(len(data), 3.5))
    np.testing.assert_allclose(uniform.means_, plain.means_, rtol=1e-10)
    np.testing.assert_allclose(uniform.covariances_, plain.covariances_, rtol=1e-10)
    assert uniform.log_likelihood_ == pytest.approx(3.5 * plain.log_likelihood_, rel=1e-10)
    assert uniform.score(data) == pytest.approx(plain.score(data), rel=1e-10)


def test_log_likelihood_never_decreases_over_iterations(data, start):
    weights = np.random.default_rng(4).uniform(0.2, 2.0, len(data))
    history = [scipy_log_likelihood(
        GaussianMixture(3, init=start, tol=0.0, max_iter=i).fit(data, weights), data, weights)
        for i in range(1, 25)]
    assert np.all(np.diff(history) >= -1e-9 * abs(history[0]))
    assert history[-1] > history[0] + 10.0  # it did climb from the poor start


def test_responsibilities_sum_to_one_and_follow_bayes_rule(data):
    model = GaussianMixture(3, random_state=0).fit(data)
    resp = model.predict_proba(data)
    np.testing.assert_allclose(resp.sum(1), 1.0, rtol=1e-12)
    joint = np.stack([w * multivariate_normal(m, c).pdf(data)
                      for w, m, c in zip(model.weights_, model.means_, model.covariances_)], 1)
    np.testing.assert_allclose(resp, joint / joint.sum(1, keepdims=True), atol=1e-12)
    np.testing.assert_allclose(model.score_samples(data), np.log(joint.sum(1)), rtol=1e-10)


def test_robust_when_one_dimension_is_scaled_by_1e4(data):
    scale = np.array([1.0, 1e4])
    plain = GaussianMixture(3, n_init=2, random_state=11).fit(data)
    scaled = GaussianMixture(3, n_init=2, random_state=11).fit(data * scale)
    order = np.argsort(plain.means_[:, 0])
    order_scaled = np.argsort(scaled.means_[:, 0])
    np.testing.assert_allclose(scaled.weights_[order_scaled], plain.weights_[order], rtol=1e-6)
    np.testing.assert_allclose(scaled.means_[order_scaled], plain.means_[order] * scale,
                               rtol=1e-6)
    np.testing.assert_allclose(scaled.predict_proba(data * scale)[:, order_scaled],
                               plain.predict_proba(data)[:, order], atol=1e-6)
    # The density changes by the Jacobian of the rescaling only.
    assert scaled.log_likelihood_ == pytest.approx(
        plain.log_likelihood_ - len(data) * np.log(1e4), rel=1e-6)


def test_converged_log_likelihood_matches_scikit_learn(data, start):
    standardised = (data - data.mean(0)) / data.std(0)
    means0 = standardised[[0, 200, 400]]
    ours = GaussianMixture(3, init=GaussianMixture.from_parameters(
        start.weights_, means0, start.covariances_), tol=1e-12, max_iter=5000).fit(standardised)
    theirs = SkGaussianMixture(3, weights_init=start.weights_, means_init=means0,
                               precisions_init=np.linalg.inv(start.covariances_),
                               reg_covar=1e-6, tol=1e-12, max_iter=5000).fit(standardised)
    assert theirs.converged_ and ours.converged_
    theirs_total = theirs.score(standardised) * len(standardised)
    assert ours.log_likelihood_ == pytest.approx(theirs_total, rel=1e-6)
    assert ours.bic(standardised) == pytest.approx(theirs.bic(standardised), rel=1e-6)


def test_bic_parameter_count_is_that_of_scikit_learn():
    X = np.random.default_rng(0).normal(size=(200, 5))
    theirs = SkGaussianMixture(2, random_state=0).fit(X)
    ours = GaussianMixture(2, random_state=0).fit(X)
    assert n_parameters(2, 5) == ours.n_parameters() == theirs._n_parameters() == 41
    # BIC by hand: -2 ln L + p ln N, with ln L from scipy.
    expected = -2.0 * scipy_log_likelihood(ours, X) + 41 * np.log(200)
    assert ours.bic(X) == pytest.approx(expected, rel=1e-10)


def test_weighted_bic_counts_the_weights_as_points(data):
    model = GaussianMixture(3, random_state=0).fit(data)
    weights = np.full(len(data), 2.0)
    expected = -2.0 * scipy_log_likelihood(model, data, weights) \
        + model.n_parameters() * np.log(2.0 * len(data))
    assert model.bic(data, weights) == pytest.approx(expected, rel=1e-10)


def test_select_by_bic_finds_three_clusters_with_the_table_of_each_k(data):
    best, table = select_by_bic(data, k_range=range(1, 6), n_init=3, random_state=0)
    assert best.n_components == 3
    assert sorted(table) == [1, 2, 3, 4, 5]
    assert min(table, key=table.get) == 3
    assert table[3] == pytest.approx(best.bic(data), rel=1e-10)


def test_select_by_bic_skips_k_with_more_parameters_than_points():
    X = np.random.default_rng(0).normal(size=(30, 2))      # K = 6 needs 35 parameters
    _, table = select_by_bic(X, k_range=range(1, 9), n_init=1, random_state=0)
    assert max(table) == 5


def test_fit_is_reproducible_from_its_seed(data):
    a = GaussianMixture(3, n_init=2, random_state=42).fit(data)
    b = GaussianMixture(3, n_init=2, random_state=np.random.default_rng(42)).fit(data)
    np.testing.assert_array_equal(a.means_, b.means_)


def test_fit_from_a_fitted_model_starts_at_its_optimum(data):
    first = GaussianMixture(3, random_state=0, tol=1e-8, max_iter=1000).fit(data)
    again = GaussianMixture(3, init=first, tol=1e-8).fit(data)
    assert again.n_iter_ <= 2
    assert again.log_likelihood_ == pytest.approx(first.log_likelihood_, rel=1e-8)


def test_samples_follow_the_mixture_moments():
    model = GaussianMixture.from_parameters([0.3, 0.7], [[0.0, 1.0], [3.0, -1.0]],
                                            [[[1.0, 0.3], [0.3, 0.5]], [[0.4, 0.0], [0.0, 2.0]]])
    X, labels = model.sample(40000, random_state=3)
    mean = 0.3 * np.array([0.0, 1.0]) + 0.7 * np.array([3.0, -1.0])
    np.testing.assert_allclose(X.mean(0), mean, atol=0.03)
    assert np.mean(labels == 1) == pytest.approx(0.7, abs=0.01)
    np.testing.assert_allclose(np.cov(X[labels == 0].T), model.covariances_[0], atol=0.04)
    again, _ = model.sample(40000, random_state=3)
    np.testing.assert_array_equal(X, again)


def test_weighted_kmeans_leaves_no_cluster_empty():
    # Mostly identical points: seeds coincide and clusters empty out, then get re-seeded.
    X = np.vstack([np.zeros((50, 2)), [[1.0, 1.0], [5.0, 5.0], [9.0, 0.0]]])
    weights = np.r_[np.ones(50), 1.0, 1.0, 0.5]
    for seed in range(20):
        labels = weighted_kmeans(X, weights, 4, np.random.default_rng(seed))
        assert set(labels.tolist()) == {0, 1, 2, 3}


@pytest.mark.parametrize("X, weights, message", [
    (np.array([[0.0, np.nan]] * 50), None, "NaN"),
    (np.zeros(50), None, "2 dimension"),
    (np.random.default_rng(0).normal(size=(8, 2)), None, "fewer than the 11 free parameters"),
    (np.c_[np.random.default_rng(0).normal(size=50), np.full(50, 3.0)], None, "constant"),
    (np.random.default_rng(0).normal(size=(50, 2)), -np.ones(50), "non-negative"),
    (np.random.default_rng(0).normal(size=(50, 2)), np.zeros(50), "all zero"),
    (np.random.default_rng(0).normal(size=(50, 2)), np.ones(49), "shape"),
])
def test_bad_input_is_refused_with_a_reason(X, weights, message):
    with pytest.raises(ValueError, match=message):
        GaussianMixture(2, random_state=0).fit(X, weights)


def test_bad_hyper_parameters_and_unfitted_use_are_refused(data):
    with pytest.raises(ValueError, match="n_components"):
        GaussianMixture(0).fit(data)
    with pytest.raises(ValueError, match="init"):
        GaussianMixture(2, init="random").fit(data)
    with pytest.raises(ValueError, match="random_state"):
        GaussianMixture(2, random_state=1.5).fit(data)
    with pytest.raises(ValueError, match="not fitted"):
        GaussianMixture(2).score_samples(data)
    other = GaussianMixture(2, random_state=0).fit(data)
    with pytest.raises(ValueError, match="components"):
        GaussianMixture(3, init=other).fit(data)


def test_a_warm_start_at_a_converged_model_reports_convergence(data):
    # scikit-learn's warm-start behaviour: one EM step at a converged model has converged
    fitted = GaussianMixture(3, random_state=4, tol=1e-6).fit(data)
    assert fitted.converged_
    again = GaussianMixture(3, init=fitted, max_iter=1, tol=1e-6).fit(data)
    assert again.converged_ and again.n_iter_ == 1
    np.testing.assert_allclose(again.means_, fitted.means_, atol=1e-4)
    # one step from a poor start has not
    poor = GaussianMixture.from_parameters(np.full(3, 1 / 3), data[:3], np.stack([np.eye(2)] * 3))
    assert not GaussianMixture(3, init=poor, max_iter=1, tol=1e-6).fit(data).converged_
