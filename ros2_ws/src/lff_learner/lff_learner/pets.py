"""PETS ([HDM20] Sect. III-C, Eqs. 11-15; math.md §8): an ensemble of deterministic neural
dynamics models and cross-entropy-method model-predictive control with trajectory sampling.

ROS-free, PyTorch on the CPU. Units are the caller's; the peg-in-hole session uses millimetres
for states and millimetres per second for actions.

- :class:`Ensemble`: B networks (default 3) of three fully connected hidden layers of 100 ReLU
  units, each predicting the state change ``s_{t+1} - s_t`` from ``(s_t, u_t)`` (inputs and
  outputs standardised by the training data's statistics). [HDM20] found probabilistic models
  did not help and used deterministic ones; each member is trained on its own bootstrap
  resample of the transitions.
- :class:`CEMPlanner`: ``I`` (300) action sequences of horizon ``H`` (3) drawn from
  N(mu, Sigma) (Eq. 11) within the action bounds, each propagated through every member
  (trajectory sampling with one particle per member: the members are deterministic), scored by
  the mean over members of the summed reward, the ``J`` (100) best kept (Eq. 12) and the
  sampling distribution smoothed towards theirs, ``mu <- beta mean + (1 - beta) mu`` (Eqs.
  13-14), for ``L`` (5) iterations; the first action of the best sequence of the last iteration
  is applied. [HDM20] does not give beta: 0.9, PETS's own (its ``alpha`` = 1 - beta = 0.1). The
  next plan starts from this one shifted by a step.
- :class:`Eq15Reward`: ``r = -(x_ref_t - x_t)^T W_x (x_ref_t - x_t) - W_u u_z^2`` with
  ``W_u = 0.01`` while the x-y distance from the goal ``d > eps``, else 0.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np
import torch

from lff_common import validation

#: (states (N, H, ds), actions (N, H, du), steps (H,)) -> rewards (N, H)
RewardFunction = Callable[[torch.Tensor, torch.Tensor, torch.Tensor], torch.Tensor]


class Ensemble(torch.nn.Module):
    """B fully connected networks evaluated as one batched model.

    Parameters
    ----------
    state_dim, action_dim : sizes of s and u
    members : B
    hidden : units per hidden layer
    layers : hidden layers
    seed : the initial weights' seed
    """

    def __init__(self, state_dim: int, action_dim: int, *, members: int = 3,
                 hidden: int = 100, layers: int = 3, seed: int = 0) -> None:
        super().__init__()
        self.state_dim = validation.count(state_dim, "state_dim", minimum=1)
        self.action_dim = validation.count(action_dim, "action_dim", minimum=1)
        self.members = validation.count(members, "members", minimum=1)
        generator = torch.Generator().manual_seed(int(seed))
        sizes = [state_dim + action_dim] + [hidden] * layers + [state_dim]
        self.weights = torch.nn.ParameterList()
        self.biases = torch.nn.ParameterList()
        for fan_in, fan_out in zip(sizes, sizes[1:]):
            bound = 1.0 / np.sqrt(fan_in)
            w = (torch.rand(members, fan_in, fan_out, generator=generator) * 2 - 1) * bound
            self.weights.append(torch.nn.Parameter(w))
            self.biases.append(torch.nn.Parameter(torch.zeros(members, 1, fan_out)))
        n_in = state_dim + action_dim
        self.register_buffer("in_mean", torch.zeros(n_in))
        self.register_buffer("in_std", torch.ones(n_in))
        self.register_buffer("out_mean", torch.zeros(state_dim))
        self.register_buffer("out_std", torch.ones(state_dim))

    def _raw(self, z: torch.Tensor) -> torch.Tensor:
        """Standardised inputs (B, N, n_in) to standardised outputs (B, N, ds)."""
        last = len(self.weights) - 1
        for k, (w, b) in enumerate(zip(self.weights, self.biases)):
            z = torch.baddbmm(b, z, w)
            if k < last:
                z = torch.relu(z)
        return z

    def forward(self, states: torch.Tensor, actions: torch.Tensor) -> torch.Tensor:
        """Next states, shape (B, N, ds), from states and actions of shape (B, N, .)."""
        z = (torch.cat([states, actions], dim=-1) - self.in_mean) / self.in_std
        return states + self._raw(z) * self.out_std + self.out_mean

    def fit(self, states: np.ndarray, actions: np.ndarray, next_states: np.ndarray, *,
            epochs: int = 50, batch_size: int = 32, learning_rate: float = 1e-3,
            rng: np.random.Generator) -> float:
        """Train every member on its own bootstrap resample of the transitions.

        Parameters
        ----------
        states, next_states : shape (N, ds); actions : shape (N, du)
        epochs : passes over the (resampled) data
        rng : the resampling's and the batches' generator

        Returns
        -------
        float
            The ensemble's mean squared error on all transitions after training
            (standardised state changes).
        """
        s = validation.float_array(states, "states", shape=(None, self.state_dim))
        u = validation.float_array(actions, "actions", shape=(s.shape[0], self.action_dim))
        s1 = validation.float_array(next_states, "next_states", shape=s.shape)
        n = s.shape[0]
        if n < 2:
            raise ValueError(f"states: at least 2 transitions are needed, got {n}")
        x = np.concatenate([s, u], axis=1)
        delta = s1 - s
        self.in_mean.copy_(torch.as_tensor(x.mean(0), dtype=torch.float32))
        self.in_std.copy_(torch.as_tensor(np.maximum(x.std(0), 1e-6), dtype=torch.float32))
        self.out_mean.copy_(torch.as_tensor(delta.mean(0), dtype=torch.float32))
        self.out_std.copy_(torch.as_tensor(np.maximum(delta.std(0), 1e-6), dtype=torch.float32))
        X = (torch.as_tensor(x, dtype=torch.float32) - self.in_mean) / self.in_std
        Y = (torch.as_tensor(delta, dtype=torch.float32) - self.out_mean) / self.out_std
        boot = torch.as_tensor(rng.integers(0, n, size=(self.members, n)))
        optimiser = torch.optim.Adam(self.parameters(), lr=learning_rate, weight_decay=1e-5)
        for _ in range(epochs):
            order = torch.as_tensor(rng.permutation(n))
            for start in range(0, n, batch_size):
                idx = boot[:, order[start:start + batch_size]]
                loss = torch.mean((self._raw(X[idx]) - Y[idx]) ** 2)
                optimiser.zero_grad()
                loss.backward()
                optimiser.step()
        with torch.no_grad():
            pred = self._raw(X.expand(self.members, -1, -1))
            return float(torch.mean((pred - Y) ** 2))


@dataclass(frozen=True)
class CEMSettings:
    """[HDM20]'s planner: I candidates, L iterations, J elites, horizon H, smoothing beta."""

    candidates: int = 300
    iterations: int = 5
    elites: int = 100
    horizon: int = 3
    beta: float = 0.9

    def __post_init__(self) -> None:
        validation.count(self.candidates, "candidates", minimum=2)
        validation.count(self.iterations, "iterations", minimum=1)
        validation.count(self.elites, "elites", minimum=1, maximum=self.candidates)
        validation.count(self.horizon, "horizon", minimum=1)
        validation.bounded(self.beta, "beta", 0.0, 1.0)


class CEMPlanner:
    """Model-predictive control by the cross-entropy method (Eqs. 11-14).

    Parameters
    ----------
    model : the dynamics ensemble
    reward : the reward of predicted states and actions at absolute steps
    action_bound : |u_i| <= action_bound, shape (du,) or a float
    settings : :class:`CEMSettings`
    seed : the sampling's seed
    """

    def __init__(self, model: Ensemble, reward: RewardFunction, action_bound: float | np.ndarray,
                 settings: CEMSettings = CEMSettings(), *, seed: int = 0) -> None:
        self.model = model
        self.reward = reward
        self.settings = settings
        bound = np.broadcast_to(np.asarray(action_bound, dtype=float), (model.action_dim,)).copy()
        if not np.all(np.isfinite(bound) & (bound > 0)):
            raise ValueError(f"action_bound must be positive and finite, got {action_bound}")
        self.bound = torch.as_tensor(bound, dtype=torch.float32)
        self.generator = torch.Generator().manual_seed(int(seed))
        self.reset()

    def reset(self) -> None:
        """Forget the previous plan (a new episode)."""
        H, du = self.settings.horizon, self.model.action_dim
        self._mean = torch.zeros(H, du)

    def plan(self, state: np.ndarray, step: int) -> np.ndarray:
        """The action for ``state`` at absolute step ``step`` of the episode, shape (du,).

        Raises
        ------
        ValueError
            A state of the wrong shape or with non-finite values.
        """
        s0 = torch.as_tensor(validation.float_array(state, "state",
                                                    shape=(self.model.state_dim,)),
                             dtype=torch.float32)
        st = self.settings
        H, I, B = st.horizon, st.candidates, self.model.members
        mean = self._mean.clone()
        var = (self.bound ** 2 / 4.0).expand(H, -1).clone()
        steps = torch.arange(step + 1, step + H + 1)
        with torch.no_grad():
            for _ in range(st.iterations):
                noise = torch.randn(I, H, self.model.action_dim, generator=self.generator)
                actions = torch.maximum(torch.minimum(mean + noise * var.sqrt(), self.bound),
                                        -self.bound)
                returns = self._returns(s0, actions, steps)
                elite = actions[torch.argsort(returns, descending=True)[:st.elites]]
                mean = st.beta * elite.mean(0) + (1 - st.beta) * mean
                var = st.beta * elite.var(0, unbiased=False) + (1 - st.beta) * var
            best = actions[int(torch.argmax(returns))]
        self._mean = torch.cat([mean[1:], torch.zeros(1, self.model.action_dim)])
        return best[0].numpy().astype(float)

    def _returns(self, s0: torch.Tensor, actions: torch.Tensor, steps: torch.Tensor
                 ) -> torch.Tensor:
        """Mean over members of each candidate's summed reward, shape (I,)."""
        B, (I, H, _) = self.model.members, actions.shape
        s = s0.expand(B, I, -1)
        states = []
        for h in range(H):
            s = self.model(s, actions[:, h].expand(B, -1, -1))
            states.append(s)
        predicted = torch.stack(states, dim=2)                   # (B, I, H, ds)
        rewards = self.reward(predicted.reshape(B * I, H, -1),
                              actions.repeat(B, 1, 1), steps)    # (B I, H)
        return rewards.sum(-1).reshape(B, I).mean(0)


class Eq15Reward:
    """[HDM20] Eq. 15 on the first ``n`` state components, ``n`` the reference's width (the
    tip's position, 3; or the tip's and a second point's, 6); d from the first two.

    Parameters
    ----------
    reference : x_ref at each step of the episode, shape (T, n); steps beyond T use the last
    goal_xy : where the x-y distance d is measured from, shape (2,)
    eps : d threshold of the action penalty
    position_weight : the diagonal of W_x, shape (n,) or a float
    action_weight : W_u while d > eps (0.01)
    """

    def __init__(self, reference: np.ndarray, goal_xy: np.ndarray, *, eps: float,
                 position_weight: float | np.ndarray = 1.0, action_weight: float = 0.01) -> None:
        ref = validation.float_array(reference, "reference", ndim=2)
        if ref.shape[1] < 2:
            raise ValueError(f"reference: expected at least the tip's x and y per step, got "
                             f"shape {ref.shape}")
        self.reference = torch.as_tensor(ref, dtype=torch.float32)
        self.goal = torch.as_tensor(validation.float_array(goal_xy, "goal_xy", shape=(2,)),
                                    dtype=torch.float32)
        self.eps = validation.positive(eps, "eps")
        self.position_weight = torch.as_tensor(
            np.broadcast_to(np.asarray(position_weight, dtype=float), (ref.shape[1],)).copy(),
            dtype=torch.float32)
        self.action_weight = validation.positive(action_weight, "action_weight", allow_zero=True)

    def __call__(self, states: torch.Tensor, actions: torch.Tensor,
                 steps: torch.Tensor) -> torch.Tensor:
        ref = self.reference[torch.clamp(steps, max=self.reference.shape[0] - 1)]
        error = ref - states[..., :ref.shape[-1]]
        cost = torch.sum(error * error * self.position_weight, dim=-1)
        far = torch.linalg.norm(states[..., :2] - self.goal, dim=-1) > self.eps
        return -cost - torch.where(far, self.action_weight, 0.0) * actions[..., 2] ** 2

    def numpy(self, states: np.ndarray, actions: np.ndarray, steps: np.ndarray) -> np.ndarray:
        """The same reward for numpy arrays."""
        with torch.no_grad():
            return self(torch.as_tensor(states, dtype=torch.float32),
                        torch.as_tensor(actions, dtype=torch.float32),
                        torch.as_tensor(steps)).numpy().astype(float)
