"""Batched local maximisers for smooth objectives: BFGS ([MRM13] Sect. V-B) and gradient ascent ([GB12]).

Both run S starting points in lock-step on arrays of shape (S, D), so Multi-way search costs one
vectorised evaluation per iteration rather than S Python loops; ``scipy.optimize.minimize`` spends
about a millisecond of Python per call, too slow for a 500 Hz control loop.

The objective ``fun(X) -> (values (S,), gradients (S, D))`` is maximised. A start stops when the
increase its next step promises, g^T H g / 2 for the step H g, is at most ``ftol`` (for BFGS this
is the quasi-Newton decrement, an estimate of how far the objective is below its maximum). Unlike
a gradient tolerance it is independent of the units of x, and it ends the search on a flat-topped
peak, where the gradient shrinks only slowly but the value no longer changes.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

Objective = Callable[[np.ndarray], "tuple[np.ndarray, np.ndarray]"]

# Armijo sufficient-increase constant and the backtracking budget of one line search.
_ARMIJO = 1e-4
_MAX_BACKTRACKS = 30
# Skip the BFGS update unless s^T y > this * |y|^2 (the curvature condition with a margin).
_CURVATURE_MARGIN = 1e-12


@dataclass(frozen=True)
class Maxima:
    """Where the starts ended.

    Attributes
    ----------
    x : (S, D) final points
    value : (S,) objective there
    gradient : (S, D) gradient there
    iterations : lock-step iterations run (the slowest start's count)
    inverse_hessian : (S, D, D) each start's final metric (BFGS's estimate of the inverse of minus
        the Hessian; the fixed metric for gradient ascent), to warm-start a later search
    """

    x: np.ndarray
    value: np.ndarray
    gradient: np.ndarray
    iterations: int
    inverse_hessian: np.ndarray

    def best(self) -> int:
        """Index of the start with the highest value."""
        return int(np.argmax(self.value))


def promised_gain(gradient: np.ndarray, direction: np.ndarray) -> np.ndarray:
    """g^T d / 2 per start (S,): the increase a step ``direction`` = H g promises."""
    return 0.5 * (gradient * direction).sum(1)


def bfgs_maximize(fun: Objective, x: np.ndarray, value: np.ndarray, gradient: np.ndarray,
                  inverse_hessian: np.ndarray, *, ftol: float, max_iter: int) -> Maxima:
    """BFGS with a backtracking (Armijo) line search, from S starts at once.

    Parameters
    ----------
    fun : objective to maximise
    x, value, gradient : (S, D), (S,), (S, D) the starts and ``fun`` there
    inverse_hessian : (D, D) or (S, D, D) symmetric positive definite first guess of the inverse
        of minus the Hessian (the metric of the first step)
    ftol : stopping tolerance (module notes) [objective units]; max_iter : iteration cap

    Notes
    -----
    The inverse-Hessian update is skipped where the curvature condition s^T y > 0 fails, which
    keeps every approximation positive definite, so every direction is an ascent direction. A
    start whose line search finds no increase stops where it is.
    """
    n_starts, d = x.shape
    H = np.empty((n_starts, d, d))
    H[...] = inverse_hessian
    active = np.ones(n_starts, dtype=bool)
    iterations = 0
    while iterations < max_iter:
        direction = (H @ gradient[:, :, None])[:, :, 0]
        slope = (gradient * direction).sum(1)
        active &= slope > 2.0 * ftol
        if not active.any():
            break
        iterations += 1
        # Stopped starts take a zero step: they re-evaluate where they are and pass the test.
        step = active.astype(float)
        for _ in range(_MAX_BACKTRACKS):
            trial = x + step[:, None] * direction
            trial_value, trial_gradient = fun(trial)
            accept = trial_value >= value + _ARMIJO * step * slope
            if accept.all():
                break
            step = np.where(accept, step, 0.5 * step)
        else:
            # No increase found along the direction: those starts stay where they are.
            trial = np.where(accept[:, None], trial, x)
            trial_value = np.where(accept, trial_value, value)
            trial_gradient = np.where(accept[:, None], trial_gradient, gradient)
            active &= accept
        s = trial - x
        y = gradient - trial_gradient         # gradient change of the minimised -fun
        sy = (s * y).sum(1)
        update = sy > _CURVATURE_MARGIN * (y * y).sum(1)
        inv_sy = 1.0 / np.where(update, sy, 1.0)
        Hy = (H @ y[:, :, None])[:, :, 0]
        # H+ = H + (sy + y'Hy)/sy^2 s s' - (Hy s' + s y'H)/sy, written as s w' + w s'.
        w = (0.5 * (sy + (y * Hy).sum(1)) * inv_sy)[:, None] * s - Hy
        sw = s[:, :, None] * (w * inv_sy[:, None])[:, None, :]
        H = np.where(update[:, None, None], H + sw + np.swapaxes(sw, 1, 2), H)
        x, value, gradient = trial, trial_value, trial_gradient
    return Maxima(x, value, gradient, iterations, H)


def gradient_ascent(fun: Objective, x: np.ndarray, value: np.ndarray, gradient: np.ndarray,
                    metric: np.ndarray, *, step: float, ftol: float, max_iter: int) -> Maxima:
    """Fixed-step gradient ascent x <- x + step * metric @ grad, from S starts at once ([GB12]).

    Parameters
    ----------
    fun : objective to maximise
    x, value, gradient : (S, D), (S,), (S, D) the starts and ``fun`` there
    metric : (D, D) symmetric positive definite preconditioner (the scale of one step)
    step : step size; ftol : stopping tolerance; max_iter : iteration cap
    """
    active = np.ones(len(x), dtype=bool)
    iterations = 0
    while iterations < max_iter:
        direction = step * (gradient @ metric)
        active &= promised_gain(gradient, direction) > ftol
        if not active.any():
            break
        iterations += 1
        trial_value, trial_gradient = fun(x + direction)
        x = np.where(active[:, None], x + direction, x)
        value = np.where(active, trial_value, value)
        gradient = np.where(active[:, None], trial_gradient, gradient)
    return Maxima(x, value, gradient, iterations, np.broadcast_to(metric, x.shape + x.shape[1:]))
