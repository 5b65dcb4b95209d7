"""PolicyWalk over the reward weights omega: BIRLF (Eq. 6), BIRLF-A (Eq. 14) and BIRL (Eq. 4).

[XLZ19] Algorithm 1, one MCMC step per training episode (math.md §9):

1. propose omega~ = (omega + delta n) / |omega + delta n|, n ~ N(0, I) (omega stays a unit
   vector, line 3);
2. if some demonstrated pair (s_t, a_t) of D has omega~^T mu(s_t, pi(s_t)) < omega~^T
   mu(s_t, a_t) (line 9: the policy is not optimal under omega~), run ``policy_iteration``
   DDPG updates under omega~ from the current networks (line 10), recompute dU (line 11) and
   accept omega~ with the new networks with probability min(1, P(omega~ | Psi) / P(omega |
   Psi)) (line 12); a rejected move restores the networks;
3. otherwise accept omega~ with that probability, the networks unchanged (line 14).

The log posterior (a uniform prior on the sphere) is

    BIRLF:    alpha sum_(s,a) [Q(s, a) - log mean_b exp Q(s, b)] + beta dU          (Eq. 6)
    BIRLF-A:  the same with alpha = 1, + beta1 dU + beta2 |dU|                     (Eq. 14)
    BIRL:     beta = 0, D alone                                                      (Eq. 4)

with Q = omega^T mu, the sum over every pair of Psi = D u F (of D for BIRL), and b over the
taken action and :attr:`alternatives` actions drawn uniformly in [-1, 1]^4 per pair, once:
[XLZ19]'s 1/Z read as Ramachandran and Amir's per-state normaliser, without which the Q sum
favours whatever makes every action's value large. BIRLF-A anneals beta2 linearly from beta2
to beta1 in steps every ``anneal_every`` episodes. dU uses ``potential_pairs`` pairs of D and
of F (fixed draws).
"""
from __future__ import annotations

import time

import numpy as np
from scipy.special import logsumexp

from lff_learner.irl.context import TrainingContext
from lff_learner.irl.halfspace import potential


def _pairs(demos) -> tuple[np.ndarray, np.ndarray]:
    return (np.concatenate([d.states[:-1] for d in demos]),
            np.concatenate([d.actions for d in demos]))


class PolicyWalk:
    """BIRLF, BIRLF-A or BIRL (module docstring); ``omega`` the current weights.

    Parameters
    ----------
    variant : ``"birlf"``, ``"birlf_a"`` or ``"birl"``
    feature_dim : k, the agent's phi size
    alpha, beta, beta1, beta2 : the likelihood's coefficients ([XLZ19] Sect. V-E's defaults)
    anneal_every : [episodes] between BIRLF-A's beta2 steps
    step : delta, the proposal's scale
    policy_iteration : DDPG updates of line 10
    alternatives : actions b per pair (the normaliser and the halfspace normals)
    potential_pairs : pairs of D and of F in dU
    """

    reward_features = None

    def __init__(self, variant: str, feature_dim: int, rng: np.random.Generator, *,
                 alpha: float = 1.0, beta: float = 1e2, beta1: float = 1e2,
                 beta2: float = 1e3, anneal_every: int = 50, step: float = 0.2,
                 policy_iteration: int = 20, alternatives: int = 4,
                 potential_pairs: int = 128) -> None:
        if variant not in ("birlf", "birlf_a", "birl"):
            raise ValueError(f"variant must be one of birlf, birlf_a, birl; got {variant!r}")
        self.variant = variant
        self.uses_failures = variant != "birl"
        self.reward_dim = feature_dim
        omega = rng.normal(size=feature_dim)
        self.omega = omega / np.linalg.norm(omega)
        self.alpha, self.beta, self.beta1, self.beta2 = alpha, beta, beta1, beta2
        self.anneal_every, self.step_size = anneal_every, step
        self.policy_iteration, self.n_alt, self.n_pot = policy_iteration, alternatives, \
            potential_pairs
        self.proposals = self.accepted = 0
        self.seconds = 0.0
        self._changes: list[tuple[float, float]] = []
        self._potentials: list[float] = []
        self._ready = False

    def _prepare(self, ctx: TrainingContext) -> None:
        rng = ctx.rng
        demos = ctx.successes + (ctx.failures if self.uses_failures else [])
        self._s, self._a = _pairs(demos)
        self._b = rng.uniform(-1.0, 1.0, (len(self._s), self.n_alt, 4))
        self._n_success = sum(len(d) for d in ctx.successes)  # D's pairs come first
        if self.uses_failures:
            def pick(demos):
                s, a = _pairs(demos)
                i = rng.choice(len(s), min(self.n_pot, len(s)), replace=False)
                return s[i], a[i], rng.uniform(-1.0, 1.0, (len(i), self.n_alt, 4))
            self._pot_d, self._pot_f = pick(ctx.successes), pick(ctx.failures)
        self._ready = True

    def beta2_at(self, episode: int, episodes: int) -> float:
        """BIRLF-A's beta2 at ``episode`` of ``episodes``: beta2 down to beta1, linearly, in
        steps every ``anneal_every`` episodes."""
        steps = max((episodes - 1) // self.anneal_every, 1)
        done = min(episode // self.anneal_every, steps)
        return self.beta2 + (self.beta1 - self.beta2) * done / steps

    # -- the posterior -------------------------------------------------------------------------

    def _mu(self, agent) -> dict:
        """mu(s, a), mu(s, b) and mu(s, pi(s)) of Psi's pairs (D's first), and dU."""
        mu_a, mu_pi, mu_b = agent.mu_table(self._s, self._a, self._b)
        out = {"a": mu_a, "b": mu_b, "pi": mu_pi}
        if self.uses_failures:
            out["dU"] = potential(agent.mu_table(*self._pot_d), agent.mu_table(*self._pot_f))
        return out

    def log_posterior_terms(self, omega: np.ndarray, mu: dict, episode: int, episodes: int
                            ) -> tuple[float, ...]:
        """The log posterior of the module docstring (up to a constant) as its addends, in Eqs.
        6 and 14's order: alpha times the Boltzmann sum, then the potential's terms (none for
        BIRL). Their sum, left to right, is the log posterior."""
        q_a = mu["a"] @ omega
        q_all = np.concatenate([q_a[:, None], mu["b"] @ omega], axis=1)
        boltzmann = float(np.sum(q_a - logsumexp(q_all, axis=1) + np.log(q_all.shape[1])))
        if self.variant == "birl":
            return (self.alpha * boltzmann,)
        if self.variant == "birlf":
            return self.alpha * boltzmann, self.beta * mu["dU"]
        return boltzmann, self.beta1 * mu["dU"], self.beta2_at(episode, episodes) * abs(mu["dU"])

    def summary(self) -> dict:
        """What the chain did: proposals, accepted, PolicyWalk iterations per second; for BIRLF
        and BIRLF-A also, over the proposals, the median size of each term's change of the log
        acceptance ratio (``demo_term_change``: alpha times the Boltzmann sum's;
        ``potential_change``: the potential's), the fraction of proposals whose potential change
        was the larger (``potential_outweighs``), and the mean dU of the first and of the last
        tenth of the proposals (``dU_first``, ``dU_last``)."""
        out = {"proposals": self.proposals, "accepted": self.accepted,
               "iterations_per_s": self.proposals / max(self.seconds, 1e-9)}
        if self.uses_failures and self._changes:
            changes = np.abs(np.array(self._changes))
            tenth = max(len(self._potentials) // 10, 1)
            out.update(demo_term_change=float(np.median(changes[:, 0])),
                       potential_change=float(np.median(changes[:, 1])),
                       potential_outweighs=float(np.mean(changes[:, 1] > changes[:, 0])),
                       dU_first=float(np.mean(self._potentials[:tenth])),
                       dU_last=float(np.mean(self._potentials[-tenth:])))
        return out

    # -- one MCMC step -------------------------------------------------------------------------

    def step(self, episode: int, ctx: TrainingContext) -> None:
        """One PolicyWalk move (module docstring)."""
        t0 = time.perf_counter()
        if not self._ready:
            self._prepare(ctx)
        agent, rng = ctx.agent, ctx.rng
        mu = self._mu(agent)
        current = self.log_posterior_terms(self.omega, mu, episode, ctx.episodes)
        if self.uses_failures:
            self._potentials.append(mu["dU"])
        proposal = self.omega + self.step_size * rng.normal(size=self.omega.shape)
        proposal /= np.linalg.norm(proposal)
        q_pi = mu["pi"][:self._n_success] @ proposal
        q_demo = mu["a"][:self._n_success] @ proposal
        self.proposals += 1
        improve = bool(np.any(q_pi < q_demo))
        if improve:
            snapshot = agent.snapshot()
            agent.update(proposal, ctx.buffer, self.policy_iteration)
            mu = self._mu(agent)
        new = self.log_posterior_terms(proposal, mu, episode, ctx.episodes)
        self._changes.append((new[0] - current[0], sum(new[1:]) - sum(current[1:])))
        if np.log(rng.uniform()) < sum(new) - sum(current):
            self.omega, self.accepted = proposal, self.accepted + 1
        elif improve:
            agent.restore(snapshot)
        self.seconds += time.perf_counter() - t0
