"""Reference rows beside the IRL methods (ours, not [XLZ19]'s): what the metrics give without
a learnt reward.

- :class:`BehaviourCloning` (``bc``): the actor cloned on D (``clone_steps``) and nothing else:
  no DDPG, no reward. What the demonstrations alone give the shared policy learner.
- :class:`GroundTruthReward` (``oracle``): DDPG (the same loop as every method) on the
  evaluation reward of Eq. 15 itself, never changed. The best an IRL method can hope for: a
  method whose reward were exactly right would train the policy this row shows.
- :func:`demonstration_scores`: the training set's demonstrations themselves scored as if each
  were the policy's trajectory: what the metrics give a successful grasp by a person, and a
  failed one.

The two classes have the interface the training loop calls (``reward_features``,
``reward_dim``, ``omega``, ``step``); the loop trains no policy for :class:`BehaviourCloning`.
"""
from __future__ import annotations

from typing import Sequence

import numpy as np
import torch

from lff_learner.irl.context import TrainingContext
from lff_learner.irl.demos import GraspDemo
from lff_learner.irl.ground_truth import HullReward
from lff_learner.irl.metrics import Scorer


class BehaviourCloning:
    """Behaviour cloning alone: the policy is never trained on a reward."""

    reward_features = None
    reward_dim = 0
    omega = np.zeros(0)

    def step(self, episode: int, ctx: TrainingContext) -> None:
        """Nothing: no reward to learn."""


class GroundTruthReward:
    """DDPG on Eq. 15: the reward feature is the hull reward r(s) (one feature, weight 1).

    Parameters
    ----------
    reward : the evaluation reward (:class:`~lff_learner.irl.ground_truth.HullReward`)
    """

    reward_dim = 1
    omega = np.ones(1)

    def __init__(self, reward: HullReward) -> None:
        self._reward = reward

    def reward_features(self, states: torch.Tensor) -> torch.Tensor:
        """(N, 1) Eq. 15 rewards of raw states (N, 9) [m]."""
        return torch.as_tensor(self._reward(states.numpy())[:, None], dtype=torch.float32)

    def step(self, episode: int, ctx: TrainingContext) -> None:
        """Nothing: the reward is given."""


def demonstration_scores(demos: Sequence[GraspDemo], evaluation: Sequence[GraspDemo]) -> dict:
    """AVD and MSE [%] of each of ``demos`` scored as the policy's trajectory would be, against
    the ``evaluation`` demonstrations (the object's successful ones, as :func:`.training.train`
    scores), averaged; ``grasped`` of ``trials``: how many of ``demos`` are successes.

    A demonstration that is one of ``evaluation`` is compared with itself too (one term of
    zero in its mean).
    """
    if not demos:
        raise ValueError("demos: no demonstrations to score")
    score = Scorer.on_eq15([d.states for d in evaluation])
    scores = [score(d.states) for d in demos]
    return {"avd": float(np.mean([s["avd"] for s in scores])),
            "mse": float(np.mean([s["mse"] for s in scores])),
            "grasped": sum(d.success for d in demos), "trials": len(demos)}
