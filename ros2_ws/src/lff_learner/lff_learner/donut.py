"""The Donut distribution: a centre-off difference of two Gaussians ([GB12] Sect. 3.1-3.2, math.md §3).

    D(x | mu, S, eps) = g N(x | mu, S / r_a^2) - (g - 1) N(x | mu, S / r_b^2),   g = gamma > 1

The radii follow the exploration eps in [0, 1] along the line of [GB12] Eq. 15 between

    r_b(0) = [g c^(D/(D+2)) - (g-1)]^(-1/D),        r_a(0) = r_b(0) c^(1/(D+2))
    r_b(1) = sqrt(4 ln c / (lambda*^2 D (c^(2/D) - 1))),   r_a(1) = r_b(1) c^(1/D),  c = (g-1)/g

so that eps = 0 gives height eta = 1 and width lambda = 0 (the base Gaussian's peak) and eps = 1
gives eta = 0 and lambda = lambda* (math.md §3 fixes the garbled Eqs. 12 and 14). The project uses
[GB12]'s covariance convention S / r^2 for every dimension D.

With q = (x - mu)^T S^-1 (x - mu), the density is (2 pi)^(-D/2) |S|^(-1/2) exp(h(q)) with the log
profile h(q) = log(g r_a^D exp(-r_a^2 q / 2) - (g-1) r_b^D exp(-r_b^2 q / 2)), computed here in
log space so no tail underflows.
"""
from __future__ import annotations

import math

import numpy as np

from . import kernels
from .conditional import LOG_2PI
from lff_common import validation

GAMMA = 2.0
LAMBDA_MAX = 3.0


class DonutFamily:
    """The donuts of one dimension, gamma and maximum width, indexed by the exploration eps.

    Parameters
    ----------
    n_dims : D >= 1
    gamma : g > 1, the weight of the narrow component
    lambda_max : lambda* > 0, the width at eps = 1 [standard deviations of the base Gaussian]
    """

    def __init__(self, n_dims: int, gamma: float = GAMMA, lambda_max: float = LAMBDA_MAX) -> None:
        self.n_dims = validation.count(n_dims, "n_dims", minimum=1)
        self.gamma = validation.positive(gamma, "gamma")
        if self.gamma <= 1.0:
            raise ValueError(f"gamma must be > 1, got {gamma!r}")
        self.lambda_max = validation.positive(lambda_max, "lambda_max")
        d, g = float(self.n_dims), self.gamma
        c = (g - 1.0) / g
        r_b0 = (g * c ** (d / (d + 2.0)) - (g - 1.0)) ** (-1.0 / d)
        r_b1 = math.sqrt(4.0 * math.log(c) / (self.lambda_max ** 2 * d * (c ** (2.0 / d) - 1.0)))
        self.radii_at_0 = (r_b0 * c ** (1.0 / (d + 2.0)), r_b0)
        self.radii_at_1 = (r_b1 * c ** (1.0 / d), r_b1)
        self._log_c = math.log(c)
        self.params = (self.n_dims, self._log_c, self.gamma, *self.radii_at_0, *self.radii_at_1)

    def radii(self, eps: float) -> tuple[float, float]:
        """(r_a, r_b) at exploration ``eps`` in [0, 1] ([GB12] Eq. 15); not validated (hot path)."""
        return kernels.donut_radii(eps, self.params[3:])

    def log_profile(self, q: np.ndarray, r_a: float, r_b: float) -> tuple[np.ndarray, np.ndarray]:
        """h(q) and dh/dq for squared Mahalanobis radii ``q`` (any shape).

        h(q) = log(g r_a^D) - r_a^2 q / 2 + log(1 - t)
        t    = c (r_b / r_a)^D exp(-(r_b^2 - r_a^2) q / 2)

        (1 - t is clamped at 1e-300, where the donut touches zero, so both stay finite.)
        """
        q = np.asarray(q, dtype=float)
        value, slope = kernels.log_profiles(kernels.as_array(q.reshape(-1)),
                                            *self.profile_constants(r_a, r_b))
        return value.reshape(q.shape), slope.reshape(q.shape)

    def profile_constants(self, r_a: float, r_b: float) -> tuple[float, float, float, float]:
        """What :meth:`log_profile` at radii (r_a, r_b) needs, in the form the compiled kernels
        take (:func:`lff_learner.kernels.profile_constants`)."""
        return kernels.profile_constants(self.n_dims, self._log_c, self.gamma, r_a, r_b)

    def sample(self, weights: np.ndarray, means: np.ndarray, cholesky: np.ndarray, r_a: float,
               r_b: float, rng: np.random.Generator) -> np.ndarray:
        """One draw from the donut mixture sum_k w_k D(x | mu_k, S_k) at radii (r_a, r_b).

        Rejection sampling, as [GB12] Eq. 20 samples its MultiDonut: a donut is at most g times
        its wide Gaussian, D_k(x) <= g N(x | mu_k, S_k / r_a^2), so a component k drawn by
        weight and a point from that Gaussian is kept with probability D_k(x) / (g N) = 1 - t(q)
        (the ``t`` of :meth:`log_profile`); the kept points follow the mixture exactly and half
        the proposals are kept (1/g) whatever the mixture.

        Parameters
        ----------
        weights : (K,) component weights, summing to 1
        means : (K, D) component centres
        cholesky : (K, D, D) lower Cholesky factors of the base covariances S_k
        r_a, r_b : the donut's radii (:meth:`radii`)
        rng : the draws' generator

        Returns
        -------
        (D,) the draw
        """
        d = self.n_dims
        log_t0, spread, _, _ = self.profile_constants(r_a, r_b)
        while True:
            k = rng.choice(len(weights), p=weights)
            z = rng.standard_normal(d) / r_a
            q = float(z @ z)  # (x - mu)^T S^-1 (x - mu) for x = mu + L z
            if rng.random() >= math.exp(log_t0 - spread * q):
                return means[k] + cholesky[k] @ z


def _family(n_dims: int, eps: float, gamma: float, lambda_max: float) -> DonutFamily:
    eps = float(eps)
    if not 0.0 <= eps <= 1.0:
        raise ValueError(f"eps must be in [0, 1], got {eps!r}")
    return DonutFamily(n_dims, gamma, lambda_max)


def donut_radii(n_dims: int, eps: float, gamma: float = GAMMA,
                lambda_max: float = LAMBDA_MAX) -> tuple[float, float]:
    """(r_a, r_b), the precision scales of the donut's two Gaussians (math.md §3).

    Parameters
    ----------
    n_dims : D; eps : exploration in [0, 1]; gamma : g > 1; lambda_max : lambda* > 0
    """
    return _family(n_dims, eps, gamma, lambda_max).radii(float(eps))


def donut_height(n_dims: int, r_a: float, r_b: float, gamma: float = GAMMA) -> float:
    """eta = g r_a^D - (g-1) r_b^D: the donut's density at its centre over the base Gaussian's
    ([GB12] Eq. 7)."""
    return gamma * r_a ** n_dims - (gamma - 1.0) * r_b ** n_dims


def donut_width(n_dims: int, r_a: float, r_b: float, gamma: float = GAMMA) -> float:
    """lambda, the Mahalanobis radius of the donut's maxima ([GB12] Eq. 10):
    lambda^2 = 2 ln[g/(g-1) (r_a/r_b)^(D+2)] / (r_a^2 - r_b^2); 0 where that is negative."""
    ratio = gamma / (gamma - 1.0) * (r_a / r_b) ** (n_dims + 2)
    arg = 2.0 * math.log(ratio) / (r_a ** 2 - r_b ** 2)
    return math.sqrt(max(arg, 0.0))


def _whiten(x: object, mean: object, cov: object) -> tuple[np.ndarray, np.ndarray, float, int]:
    mean = validation.float_array(mean, "mean", ndim=1)
    d = len(mean)
    cov = validation.float_array(cov, "cov", shape=(d, d))
    x = validation.float_array(x, "x")
    if x.ndim == 0 or x.shape[-1] != d:
        raise ValueError(f"x must have shape (..., {d}), got {x.shape}")
    try:
        chol = np.linalg.cholesky(cov)
    except np.linalg.LinAlgError:
        raise ValueError("cov must be symmetric positive definite") from None
    diff = x - mean
    precision_diff = np.linalg.solve(chol.T, np.linalg.solve(chol, diff.reshape(-1, d).T)).T
    half_log_det = float(np.log(np.diag(chol)).sum())
    return diff, precision_diff.reshape(diff.shape), half_log_det, d


def donut_logpdf(x: object, mean: object, cov: object, eps: float, gamma: float = GAMMA,
                 lambda_max: float = LAMBDA_MAX) -> np.ndarray:
    """log D(x | mean, cov, eps) of points x (..., D): shape (...) [nats].

    At eps = 1 the donut is exactly zero at its centre; there the log is clamped near
    log(1e-300) instead of returning -inf."""
    diff, precision_diff, half_log_det, d = _whiten(x, mean, cov)
    family = _family(d, eps, gamma, lambda_max)
    value, _ = family.log_profile((diff * precision_diff).sum(-1), *family.radii(float(eps)))
    return value - 0.5 * d * LOG_2PI - half_log_det


def donut_pdf(x: object, mean: object, cov: object, eps: float, gamma: float = GAMMA,
              lambda_max: float = LAMBDA_MAX) -> np.ndarray:
    """D(x | mean, cov, eps) of points x (..., D): shape (...)."""
    return np.exp(donut_logpdf(x, mean, cov, eps, gamma, lambda_max))


def donut_grad(x: object, mean: object, cov: object, eps: float, gamma: float = GAMMA,
               lambda_max: float = LAMBDA_MAX) -> np.ndarray:
    """Gradient of D(x | mean, cov, eps) with respect to x: shape (..., D) ([GB12] Eq. 8)."""
    diff, precision_diff, half_log_det, d = _whiten(x, mean, cov)
    family = _family(d, eps, gamma, lambda_max)
    value, slope = family.log_profile((diff * precision_diff).sum(-1), *family.radii(float(eps)))
    density = np.exp(value - 0.5 * d * LOG_2PI - half_log_det)
    return (2.0 * density * slope)[..., None] * precision_diff
