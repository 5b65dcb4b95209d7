"""[XLZ19] Sect. V-E's two metrics (math.md §9), on the ground-truth reward of Eq. 15.

- AVD, the averaged value difference: the mean return of the successful human demonstrations
  minus the return of the learnt policy's trajectory (returns: the undiscounted sum of r over
  a trajectory's frames);
- MSE of the relative reward difference: frame by frame, ``(r(s^D_t) - r(s^pi_t)) / span``
  (span: the reward's range, 0.03), squared and averaged over the successful demonstrations
  and their frames, the shorter of the two trajectories held at its last frame; in percent.
"""
from __future__ import annotations

from typing import Callable, Sequence

import numpy as np

from lff_learner.irl.ground_truth import HullReward

Reward = Callable[[np.ndarray], np.ndarray]


def average_value_difference(reward: Reward, demonstrations: Sequence[np.ndarray],
                             trajectory: np.ndarray) -> float:
    """AVD of one policy trajectory (T + 1, 9) against the successful ``demonstrations``."""
    return _avd([reward(s) for s in demonstrations], reward(trajectory))


def relative_reward_mse(reward: Reward, demonstrations: Sequence[np.ndarray],
                        trajectory: np.ndarray, span: float) -> float:
    """The MSE of the module docstring [%]."""
    return _mse([reward(s) for s in demonstrations], reward(trajectory), span)


class Scorer:
    """Both metrics of policy trajectories against fixed ``demonstrations`` (each (T + 1, 9)),
    whose rewards are computed once: ``scorer(trajectory) -> {"avd": ..., "mse": ...}``, the
    values of :func:`average_value_difference` and :func:`relative_reward_mse`."""

    def __init__(self, reward: Reward, demonstrations: Sequence[np.ndarray], span: float) -> None:
        self.reward, self._span = reward, span
        self._demos = [reward(s) for s in demonstrations]

    @classmethod
    def on_eq15(cls, successes: Sequence[np.ndarray]) -> "Scorer":
        """The evaluation of [XLZ19] Sect. V-E: Eq. 15 (:attr:`reward`) from the successful
        demonstrations ``successes`` (each (T + 1, 9)), which the trajectories are compared
        with."""
        reward = HullReward(successes)
        return cls(reward, successes, reward.span)

    def __call__(self, trajectory: np.ndarray) -> dict:
        agent = self.reward(trajectory)
        return {"avd": _avd(self._demos, agent), "mse": _mse(self._demos, agent, self._span)}


def _avd(demos: Sequence[np.ndarray], agent: np.ndarray) -> float:
    """AVD from the demonstrations' and the trajectory's per-frame rewards."""
    demo_returns = [float(np.sum(r)) for r in demos]
    return float(np.mean(demo_returns) - np.sum(agent))


def _mse(demos: Sequence[np.ndarray], agent: np.ndarray, span: float) -> float:
    """The MSE [%] from the demonstrations' and the trajectory's per-frame rewards."""
    errors = []
    for demo in demos:
        n = max(len(demo), len(agent))
        d = np.concatenate([demo, np.full(n - len(demo), demo[-1])])
        a = np.concatenate([agent, np.full(n - len(agent), agent[-1])])
        errors.append(np.mean(((d - a) / span) ** 2))
    return float(100.0 * np.mean(errors))
