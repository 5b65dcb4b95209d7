"""The feature, mapping, actor and critic modules of [XLZ19] Fig. 3, trained DDPG-style.

- ``phi``: state (9) -> feature phi(s) in [0, 1]^k (two ReLU layers, a sigmoid);
- ``actor`` A: phi(s) -> action in [-1, 1]^4 (tanh);
- ``mapping`` M: phi(s) -> context;
- ``critic`` C: (M(phi(s)), a) -> the feature expectation mu(s, a) in R^k (Eq. 7), so that
  Q(s, a) = omega^T mu(s, a).

The reward features f(s) the critic accumulates are phi(s) itself (BIRLF, BIRL: the reward is
omega^T phi(s), learnt) or a fixed map given to the agent (the baselines' RBF features or a GP
reward; phi is then only the actor's and critic's state encoder). One update, for fixed
weights omega (DDPG, [XLZ19] Sect. IV-C; target networks with Polyak averaging ``tau``)::

    critic:  mu(s, a) -> f(s) + gamma * (done ? f(s') / (1 - gamma) : mu'(s', A'(phi'(s'))))
    actor:   maximise omega^T C(M(phi(s)), A(phi(s)))   (the critic's state input phi detached)

(f detached). A terminal state s' is absorbing (the closed grasp is held, the fallen object
stays down; :func:`~lff_learner.irl.context.discount_weights`): counted once, it made ending
an episode early worth more than closing a grasp. Both losses train phi, the critic's through
its state input and the actor's through the action only: through the critic's state input,
the actor's step raised the critic's values of every state instead of choosing better actions
(the critic then held one value everywhere). Implemented in PyTorch
rather than with stable-baselines3's DDPG, whose critic is a scalar Q with no feature module:
Algorithm 1 needs the vector critic mu and the shared phi.
"""
from __future__ import annotations

import copy
from dataclasses import dataclass
from typing import Callable

import numpy as np
import torch
from torch import nn

from lff_sim_bridge.grasping import ACTION_DIM, STATE_DIM

RewardFeatures = Callable[[torch.Tensor], torch.Tensor]
"""Maps raw states (N, 9) [m] to reward features (N, k), without gradient."""


@dataclass(frozen=True)
class AgentConfig:
    """Sizes and rates of the agent (defaults: small nets that train on one CPU core)."""

    features: int = 16
    hidden: int = 64
    gamma: float = 0.95
    actor_lr: float = 1e-3
    critic_lr: float = 1e-3
    tau: float = 0.01
    batch: int = 128
    bc_weight: float = 0.0


class Networks(nn.Module):
    """phi, A, M and C of the module docstring."""

    def __init__(self, reward_dim: int, config: AgentConfig) -> None:
        super().__init__()
        h, k = config.hidden, config.features
        self.phi = nn.Sequential(nn.Linear(STATE_DIM, h), nn.ReLU(), nn.Linear(h, h), nn.ReLU(),
                                 nn.Linear(h, k), nn.Sigmoid())
        self.actor = nn.Sequential(nn.Linear(k, h), nn.ReLU(), nn.Linear(h, ACTION_DIM), nn.Tanh())
        self.mapping = nn.Sequential(nn.Linear(k, h), nn.ReLU())
        self.critic = nn.Sequential(nn.Linear(h + ACTION_DIM, h), nn.ReLU(),
                                    nn.Linear(h, reward_dim))

    def mu(self, z: torch.Tensor, action: torch.Tensor) -> torch.Tensor:
        """Feature expectations (N, reward_dim) from normalised states ``z`` (N, 9)."""
        return self.mu_of_features(self.phi(z), action)

    def mu_of_features(self, h: torch.Tensor, action: torch.Tensor) -> torch.Tensor:
        """:meth:`mu` from the states' features ``h = phi(z)`` (N, k) (phi computed once for
        several heads)."""
        return self.critic(torch.cat([self.mapping(h), action], dim=-1))

    def act(self, z: torch.Tensor) -> torch.Tensor:
        return self.actor(self.phi(z))


class ReplayBuffer:
    """Transitions (s, a, s', done) in raw units, a ring of ``capacity``."""

    def __init__(self, capacity: int = 200_000) -> None:
        self.s = np.zeros((capacity, STATE_DIM))
        self.a = np.zeros((capacity, ACTION_DIM))
        self.s2 = np.zeros((capacity, STATE_DIM))
        self.done = np.zeros(capacity)
        self.size, self._next, self.capacity = 0, 0, capacity

    def add_trajectory(self, states: np.ndarray, actions: np.ndarray, terminal: bool) -> None:
        """(T + 1, 9) states and (T, 4) actions; the last transition ends the episode when
        ``terminal`` (the grasp closed or the monitor judged), not at a step budget."""
        n = len(actions)
        idx = (self._next + np.arange(n)) % self.capacity
        self.s[idx], self.a[idx], self.s2[idx] = states[:-1], actions, states[1:]
        self.done[idx] = 0.0
        if terminal:
            self.done[idx[-1]] = 1.0
        self._next = (self._next + n) % self.capacity
        self.size = min(self.size + n, self.capacity)

    def sample(self, n: int, rng: np.random.Generator) -> tuple[np.ndarray, ...]:
        i = rng.integers(0, self.size, n)
        return self.s[i], self.a[i], self.s2[i], self.done[i]


class Agent:
    """DDPG on the networks of the module docstring.

    Parameters
    ----------
    state_mean, state_std : (9,) the demonstrations' state statistics (input normalisation)
    reward_features : fixed reward features (baselines) or None (phi is the reward feature)
    reward_dim : k of ``reward_features`` (ignored when it is None: config.features)
    config : sizes and rates
    seed : torch's and the sampler's seed
    """

    def __init__(self, state_mean: np.ndarray, state_std: np.ndarray,
                 reward_features: RewardFeatures | None = None, reward_dim: int = 0,
                 config: AgentConfig = AgentConfig(), seed: int = 0) -> None:
        torch.manual_seed(seed)
        self.config = config
        self.rng = np.random.default_rng(seed)
        self.reward_features = reward_features
        self.reward_dim = config.features if reward_features is None else reward_dim
        self.net = Networks(self.reward_dim, config)
        self.target = copy.deepcopy(self.net)
        for p in self.target.parameters():
            p.requires_grad_(False)
        actor_params = list(self.net.actor.parameters()) + list(self.net.phi.parameters())
        critic_params = list(self.net.critic.parameters()) + list(self.net.mapping.parameters()) \
            + list(self.net.phi.parameters())
        self._actor_params = actor_params
        self.actor_opt = torch.optim.Adam(actor_params, lr=config.actor_lr, foreach=True)
        self.critic_opt = torch.optim.Adam(critic_params, lr=config.critic_lr, foreach=True)
        self._mean = torch.as_tensor(state_mean, dtype=torch.float32)
        self._std = torch.as_tensor(np.maximum(state_std, 1e-3), dtype=torch.float32)

    # -- evaluation ----------------------------------------------------------------------------

    def normalise(self, states: np.ndarray | torch.Tensor) -> torch.Tensor:
        return (torch.as_tensor(states, dtype=torch.float32) - self._mean) / self._std

    def features(self, states: np.ndarray | torch.Tensor) -> torch.Tensor:
        """The reward features f(s) (N, k) of raw states, without gradient."""
        with torch.no_grad():
            raw = torch.as_tensor(states, dtype=torch.float32)
            if self.reward_features is None:
                return self.net.phi(self.normalise(raw))
            return self.reward_features(raw)

    def act(self, state: np.ndarray) -> np.ndarray:
        """The deterministic policy's action (4,) for a raw state (9,)."""
        with torch.no_grad():
            return self.net.act(self.normalise(state[None]))[0].numpy().astype(float)

    def mu(self, states: np.ndarray, actions: np.ndarray) -> torch.Tensor:
        """mu(s, a) (N, k) without gradient."""
        with torch.no_grad():
            return self.net.mu(self.normalise(states), torch.as_tensor(actions,
                                                                       dtype=torch.float32))

    def policy_actions(self, states: np.ndarray) -> np.ndarray:
        with torch.no_grad():
            return self.net.act(self.normalise(states)).numpy().astype(float)

    def mu_table(self, states: np.ndarray, actions: np.ndarray, alternatives: np.ndarray
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """mu(s, a) (N, k), mu(s, pi(s)) (N, k) and mu(s, b) (N, M, k), without gradient, of
        raw states (N, 9), their actions (N, 4) and M alternative actions each (N, M, 4): the
        values :meth:`mu` gives, with phi(s) and the mapping computed once per state."""
        n, m = alternatives.shape[:2]
        with torch.no_grad():
            h = self.net.phi(self.normalise(states))
            mapped = self.net.mapping(h)
            critic = self.net.critic
            taken = critic(torch.cat([mapped, torch.as_tensor(actions, dtype=torch.float32)],
                                     dim=-1))
            policy = critic(torch.cat([mapped, self.net.actor(h)], dim=-1))
            other = critic(torch.cat([mapped.repeat_interleave(m, dim=0), torch.as_tensor(
                alternatives.reshape(n * m, -1), dtype=torch.float32)], dim=-1))
        return taken.numpy(), policy.numpy(), other.numpy().reshape(n, m, -1)

    # -- training ------------------------------------------------------------------------------

    def set_clone_data(self, states: np.ndarray, actions: np.ndarray) -> None:
        """The demonstrated pairs the actor's behaviour-cloning term (``bc_weight``) uses."""
        self._bc = (self.normalise(states), torch.as_tensor(actions, dtype=torch.float32))

    def update(self, omega: np.ndarray, buffer: ReplayBuffer, steps: int) -> None:
        """``steps`` DDPG updates for the reward weights ``omega`` (k,); with ``bc_weight`` > 0
        the actor's loss is -Q / mean|Q| + bc_weight * |A(phi(s_D)) - a_D|^2 (TD3+BC's form;
        an option of ours, off by default)."""
        w = torch.as_tensor(omega, dtype=torch.float32)
        gamma, tau = self.config.gamma, self.config.tau
        net, target_net = self.net, self.target
        params, target_params = list(net.parameters()), list(target_net.parameters())
        for _ in range(steps):
            s, a, s2, done = buffer.sample(self.config.batch, self.rng)
            z, z2 = self.normalise(s), self.normalise(s2)
            a_t = torch.as_tensor(a, dtype=torch.float32)
            d = torch.as_tensor(done, dtype=torch.float32)[:, None]
            h = net.phi(z)
            with torch.no_grad():
                if self.reward_features is None:  # f(s) = phi(s): the h just computed
                    f, f2 = h.detach(), net.phi(z2)
                else:
                    f, f2 = self.features(s), self.features(s2)
                h2 = target_net.phi(z2)
                nxt = target_net.mu_of_features(h2, target_net.actor(h2))
                target = f + gamma * (d * f2 / (1.0 - gamma) + (1.0 - d) * nxt)
            loss = torch.mean((net.mu_of_features(h, a_t) - target) ** 2)
            self.critic_opt.zero_grad()
            loss.backward()
            self.critic_opt.step()
            h = net.phi(z)
            q = net.mu_of_features(h.detach(), net.actor(h)) @ w
            actor_loss = -torch.mean(q)
            if self.config.bc_weight > 0.0:
                zd, ad = self._bc
                i = torch.as_tensor(self.rng.integers(0, len(zd), self.config.batch))
                actor_loss = actor_loss / (q.abs().mean().detach() + 1e-6) + \
                    self.config.bc_weight * torch.mean((self.net.act(zd[i]) - ad[i]) ** 2)
            # only the actor's and phi's gradients (the critic's would be discarded)
            for p, g in zip(self._actor_params, torch.autograd.grad(actor_loss,
                                                                     self._actor_params)):
                p.grad = g
            self.actor_opt.step()
            with torch.no_grad():  # q <- (1 - tau) q + tau p, one fused call per operation
                torch._foreach_mul_(target_params, 1.0 - tau)
                torch._foreach_add_(target_params, torch._foreach_mul(params, tau))

    def clone(self, states: np.ndarray, actions: np.ndarray, steps: int) -> None:
        """Behaviour cloning: ``steps`` Adam steps regressing A(phi(s)) onto the demonstrated
        actions (N, 4) of raw states (N, 9) (the optional start of :mod:`.training`)."""
        z_all = self.normalise(states)
        a_all = torch.as_tensor(actions, dtype=torch.float32)
        for _ in range(steps):
            i = torch.as_tensor(self.rng.integers(0, len(z_all), self.config.batch))
            loss = torch.mean((self.net.act(z_all[i]) - a_all[i]) ** 2)
            self.actor_opt.zero_grad()
            loss.backward()
            self.actor_opt.step()
        self.target.load_state_dict(self.net.state_dict())

    def snapshot(self) -> dict:
        """Everything an update changes, to :meth:`restore` a rejected PolicyWalk move."""
        return copy.deepcopy({"net": self.net.state_dict(), "target": self.target.state_dict(),
                              "actor": self.actor_opt.state_dict(),
                              "critic": self.critic_opt.state_dict()})

    def restore(self, snapshot: dict) -> None:
        self.net.load_state_dict(snapshot["net"])
        self.target.load_state_dict(snapshot["target"])
        self.actor_opt.load_state_dict(snapshot["actor"])
        self.critic_opt.load_state_dict(snapshot["critic"])

    def save_policy(self, path: str) -> None:
        """The policy alone (phi, the actor, the normalisation), for the executing node."""
        torch.save({"phi": self.net.phi.state_dict(), "actor": self.net.actor.state_dict(),
                    "mean": self._mean, "std": self._std,
                    "config": self.config.__dict__}, path)


class SavedPolicy:
    """A policy saved by :meth:`Agent.save_policy`: ``policy(state, step) -> action``."""

    def __init__(self, path: str) -> None:
        data = torch.load(path, weights_only=False)
        config = AgentConfig(**data["config"])
        self.net = Networks(1, config)
        self.net.phi.load_state_dict(data["phi"])
        self.net.actor.load_state_dict(data["actor"])
        self._mean, self._std = data["mean"], data["std"]

    def __call__(self, state: np.ndarray, step: int = 0) -> np.ndarray:
        with torch.no_grad():
            z = (torch.as_tensor(state[None], dtype=torch.float32) - self._mean) / self._std
            return self.net.act(z)[0].numpy().astype(float)
