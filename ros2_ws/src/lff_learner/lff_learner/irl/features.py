"""Fixed state features for the baselines (MaxEntIRL, SSIRL): Gaussian radial basis functions.

k centres: the means of lff_learner.kmeans' clusters of the demonstrations' standardised
states, one shared width: the median distance between centres.
"""
from __future__ import annotations

import numpy as np
import torch

from lff_learner.kmeans import weighted_kmeans


class RbfFeatures:
    """phi_j(s) = exp(-|z - c_j|^2 / (2 w^2)), z the standardised state; a callable on torch
    tensors (N, 9) -> (N, k) and on numpy arrays."""

    def __init__(self, states: np.ndarray, k: int, seed: int, mean: np.ndarray,
                 std: np.ndarray) -> None:
        self.mean, self.std = mean, np.maximum(std, 1e-3)
        z = (states - self.mean) / self.std
        rng = np.random.default_rng(seed)
        labels = weighted_kmeans(z, np.ones(len(z)), k, rng)
        centres = np.stack([z[labels == j].mean(axis=0) for j in range(k)])
        d = np.linalg.norm(centres[:, None] - centres[None], axis=-1)
        self.width = float(np.median(d[np.triu_indices(k, 1)]))
        self.centres = centres
        self._c = torch.as_tensor(centres, dtype=torch.float32)
        self._m = torch.as_tensor(self.mean, dtype=torch.float32)
        self._s = torch.as_tensor(self.std, dtype=torch.float32)
        self.dim = k

    def __call__(self, states: torch.Tensor) -> torch.Tensor:
        z = (torch.as_tensor(states, dtype=torch.float32) - self._m) / self._s
        d2 = torch.cdist(z, self._c) ** 2
        return torch.exp(-d2 / (2.0 * self.width ** 2))

    def numpy(self, states: np.ndarray) -> np.ndarray:
        return self(torch.as_tensor(states)).numpy().astype(float)
