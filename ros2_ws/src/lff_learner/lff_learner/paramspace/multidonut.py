"""The MultiDonut distribution ([GB12] Eq. 19, math.md §6.2), optionally truncated to a box.

    P(x) = (1/Z) N(x | mu_0, S_0) prod_k (1 - exp(-q_k(x) / 2)) [x in box],
    q_k(x) = (x - mu_k)^T S_k^-1 (x - mu_k),

a "naught" Gaussian that keeps x near a person's attempts, times one hole per known failure
``mu_k`` whose covariance ``S_k`` sets its width. A hole is exactly 0 at its centre and tends to
1 away from it; holes multiply, so none can fill another. In parameter space the box is the
task's parameter range (a theta outside it cannot be run): the density is the MultiDonut
restricted to the box, which rejection sampling (:mod:`.sampling`) draws from exactly.

Everything is evaluated in log space with Cholesky factors: ``log(1 - exp(-q/2))`` as
``log(-expm1(-q/2))``, which is exact for small q and -inf at a hole's centre. When every hole's
covariance is a multiple of one matrix (all the models of [GB12] Sect. 7: ``c_k h^2 S_0``),
the distances to the K holes are one matrix product, ``|W x|^2 - 2 (W x).(W mu_k) +
|W mu_k|^2`` (W the shared inverse Cholesky factor), with the few pairs near a hole's centre,
where that difference loses its digits, computed again from ``x - mu_k``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from lff_common import validation


NEAR = 1e-4
"""Below this squared distance to a hole, q is computed from the difference itself."""


def _cholesky(covariance: np.ndarray, name: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(L, W, log|S|) with ``S = L L^T`` and ``W = L^-1``; ``covariance`` (..., P, P)."""
    try:
        lower = np.linalg.cholesky(covariance)
    except np.linalg.LinAlgError:
        raise ValueError(f"{name} must be symmetric positive definite") from None
    inverse = np.linalg.inv(lower)
    log_det = 2.0 * np.log(np.diagonal(lower, axis1=-2, axis2=-1)).sum(axis=-1)
    return lower, inverse, log_det


@dataclass(frozen=True, eq=False)
class MultiDonut:
    """[GB12] Eq. 19 over R^P (module notes).

    Parameters
    ----------
    mean : mu_0, shape (P,)
    covariance : S_0, shape (P, P), symmetric positive definite
    hole_centres : mu_k, shape (K, P) (K = 0: the naught Gaussian alone)
    hole_covariances : S_k, shape (K, P, P), each symmetric positive definite
    lower, upper : the box, shape (P,) each, or None for all of R^P

    Raises
    ------
    ValueError
        shapes that do not agree, non-finite values, a covariance that is not positive definite
        (the message names the argument)
    """

    mean: np.ndarray
    covariance: np.ndarray
    hole_centres: np.ndarray
    hole_covariances: np.ndarray
    lower: np.ndarray | None = None
    upper: np.ndarray | None = None

    def __post_init__(self) -> None:
        mean = validation.float_array(self.mean, "mean", ndim=1)
        p = mean.size
        if p == 0:
            raise ValueError("mean must have at least one dimension")
        covariance = validation.float_array(self.covariance, "covariance", shape=(p, p))
        centres = validation.float_array(self.hole_centres, "hole_centres")
        centres = validation.float_array(centres if centres.size else np.zeros((0, p)),
                                         "hole_centres", shape=(None, p))
        k = centres.shape[0]
        holes = validation.float_array(self.hole_covariances, "hole_covariances")
        holes = validation.float_array(holes if holes.size else np.zeros((0, p, p)),
                                       "hole_covariances", shape=(k, p, p))
        for name, value in (("mean", mean), ("covariance", covariance),
                            ("hole_centres", centres), ("hole_covariances", holes)):
            value.setflags(write=False)
            object.__setattr__(self, name, value)
        if (self.lower is None) != (self.upper is None):
            raise ValueError("lower and upper must be given together (or neither)")
        if self.lower is not None:
            lower = validation.float_array(self.lower, "lower", shape=(p,))
            upper = validation.float_array(self.upper, "upper", shape=(p,))
            if np.any(lower >= upper):
                raise ValueError("lower must be below upper in every dimension")
            object.__setattr__(self, "lower", lower)
            object.__setattr__(self, "upper", upper)
        factor, naught, log_det = _cholesky(covariance, "covariance")
        object.__setattr__(self, "_factor", factor)
        object.__setattr__(self, "_naught", (naught, float(log_det)))
        object.__setattr__(self, "_holes", _cholesky(holes, "hole_covariances")[1]
                           if k else np.zeros((0, p, p)))
        shared = None
        if k:
            scales = holes[:, 0, 0] / holes[0, 0, 0]
            if np.allclose(holes, scales[:, None, None] * holes[0], rtol=1e-10, atol=0.0):
                w = self._holes[0]
                projected = centres @ w.T
                shared = (w, projected, np.einsum("ki,ki->k", projected, projected), scales)
        object.__setattr__(self, "_shared", shared)

    @property
    def dimension(self) -> int:
        """P."""
        return self.mean.size

    @property
    def n_holes(self) -> int:
        """K."""
        return self.hole_centres.shape[0]

    def naught_cholesky(self) -> np.ndarray:
        """L_0 with ``S_0 = L_0 L_0^T`` (lower triangular), shape (P, P): the proposal's."""
        return self._factor

    def _points(self, x: np.ndarray) -> np.ndarray:
        points = validation.float_array(x, "x")
        if points.shape[-1:] != (self.dimension,):
            raise ValueError(f"x must have {self.dimension} columns (the last axis), got shape "
                             f"{points.shape}")
        return points

    def hole_distances(self, x: np.ndarray) -> np.ndarray:
        """q_k(x), the squared Mahalanobis distance to each hole, shape (..., K)."""
        points = self._points(x)
        if self._shared is None:
            diff = points[..., None, :] - self.hole_centres              # (..., K, P)
            z = np.einsum("kij,...kj->...ki", self._holes, diff)
            return np.einsum("...ki,...ki->...k", z, z)
        w, projected, squared, scales = self._shared
        flat = points.reshape(-1, self.dimension)
        a = flat @ w.T
        q = np.maximum((np.einsum("ni,ni->n", a, a)[:, None] - 2.0 * a @ projected.T
                        + squared) / scales, 0.0)
        rows, holes = np.nonzero(q < NEAR)
        if rows.size:
            z = (flat[rows] - self.hole_centres[holes]) @ w.T
            q[rows, holes] = np.einsum("ni,ni->n", z, z) / scales[holes]
        return q.reshape(*points.shape[:-1], self.n_holes)

    def log_acceptance(self, x: np.ndarray) -> np.ndarray:
        """``log prod_k (1 - exp(-q_k / 2))`` plus the box's indicator (-inf outside),
        shape (...): [GB12] Eq. 20, the log of the rejection sampler's acceptance."""
        points = self._points(x)
        q = self.hole_distances(points)
        with np.errstate(divide="ignore"):
            log_holes = np.log(-np.expm1(-0.5 * q)).sum(axis=-1)
        if self.lower is not None:
            inside = np.all((points >= self.lower) & (points <= self.upper), axis=-1)
            log_holes = np.where(inside, log_holes, -np.inf)
        return log_holes

    def acceptance(self, x: np.ndarray) -> np.ndarray:
        """The rejection sampler's acceptance probability at x, in [0, 1], shape (...)."""
        return np.exp(self.log_acceptance(x))

    def log_naught(self, x: np.ndarray) -> np.ndarray:
        """``log N(x | mu_0, S_0)``, shape (...)."""
        points = self._points(x)
        w, log_det = self._naught
        z = (points - self.mean) @ w.T
        return -0.5 * (np.einsum("...i,...i->...", z, z) + self.dimension * math.log(2 * math.pi)
                       + log_det)

    def log_unnormalised(self, x: np.ndarray) -> np.ndarray:
        """``log (Z P(x))``: the naught Gaussian's log density plus :meth:`log_acceptance`,
        shape (...)."""
        return self.log_naught(x) + self.log_acceptance(x)

    def log_density(self, x: np.ndarray, log_z: float) -> np.ndarray:
        """``log P(x)`` given ``log Z`` (e.g. :func:`~.sampling.estimate_normaliser`'s)."""
        return self.log_unnormalised(x) - log_z
