"""GPIRL ([LPK11], math.md §9): a Gaussian-process reward, sample-based as [XLZ19] Sect. V-E.

The reward is the GP posterior mean through ``m`` inducing states Z (k-means of the
demonstrations' standardised states), r(s) = k(s, Z) K_ZZ^-1 u, with an ARD squared-exponential
kernel k(x, y) = beta exp(-sum_d (x_d - y_d)^2 / (2 l_d^2)). Its values u and the kernel's
log-hyperparameters maximise

    mean_D sum_t gamma^t r(s_t) - mean_pi sum_t gamma^t r(s_t)       (MaxEnt's likelihood, whose
                                                                      gradient is the difference
                                                                      of visitation frequencies,
                                                                      here from samples)
    - u^T K_ZZ^-1 u / 2 - log|K_ZZ| / 2                               (the GP prior of u)

by ``iterations`` Adam steps per training episode over the policy's last ``recent`` rollouts.
Only D is used.
"""
from __future__ import annotations

import numpy as np
import torch

from lff_learner.irl.context import TrainingContext
from lff_learner.kmeans import weighted_kmeans


class GpIrl:
    uses_failures = False
    reward_dim = 1

    def __init__(self, states: np.ndarray, mean: np.ndarray, std: np.ndarray, gamma: float,
                 rng: np.random.Generator, *, inducing: int = 32, rate: float = 0.01,
                 iterations: int = 20, recent: int = 5) -> None:
        self._m = torch.as_tensor(mean, dtype=torch.float32)
        self._s = torch.as_tensor(np.maximum(std, 1e-3), dtype=torch.float32)
        z = (states - mean) / np.maximum(std, 1e-3)
        labels = weighted_kmeans(z, np.ones(len(z)), inducing, rng)
        self.z = torch.as_tensor(np.stack([z[labels == j].mean(axis=0)
                                           for j in range(inducing)]), dtype=torch.float32)
        self.u = torch.zeros(inducing, requires_grad=True)
        self.log_l = torch.zeros(states.shape[1], requires_grad=True)
        self.log_beta = torch.zeros((), requires_grad=True)
        self.opt = torch.optim.Adam([self.u, self.log_l, self.log_beta], lr=rate)
        self.gamma, self.iterations, self.recent = gamma, iterations, recent
        self.omega = np.ones(1)

    def _kernel(self, a: torch.Tensor, b: torch.Tensor) -> torch.Tensor:
        l = torch.exp(self.log_l)
        d2 = torch.cdist(a / l, b / l) ** 2
        return torch.exp(self.log_beta) * torch.exp(-0.5 * d2)

    def _reward(self, raw: torch.Tensor) -> torch.Tensor:
        z = (raw - self._m) / self._s
        kzz = self._kernel(self.z, self.z) + 1e-4 * torch.eye(len(self.z))
        alpha = torch.linalg.solve(kzz, self.u)
        return self._kernel(z, self.z) @ alpha

    def reward_features(self, states: torch.Tensor) -> torch.Tensor:
        with torch.no_grad():
            return self._reward(torch.as_tensor(states, dtype=torch.float32))[:, None]

    def _returns(self, trajectories) -> torch.Tensor:
        total = 0.0
        for s in trajectories:
            w = torch.as_tensor(self.gamma ** np.arange(len(s)), dtype=torch.float32)
            total = total + w @ self._reward(torch.as_tensor(s, dtype=torch.float32))
        return total / len(trajectories)

    def step(self, episode: int, ctx: TrainingContext) -> None:
        demos = [d.states for d in ctx.successes]
        policy = ctx.recent[-self.recent:]
        for _ in range(self.iterations):
            kzz = self._kernel(self.z, self.z) + 1e-4 * torch.eye(len(self.z))
            prior = -0.5 * self.u @ torch.linalg.solve(kzz, self.u) - 0.5 * torch.logdet(kzz)
            objective = self._returns(demos) - self._returns(policy) + prior / len(demos)
            self.opt.zero_grad()
            (-objective).backward()
            self.opt.step()
