"""MaxEntIRL ([ZMB08], math.md §9) on fixed RBF features, sample-based as [XLZ19] Sect. V-E.

Linear reward r(s) = w^T f(s). The log-likelihood's gradient is the demonstrations' feature
counts minus the policy's, here both empirical: the mean over D of sum_t w_t f(s_t) (w_t of
:func:`~lff_learner.irl.context.discount_weights`: gamma^t, a terminal last state absorbing) minus
the same over the policy's last ``recent`` rollouts (the state visitation frequencies "from
sampled trajectories" of [XLZ19]); one ascent step of ``rate`` per training episode, w kept in
the unit ball (the reward's scale is not identifiable; BIRLF's omega is a unit vector too).
Only D is used. The `imitation` package's MCE IRL needs a tabular MDP (an explicit transition
matrix), which this continuous task does not have; this module implements the paper.
"""
from __future__ import annotations

import numpy as np

from lff_learner.irl.context import Rollout, TrainingContext, discounted_counts
from lff_learner.irl.features import RbfFeatures


class MaxEntIrl:
    uses_failures = False

    def __init__(self, features: RbfFeatures, gamma: float, *, rate: float = 0.05,
                 recent: int = 5) -> None:
        self.features = features
        self.reward_features = features
        self.reward_dim = features.dim
        self.gamma, self.rate, self.recent = gamma, rate, recent
        self.omega = np.zeros(features.dim)

    def counts(self, trajectories: list[Rollout]) -> np.ndarray:
        return np.mean([discounted_counts(self.features.numpy(t.states), self.gamma, t.terminal)
                        for t in trajectories], axis=0)

    def step(self, episode: int, ctx: TrainingContext) -> None:
        if not hasattr(self, "_demo_counts"):
            self._demo_counts = self.counts([Rollout(d.states, True) for d in ctx.successes])
        gradient = self._demo_counts - self.counts(ctx.recent[-self.recent:])
        w = self.omega + self.rate * gradient
        norm = np.linalg.norm(w)
        self.omega = w / norm if norm > 1.0 else w
