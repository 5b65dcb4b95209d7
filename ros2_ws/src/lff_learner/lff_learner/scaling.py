"""Per-dimension standardisation to zero mean and unit variance ([GB11] Sect. III, math.md §1).

Joint positions [rad] and velocities [rad/s] differ in size; the GMM is fitted on standardised
data and the :class:`Standardizer` travels with the model, so callers keep physical units.
"""
from __future__ import annotations

from typing import Sequence

import numpy as np

from lff_common import validation

# A column whose weighted standard deviation is below this fraction of its largest magnitude is
# constant up to rounding: it carries no information and would make covariances singular.
CONSTANT_RTOL = 1e-12


def weighted_mean_std(X: np.ndarray, sample_weight: np.ndarray, name: str = "X",
                      columns: Sequence[str] | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Weighted mean and standard deviation of each column, refusing constant columns.

    Parameters
    ----------
    X : (N, d) finite data
    sample_weight : (N,) non-negative weights, not all zero
    name : argument name for error messages
    columns : optional names of the d columns for error messages

    Returns
    -------
    mean, std : (d,) each, std > 0

    Raises
    ------
    ValueError
        When a column is constant (zero variance) over the points of positive weight.
    """
    mean = np.average(X, axis=0, weights=sample_weight)
    std = np.sqrt(np.average((X - mean) ** 2, axis=0, weights=sample_weight))
    magnitude = np.abs(X[sample_weight > 0]).max(axis=0)
    constant = std <= CONSTANT_RTOL * magnitude
    if constant.any():
        j = int(np.flatnonzero(constant)[0])
        label = f" ({columns[j]})" if columns is not None else ""
        raise ValueError(f"{name}[:, {j}]{label} is constant (zero variance): a signal that never "
                         "changes cannot be standardised or modelled; drop it")
    return mean, std


class Standardizer:
    """Affine map x -> (x - mean_) / scale_ fitted to weighted data.

    Attributes
    ----------
    mean_ : (d,) weighted mean, physical units
    scale_ : (d,) weighted standard deviation, physical units, > 0
    """

    def fit(self, X: object, sample_weight: object = None,
            columns: Sequence[str] | None = None) -> "Standardizer":
        """Fit to (N, d) data ``X`` with optional (N,) weights; ``columns`` name the columns in
        error messages. Raises ValueError on non-finite data, bad weights or constant columns."""
        X = validation.float_array(X, "X", ndim=2)
        weights = validation.sample_weight(sample_weight, len(X))
        self.mean_, self.scale_ = weighted_mean_std(X, weights, "X", columns)
        return self

    @classmethod
    def from_parameters(cls, mean: object, scale: object) -> "Standardizer":
        """A fitted standardiser with the given (d,) mean and (d,) positive scale."""
        mean = validation.float_array(mean, "mean", ndim=1)
        scale = validation.float_array(scale, "scale", shape=(len(mean),))
        if (scale <= 0).any():
            raise ValueError("scale must be positive in every dimension")
        scaler = cls()
        scaler.mean_, scaler.scale_ = mean, scale
        return scaler

    def transform(self, X: np.ndarray) -> np.ndarray:
        """Standardised (..., d) array of physical (..., d) ``X``."""
        return (X - self.mean_) / self.scale_

    def inverse_transform(self, Z: np.ndarray) -> np.ndarray:
        """Physical (..., d) array of standardised (..., d) ``Z``."""
        return Z * self.scale_ + self.mean_

    def log_jacobian(self) -> float:
        """log |dz/dx| = -sum(log scale_): add it per unit weight to turn a log-density of
        standardised data into one of physical data [nats]."""
        return float(-np.log(self.scale_).sum())
