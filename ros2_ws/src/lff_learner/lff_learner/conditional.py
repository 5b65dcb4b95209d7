"""Conditioning a Gaussian mixture on some of its dimensions: GMR / GMM-ADS (math.md §2).

For the input dims x and output dims y of a mixture {rho_k, mu_k, S_k}:

    mu~_k(x)  = mu_k,y + S_k,yx S_k,xx^-1 (x - mu_k,x)
    S~_k      = S_k,yy - S_k,yx S_k,xx^-1 S_k,xy          (Schur complement, constant in x)
    rho~_k(x) = rho_k N(x | mu_k,x, S_k,xx) / sum_j rho_j N(x | mu_j,x, S_j,xx)

:class:`GaussianConditioner` precomputes everything that does not depend on x (regression
matrices, Cholesky factors, log normalisers), so one query costs one matrix product and a softmax.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import kernels
from lff_common import validation

LOG_2PI = float(np.log(2.0 * np.pi))


@dataclass(frozen=True)
class ConditionalMixture:
    """The mixture over the output dims given the input.

    Attributes
    ----------
    weights : (K,) or (M, K) responsibilities rho~, summing to 1 over K
    means : (K, b) or (M, K, b) conditional means mu~
    covariances : (K, b, b) conditional covariances S~ (the same for every input)
    """

    weights: np.ndarray
    means: np.ndarray
    covariances: np.ndarray

    def mean(self) -> np.ndarray:
        """E~[y | x] = sum_k rho~_k mu~_k: (b,) or (M, b) ([GB12] Eq. 4)."""
        return mixture_moments(self.weights, self.means, self.covariances)[0]

    def covariance(self) -> np.ndarray:
        """V~[y | x]: (b, b) or (M, b, b) ([GB11] Eq. 7, with the conditional terms)."""
        return mixture_moments(self.weights, self.means, self.covariances)[1]


def mixture_moments(weights: np.ndarray, means: np.ndarray,
                    covariances: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Mean and covariance of Gaussian mixtures that share their covariances (batched over
    leading axes; :func:`lff_learner.kernels.mixture_moments`).

    Parameters
    ----------
    weights : (..., K) component weights summing to 1
    means : (..., K, b)
    covariances : (K, b, b)

    Returns
    -------
    mean : (..., b) sum_k w_k mu_k
    covariance : (..., b, b) sum_k w_k (mu_k mu_k^T + S_k) - mean mean^T, symmetric
    """
    lead, (n_components, b) = means.shape[:-2], means.shape[-2:]
    mean, covariance, _ = kernels.mixture_moments(
        kernels.as_array(np.reshape(weights, (-1, n_components))),
        kernels.as_array(np.reshape(means, (-1, n_components, b))), kernels.as_array(covariances))
    return mean.reshape(lead + (b,)), covariance.reshape(lead + (b, b))


class GaussianConditioner:
    """Conditional mixtures p(y | x) of one Gaussian mixture for a fixed split of its dims.

    Parameters
    ----------
    weights : (K,) mixture weights, positive, summing to 1
    means : (K, d)
    covariances : (K, d, d) symmetric positive definite
    in_dims : indices of the conditioning dims x (a of them, 1 <= a < d); the remaining dims, in
        increasing order, are the outputs y

    Attributes
    ----------
    in_dims, out_dims : index arrays
    covariances : (K, b, b) conditional covariances S~_k
    cond_cholesky : (K, b, b) lower Cholesky factors of S~_k
    """

    def __init__(self, weights: np.ndarray, means: np.ndarray, covariances: np.ndarray,
                 in_dims: object) -> None:
        n_components, d = means.shape
        in_dims = np.asarray(in_dims, dtype=int).reshape(-1)
        if (len(in_dims) == 0 or len(in_dims) >= d or len(set(in_dims.tolist())) != len(in_dims)
                or in_dims.min() < 0 or in_dims.max() >= d):
            raise ValueError(f"in_dims must be distinct indices in [0, {d}) leaving at least one "
                             f"output dimension, got {in_dims.tolist()}")
        out_dims = np.setdiff1d(np.arange(d), in_dims)
        a, b = len(in_dims), len(out_dims)
        s_xx = covariances[:, in_dims[:, None], in_dims[None, :]]
        s_xy = covariances[:, in_dims[:, None], out_dims[None, :]]
        s_yy = covariances[:, out_dims[:, None], out_dims[None, :]]
        l_xx = _cholesky(s_xx, "the input block of covariances")
        # A_k = S_yx S_xx^-1, from two triangular solves with the Cholesky factor.
        half = np.linalg.solve(l_xx, s_xy)                       # L^-1 S_xy: (K, a, b)
        regression = np.swapaxes(np.linalg.solve(np.swapaxes(l_xx, 1, 2), half), 1, 2)
        self.covariances = s_yy - np.swapaxes(half, 1, 2) @ half  # Schur complement
        self.covariances = 0.5 * (self.covariances + np.swapaxes(self.covariances, 1, 2))
        self.cond_cholesky = _cholesky(self.covariances, "the conditional covariances")
        # Input marginals in precision-Cholesky form: y_k = (x - mu_k,x) U_k, U_k = L_k^-T.
        u_xx = np.swapaxes(np.linalg.inv(l_xx), 1, 2)
        mu_x, mu_y = means[:, in_dims], means[:, out_dims]
        self._log_prior = kernels.as_array(np.log(weights) - 0.5 * a * LOG_2PI
                                           + np.log(np.diagonal(u_xx, axis1=1, axis2=2)).sum(1))
        # One stacked matrix gives, for an input x, both the whitened inputs and the regressions:
        # x @ stack = [x U_1, ..., x U_K, A_1 x, ..., A_K x] (flattened).
        self._stack = kernels.as_array(np.concatenate(
            [u_xx.transpose(1, 0, 2).reshape(a, n_components * a),
             regression.transpose(2, 0, 1).reshape(a, n_components * b)], axis=1))
        self._offset = kernels.as_array(np.concatenate(
            [np.einsum("kd,kde->ke", mu_x, u_xx).reshape(-1),
             (np.einsum("kbd,kd->kb", regression, mu_x) - mu_y).reshape(-1)]))
        self.in_dims, self.out_dims = in_dims, out_dims
        self.params = (self._stack, self._offset, self._log_prior)
        self._n_components, self._n_out = n_components, b

    @property
    def n_in(self) -> int:
        return len(self.in_dims)

    def log_weights_and_means(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """log rho~ (..., K) and mu~ (..., K, b) for validated inputs x of shape (..., a)
        (:func:`lff_learner.kernels.conditional_log_weights_and_means`)."""
        lead = x.shape[:-1]
        log_rho, means = kernels.conditional_log_weights_and_means(
            kernels.as_array(np.reshape(x, (-1, self.n_in))), self._stack, self._offset,
            self._log_prior, self._n_out)
        return (log_rho.reshape(lead + (self._n_components,)),
                means.reshape(lead + (self._n_components, self._n_out)))

    def __call__(self, x: object) -> ConditionalMixture:
        """The conditional mixture at input ``x`` of shape (a,) or (M, a)."""
        x = validation.float_array(x, "x")
        if x.ndim not in (1, 2) or x.shape[-1] != self.n_in:
            raise ValueError(f"x must have shape ({self.n_in},) or (M, {self.n_in}), "
                             f"got {x.shape}")
        log_rho, means = self.log_weights_and_means(x)
        return ConditionalMixture(np.exp(log_rho), means, self.covariances)


def _cholesky(matrices: np.ndarray, what: str) -> np.ndarray:
    try:
        return np.linalg.cholesky(matrices)
    except np.linalg.LinAlgError:
        raise ValueError(f"{what} are not all symmetric positive definite") from None
