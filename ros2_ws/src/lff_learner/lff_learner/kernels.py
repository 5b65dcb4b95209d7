"""Compiled kernels of a velocity query: Gaussian conditioning and mixture moments (GMR), eps
from the conditional variance, the donut's radii and log profile, the donut mixture's
log-density and gradient, batched BFGS and gradient ascent, a whole warm-started step of the DMM
policy in one call and a trajectory's first search (Multi-way starts, Start Check, the ascent) in
another, and the envelope's checks of a state and a velocity (numba, cached on disk).

Why compiled: a warm-started query of the DMM policy conditions the mixture, evaluates the DMM
a few times and runs a few optimiser iterations, on arrays of 1-7 numbers. In numpy each of
those small operations costs a microsecond of dispatch, about 30 us an evaluation and as much
again an iteration, so a query that needs 10 iterations took 0.5 ms at D = 7; compiled, the same
arithmetic takes a few microseconds and the answers agree to rounding. At control rate the
difference is larger still: run once every 2 ms, with the caches cold, the numpy path cost three
to six times its tight-loop time on the 2-core machine this was measured on. The same holds for
the Python around the kernels, which is why a trajectory's later steps are one call
(:func:`dmm_step`): paced by a 2 ms sleep, the thirty-odd Python-level operations of a step cost
more than the step's arithmetic.

Everything compiled lives in this one file on purpose: numba's on-disk cache is invalidated by
changes to the file a cached function is defined in, not by changes to the functions it calls
from other files.

Layout of the arrays: X (S, D) points, values (S,), gradients (S, D), metrics (S, D, D), all
float64, C-contiguous and writeable (:func:`as_array`; the callers in :mod:`lff_learner.optimize`,
:mod:`~lff_learner.dmm`, :mod:`~lff_learner.conditional`, :mod:`~lff_learner.donut`,
:mod:`~lff_learner.policy` and :mod:`~lff_learner.envelope` make them so: another layout or a
read-only array would compile another specialisation at run time).

The first call of each kernel in a process loads it from the cache (tenths of a second) or, on a
fresh install or after this file changed, compiles it (about 20 s for all; the project's set-up
does it once): a control loop calls :func:`warm_up` before it starts.

``params`` of the DMM objective: (log_weights (K,), means (K, D), precisions (K, D, D),
log_t0, spread, h0, half_a2), the last four from :func:`profile_constants`.
"""
from __future__ import annotations

import math
from typing import Callable

import numpy as np
from numba import njit

# 1 - t where the donut touches zero (eps = 1 at its centre): clamped so log and slope stay finite.
TINY = 1e-300
# Armijo sufficient-increase constant and the backtracking budget of one line search.
_ARMIJO = 1e-4
_MAX_BACKTRACKS = 30
# Skip the BFGS update unless s^T y > this * |y|^2 (the curvature condition with a margin).
_CURVATURE_MARGIN = 1e-12
# Multi-way search skips components whose peak (weight / sqrt|S~|) is below 1e-3 of the
# highest: their donut is buried under the others and would only cost a start.
MULTIWAY_LOG_MIN_PEAK = math.log(1e-3)


@njit(cache=True)
def conditional_log_weights_and_means(X: np.ndarray, stack: np.ndarray, offset: np.ndarray,
                                      log_prior: np.ndarray,
                                      n_out: int) -> tuple[np.ndarray, np.ndarray]:
    """log rho~ (M, K) and mu~ (M, K, b) at inputs X (M, a) of a Gaussian conditioner
    (:class:`lff_learner.conditional.GaussianConditioner`: X @ stack - offset gives every
    component's whitened input, then its regression)."""
    n_inputs, a = X.shape
    n_components = log_prior.size
    split = n_components * a
    log_rho = np.empty((n_inputs, n_components))
    means = np.empty((n_inputs, n_components, n_out))
    z = np.empty(stack.shape[1])
    for m in range(n_inputs):
        for c in range(z.size):
            acc = 0.0
            for i in range(a):
                acc += X[m, i] * stack[i, c]
            z[c] = acc - offset[c]
        top = -np.inf
        for k in range(n_components):
            q = 0.0
            for i in range(a):
                q += z[k * a + i] * z[k * a + i]
            log_rho[m, k] = log_prior[k] - 0.5 * q
            top = max(top, log_rho[m, k])
            for j in range(n_out):
                means[m, k, j] = z[split + k * n_out + j]
        total = 0.0
        for k in range(n_components):
            log_rho[m, k] -= top
            total += math.exp(log_rho[m, k])
        log_total = math.log(total)
        for k in range(n_components):
            log_rho[m, k] -= log_total
    return log_rho, means


@njit(cache=True)
def mixture_moments(weights: np.ndarray, means: np.ndarray,
                    covariances: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Mean (M, b), covariance (M, b, b) and within-component part sum_k w_k S_k (M, b, b) of
    M Gaussian mixtures: weights (M, K) summing to 1, means (M, K, b), covariances (K, b, b)
    shared. The covariance is computed centred, sum_k w_k (mu_k - E)(mu_k - E)^T + within,
    which avoids the cancellation of sum w mu mu^T - E E^T."""
    n_inputs, n_components, b = means.shape
    mean = np.zeros((n_inputs, b))
    covariance = np.empty((n_inputs, b, b))
    within = np.zeros((n_inputs, b, b))
    centred = np.empty(b)
    for m in range(n_inputs):
        for k in range(n_components):
            w = weights[m, k]
            for i in range(b):
                mean[m, i] += w * means[m, k, i]
                for j in range(b):
                    within[m, i, j] += w * covariances[k, i, j]
        covariance[m] = within[m]
        for k in range(n_components):
            w = weights[m, k]
            for i in range(b):
                centred[i] = means[m, k, i] - mean[m, i]
            for i in range(b):
                for j in range(i, b):
                    term = w * centred[i] * centred[j]
                    covariance[m, i, j] += term
                    if j != i:
                        covariance[m, j, i] += term
    return mean, covariance, within


@njit(cache=True)
def largest_eigenvalue(matrix: np.ndarray) -> float:
    """The largest eigenvalue of a symmetric (D, D) matrix."""
    if matrix.shape[0] == 1:
        return matrix[0, 0]
    return np.linalg.eigvalsh(matrix)[-1]


EXPLORATION_NORMS = ("max_eig", "frobenius", "trace")
"""The norms of the conditional variance behind eps, in the order of their codes here."""


@njit(cache=True)
def exploration(variance: np.ndarray, norm: int) -> float:
    """eps = ||V|| / (1 + ||V||) of a (D, D) covariance, ``norm`` the index of the norm in
    :data:`EXPLORATION_NORMS`."""
    if norm == 0:
        size = largest_eigenvalue(variance)
    elif norm == 1:
        size = math.sqrt(np.sum(variance * variance))
    else:
        size = np.trace(variance)
    # Rounding can leave a PSD matrix a hair below zero.
    size = max(size, 0.0)
    return size / (1.0 + size)


@njit(cache=True)
def envelope_state(state: np.ndarray, region: np.ndarray, low: np.ndarray,
                   high: np.ndarray) -> tuple[float, int]:
    """How far a (D,) state lies outside the (D, 2) [min, max] ``region`` (0 inside), and the
    first joint outside [low, high] (D,) (-1: none; a NaN is outside)
    (:meth:`lff_learner.envelope.Envelope.check`)."""
    excursion = 0.0
    first = -1
    for i in range(state.size):
        excursion = max(excursion, region[i, 0] - state[i], state[i] - region[i, 1])
        if first < 0 and not (low[i] <= state[i] <= high[i]):
            first = i
    return excursion, first


@njit(cache=True)
def scale_to_limits(velocity: np.ndarray, limits: np.ndarray) -> tuple[np.ndarray, float]:
    """``velocity`` (D,) scaled down, direction kept, until no |v_i| exceeds ``limits`` (D,)
    (a copy only when scaled), and the largest |v_i| / limit_i before scaling."""
    fraction = 0.0
    for i in range(velocity.size):
        fraction = max(fraction, abs(velocity[i]) / limits[i])
    if fraction > 1.0:
        return velocity / fraction, fraction
    return velocity, fraction


def as_array(values: object) -> np.ndarray:
    """``values`` as a float64, C-contiguous, writeable array (itself when it is one, which
    this tests in 0.3 us where ``np.require`` takes 1.4 us: it runs several times a query)."""
    if type(values) is np.ndarray and values.dtype == np.float64:
        flags = values.flags
        if flags.c_contiguous and flags.writeable:
            return values
    return np.array(values, dtype=np.float64, order="C")


@njit(cache=True)
def profile_constants(n_dims: int, log_c: float, gamma: float, r_a: float,
                      r_b: float) -> tuple[float, float, float, float]:
    """(log_t0, spread, h0, half_a2) of the donut log profile at radii (r_a, r_b):
    log t = log_t0 - spread q, h(q) = h0 - half_a2 q + log(1 - t) (:func:`log_profile`)."""
    return (log_c + n_dims * math.log(r_b / r_a), 0.5 * (r_b * r_b - r_a * r_a),
            math.log(gamma) + n_dims * math.log(r_a), 0.5 * r_a * r_a)


@njit(cache=True)
def log_profile(q: float, log_t0: float, spread: float, h0: float,
                half_a2: float) -> tuple[float, float]:
    """h(q) and dh/dq of one squared Mahalanobis radius q (:meth:`DonutFamily.log_profile`)."""
    log_t = log_t0 - spread * q
    one_minus_t = max(-math.expm1(log_t), TINY)
    return (h0 - half_a2 * q + math.log(one_minus_t),
            -half_a2 + spread * math.exp(log_t) / one_minus_t)


@njit(cache=True)
def log_profiles(q: np.ndarray, log_t0: float, spread: float, h0: float,
                 half_a2: float) -> tuple[np.ndarray, np.ndarray]:
    """:func:`log_profile` of every element of a 1-D array ``q``: values and slopes (n,)."""
    value = np.empty(q.size)
    slope = np.empty(q.size)
    for i in range(q.size):
        value[i], slope[i] = log_profile(q[i], log_t0, spread, h0, half_a2)
    return value, slope


@njit(cache=True)
def dmm_log_density_and_grad(Z: np.ndarray, params: tuple) -> tuple[np.ndarray, np.ndarray]:
    """log P_DMM (S,) and its gradient (S, D) at velocities Z (S, D) (math.md §4):
    d log P / dv = sum_k (share of component k) h'(q_k) 2 S_k^-1 (v - mu_k)."""
    log_weights, means, precisions, log_t0, spread, h0, half_a2 = params
    n_points, d = Z.shape
    n_components = means.shape[0]
    value = np.empty(n_points)
    gradient = np.zeros((n_points, d))
    diff = np.empty(d)
    scaled = np.empty((n_components, d))            # S_k^-1 (v - mu_k)
    parts = np.empty(n_components)
    slopes = np.empty(n_components)
    for s in range(n_points):
        for k in range(n_components):
            for i in range(d):
                diff[i] = Z[s, i] - means[k, i]
            q = 0.0
            for j in range(d):
                acc = 0.0
                for i in range(d):
                    acc += diff[i] * precisions[k, i, j]
                scaled[k, j] = acc
                q += diff[j] * acc
            h, slopes[k] = log_profile(q, log_t0, spread, h0, half_a2)
            parts[k] = log_weights[k] + h
        top = parts.max()
        total = 0.0
        for k in range(n_components):
            parts[k] = math.exp(parts[k] - top)
            total += parts[k]
        value[s] = top + math.log(total)
        for k in range(n_components):
            share_slope = 2.0 * slopes[k] * parts[k] / total
            for j in range(d):
                gradient[s, j] += share_slope * scaled[k, j]
    return value, gradient


@njit(inline="always")
def _ascent_direction(metric: np.ndarray, gradient: np.ndarray, direction: np.ndarray) -> float:
    """direction = metric @ gradient for one start (``metric`` (D, D) symmetric), in place;
    returns gradient^T direction, twice the increase the step promises."""
    total = 0.0
    for i in range(gradient.size):
        acc = 0.0
        for j in range(gradient.size):
            acc += metric[i, j] * gradient[j]
        direction[i] = acc
        total += gradient[i] * acc
    return total


@njit(inline="always")
def bfgs(fun: Callable, params: tuple, x: np.ndarray, value: np.ndarray, gradient: np.ndarray,
         H: np.ndarray, ftol: float, max_iter: int) -> int:
    """BFGS with a backtracking (Armijo) line search from S starts in lock-step, maximising
    ``fun(X, params) -> (values (S,), gradients (S, D))``; ``x``, ``value``, ``gradient`` and
    the metrics ``H`` (S, D, D) are updated in place. Returns the iterations run.

    A start stops once the increase its next step promises, g^T H g / 2, is at most ``ftol``;
    one whose line search finds no increase stops where it is. The update is skipped where the
    curvature condition s^T y > 0 fails, which keeps every H positive definite, so every
    direction is an ascent direction. (Inlined into its callers, so that they can be cached.)
    """
    n_starts, d = x.shape
    active = np.ones(n_starts, dtype=np.bool_)
    direction = np.empty((n_starts, d))
    slope = np.empty(n_starts)
    step = np.empty(n_starts)
    trial = np.empty((n_starts, d))
    accept = np.zeros(n_starts, dtype=np.bool_)
    s_vec = np.empty(d)
    y_vec = np.empty(d)
    h_y = np.empty(d)
    iterations = 0
    while iterations < max_iter:
        any_active = False
        for s in range(n_starts):
            slope[s] = _ascent_direction(H[s], gradient[s], direction[s])
            active[s] = active[s] and slope[s] > 2.0 * ftol
            any_active = any_active or active[s]
            # Stopped starts take a zero step: they re-evaluate where they are and pass the test.
            step[s] = 1.0 if active[s] else 0.0
        if not any_active:
            break
        iterations += 1
        found = False
        for _ in range(_MAX_BACKTRACKS):
            for s in range(n_starts):
                for i in range(d):
                    trial[s, i] = x[s, i] + step[s] * direction[s, i]
            trial_value, trial_gradient = fun(trial, params)
            found = True
            for s in range(n_starts):
                accept[s] = trial_value[s] >= value[s] + _ARMIJO * step[s] * slope[s]
                if not accept[s]:
                    found = False
                    step[s] *= 0.5
            if found:
                break
        for s in range(n_starts):
            if not found and not accept[s]:
                # No increase found along the direction: the start stays where it is.
                active[s] = False
                continue
            sy = 0.0
            yy = 0.0
            for i in range(d):
                s_vec[i] = trial[s, i] - x[s, i]
                y_vec[i] = gradient[s, i] - trial_gradient[s, i]   # of the minimised -fun
                sy += s_vec[i] * y_vec[i]
                yy += y_vec[i] * y_vec[i]
            if sy > _CURVATURE_MARGIN * yy:
                y_h_y = 0.0
                for i in range(d):
                    acc = 0.0
                    for j in range(d):
                        acc += H[s, i, j] * y_vec[j]
                    h_y[i] = acc
                    y_h_y += y_vec[i] * acc
                # H+ = H + (sy + y'Hy)/sy^2 s s' - (Hy s' + s y'H)/sy, written as s w' + w s'.
                c = 0.5 * (sy + y_h_y) / sy
                for i in range(d):
                    w_i = (c * s_vec[i] - h_y[i]) / sy
                    for j in range(d):
                        H[s, i, j] += s_vec[i] * ((c * s_vec[j] - h_y[j]) / sy) + w_i * s_vec[j]
            for i in range(d):
                x[s, i] = trial[s, i]
                gradient[s, i] = trial_gradient[s, i]
            value[s] = trial_value[s]
    return iterations


@njit(inline="always")
def gradient_ascent(fun: Callable, params: tuple, x: np.ndarray, value: np.ndarray,
                    gradient: np.ndarray, metric: np.ndarray, step: float, ftol: float,
                    max_iter: int) -> int:
    """Fixed-step gradient ascent x <- x + step * metric @ g from S starts in lock-step
    ([GB12]), ``metric`` (D, D); updates ``x``, ``value``, ``gradient`` in place and returns
    the iterations run. A start stops once g^T (step metric) g / 2 is at most ``ftol``."""
    n_starts, d = x.shape
    active = np.ones(n_starts, dtype=np.bool_)
    direction = np.empty((n_starts, d))
    iterations = 0
    while iterations < max_iter:
        any_active = False
        for s in range(n_starts):
            gain = step * _ascent_direction(metric, gradient[s], direction[s])
            for i in range(d):
                direction[s, i] *= step
            active[s] = active[s] and 0.5 * gain > ftol
            any_active = any_active or active[s]
        if not any_active:
            break
        iterations += 1
        trial = x + direction
        trial_value, trial_gradient = fun(trial, params)
        for s in range(n_starts):
            if active[s]:
                for i in range(d):
                    x[s, i] = trial[s, i]
                    gradient[s, i] = trial_gradient[s, i]
                value[s] = trial_value[s]
    return iterations


@njit(cache=True)
def dmm_bfgs(params: tuple, x: np.ndarray, value: np.ndarray, gradient: np.ndarray,
             H: np.ndarray, ftol: float, max_iter: int) -> int:
    """:func:`bfgs` on :func:`dmm_log_density_and_grad` (compiled once, cached)."""
    return bfgs(dmm_log_density_and_grad, params, x, value, gradient, H, ftol, max_iter)


@njit(cache=True)
def dmm_gradient_ascent(params: tuple, x: np.ndarray, value: np.ndarray, gradient: np.ndarray,
                        metric: np.ndarray, step: float, ftol: float, max_iter: int) -> int:
    """:func:`gradient_ascent` on :func:`dmm_log_density_and_grad` (compiled once, cached)."""
    return gradient_ascent(dmm_log_density_and_grad, params, x, value, gradient, metric, step,
                           ftol, max_iter)


@njit(cache=True)
def donut_radii(eps: float, radii: tuple) -> tuple[float, float]:
    """(r_a, r_b) at exploration eps, on the line between ``radii`` = (r_a(0), r_b(0), r_a(1),
    r_b(1)) ([GB12] Eq. 15, :meth:`lff_learner.donut.DonutFamily.radii`)."""
    a0, b0, a1, b1 = radii
    keep = 1.0 - eps
    return keep * (a0 - a1) + a1, keep * (b0 - b1) + b1


@njit(cache=True)
def field_query(field: tuple, state: np.ndarray) -> tuple:
    """The state-velocity GMM conditioned on a physical (D,) state: (log rho~ (K,), rho~ (K,),
    mu~ (K, D), E~ (D,), V~ (D, D), sum_k rho~_k S~_k (D, D)), velocities standardised.
    ``field``: :attr:`lff_learner.policy.VelocityField.params`."""
    state_mean, state_scale, stack, offset, log_prior, covariances = field[:6]
    x = np.empty((1, state.size))
    for i in range(state.size):
        x[0, i] = (state[i] - state_mean[i]) / state_scale[i]
    log_rho, means = conditional_log_weights_and_means(x, stack, offset, log_prior,
                                                       covariances.shape[1])
    rho = np.exp(log_rho)
    mean, variance, spread = mixture_moments(rho, means, covariances)
    return log_rho[0], rho[0], means[0], mean[0], variance[0], spread[0]


@njit(cache=True)
def dmm_query(field: tuple, family: tuple, exploration_norm: int, fixed_eps: float,
              state: np.ndarray) -> tuple:
    """The DMM at a physical (D,) state: (:func:`field_query`'s six, eps, r_a, r_b, the
    objective's ``params``). ``family`` = (D, log c, gamma, r_a(0), r_b(0), r_a(1), r_b(1))
    (:attr:`lff_learner.donut.DonutFamily.params`); ``fixed_eps`` >= 0 replaces the eps of
    the conditional variance."""
    log_rho, rho, means, mean, variance, spread = field_query(field, state)
    eps = fixed_eps if fixed_eps >= 0.0 else exploration(variance, exploration_norm)
    n_dims, log_c, gamma = family[0], family[1], family[2]
    r_a, r_b = donut_radii(eps, family[3:])
    log_t0, width, h0, half_a2 = profile_constants(n_dims, log_c, gamma, r_a, r_b)
    params = (log_rho + field[6], means, field[7], log_t0, width, h0, half_a2)
    return log_rho, rho, means, mean, variance, spread, eps, r_a, r_b, params


@njit(cache=True)
def dmm_step(field: tuple, family: tuple, settings: tuple, state: np.ndarray,
             first: np.ndarray, metric: np.ndarray
             ) -> tuple[np.ndarray, np.ndarray, np.ndarray, float, int, np.ndarray]:
    """One warm-started step of the DMM policy at a physical (D,) state, as one compiled call:
    :func:`dmm_query`, then :func:`dmm_ascend`'s local ascent from ``first`` (D,)
    (standardised; no Multi-way starts, no Start Check).

    ``settings`` = (exploration norm, fixed eps or -1, 0 for BFGS or 1 for gradient ascent,
    BFGS metric scale, ftol, max_iter, gradient step). ``metric``: the last step's (D, D), or
    empty (0, 0) when the step is not warm (:func:`dmm_ascend`). Returns the answer
    (standardised and physical), E~ (physical), eps, the iterations and the final metric.
    """
    query = dmm_query(field, family, settings[0], settings[1], state)
    mean, spread, eps, params = query[3], query[5], query[6], query[9]
    start = np.empty((1, first.size))
    start[0] = first
    _, x, _, _, iterations, metrics = dmm_ascend(params, query[2], spread, 1.0, settings,
                                                 start, False, False, False, metric)
    velocity_mean, velocity_scale = field[8], field[9]
    answer = x[0]
    return (answer, answer * velocity_scale + velocity_mean,
            mean * velocity_scale + velocity_mean, eps, iterations, metrics[0])


@njit(cache=True)
def dmm_ascend(params: tuple, means: np.ndarray, spread: np.ndarray, reach: float,
               settings: tuple, starts: np.ndarray, multiway: bool, start_check: bool,
               fresh: bool, warm_metric: np.ndarray) -> tuple:
    """The DMM's search from chosen starts at one state, as one compiled call: Multi-way
    starts, Start Check, then BFGS or gradient ascent from every start (policy.py's module
    notes).

    Parameters
    ----------
    params : the objective's at the state (:func:`dmm_query`)
    means, spread : (K, D) conditional means and (D, D) sum_k rho~_k S~_k, standardised
    reach : how far (in the spread's largest standard deviation) Start Check moves a start
        off a flat spot: max(lambda, 1), lambda the donut's width
    settings : as for :func:`dmm_step`
    starts : (S, D) standardised; Start Check leaves the first alone unless ``fresh`` (it
        continues the previous maximum)
    multiway : add the conditional means of the components whose peak (weight / sqrt|S~|,
        ``params[0]``) is within :data:`MULTIWAY_LOG_MIN_PEAK` of the highest
    start_check : add two starts along the spread's main axis, +- reach sigma, for every
        start where the gradient promises no gain (fresh searches, or several starts)
    warm_metric : the first start's BFGS metric (D, D) (the last step's), or empty (0, 0):
        every start's metric is then the metric scale times the spread (gradient ascent always
        uses the spread)

    Returns
    -------
    tuple
        the starts ascended (S', D), where they ended (S', D), the objective (S',) and its
        gradient (S', D) there, the iterations, and each start's final metric (S', D, D)
    """
    optimizer, metric_scale, ftol, max_iter, step = settings[2:]
    n_dims = starts.shape[1]
    metric = metric_scale * spread if optimizer == 0 else spread.copy()
    if multiway:
        peaks = params[0]
        floor = peaks.max() + MULTIWAY_LOG_MIN_PEAK
        keep = np.flatnonzero(peaks >= floor)
        x = np.empty((starts.shape[0] + keep.size, n_dims))
        x[:starts.shape[0]] = starts
        x[starts.shape[0]:] = means[keep]
    else:
        x = starts.copy()
    value, gradient = dmm_log_density_and_grad(x, params)
    if start_check and (fresh or x.shape[0] > 1):
        flat = 0.5 * (gradient * (gradient @ metric)).sum(1) <= ftol
        if not fresh:
            flat[0] = False  # the warm start continues the previous maximum: keep it
        n_flat = int(flat.sum())
        if n_flat:
            variances, axes = np.linalg.eigh(spread)
            offset = reach * math.sqrt(max(variances[-1], 0.0)) * axes[:, -1]
            moved = np.empty((2 * n_flat, n_dims))
            moved[:n_flat] = x[flat] + offset
            moved[n_flat:] = x[flat] - offset
            moved_value, moved_gradient = dmm_log_density_and_grad(moved, params)
            x = np.concatenate((x, moved))
            value = np.concatenate((value, moved_value))
            gradient = np.concatenate((gradient, moved_gradient))
    ascended = x.copy()
    metrics = np.empty((x.shape[0], n_dims, n_dims))
    metrics[:] = metric
    if optimizer == 0:
        if warm_metric.size:
            metrics[0] = warm_metric
        iterations = bfgs(dmm_log_density_and_grad, params, x, value, gradient, metrics, ftol,
                          max_iter)
    else:
        iterations = gradient_ascent(dmm_log_density_and_grad, params, x, value, gradient,
                                     metric, step, ftol, max_iter)
    return ascended, x, value, gradient, iterations, metrics


def warm_up() -> None:
    """Load (or compile) every cached kernel now, on a one-component DMM of D = 1, so that the
    first query of a control loop does not pay for it."""
    params = (np.zeros(1), np.zeros((1, 1)), np.ones((1, 1, 1)),
              *profile_constants(1, math.log(0.5), 2.0, 1.0, 0.5))
    x = np.ones((1, 1))
    value, gradient = dmm_log_density_and_grad(x, params)
    dmm_bfgs(params, x.copy(), value.copy(), gradient.copy(), np.ones((1, 1, 1)), 1e-4, 5)
    dmm_gradient_ascent(params, x.copy(), value.copy(), gradient.copy(), np.ones((1, 1)), 0.1,
                        1e-4, 5)
    log_profiles(np.ones(1), *params[3:])
    log_rho, means = conditional_log_weights_and_means(np.zeros((1, 1)), np.ones((1, 2)),
                                                       np.zeros(2), np.zeros(1), 1)
    mixture_moments(np.exp(log_rho), means, np.ones((1, 1, 1)))
    largest_eigenvalue(np.eye(2))
    envelope_state(np.zeros(1), np.zeros((1, 2)), -np.ones(1), np.ones(1))
    scale_to_limits(np.ones(1), np.ones(1))
    for norm in range(len(EXPLORATION_NORMS)):
        exploration(np.eye(1), norm)
    field = (np.zeros(1), np.ones(1), np.ones((1, 2)), np.zeros(2), np.zeros(1), np.ones((1, 1, 1)),
             np.zeros(1), np.ones((1, 1, 1)), np.zeros(1), np.ones(1))
    family = (1, math.log(0.5), 2.0, 1.0, 0.9, 1.2, 1.0)
    field_query(field, np.zeros(1))
    dmm_query(field, family, 0, -1.0, np.zeros(1))
    for optimizer in (0, 1):
        settings = (0, -1.0, optimizer, 2.0, 1e-4, 5, 0.1)
        for metric in (np.ones((1, 1)), np.empty((0, 0))):
            dmm_step(field, family, settings, np.zeros(1), np.zeros(1), metric)
            dmm_ascend(params, np.zeros((1, 1)), np.ones((1, 1)), 1.0, settings,
                       np.zeros((1, 1)), True, True, True, metric)
