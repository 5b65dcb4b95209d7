"""What a reward method sees at each training episode (shared by every method)."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from lff_learner.irl.agent import Agent, ReplayBuffer
from lff_learner.irl.demos import GraspDemo


@dataclass
class TrainingContext:
    """The agent, its replay buffer, the training demonstrations (D successes, F failures),
    the policy's recent trajectories ((T + 1, 9) states, newest last) and the generator."""

    agent: Agent
    buffer: ReplayBuffer
    successes: list[GraspDemo]
    failures: list[GraspDemo]
    rng: np.random.Generator
    episodes: int
    recent: list[np.ndarray] = field(default_factory=list)


def discounted_counts(features: np.ndarray, gamma: float) -> np.ndarray:
    """sum_t gamma^t f(s_t) of one trajectory's features (T, k): (k,)."""
    weights = gamma ** np.arange(len(features))
    return weights @ features
