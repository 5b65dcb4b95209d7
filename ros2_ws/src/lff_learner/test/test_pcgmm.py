"""PC-GMM ([HDM20] Eqs. 1-5): the NIW marginal likelihood against the chain rule of Student-t
predictives, the sampler's seatings against the exact posterior of small cases (every link
configuration enumerated), the similarity's label factor, reproducibility, bad input."""
import itertools

import numpy as np
import pytest
from scipy import stats

from lff_learner.pcgmm import (PCGMM, NIWPrior, _Sampler, log_likelihood, log_prior,
                               niw_log_marginal, similarity, tables)


def _predictive_chain(X, prior):
    """log p(X) as the product of NIW posterior predictives (multivariate t), one point at a
    time: an independent evaluation of the closed form."""
    d = X.shape[1]
    mu, kappa, nu, psi = prior.mean.copy(), prior.kappa, prior.dof, prior.scale.copy()
    total = 0.0
    for x in X:
        dof = nu - d + 1
        shape = psi * (kappa + 1) / (kappa * dof)
        total += stats.multivariate_t(loc=mu, shape=shape, df=dof).logpdf(x)
        mu_new = (kappa * mu + x) / (kappa + 1)
        psi = psi + kappa / (kappa + 1) * np.outer(x - mu, x - mu)
        mu, kappa, nu = mu_new, kappa + 1, nu + 1
    return total


@pytest.mark.parametrize("d", [1, 3])
def test_niw_marginal_equals_the_chain_of_predictives(d):
    rng = np.random.default_rng(d)
    X = rng.normal(size=(7, d))
    prior = NIWPrior(mean=rng.normal(size=d), kappa=0.7, dof=d + 1.5,
                     scale=np.eye(d) * 0.5 + 0.1)
    got = niw_log_marginal(np.array([7.0]), X.sum(0)[None], (X.T @ X)[None], prior)[0]
    assert got == pytest.approx(_predictive_chain(X, prior), rel=1e-10)
    assert niw_log_marginal(np.array([0.0]), np.zeros((1, d)), np.zeros((1, d, d)),
                            prior)[0] == pytest.approx(0.0, abs=1e-12)


def test_tables_are_connected_components_of_the_links():
    assert tables(np.array([0, 0, 3, 2, 4])).tolist() == [0, 0, 1, 1, 2]
    assert tables(np.array([1, 2, 0])).tolist() == [0, 0, 0]


def test_similarity_reduces_across_labels_and_ignores_zero_velocity():
    X = np.zeros((3, 2))
    v = np.array([[1.0, 0.0], [1.0, 0.0], [0.0, 0.0]])
    labels = np.array([True, False, True])
    delta = similarity(X, v, labels, length_scale=1.0, eta=0.01)
    assert delta[0, 1] == pytest.approx(2.0 * 0.01)      # same direction, other label
    assert delta[0, 2] == pytest.approx(1.0)             # no direction: cosine 0
    assert np.all(np.diag(delta) == 0.0)


def _exact_partitions(Z, delta, alpha, prior):
    """Posterior probability of each partition: every link configuration enumerated."""
    M = len(Z)
    probs = {}
    for links in itertools.product(range(M), repeat=M):
        links = np.array(links)
        own = links == np.arange(M)
        if np.any(~own & (delta[np.arange(M), links] == 0.0)):
            continue
        lp = log_prior(links, delta, alpha) + log_likelihood(Z, tables(links), prior)
        key = tuple(tables(links))
        probs[key] = np.logaddexp(probs.get(key, -np.inf), lp)
    values = np.array(list(probs.values()))
    values = np.exp(values - values.max())
    return dict(zip(probs, values / values.sum()))


def test_gibbs_seatings_follow_the_exact_posterior_of_a_small_case():
    rng = np.random.default_rng(3)
    Z = np.concatenate([rng.normal(-1.0, 0.3, (2, 2)), rng.normal(1.0, 0.3, (2, 2))])
    v = rng.normal(size=(4, 2))
    labels = np.array([True, True, False, True])
    delta = similarity(Z, v, labels, length_scale=0.5, eta=0.01)
    prior = NIWPrior.default(2, spread=0.5)
    exact = _exact_partitions(Z, delta, 1.0, prior)
    sampler = _Sampler(Z, delta, 1.0, prior, np.random.default_rng(0))
    counts: dict = {}
    sweeps = 2000
    for sweep in range(sweeps):
        sampler.sweep()
        key = tuple(tables(sampler.links))
        counts[key] = counts.get(key, 0) + 1
        if sweep % 500 == 0:  # the sampler's statistics stay those of its tables
            assert sampler.log_posterior() == pytest.approx(
            log_prior(sampler.links, delta, 1.0) + log_likelihood(Z, tables(sampler.links),
                                                                   prior))
    tv = 0.5 * sum(abs(counts.get(k, 0) / sweeps - p) for k, p in exact.items())
    assert tv < 0.05, (tv, exact, counts)


def _two_groups(seed=0):
    rng = np.random.default_rng(seed)
    t = np.linspace(0.0, 1.0, 40)
    ok = np.stack([t, np.sin(t)], 1) + rng.normal(0, 0.01, (40, 2))
    bad = np.stack([t, np.sin(t) + 0.05], 1) + rng.normal(0, 0.01, (40, 2))
    X = np.concatenate([ok, bad])
    v = np.gradient(X, axis=0)
    labels = np.r_[np.ones(40, bool), np.zeros(40, bool)]
    return X, v, labels


def test_eta_keeps_components_apart_by_label_and_is_reproducible():
    X, v, labels = _two_groups()
    a = PCGMM(random_state=5, n_sweeps=15).fit(X, v, labels)
    b = PCGMM(random_state=5, n_sweeps=15).fit(X, v, labels)
    assert np.array_equal(a.assignments, b.assignments) and a.log_posterior == b.log_posterior
    # the points of a component carry its label (eta keeps the labels' tables apart)
    majority = np.array([max(labels[a.assignments == k].mean(), 1 - labels[
        a.assignments == k].mean()) for k in range(a.n_components)])
    assert np.sum(majority * a.weights) > 0.9, (majority, a.weights)
    assert a.success.sum() >= 1 and (~a.success).sum() >= 1
    assert a.weights.sum() == pytest.approx(1.0)
    assert np.all(np.linalg.eigvalsh(a.covariances) > 0)
    assert a.log_posterior >= a.trace.max() - 1e-9


def test_bad_input_is_refused_by_name():
    X, v, labels = _two_groups()
    with pytest.raises(ValueError, match="velocities"):
        PCGMM().fit(X, v[:3], labels)
    with pytest.raises(ValueError, match="labels"):
        PCGMM().fit(X, v, labels[:3])
    with pytest.raises(ValueError, match="X"):
        PCGMM().fit(np.full((4, 2), np.nan), v[:4], labels[:4])
    with pytest.raises(ValueError, match="eta"):
        PCGMM(eta=2.0)
