"""The Donut Mixture Model of one query and its exploration ([GB12] Sect. 3.3, math.md §4).

    P_DMM(v | xi) = sum_k rho~_k D(v | mu~_k, S~_k, eps),   eps = 1 - 1 / (1 + ||V~[v | xi]||)

Every component shares the exploration eps (it comes from the overall conditional variance), so
one pair of radii serves the whole mixture. Log-density and gradient are evaluated for a batch of
S candidate velocities at once, the shape the batched optimisers of :mod:`lff_learner.optimize`
work on.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from . import kernels
from .conditional import LOG_2PI
from .donut import GAMMA, LAMBDA_MAX, DonutFamily
from lff_common import validation

EXPLORATION_NORMS = kernels.EXPLORATION_NORMS


def exploration(variance: np.ndarray, norm: str = "max_eig") -> float:
    """eps = ||V|| / (1 + ||V||) in [0, 1) for a (D, D) covariance ``V`` (normalised units).

    Parameters
    ----------
    variance : (D, D) symmetric positive semi-definite
    norm : ``"max_eig"`` (largest eigenvalue, the default of math.md §4), ``"frobenius"`` or
        ``"trace"``
    """
    validation.choice(norm, "exploration_norm", EXPLORATION_NORMS)
    return kernels.exploration(kernels.as_array(variance), EXPLORATION_NORMS.index(norm))


def component_log_norms(covariances: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Precisions S_k^-1 (K, D, D) and log normalisers -(D/2) log 2 pi - (1/2) log |S_k| (K,)
    of (K, D, D) covariances: what a donut mixture needs that does not change with the query."""
    chol = np.linalg.cholesky(covariances)
    d = covariances.shape[-1]
    inv_chol = np.linalg.inv(chol)
    precisions = np.swapaxes(inv_chol, 1, 2) @ inv_chol
    log_norms = -0.5 * d * LOG_2PI - np.log(np.diagonal(chol, axis1=1, axis2=2)).sum(1)
    return precisions, log_norms


@dataclass(frozen=True)
class DonutMixture:
    """P_DMM of one query in precomputed form (use :meth:`from_components` to build one).

    Attributes
    ----------
    log_weights : (K,) log rho~_k plus component k's log normaliser
    means : (K, D) donut centres mu~_k
    precisions : (K, D, D) S~_k^-1
    family : the donuts of this D, gamma and lambda*
    r_a, r_b : radii at this query's eps
    objective : (fun, params), log P_DMM in the form :mod:`lff_learner.optimize` maximises
    """

    log_weights: np.ndarray
    means: np.ndarray
    precisions: np.ndarray
    family: DonutFamily
    r_a: float
    r_b: float
    objective: tuple = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        params = (kernels.as_array(self.log_weights), kernels.as_array(self.means),
                  kernels.as_array(self.precisions),
                  *self.family.profile_constants(self.r_a, self.r_b))
        object.__setattr__(self, "objective", (kernels.dmm_log_density_and_grad, params))

    @classmethod
    def from_components(cls, weights: object, means: object, covariances: object, eps: float,
                        gamma: float = GAMMA, lambda_max: float = LAMBDA_MAX) -> "DonutMixture":
        """The DMM with component weights (K,), centres (K, D), covariances (K, D, D) and
        exploration eps in [0, 1]."""
        weights = validation.float_array(weights, "weights", ndim=1)
        means = validation.float_array(means, "means", shape=(len(weights), None))
        d = means.shape[1]
        covariances = validation.float_array(covariances, "covariances", shape=(len(weights), d, d))
        if (weights <= 0).any():
            raise ValueError("weights must be positive")
        if not 0.0 <= float(eps) <= 1.0:
            raise ValueError(f"eps must be in [0, 1], got {eps!r}")
        try:
            precisions, log_norms = component_log_norms(covariances)
        except np.linalg.LinAlgError:
            raise ValueError("covariances must be symmetric positive definite") from None
        family = DonutFamily(d, gamma, lambda_max)
        return cls(np.log(weights / weights.sum()) + log_norms, means, precisions, family,
                   *family.radii(float(eps)))

    def log_density_and_grad(self, Z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """log P_DMM (S,) and its gradient (S, D) at S velocities ``Z`` (S, D)
        (:func:`lff_learner.kernels.dmm_log_density_and_grad`)."""
        fun, params = self.objective
        return fun(kernels.as_array(Z), params)

    def log_density(self, Z: object) -> np.ndarray:
        """log P_DMM at velocities ``Z`` of shape (S, D): (S,)."""
        Z = validation.float_array(Z, "Z", shape=(None, self.means.shape[1]))
        return self.log_density_and_grad(Z)[0]
