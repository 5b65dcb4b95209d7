"""What a reward method sees at each training episode (shared by every method)."""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from lff_learner.irl.agent import Agent, ReplayBuffer
from lff_learner.irl.demos import GraspDemo


class Rollout(NamedTuple):
    """One of the policy's trajectories: its states (T + 1, 9) and whether it ended in a
    terminal state (the grasp closed or the monitor judged) rather than at the step budget."""

    states: np.ndarray
    terminal: bool


@dataclass
class TrainingContext:
    """The agent, its replay buffer, the training demonstrations (D successes, F failures; each
    ends in a terminal state), the policy's recent rollouts (newest last) and the generator."""

    agent: Agent
    buffer: ReplayBuffer
    successes: list[GraspDemo]
    failures: list[GraspDemo]
    rng: np.random.Generator
    episodes: int
    recent: list[Rollout] = field(default_factory=list)


def discount_weights(length: int, gamma: float, terminal: bool) -> np.ndarray:
    """The weights (length,) of a trajectory's frames in its discounted sum: gamma^t, and for a
    trajectory that ended in a terminal state, its last frame gamma^T / (1 - gamma).

    A terminal state is absorbing: the grasp that closed is held, the object that fell stays
    down. Ending the episode there must not end what the state is worth; otherwise a policy
    gains by ending early in a state of negative reward, and loses by closing a grasp whose
    reward it would collect for the rest of the episode. The critic's target
    (:meth:`~lff_learner.irl.agent.Agent.update`) counts it the same way.
    """
    weights = gamma ** np.arange(length, dtype=float)
    if terminal and length:
        weights[-1] /= 1.0 - gamma
    return weights


def discounted_counts(features: np.ndarray, gamma: float, terminal: bool) -> np.ndarray:
    """sum_t w_t f(s_t) of one trajectory's features (T + 1, k), the weights of
    :func:`discount_weights`: (k,)."""
    return discount_weights(len(features), gamma, terminal) @ features
