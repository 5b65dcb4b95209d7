"""The training loop every IRL method shares ([XLZ19] Sect. V-D, math.md §9).

Start: the actor is behaviour-cloned on D (``clone_steps`` steps; an addition of ours, the same
for every method: without it no method's policy left its first behaviour, closing the gripper
at once, within the episodes this machine affords), then ``warmup`` DDPG updates on the
demonstrations under the method's initial reward. Per training episode: one rollout of the current policy in the grasp sim with Gaussian
exploration noise (``exploration``, clipped to [-1, 1]; no grasp check), its transitions into
the replay buffer (which starts with the method's demonstrations: D, and F for the methods that
use failures), ``updates`` DDPG updates under the method's current reward, then the method's
reward step (a PolicyWalk move, a MaxEnt or GPIRL gradient step, an SSIRL margin). Every
``eval_every`` episodes the deterministic policy is rolled out and scored with AVD and the
relative-reward MSE against the object's successful demonstrations under Eq. 15
(:mod:`.ground_truth`); the final policy is rolled out once more with the grasp check. The
``bc`` row of :mod:`.yardsticks` skips every DDPG update and training rollout: its policy is
the clone.

:func:`train` returns plain data (the curve, the final scores, timings, peak memory).
"""
from __future__ import annotations

import resource
import time
from dataclasses import asdict, dataclass, field
from typing import Callable, Sequence

import numpy as np
import torch
from threadpoolctl import threadpool_limits

from lff_sim_bridge.grasping import MAX_STEPS, GraspEnv
from lff_learner.irl.agent import Agent, AgentConfig, ReplayBuffer
from lff_learner.irl.birlf import PolicyWalk
from lff_learner.irl.context import Rollout, TrainingContext
from lff_learner.irl.demos import GraspDemo
from lff_learner.irl.features import RbfFeatures
from lff_learner.irl.gpirl import GpIrl
from lff_learner.irl.ground_truth import HullReward
from lff_learner.irl.maxent import MaxEntIrl
from lff_learner.irl.metrics import Scorer
from lff_learner.irl.ssirl import SsIrl
from lff_learner.irl.yardsticks import BehaviourCloning, GroundTruthReward

METHODS = ("birlf_a", "birlf", "birl", "ssirl", "maxent", "gpirl")
"""Table I's rows, in its order."""
YARDSTICKS = ("bc", "oracle")
"""The reference rows of :mod:`.yardsticks` (ours): behaviour cloning alone, DDPG on Eq. 15."""
USES_FAILURES = {"birlf_a": True, "birlf": True, "birl": False, "ssirl": True,
                 "maxent": False, "gpirl": False, "bc": False, "oracle": False}


@dataclass(frozen=True)
class TrainConfig:
    """The loop's settings ([XLZ19]: 600 episodes, alpha 1, beta 1e2, BIRLF-A beta1 1e2,
    beta2 1e3 annealed every 50 episodes)."""

    episodes: int = 150
    updates: int = 20
    warmup: int = 300
    eval_every: int = 10
    exploration: float = 0.3
    clone_steps: int = 500
    policy_iteration: int = 20
    alternatives: int = 4
    potential_pairs: int = 64
    walk_step: float = 0.2
    alpha: float = 1.0
    beta: float = 1e2
    beta1: float = 1e2
    beta2: float = 1e3
    anneal_every: int = 50
    rbf_features: int = 16
    agent: AgentConfig = field(default_factory=AgentConfig)

    def __post_init__(self) -> None:
        if self.episodes < 1 or self.eval_every < 1:
            raise ValueError(f"episodes and eval_every must be >= 1, got {self.episodes} and "
                             f"{self.eval_every}")


def make_method(name: str, successes: Sequence[GraspDemo], failures: Sequence[GraspDemo],
                mean: np.ndarray, std: np.ndarray, config: TrainConfig,
                rng: np.random.Generator, ground_truth: HullReward):
    """The reward method ``name`` (one of :data:`METHODS` or :data:`YARDSTICKS`);
    ``ground_truth`` is Eq. 15, which only the ``oracle`` row sees."""
    c = config
    if name == "bc":
        return BehaviourCloning()
    if name == "oracle":
        return GroundTruthReward(ground_truth)
    if name in ("birlf", "birlf_a", "birl"):
        return PolicyWalk(name, c.agent.features, rng, alpha=c.alpha, beta=c.beta,
                          beta1=c.beta1, beta2=c.beta2, anneal_every=c.anneal_every,
                          step=c.walk_step, policy_iteration=c.policy_iteration,
                          alternatives=c.alternatives, potential_pairs=c.potential_pairs)
    states = np.concatenate([d.states for d in successes])
    seed = int(rng.integers(2 ** 31))
    if name == "maxent":
        return MaxEntIrl(RbfFeatures(states, c.rbf_features, seed, mean, std), c.agent.gamma)
    if name == "ssirl":
        return SsIrl(RbfFeatures(states, c.rbf_features, seed, mean, std), c.agent.gamma)
    if name == "gpirl":
        return GpIrl(states, mean, std, c.agent.gamma, rng)
    raise ValueError(f"method must be one of {', '.join(METHODS + YARDSTICKS)}; got {name!r}")


def train(method_name: str, object: str, successes: Sequence[GraspDemo],
          failures: Sequence[GraspDemo], evaluation: Sequence[GraspDemo],
          config: TrainConfig, seed: int,
          progress: Callable[[int, dict], None] | None = None,
          policy_path: str | None = None) -> dict:
    """Train ``method_name`` on the training sets and score it (module docstring).

    Parameters
    ----------
    method_name : one of :data:`METHODS` or :data:`YARDSTICKS`
    object : the grasp task's object
    successes, failures : the training demonstrations (failures ignored by the methods that
        only take D)
    evaluation : the object's successful demonstrations (Eq. 15's hulls and the metrics)
    config : the loop's settings
    seed : every random draw's seed (torch, the sampler, the exploration)
    progress : called after each evaluation with (episode, its scores)
    policy_path : where to save the final policy (:class:`~lff_learner.irl.agent.SavedPolicy`)

    Returns
    -------
    dict
        ``curve`` (episode, avd, mse), ``final`` (avd, mse, success, failure_mode, steps),
        ``seconds``, ``walk`` (PolicyWalk proposals, accepted, iterations/s), ``peak_rss_mib``.
    """
    torch.set_num_threads(1)
    # numpy's BLAS in one thread too: its threads, on a machine whose cores are busy, made a
    # (256, 16) x (16, 256) product of the potential take 20 ms instead of 60 us
    with threadpool_limits(1):
        return _train(method_name, object, successes, failures, evaluation, config, seed,
                      progress, policy_path)


def _train(method_name: str, object: str, successes: Sequence[GraspDemo],
           failures: Sequence[GraspDemo], evaluation: Sequence[GraspDemo],
           config: TrainConfig, seed: int, progress: Callable[[int, dict], None] | None,
           policy_path: str | None) -> dict:
    t0 = time.perf_counter()
    rng = np.random.default_rng(seed)
    failures = list(failures) if USES_FAILURES.get(method_name, False) else []
    successes = list(successes)
    states = np.concatenate([d.states for d in successes + failures])
    mean, std = states.mean(axis=0), states.std(axis=0)
    score = Scorer.on_eq15([d.states for d in evaluation])
    method = make_method(method_name, successes, failures, mean, std, config, rng, score.reward)
    trains = not isinstance(method, BehaviourCloning)
    agent = Agent(mean, std, method.reward_features, method.reward_dim, config.agent,
                  seed=int(rng.integers(2 ** 31)))
    buffer = ReplayBuffer()
    for demo in successes + failures:
        buffer.add_trajectory(demo.states, demo.actions, terminal=True)
    ctx = TrainingContext(agent, buffer, successes, failures, rng, config.episodes)
    env = GraspEnv(object)
    demo_states = np.concatenate([d.states[:-1] for d in successes])
    demo_actions = np.concatenate([d.actions for d in successes])
    agent.set_clone_data(demo_states, demo_actions)
    if config.clone_steps:
        agent.clone(demo_states, demo_actions, config.clone_steps)
    if trains:
        agent.update(method.omega, buffer, config.warmup)
    noise = config.exploration

    def explore(state: np.ndarray, _k: int) -> np.ndarray:
        return np.clip(agent.act(state) + noise * rng.normal(size=4), -1.0, 1.0)

    def greedy(state: np.ndarray, _k: int) -> np.ndarray:
        return np.clip(agent.act(state), -1.0, 1.0)

    curve = []
    for episode in range(config.episodes):
        if trains:
            record = env.rollout(explore, validate=False)
            rollout = Rollout(np.array(record.states), record.end in ("closed", "judged"))
            buffer.add_trajectory(rollout.states, np.array(record.actions), rollout.terminal)
            ctx.recent.append(rollout)
            agent.update(method.omega, buffer, config.updates)
            method.step(episode, ctx)
        if (episode + 1) % config.eval_every == 0 or episode == 0:
            if trains or not curve:  # an untrained policy's rollout would only repeat itself
                scores = score(np.array(env.rollout(greedy, validate=False).states))
            curve.append({"episode": episode + 1, **scores})
            if progress is not None:
                progress(episode + 1, scores)
    final_record = env.rollout(greedy, validate=True)
    outcome = final_record.outcome
    final = {**score(np.array(final_record.states)), "success": bool(outcome.success),
             "failure_mode": outcome.failure_mode, "steps": len(final_record.actions),
             "end": final_record.end}
    if policy_path is not None:
        agent.save_policy(policy_path)
    walk = method.summary() if isinstance(method, PolicyWalk) else {}
    return {"method": method_name, "object": object, "curve": curve, "final": final,
            "seconds": time.perf_counter() - t0, "walk": walk,
            "peak_rss_mib": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0,
            "train_sizes": [len(successes), len(failures)], "config": asdict(config)}
