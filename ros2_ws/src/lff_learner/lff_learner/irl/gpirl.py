"""GPIRL ([LPK11], math.md §9): a Gaussian-process reward, sample-based as [XLZ19] Sect. V-E.

The reward is the GP posterior mean through ``m`` inducing states Z (k-means of the
demonstrations' standardised states), r(s) = k(s, Z) K_ZZ^-1 u, with an ARD squared-exponential
kernel k(x, y) = beta exp(-sum_d (x_d - y_d)^2 / (2 l_d^2)). Its values u and the kernel's
log-hyperparameters maximise

    mean_D sum_t w_t r(s_t) - mean_pi sum_t w_t r(s_t)               (MaxEnt's likelihood, whose
                                                                      gradient is the difference
                                                                      of visitation frequencies,
                                                                      here from samples)
    - u^T K_ZZ^-1 u / 2 - log|K_ZZ| / 2                               (the GP prior of u)

(w_t: gamma^t, a terminal last state absorbing: :func:`~lff_learner.irl.context.discount_weights`)
by ``iterations`` Adam steps per training episode over the policy's last ``recent`` rollouts.
Only D is used.
"""
from __future__ import annotations

import numpy as np
import torch

from lff_learner.irl.context import Rollout, TrainingContext, discount_weights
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
        self._alpha: torch.Tensor | None = None
        self._demos: tuple[torch.Tensor, torch.Tensor] | None = None

    def _kernel(self, a: torch.Tensor, b: torch.Tensor) -> torch.Tensor:
        l = torch.exp(self.log_l)
        d2 = torch.cdist(a / l, b / l) ** 2
        return torch.exp(self.log_beta) * torch.exp(-0.5 * d2)

    def _inducing(self) -> tuple[torch.Tensor, torch.Tensor]:
        """K_ZZ (with its jitter) and K_ZZ^-1 u."""
        kzz = self._kernel(self.z, self.z) + 1e-4 * torch.eye(len(self.z))
        return kzz, torch.linalg.solve(kzz, self.u)

    def _reward(self, raw: torch.Tensor, alpha: torch.Tensor) -> torch.Tensor:
        z = (raw - self._m) / self._s
        return self._kernel(z, self.z) @ alpha

    def reward_features(self, states: torch.Tensor) -> torch.Tensor:
        with torch.no_grad():
            if self._alpha is None:  # the reward's parameters change only in step()
                self._alpha = self._inducing()[1]
            return self._reward(torch.as_tensor(states, dtype=torch.float32),
                                self._alpha)[:, None]

    def _stack(self, trajectories: list[Rollout]) -> tuple[torch.Tensor, torch.Tensor]:
        """The trajectories' states stacked (N, 9) and each state's weight (N,): its
        :func:`~lff_learner.irl.context.discount_weights` / n."""
        states = torch.as_tensor(np.concatenate([t.states for t in trajectories]),
                                 dtype=torch.float32)
        weights = np.concatenate([discount_weights(len(t.states), self.gamma, t.terminal)
                                  for t in trajectories])
        return states, torch.as_tensor(weights / len(trajectories), dtype=torch.float32)

    def _returns(self, stacked: tuple[torch.Tensor, torch.Tensor],
                 alpha: torch.Tensor) -> torch.Tensor:
        """The mean discounted return of trajectories :meth:`_stack` ed."""
        states, weights = stacked
        return weights @ self._reward(states, alpha)

    def step(self, episode: int, ctx: TrainingContext) -> None:
        if self._demos is None:
            self._demos = self._stack([Rollout(d.states, True) for d in ctx.successes])
        policy = self._stack(ctx.recent[-self.recent:])
        for _ in range(self.iterations):
            kzz, alpha = self._inducing()
            prior = -0.5 * self.u @ alpha - 0.5 * torch.logdet(kzz)
            objective = self._returns(self._demos, alpha) - self._returns(policy, alpha) \
                + prior / len(ctx.successes)
            self.opt.zero_grad()
            (-objective).backward()
            self.opt.step()
        self._alpha = None
