"""Velocity policies (mean, DMM, Balanced Mean) and the DMM objective, against hand-computed
conditionals, math.md's donut formulas written out here, dense grids and finite differences."""
import math

import numpy as np
import pytest
from scipy.stats import multivariate_normal, norm

from lff_learner.dmm import DonutMixture, exploration
from lff_learner.donut import donut_width
from lff_learner.gmm import GaussianMixture
from lff_learner.optimize import bfgs_maximize, gradient_ascent
from lff_learner.policy import (BFGS_METRIC_SCALE, BalancedMeanPolicy, DonutPolicy, MeanPolicy,
                                PolicyInfo, PolicyOptions, VelocityField)
from lff_learner.scaling import Standardizer

IDENTITY = Standardizer.from_parameters([0.0, 0.0], [1.0, 1.0])


def math_md_radii(d, eps, lambda_max=3.0, g=2.0):
    """(r_a, r_b) from math.md §3, written out independently of lff_learner.donut."""
    c = (g - 1) / g
    rb0 = (g * c ** (d / (d + 2)) - (g - 1)) ** (-1 / d)
    ra0 = rb0 * c ** (1 / (d + 2))
    rb1 = math.sqrt(4 * math.log(c) / (lambda_max ** 2 * d * (c ** (2 / d) - 1)))
    ra1 = rb1 * c ** (1 / d)
    return (1 - eps) * (ra0 - ra1) + ra1, (1 - eps) * (rb0 - rb1) + rb1


def math_md_width(d, eps, g=2.0):
    """lambda(eps), math.md §3 ([GB12] Eq. 10)."""
    ra, rb = math_md_radii(d, eps)
    return math.sqrt(2 * math.log(g / (g - 1) * (ra / rb) ** (d + 2)) / (ra ** 2 - rb ** 2))


def one_component_field():
    """A 1-joint model, standardised units, with a non-trivial scaler."""
    mixture = GaussianMixture.from_parameters([1.0], [[0.2, -0.3]], [[[1.0, 0.6], [0.6, 0.8]]])
    scaler = Standardizer.from_parameters([1.5, 0.4], [0.5, 2.0])
    return VelocityField(mixture, scaler), scaler


def two_mode_field(weights=(0.7, 0.3)):
    """Conditional velocity modes at +2 (heavy) and -2 (light) for every state."""
    mixture = GaussianMixture.from_parameters(
        list(weights), [[0.0, 2.0], [0.0, -2.0]], [np.diag([1.0, 0.1]), np.diag([1.0, 0.1])])
    return VelocityField(mixture, IDENTITY)


def reference_dmm_log_density(v, weights, means, variances, eps):
    """log sum_k w_k (2 N(v | m_k, s_k / r_a^2) - N(v | m_k, s_k / r_b^2)) in 1-D, via scipy."""
    r_a, r_b = math_md_radii(1, eps)
    total = sum(w * (2 * norm.pdf(v, m, math.sqrt(s) / r_a) - norm.pdf(v, m, math.sqrt(s) / r_b))
                for w, m, s in zip(weights, means, variances))
    return np.log(total)


def test_exploration_norms_by_hand():
    V = np.array([[2.0, 1.0], [1.0, 2.0]])            # eigenvalues 1 and 3
    assert exploration(V, "max_eig") == pytest.approx(3 / 4)
    assert exploration(V, "trace") == pytest.approx(4 / 5)
    assert exploration(V, "frobenius") == pytest.approx(math.sqrt(10) / (1 + math.sqrt(10)))
    assert exploration(np.array([[0.25]])) == pytest.approx(0.2)
    with pytest.raises(ValueError, match="exploration_norm"):
        exploration(V, "spectral")


def test_dmm_log_density_and_gradient_against_scipy_and_finite_differences():
    weights, means, variances = [0.3, 0.7], [-1.0, 1.5], [0.4, 0.2]
    dmm = DonutMixture.from_components(weights, np.array(means)[:, None],
                                       np.array(variances)[:, None, None], 0.6)
    v = np.linspace(-3, 4, 41)[:, None]
    value, gradient = dmm.log_density_and_grad(v)
    np.testing.assert_allclose(value, reference_dmm_log_density(v[:, 0], weights, means,
                                                                variances, 0.6), rtol=1e-10)
    h = 1e-6
    numeric = (dmm.log_density(v + h) - dmm.log_density(v - h)) / (2 * h)
    np.testing.assert_allclose(gradient[:, 0], numeric, rtol=1e-5, atol=1e-7)


def test_dmm_gradient_in_several_dimensions_matches_finite_differences():
    rng = np.random.default_rng(0)
    factors = rng.normal(size=(3, 4, 4))
    covs = factors @ np.swapaxes(factors, 1, 2) + np.eye(4)
    dmm = DonutMixture.from_components([0.2, 0.5, 0.3], rng.normal(size=(3, 4)), covs, 0.8)
    v = rng.normal(size=(5, 4))
    _, gradient = dmm.log_density_and_grad(v)
    h = 1e-6
    numeric = np.stack([(dmm.log_density(v + h * e) - dmm.log_density(v - h * e)) / (2 * h)
                        for e in np.eye(4)], axis=1)
    np.testing.assert_allclose(gradient, numeric, rtol=1e-5, atol=1e-8)


def test_one_component_gives_mean_plus_or_minus_lambda_sigma():
    field, scaler = one_component_field()
    state = np.array([1.8])
    z = (state[0] - 1.5) / 0.5
    m = -0.3 + 0.6 / 1.0 * (z - 0.2)                 # conditional mean, standardised
    s2 = 0.8 - 0.6 ** 2 / 1.0                         # conditional variance, standardised
    eps = s2 / (1 + s2)
    lam = math_md_width(1, eps)
    expected = [0.4 + 2.0 * (m + sign * lam * math.sqrt(s2)) for sign in (-1, 1)]
    policy = DonutPolicy(field, PolicyOptions(ftol=1e-14))
    velocity, info = policy.velocity(state)
    assert min(abs(velocity[0] - e) for e in expected) < 1e-5
    assert info.exploration == pytest.approx(eps, rel=1e-12)
    assert info.mean_velocity == pytest.approx([0.4 + 2.0 * m], rel=1e-12)
    # warm-started from either ring point, it stays there
    for e in expected:
        again, info = policy.velocity(state, np.array([e]))
        assert again[0] == pytest.approx(e, abs=1e-5)


def test_exploration_forced_to_zero_returns_the_gmr_mean():
    rng = np.random.default_rng(3)
    factor = rng.normal(size=(4, 4))
    cov = factor @ factor.T + np.eye(4)
    mean = rng.normal(size=4)
    field = VelocityField(GaussianMixture.from_parameters([1.0], [mean], [cov]),
                          Standardizer.from_parameters(np.zeros(4), np.ones(4)))
    state = np.array([0.3, -0.2])
    gmr = mean[2:] + cov[2:, :2] @ np.linalg.solve(cov[:2, :2], state - mean[:2])
    policy = DonutPolicy(field, PolicyOptions(exploration=0.0))
    velocity, info = policy.velocity(state)
    np.testing.assert_allclose(velocity, gmr, atol=1e-9)
    assert info.exploration == 0.0
    # From a warm start elsewhere it climbs onto the same peak, which is flat-topped at eps = 0:
    # the density there is within the optimiser's tolerance (1e-4 nats) of the peak's.
    cond = cov[2:, 2:] - cov[2:, :2] @ np.linalg.solve(cov[:2, :2], cov[:2, 2:])
    r_a, r_b = math_md_radii(2, 0.0)

    def log_donut(v):
        return math.log(2 * multivariate_normal(gmr, cond / r_a ** 2).pdf(v)
                        - multivariate_normal(gmr, cond / r_b ** 2).pdf(v))

    start = gmr + 0.5 * math.sqrt(np.linalg.eigvalsh(cond)[-1])
    velocity, _ = policy.velocity(state, start)
    assert log_donut(velocity) > log_donut(start) + 0.01
    assert log_donut(velocity) == pytest.approx(log_donut(gmr), abs=1e-3)


def test_bfgs_with_multiway_finds_the_global_maximum_where_gradient_ascent_stalls():
    field = two_mode_field()
    state, bad_start = np.array([0.0]), np.array([-2.3])       # in the light mode's basin
    eps = exploration(np.array([[0.1 + 0.7 * 0.3 * 16.0]]))
    grid = np.linspace(-4, 4, 80001)
    reference = reference_dmm_log_density(grid, [0.7, 0.3], [2.0, -2.0], [0.1, 0.1], eps)
    best = reference.max()

    def value(v):
        return reference_dmm_log_density(v, [0.7, 0.3], [2.0, -2.0], [0.1, 0.1], eps)

    ascent = DonutPolicy(field, PolicyOptions(optimizer="gradient", multiway="never",
                                              start_check=False))
    stalled, ascent_info = ascent.velocity(state, bad_start)
    assert stalled[0] < 0 and value(stalled[0]) < best - 0.5     # a local maximum only
    search = DonutPolicy(field, PolicyOptions(multiway="always"))
    found, search_info = search.velocity(state, bad_start)
    assert value(found[0]) == pytest.approx(best, abs=1e-5)
    assert search_info.iterations <= 10 < 30 <= ascent_info.iterations
    plain = DonutPolicy(field, PolicyOptions(multiway="never"))
    local, _ = plain.velocity(state, bad_start)
    assert local[0] < 0 and value(local[0]) < best - 0.5            # BFGS alone: same basin


def test_start_check_leaves_a_donut_centre_where_plain_bfgs_stays():
    field, _ = one_component_field()
    state = np.array([1.5])
    stuck = DonutPolicy(field, PolicyOptions(multiway="never", start_check=False))
    centre, info = stuck.velocity(state)
    assert info.iterations == 0
    assert centre == pytest.approx(info.mean_velocity, abs=1e-12)   # the donut's minimum
    checked = DonutPolicy(field, PolicyOptions(multiway="never", start_check=True))
    moved, info = checked.velocity(state)
    assert abs(moved[0] - info.mean_velocity[0]) > 0.5


def test_maximize_treats_given_starts_as_fresh_and_reports_every_start():
    """DonutPolicy.maximize (the optimiser study's entry): the given starts get Start Check and
    the Multi-way starts as a first step would, each start's end is reported, and the policy's
    warm-start memory is left alone."""
    field = two_mode_field()
    state = np.array([0.0])
    plain = DonutPolicy(field, PolicyOptions(multiway="never", start_check=False))
    local = plain.maximize(state, [[-2.3]])
    assert local.starts.shape == (1, 1) and local.maxima.x[0, 0] < 0       # the light mode
    both = DonutPolicy(field, PolicyOptions(multiway="always"))
    found = both.maximize(state, [[-2.3]])
    # the start, then mu~_k, then Start Check's moves off the two centres (flat: far apart)
    np.testing.assert_allclose(found.starts[:3, 0], [-2.3, 2.0, -2.0])
    assert len(found.starts) == 7
    assert found.maxima.x[found.maxima.best(), 0] > 0                      # the heavy mode
    assert found.maxima.value.max() > local.maxima.value[0] + 0.5
    # A start at a donut's centre: Start Check adds two moved starts (a warm start gets none).
    centre_field, _ = one_component_field()
    checked = DonutPolicy(centre_field, PolicyOptions(multiway="never"))
    _, info = checked.velocity(np.array([1.5]))
    centre = info.mean_velocity
    search = checked.maximize(np.array([1.5]), centre[None, :])
    assert len(search.starts) == 3 and search.maxima.iterations > 0
    best = search.maxima.best()
    assert abs(search.maxima.x[best, 0] - search.starts[0, 0]) > 0.3       # onto the ring
    assert search.maxima.value[best] > search.dmm.log_density(search.starts[:1])[0] + 0.02
    # The memory: a warm-started step after maximize is the step without it.
    alone = DonutPolicy(centre_field, PolicyOptions(multiway="never"))
    first = alone.velocity(np.array([1.5]))[0]
    assert np.array_equal(checked.velocity(np.array([1.6]), first)[0],
                          alone.velocity(np.array([1.6]), first)[0])
    with pytest.raises(ValueError, match="starts"):
        checked.maximize(np.array([1.5]), [1.0, 2.0])
    with pytest.raises(ValueError, match="starts"):
        checked.maximize(np.array([1.5]), np.empty((0, 1)))


def test_random_first_steps_are_reproducible_and_reach_both_modes():
    field = two_mode_field((0.5, 0.5))
    options = PolicyOptions(first_step="random", multiway="never")
    state = np.array([0.0])
    answers = [DonutPolicy(field, options, random_state=seed).velocity(state)[0][0]
               for seed in range(12)]
    again = [DonutPolicy(field, options, random_state=seed).velocity(state)[0][0]
             for seed in range(12)]
    assert answers == again
    assert min(answers) < -1 and max(answers) > 1


def test_random_first_steps_differ_between_seeds_with_the_learners_defaults():
    """first_step random with multiway first (the learner's defaults): the draw picks the
    basin, so trials on one model differ between seeds; a Multi-way search after the draw used
    to return the best maximum whatever the seed."""
    field = two_mode_field((0.5, 0.5))
    options = PolicyOptions(first_step="random", multiway="first")
    state = np.array([0.0])
    answers = [DonutPolicy(field, options, random_state=seed).velocity(state)[0][0]
               for seed in range(12)]
    assert len(set(np.round(answers, 9))) >= 6
    assert min(answers) < -1 and max(answers) > 1


def test_warm_start_from_a_foreign_previous_still_ascends_locally():
    field = two_mode_field()
    policy = DonutPolicy(field)
    state = np.array([0.0])
    first, _ = policy.velocity(state)
    foreign, _ = policy.velocity(state, np.array([-2.4]))   # not the policy's own answer
    assert foreign[0] < -1.0 < 1.0 < first[0]


def test_a_resumed_warm_start_repeats_the_trajectory_it_was_saved_from():
    """Trying a trajectory's next state more than once (what the latency bench does to find
    which state a reply answered): resuming the saved warm start gives each try the answer an
    untouched policy gives; resuming None is a policy that never answered."""
    field, _ = one_component_field()
    states = np.array([[1.5], [1.55], [1.6]])
    straight = DonutPolicy(field)
    answers = [straight.velocity(states[0])[0]]
    for state in states[1:]:
        answers.append(straight.velocity(state, answers[-1])[0])

    tried = DonutPolicy(field)
    first = tried.velocity(states[0])[0]
    saved = tried.warm_start
    assert saved is not None
    tried.velocity(states[2], first)                       # a wrong guess of the next state
    tried.resume(saved)
    second = tried.velocity(states[1], first)[0]
    assert np.array_equal(second, answers[1])
    assert np.array_equal(tried.velocity(states[2], second)[0], answers[2])
    tried.resume(None)                  # forgets its own answer: `second` is taken as given
    assert tried.warm_start is None
    assert np.array_equal(tried.velocity(states[2], second)[0],
                          DonutPolicy(field).velocity(states[2], second)[0])


@pytest.mark.parametrize("optimizer", ["bfgs", "gradient"])
@pytest.mark.parametrize("n_dims", [1, 7])
def test_the_one_call_warm_step_is_the_general_search_from_the_same_start(n_dims, optimizer):
    """A trajectory's later steps run as one compiled call; a search with Multi-way starts
    runs the general path. From the same start and metric both must find the same maximum."""
    rng = np.random.default_rng(n_dims)
    d = 2 * n_dims
    factors = rng.normal(size=(4, d, d))
    field = VelocityField(GaussianMixture.from_parameters(
        np.full(4, 0.25), rng.normal(size=(4, d)), factors @ np.swapaxes(factors, 1, 2)
        + np.eye(d)), IDENTITY if n_dims == 1 else Standardizer.from_parameters(
        np.zeros(d), np.ones(d)))
    policy = DonutPolicy(field, PolicyOptions(optimizer=optimizer))
    state = np.zeros(n_dims)
    previous, _ = policy.velocity(state)
    for _ in range(20):
        state = state + 0.01 * previous
        first, own = policy._first_guess(previous)
        query = policy._query(state)
        _, found = policy._ascend(query, first[None], False, False, policy._memory[3])
        expected = field.to_physical(found.x[found.best()])
        previous, info = policy.velocity(state, previous)
        assert own is not None
        assert np.array_equal(previous, expected)
        assert info.iterations == found.iterations
        assert info.exploration == query.eps


def numpy_search(policy, state, starts, multiway, fresh, warm_metric):
    """Multi-way starts, Start Check and the batched optimisers of lff_learner.optimize, on
    the DMM's own objective, step by step in numpy: what the one compiled search must do."""
    query = policy._query(state)
    dmm, q, o = query.dmm, query.conditional, policy.options
    metric = (BFGS_METRIC_SCALE if o.optimizer == "bfgs" else 1.0) * q.spread
    if multiway:
        peaks = dmm.log_weights
        starts = np.concatenate([starts, q.means[peaks >= peaks.max() + np.log(1e-3)]])
    value, gradient = dmm.log_density_and_grad(starts)
    if o.start_check and (fresh or len(starts) > 1):
        flat = 0.5 * (gradient * (gradient @ metric)).sum(1) <= o.ftol
        flat[0] &= fresh
        if flat.any():
            variances, axes = np.linalg.eigh(q.spread)
            reach = max(donut_width(len(state), dmm.r_a, dmm.r_b, o.gamma), 1.0)
            offset = reach * math.sqrt(max(variances[-1], 0.0)) * axes[:, -1]
            moved = np.concatenate([starts[flat] + offset, starts[flat] - offset])
            moved_value, moved_gradient = dmm.log_density_and_grad(moved)
            starts = np.concatenate([starts, moved])
            value = np.concatenate([value, moved_value])
            gradient = np.concatenate([gradient, moved_gradient])
    if o.optimizer == "bfgs":
        metrics = np.empty(starts.shape + starts.shape[1:])
        metrics[...] = metric
        if warm_metric.size:
            metrics[0] = warm_metric
        return starts, bfgs_maximize(*dmm.objective, starts, value, gradient, metrics,
                                     ftol=o.ftol, max_iter=o.max_iter)
    return starts, gradient_ascent(*dmm.objective, starts, value, gradient, metric,
                                   step=o.learning_rate, ftol=o.ftol, max_iter=o.max_iter)


@pytest.mark.parametrize("optimizer", ["bfgs", "gradient"])
@pytest.mark.parametrize("n_dims", [1, 3])
@pytest.mark.parametrize("multiway, fresh", [(True, True), (False, True), (True, False)])
def test_the_compiled_search_is_multiway_and_start_check_written_out(n_dims, optimizer,
                                                                    multiway, fresh):
    """A trajectory's first step (and DonutPolicy.maximize) is one compiled search; step by
    step in numpy, from the same starts, it must end at the same points. The starts include
    components' conditional means, donut centres where the gradient is flat (Start Check)."""
    rng = np.random.default_rng(10 * n_dims + multiway)
    d = 2 * n_dims
    factors = 0.3 * rng.normal(size=(4, d, d))
    field = VelocityField(GaussianMixture.from_parameters(
        np.full(4, 0.25), 3.0 * rng.normal(size=(4, d)), factors @ np.swapaxes(factors, 1, 2)
        + 0.1 * np.eye(d)), Standardizer.from_parameters(np.zeros(d), np.ones(d)))
    policy = DonutPolicy(field, PolicyOptions(optimizer=optimizer))
    state = np.zeros(n_dims)
    query = policy._query(state)
    starts = np.concatenate([query.conditional.means[:2], rng.normal(size=(2, n_dims))])
    spread = query.conditional.spread
    warm_metric = np.empty((0, 0)) if fresh else 0.5 * BFGS_METRIC_SCALE * spread
    expected_starts, expected = numpy_search(policy, state, starts, multiway, fresh,
                                             warm_metric)
    ascended, found = policy._ascend(query, starts, multiway, fresh, warm_metric)
    peaks = query.dmm.log_weights
    kept = int((peaks >= peaks.max() + np.log(1e-3)).sum()) if multiway else 0
    assert len(ascended) > len(starts) + kept  # Start Check moved some starts
    np.testing.assert_allclose(ascended, expected_starts, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(found.x, expected.x, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(found.value, expected.value, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(found.inverse_hessian, expected.inverse_hessian, rtol=1e-9,
                               atol=1e-9)
    assert found.iterations == expected.iterations and found.best() == expected.best()


def test_an_answer_changed_by_the_caller_is_taken_as_given():
    policy = DonutPolicy(two_mode_field())
    state = np.array([0.0])
    velocity, _ = policy.velocity(state)
    assert velocity[0] > 1.0
    velocity[:] = -2.4                      # e.g. overridden in place before being passed back
    again, _ = policy.velocity(state, velocity)
    assert again[0] < -1.0


def test_mean_policy_is_the_gmr_expectation():
    weights = np.array([0.4, 0.6])
    means = np.array([[0.0, 1.0], [2.0, -1.0]])
    covs = np.array([[[1.0, 0.5], [0.5, 1.0]], [[0.5, -0.2], [-0.2, 0.3]]])
    field = VelocityField(GaussianMixture.from_parameters(weights, means, covs), IDENTITY)
    state = 0.8
    rho = weights * np.array([norm.pdf(state, m[0], math.sqrt(c[0, 0]))
                              for m, c in zip(means, covs)])
    rho /= rho.sum()
    regressions = [m[1] + c[1, 0] / c[0, 0] * (state - m[0]) for m, c in zip(means, covs)]
    velocity, info = MeanPolicy(field).velocity([state])
    assert velocity[0] == pytest.approx(rho @ regressions, rel=1e-12)
    assert info.iterations == 0 and info.mean_velocity[0] == velocity[0]


def test_balanced_mean_mixes_the_two_class_means_with_alpha():
    def field(mean, cov):
        return VelocityField(GaussianMixture.from_parameters([1.0], [mean], [cov]), IDENTITY)

    plus = field([0.0, 1.0], [[1.0, 0.5], [0.5, 1.0]])
    minus = field([0.0, -1.0], [[1.0, -0.2], [-0.2, 0.5]])
    state = 0.6
    e_plus, e_minus = 1.0 + 0.5 * state, -1.0 - 0.2 * state
    policy = BalancedMeanPolicy([plus, minus], [100.0, 300.0], PolicyOptions(alpha=0.3))
    velocity, info = policy.velocity([state])
    assert velocity[0] == pytest.approx(0.3 * e_plus + 0.7 * e_minus, rel=1e-12)
    # the info is the pooled model's: class weights 1/4 and 3/4
    assert info.mean_velocity[0] == pytest.approx(0.25 * e_plus + 0.75 * e_minus, rel=1e-12)
    pooled_var = 0.25 * (1 - 0.25) + 0.75 * (0.5 - 0.04) + 0.25 * 0.75 * (e_plus - e_minus) ** 2
    assert info.exploration == pytest.approx(pooled_var / (1 + pooled_var), rel=1e-12)


def test_every_policy_shares_the_call_shape():
    field, _ = one_component_field()
    for policy in (MeanPolicy(field), DonutPolicy(field),
                   BalancedMeanPolicy([field, field], [1.0, 1.0])):
        velocity, info = policy.velocity(np.array([1.6]))
        velocity, info = policy.velocity(np.array([1.61]), velocity)
        assert velocity.shape == (1,) and isinstance(info, PolicyInfo)
        assert 0.0 <= info.exploration < 1.0 and info.iterations >= 0
        with pytest.raises(ValueError, match="state"):
            policy.velocity(np.array([1.6, 0.0]))
        with pytest.raises(ValueError, match="previous"):
            policy.velocity(np.array([1.6]), np.array([np.nan]))


@pytest.mark.parametrize("options, message", [
    ({"exploration_norm": "l1"}, "exploration_norm"),
    ({"optimizer": "newton"}, "optimizer"),
    ({"first_step": "zero"}, "first_step"),
    ({"multiway": True}, "multiway"),
    ({"alpha": 1.5}, "alpha"),
    ({"lambda_max": -1.0}, "lambda_max"),
    ({"gamma": 1.0}, "gamma"),
    ({"exploration": 2.0}, "exploration"),
    ({"max_iter": 0}, "max_iter"),
    ({"start_check": "yes"}, "start_check"),
])
def test_bad_options_are_refused(options, message):
    with pytest.raises(ValueError, match=message):
        PolicyOptions(**options)
    with pytest.raises(ValueError, match="unknown"):
        PolicyOptions.from_dict({"lambda": 3.0})
