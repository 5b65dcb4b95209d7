"""Sample-and-merge ([GB12] Sect. 3.3.1, 4.3): constant cost, movement towards the trial, weights."""

import numpy as np
import pytest

from lff_learner.gmm import GaussianMixture
from lff_learner.update import sample_and_merge


def curve(rng, n, offset=0.0):
    x = rng.uniform(-1.0, 1.0, n)
    return np.c_[x, np.sin(2.0 * x) + offset + rng.normal(0.0, 0.05, n)]


@pytest.fixture
def base():
    data = curve(np.random.default_rng(0), 2000)
    # tol = 0: every EM runs exactly max_iter iterations, so the work per update is fixed.
    return GaussianMixture(4, tol=0.0, max_iter=15, random_state=0).fit(data)


def test_cost_does_not_grow_with_the_number_of_merged_trials(base):
    """Counted, not timed (a timing belongs in a benchmark): the EM of every update sees the
    same number of points for the same number of iterations, however many trials were merged
    before it."""
    rng = np.random.default_rng(1)
    trials = [curve(rng, 200, offset=0.1) for _ in range(20)]
    models = [base]
    for i, trial in enumerate(trials):
        models.append(sample_and_merge(models[-1], trial, random_state=i))
    assert {m.n_points_ for m in models[1:]} == {200 + 200}
    assert {m.n_iter_ for m in models[1:]} == {15}


def test_merging_a_trial_moves_the_density_towards_it(base):
    trial = curve(np.random.default_rng(2), 300, offset=0.3)
    merged = sample_and_merge(base, trial, random_state=3)
    assert merged.score(trial) > base.score(trial) + 0.5
    again = sample_and_merge(merged, trial, random_state=4)
    assert again.score(trial) > merged.score(trial)
    assert merged.n_components == base.n_components == 4


def test_weights_stand_for_the_old_data_and_the_trial(base):
    trial = curve(np.random.default_rng(5), 300, offset=0.2)
    merged = sample_and_merge(base, trial, random_state=0)
    assert merged.total_weight_ == pytest.approx(2000 + 300)
    graded = sample_and_merge(base, trial, random_state=0, reward=0.5, weight=0.4)
    assert graded.total_weight_ == pytest.approx(2000 + 300 * 0.5 * 0.4)
    unweighted = sample_and_merge(base, trial, random_state=0, reward=float("nan"))
    assert unweighted.total_weight_ == pytest.approx(2300)


def test_a_higher_reward_pulls_harder(base):
    trial = curve(np.random.default_rng(6), 300, offset=0.3)
    low = sample_and_merge(base, trial, random_state=7, reward=0.1)
    high = sample_and_merge(base, trial, random_state=7, reward=1.0)
    assert high.score(trial) > low.score(trial) > base.score(trial)


def test_the_given_model_is_left_unchanged(base):
    means = base.means_.copy()
    sample_and_merge(base, curve(np.random.default_rng(8), 100), random_state=0)
    np.testing.assert_array_equal(base.means_, means)


def test_a_short_trial_still_gives_a_well_posed_fit(base):
    merged = sample_and_merge(base, curve(np.random.default_rng(9), 5), random_state=0)
    assert merged.n_points_ == base.n_parameters() + 5


def test_bad_input_is_refused(base):
    with pytest.raises(ValueError, match="fitted"):
        sample_and_merge(GaussianMixture(2), np.zeros((10, 2)), 0)
    blank = GaussianMixture.from_parameters([1.0], [[0.0, 0.0]], [np.eye(2)])
    with pytest.raises(ValueError, match="no data weight"):
        sample_and_merge(blank, np.zeros((10, 2)), 0)
    with pytest.raises(ValueError, match="shape"):
        sample_and_merge(base, np.zeros((10, 3)), 0)
    with pytest.raises(ValueError, match="at least one point"):
        sample_and_merge(base, np.zeros((0, 2)), 0)
    with pytest.raises(ValueError, match="reward"):
        sample_and_merge(base, np.zeros((10, 2)), 0, reward=-1.0)
    with pytest.raises(ValueError, match="weight"):
        sample_and_merge(base, np.zeros((10, 2)), 0, weight=-1.0)


def test_merging_the_models_own_draws_keeps_its_spread():
    """Nothing learnt, nothing changed: 20 merges of trials drawn from the model (what its data
    gave it, without the floor) keep every dimension's variance within 20 %. Before the floor
    was fixed, each refit re-added it and 20 merges grew the velocity variance about 37-fold;
    with plain multinomial draws the model random-walked by a factor 0.3-2."""
    rng = np.random.default_rng(7)
    data = np.vstack([curve(rng, 150), curve(rng, 150, offset=0.6)])
    model = GaussianMixture(4, reg_covar=0.2, random_state=0).fit(data)
    reference, _ = model.sample(100_000, 0)
    for i in range(20):
        trial, _ = model.sample(150, rng, without_floor=True)
        model = sample_and_merge(model, trial, random_state=rng)
    merged, _ = model.sample(100_000, 0)
    np.testing.assert_allclose(merged.var(axis=0) / reference.var(axis=0), 1.0, atol=0.2)


def test_representative_draws_carry_the_mixtures_weights_and_moments(base):
    drawn, labels = base.sample(1001, 3, matched=True)
    counts = np.bincount(labels, minlength=base.n_components)
    assert counts.sum() == 1001
    np.testing.assert_array_less(np.abs(counts - base.weights_ * 1001), 1.0)
    for k in range(base.n_components):
        points = drawn[labels == k]
        np.testing.assert_allclose(points.mean(axis=0), base.means_[k], atol=1e-9)
        np.testing.assert_allclose(np.cov(points.T, bias=True), base.covariances_[k], atol=1e-9)
