"""SSIRL: semi-supervised apprenticeship learning ([VGL13], math.md §9) on fixed RBF features.

Abbeel and Ng's max-margin apprenticeship learning with a transductive SVM: the feature
expectations (sum_t gamma^t f(s_t), a terminal last state absorbing) of the successful
demonstrations are labelled +1, those of the policies met so far (its rollouts, the last
``memory``) -1, and the failed demonstrations are the unlabelled trajectories, which the margin
is pushed away from (the TSVM's symmetric hinge). Each training episode minimises

    |w|^2 / 2 + C sum_labelled max(0, 1 - y (w^T mu + b)) + C_u sum_unlabelled max(0, 1 - |w^T mu + b|)

by ``iterations`` subgradient steps from the previous (w, b) ("a minimax scheme"); the reward
is r(s) = w^T f(s) / |w| (a unit vector, as BIRLF's).
"""
from __future__ import annotations

import numpy as np

from lff_learner.irl.context import TrainingContext, discounted_counts
from lff_learner.irl.features import RbfFeatures


class SsIrl:
    uses_failures = True

    def __init__(self, features: RbfFeatures, gamma: float, *, c: float = 1.0,
                 c_unlabelled: float = 0.5, rate: float = 0.01, iterations: int = 100,
                 memory: int = 30) -> None:
        self.features = features
        self.reward_features = features
        self.reward_dim = features.dim
        self.gamma, self.c, self.cu, self.rate = gamma, c, c_unlabelled, rate
        self.iterations, self.memory = iterations, memory
        self.w = np.zeros(features.dim)
        self.b = 0.0
        self.omega = np.zeros(features.dim)

    def _mu(self, states: np.ndarray, terminal: bool) -> np.ndarray:
        return discounted_counts(self.features.numpy(states), self.gamma, terminal)

    def step(self, episode: int, ctx: TrainingContext) -> None:
        if not hasattr(self, "_positive"):
            self._positive = np.array([self._mu(d.states, True) for d in ctx.successes])
            self._unlabelled = np.array([self._mu(d.states, True) for d in ctx.failures])
        negative = np.array([self._mu(*t) for t in ctx.recent[-self.memory:]])
        x = np.concatenate([self._positive, negative])
        y = np.concatenate([np.ones(len(self._positive)), -np.ones(len(negative))])
        w, b = self.w, self.b
        for _ in range(self.iterations):
            margin = y * (x @ w + b)
            active = margin < 1.0
            gw = w - self.c * (y[active, None] * x[active]).sum(axis=0)
            gb = -self.c * y[active].sum()
            if len(self._unlabelled):
                f = self._unlabelled @ w + b
                near = np.abs(f) < 1.0
                sign = np.sign(f[near])
                gw = gw - self.cu * (sign[:, None] * self._unlabelled[near]).sum(axis=0)
                gb = gb - self.cu * sign.sum()
            w, b = w - self.rate * gw, b - self.rate * gb
        self.w, self.b = w, b
        norm = np.linalg.norm(w)
        self.omega = w / norm if norm > 0 else w
