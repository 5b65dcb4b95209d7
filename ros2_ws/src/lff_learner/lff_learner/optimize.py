"""Batched local maximisers for smooth objectives: BFGS ([MRM13] Sect. V-B) and gradient ascent ([GB12]).

Both run S starting points in lock-step on arrays of shape (S, D), so Multi-way search costs one
evaluation per iteration for all starts; ``scipy.optimize.minimize`` spends about a millisecond of
Python per call, too slow for a 500 Hz control loop. The loops are compiled
(:mod:`lff_learner.kernels`), and so must the objective be.

The objective ``fun(X, params) -> (values (S,), gradients (S, D))``, a numba-compiled function
(``@numba.njit``) with ``params`` a tuple of its data, is maximised. The DMM's own objective,
:func:`lff_learner.kernels.dmm_log_density_and_grad`, runs code compiled once and cached on disk;
any other compiles on its first call in a process.

A start stops when the increase its next step promises, g^T H g / 2 for the step H g, is at most
``ftol`` (for BFGS this is the quasi-Newton decrement, an estimate of how far the objective is
below its maximum). Unlike a gradient tolerance it is independent of the units of x, and it ends
the search on a flat-topped peak, where the gradient shrinks only slowly but the value no longer
changes.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

from . import kernels

# A numba-compiled fun(X (S, D), params) -> (values (S,), gradients (S, D)).
Objective = Callable[[np.ndarray, Any], "tuple[np.ndarray, np.ndarray]"]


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


def _starts(x: np.ndarray, value: np.ndarray,
            gradient: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Fresh C-contiguous float64 copies, which the compiled loops update in place."""
    return (np.array(x, dtype=float, order="C"), np.array(value, dtype=float, order="C"),
            np.array(gradient, dtype=float, order="C"))


def bfgs_maximize(fun: Objective, params: Any, x: np.ndarray, value: np.ndarray,
                  gradient: np.ndarray, inverse_hessian: np.ndarray, *, ftol: float,
                  max_iter: int) -> Maxima:
    """BFGS with a backtracking (Armijo) line search, from S starts at once
    (:func:`lff_learner.kernels.bfgs`).

    Parameters
    ----------
    fun, params : the compiled objective to maximise and its data (module notes)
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
    x, value, gradient = _starts(x, value, gradient)
    H = np.empty(x.shape + x.shape[1:])
    H[...] = inverse_hessian
    if fun is kernels.dmm_log_density_and_grad:
        iterations = kernels.dmm_bfgs(params, x, value, gradient, H, ftol, max_iter)
    else:
        iterations = kernels.bfgs(fun, params, x, value, gradient, H, ftol, max_iter)
    return Maxima(x, value, gradient, int(iterations), H)


def gradient_ascent(fun: Objective, params: Any, x: np.ndarray, value: np.ndarray,
                    gradient: np.ndarray, metric: np.ndarray, *, step: float, ftol: float,
                    max_iter: int) -> Maxima:
    """Fixed-step gradient ascent x <- x + step * metric @ grad, from S starts at once ([GB12],
    :func:`lff_learner.kernels.gradient_ascent`).

    Parameters
    ----------
    fun, params : the compiled objective to maximise and its data (module notes)
    x, value, gradient : (S, D), (S,), (S, D) the starts and ``fun`` there
    metric : (D, D) symmetric positive definite preconditioner (the scale of one step)
    step : step size; ftol : stopping tolerance; max_iter : iteration cap
    """
    x, value, gradient = _starts(x, value, gradient)
    metric = kernels.as_array(metric)
    if fun is kernels.dmm_log_density_and_grad:
        iterations = kernels.dmm_gradient_ascent(params, x, value, gradient, metric, step, ftol,
                                                 max_iter)
    else:
        iterations = kernels.gradient_ascent(fun, params, x, value, gradient, metric, step, ftol,
                                             max_iter)
    return Maxima(x, value, gradient, int(iterations),
                  np.broadcast_to(metric, x.shape + x.shape[1:]))
