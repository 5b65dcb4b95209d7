"""The Physically-Consistent Gaussian Mixture Model ([HDM20] Sect. III-A, Eqs. 1-5; math.md §8).

ROS-free. A mixture whose number of components K is inferred: a similarity-dependent Chinese
Restaurant Process (sd-CRP) over customer links, with Normal-inverse-Wishart (NIW) components
integrated out, sampled by collapsed Gibbs sampling; the maximum a posteriori (MAP) seating of
the chain gives K and the components.

- Similarity (Eq. 2): ``Delta_ij = eta_ij (1 + cos(xdot_i, xdot_j)) exp(-l_s ||x_i - x_j||^2)``
  with ``eta_ij`` = :attr:`PCGMM.eta` (0.01) when points i and j carry different success labels,
  else 1. A zero velocity has no direction: its cosine counts as 0.
- Prior (Eqs. 3-4): customer i sits with customer j != i with probability proportional to
  ``Delta_ij``, alone with probability proportional to ``alpha`` (the standard sd-CRP
  normalisation ``sum_j Delta_ij + alpha``; [HDM20]'s printed Eq. 4 writes ``M + alpha`` for the
  self-link, which does not normalise). Tables are the connected components of the links.
- Likelihood: each table's points are Gaussian with a NIW(mu0, kappa0, nu0, Psi0) prior,
  integrated out in closed form (:func:`niw_log_marginal`).
- Sampler (Eq. 5): for each customer in turn, its link is removed (which may split its table)
  and redrawn from prior x likelihood ratio over: staying apart (a self-link or a link inside
  its own part) or joining each other table. The MAP seating over the sweeps is kept; each
  component's parameters are its NIW posterior means.

Data are standardised (zero mean, unit variance per dimension, math.md §1) before fitting; the
scaler is kept and the components are returned in physical units.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
from scipy.special import gammaln, multigammaln

from lff_common import validation
from lff_learner.scaling import Standardizer


@dataclass(frozen=True)
class NIWPrior:
    """A Normal-inverse-Wishart prior in standardised units.

    Attributes
    ----------
    mean : mu0, shape (d,)
    kappa : kappa0 > 0, the prior mean's weight in points
    dof : nu0 > d - 1
    scale : Psi0, shape (d, d), symmetric positive definite
    """

    mean: np.ndarray
    kappa: float
    dof: float
    scale: np.ndarray

    @classmethod
    def default(cls, d: int, *, spread: float = 0.1, kappa: float = 0.1) -> "NIWPrior":
        """mu0 = 0, nu0 = d + 2, Psi0 = spread^2 I: a component's expected covariance is
        ``spread^2 I`` (a tenth of each standardised dimension by default)."""
        dof = d + 2.0
        return cls(np.zeros(d), float(kappa), dof, (dof - d - 1.0) * spread ** 2 * np.eye(d))

    @cached_property
    def log_normaliser(self) -> float:
        """The prior's terms of the marginal likelihood: -log Gamma_d(nu0 / 2) +
        (nu0 / 2) log|Psi0| + (d / 2) log kappa0."""
        d = self.mean.shape[0]
        _, logdet = np.linalg.slogdet(self.scale)
        return float(-multigammaln(self.dof / 2.0, d) + 0.5 * self.dof * logdet
                     + 0.5 * d * np.log(self.kappa))

    @cached_property
    def mean_outer(self) -> np.ndarray:
        """kappa0 mu0 mu0^T + Psi0, shape (d, d)."""
        return self.scale + self.kappa * np.outer(self.mean, self.mean)


def niw_log_marginal(n: np.ndarray, s1: np.ndarray, s2: np.ndarray, prior: NIWPrior
                     ) -> np.ndarray:
    """log p(X) of data whose Gaussian's mean and covariance have the NIW prior, integrated out.

    Parameters
    ----------
    n : point counts, shape (K,)
    s1 : sums of the points, shape (K, d)
    s2 : sums of their outer products, shape (K, d, d)
    prior : the NIW prior

    Returns
    -------
    ndarray, shape (K,)
        ``-(n d / 2) log pi + log Gamma_d(nu_n / 2) - log Gamma_d(nu0 / 2)
        + (nu0 / 2) log|Psi0| - (nu_n / 2) log|Psi_n| + (d / 2)(log kappa0 - log kappa_n)``;
        0 for an empty table.
    """
    n = np.asarray(n, dtype=float)
    d = prior.mean.shape[0]
    kappa_n = prior.kappa + n
    nu_n = prior.dof + n
    mu_n = (prior.kappa * prior.mean + s1) / kappa_n[:, None]
    psi_n = (prior.mean_outer + s2 - kappa_n[:, None, None] * mu_n[:, :, None] * mu_n[:, None, :])
    _, logdet_n = np.linalg.slogdet(psi_n)
    gamma_n = np.sum(gammaln(nu_n[:, None] / 2.0 + (1.0 - np.arange(1, d + 1)) / 2.0), axis=1) \
        + 0.25 * d * (d - 1) * np.log(np.pi)
    return (-0.5 * n * d * np.log(np.pi) + gamma_n + prior.log_normaliser
            - 0.5 * nu_n * logdet_n - 0.5 * d * np.log(kappa_n))


def similarity(X: np.ndarray, velocities: np.ndarray, labels: np.ndarray, *,
               length_scale: float, eta: float) -> np.ndarray:
    """The physically-consistent similarity of [HDM20] Eq. 2, shape (M, M), zero diagonal.

    Parameters
    ----------
    X : points (standardised), shape (M, d): the locality term's positions
    velocities : shape (M, v): the directionality term's velocities
    labels : success labels, shape (M,) (bool)
    length_scale : l_s > 0 [1 / standardised unit^2]
    eta : the factor between points of different labels, in (0, 1]
    """
    norms = np.linalg.norm(velocities, axis=1)
    unit = np.divide(velocities, norms[:, None], out=np.zeros_like(velocities),
                     where=norms[:, None] > 1e-12)
    cosine = unit @ unit.T
    squared = np.sum((X[:, None, :] - X[None, :, :]) ** 2, axis=-1)
    delta = (1.0 + cosine) * np.exp(-length_scale * squared)
    delta *= np.where(labels[:, None] == labels[None, :], 1.0, eta)
    np.fill_diagonal(delta, 0.0)
    return delta


@dataclass(frozen=True, eq=False)
class PCGMMResult:
    """A fitted PC-GMM (physical units).

    Attributes
    ----------
    weights : pi_k, shape (K,)
    means : shape (K, d)
    covariances : shape (K, d, d)
    success : whether each component holds mostly successful points, shape (K,)
    assignments : each point's component, shape (M,)
    links : the MAP seating's customer links, shape (M,)
    log_posterior : the MAP seating's log posterior (up to a constant)
    trace : the log posterior after each sweep, shape (n_sweeps,)
    scaler : the standardisation the model was fitted in
    """

    weights: np.ndarray
    means: np.ndarray
    covariances: np.ndarray
    success: np.ndarray
    assignments: np.ndarray
    links: np.ndarray
    log_posterior: float
    trace: np.ndarray
    scaler: Standardizer

    @property
    def n_components(self) -> int:
        """K, the number of tables of the MAP seating."""
        return int(self.weights.shape[0])


class PCGMM:
    """Physically-Consistent GMM fitted by collapsed Gibbs sampling of the sd-CRP.

    Parameters
    ----------
    alpha : the concentration (self-link weight), > 0
    eta : the similarity factor between points of different success labels ([HDM20]: 0.01)
    length_scale : l_s of Eq. 2 in standardised units
    n_sweeps : Gibbs sweeps (each visits every customer once, in a random order)
    prior : the NIW prior in standardised units (default :meth:`NIWPrior.default`)
    random_state : None, an int seed or a Generator

    Examples
    --------
    >>> model = PCGMM(random_state=0).fit(X, velocities, labels)      # doctest: +SKIP
    >>> model.n_components, model.success                               # doctest: +SKIP
    """

    def __init__(self, *, alpha: float = 1.0, eta: float = 0.01, length_scale: float = 1.0,
                 n_sweeps: int = 50, prior: NIWPrior | None = None,
                 random_state: validation.RandomState = None) -> None:
        self.alpha = validation.positive(alpha, "alpha")
        self.eta = validation.bounded(eta, "eta", 1e-12, 1.0)
        self.length_scale = validation.positive(length_scale, "length_scale")
        self.n_sweeps = validation.count(n_sweeps, "n_sweeps", minimum=1)
        self.prior = prior
        self.random_state = random_state

    def fit(self, X: object, velocities: object, labels: object) -> PCGMMResult:
        """Fit the mixture.

        Parameters
        ----------
        X : points, shape (M, d) (e.g. [time, position]); standardised here
        velocities : shape (M, v), the directionality term's velocities (physical units)
        labels : shape (M,), True for points of successful demonstrations

        Raises
        ------
        ValueError
            Non-finite values, mismatched lengths, fewer than 2 points, a constant dimension.
        """
        X = validation.float_array(X, "X", ndim=2)
        M, d = X.shape
        if M < 2:
            raise ValueError(f"X must hold at least 2 points, got {M}")
        velocities = validation.float_array(velocities, "velocities", ndim=2)
        if velocities.shape[0] != M:
            raise ValueError(f"velocities must have {M} rows (one per point), got "
                             f"{velocities.shape[0]}")
        labels = np.asarray(labels, dtype=bool)
        if labels.shape != (M,):
            raise ValueError(f"labels must have shape ({M},), got {labels.shape}")
        scaler = Standardizer().fit(X)
        Z = scaler.transform(X)
        prior = self.prior or NIWPrior.default(d)
        if prior.mean.shape != (d,):
            raise ValueError(f"prior: expected a NIW prior of dimension {d}, got "
                             f"{prior.mean.shape[0]}")
        delta = similarity(Z, velocities, labels, length_scale=self.length_scale, eta=self.eta)
        sampler = _Sampler(Z, delta, self.alpha, prior, validation.random_state(self.random_state))
        best_links, best = sampler.links.copy(), sampler.log_posterior()
        trace = np.empty(self.n_sweeps)
        for sweep in range(self.n_sweeps):
            sampler.sweep()
            trace[sweep] = sampler.log_posterior()
            if trace[sweep] > best:
                best, best_links = trace[sweep], sampler.links.copy()
        return _result(Z, labels, best_links, best, trace, prior, scaler)


def tables(links: np.ndarray) -> np.ndarray:
    """The table of each customer (connected components of the links), labels 0..K-1 in order
    of first appearance, shape (M,)."""
    M = links.shape[0]
    parent = np.arange(M)

    def root(i: int) -> int:
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    for i, j in enumerate(links):
        a, b = root(i), root(int(j))
        if a != b:
            parent[max(a, b)] = min(a, b)
    roots = np.array([root(i) for i in range(M)])
    _, labels = np.unique(roots, return_inverse=True)
    order = {}
    return np.array([order.setdefault(label, len(order)) for label in labels])


def log_prior(links: np.ndarray, delta: np.ndarray, alpha: float) -> float:
    """log p(C | Delta, alpha) of the sd-CRP (Eqs. 3-4), shape ()."""
    M = links.shape[0]
    own = links == np.arange(M)
    chosen = np.where(own, alpha, delta[np.arange(M), links])
    with np.errstate(divide="ignore"):
        return float(np.sum(np.log(chosen)) - np.sum(np.log(delta.sum(axis=1) + alpha)))


def log_likelihood(Z: np.ndarray, table_of: np.ndarray, prior: NIWPrior) -> float:
    """sum over tables of the NIW marginal likelihood of their points."""
    K = int(table_of.max()) + 1
    n = np.bincount(table_of, minlength=K).astype(float)
    s1 = np.zeros((K, Z.shape[1]))
    np.add.at(s1, table_of, Z)
    s2 = np.zeros((K, Z.shape[1], Z.shape[1]))
    np.add.at(s2, table_of, Z[:, :, None] * Z[:, None, :])
    return float(np.sum(niw_log_marginal(n, s1, s2, prior)))


class _Sampler:
    """The collapsed Gibbs sampler's state: links, tables and their sufficient statistics."""

    def __init__(self, Z: np.ndarray, delta: np.ndarray, alpha: float, prior: NIWPrior,
                 rng: np.random.Generator) -> None:
        self.Z, self.delta, self.alpha, self.prior, self.rng = Z, delta, alpha, prior, rng
        M, d = Z.shape
        self.outer = Z[:, :, None] * Z[:, None, :]
        # start: every customer with its most similar one (alone where nobody is similar)
        best = np.argmax(delta, axis=1)
        self.links = np.where(delta[np.arange(M), best] > 0.0, best, np.arange(M))
        self.table = tables(self.links)
        self.n = np.zeros(M)
        self.s1 = np.zeros((M, d))
        self.s2 = np.zeros((M, d, d))
        np.add.at(self.n, self.table, 1.0)
        np.add.at(self.s1, self.table, Z)
        np.add.at(self.s2, self.table, self.outer)
        self.free = sorted(set(range(M)) - set(self.table.tolist()), reverse=True)
        self.loglik = np.zeros(M)
        used = np.unique(self.table)
        self.loglik[used] = niw_log_marginal(self.n[used], self.s1[used], self.s2[used], prior)

    def log_posterior(self) -> float:
        used = np.unique(self.table)
        return log_prior(self.links, self.delta, self.alpha) + float(np.sum(self.loglik[used]))

    def _move(self, members: np.ndarray, source: int, target: int) -> None:
        """Move ``members`` from table ``source`` to ``target``, updating the statistics."""
        self.table[members] = target
        count, total, outer = float(len(members)), self.Z[members].sum(0), \
            self.outer[members].sum(0)
        self.n[source] -= count
        self.s1[source] -= total
        self.s2[source] -= outer
        self.n[target] += count
        self.s1[target] += total
        self.s2[target] += outer
        for t in (source, target):
            self.loglik[t] = 0.0 if self.n[t] == 0 else niw_log_marginal(
                self.n[t:t + 1], self.s1[t:t + 1], self.s2[t:t + 1], self.prior)[0]
        if self.n[source] == 0:
            self.free.append(source)

    def _component(self, i: int, members: np.ndarray) -> np.ndarray:
        """The members still connected to ``i`` by links (in either direction)."""
        inside = set(members.tolist())
        neighbours: dict[int, list[int]] = {m: [] for m in inside}
        for m in inside:
            j = int(self.links[m])
            if j != m and j in inside:
                neighbours[m].append(j)
                neighbours[j].append(m)
        seen, stack = {i}, [i]
        while stack:
            for j in neighbours[stack.pop()]:
                if j not in seen:
                    seen.add(j)
                    stack.append(j)
        return np.array(sorted(seen))

    def sweep(self) -> None:
        for i in self.rng.permutation(self.Z.shape[0]):
            self._resample(int(i))

    def _resample(self, i: int) -> None:
        old = int(self.table[i])
        self.links[i] = i
        members = np.flatnonzero(self.table == old)
        part = self._component(i, members)
        own = old
        if len(part) < len(members):  # removing the link split the table: i's part moves out
            own = self.free.pop()
            self._move(part, old, own)
        weights = np.bincount(self.table, weights=self.delta[i], minlength=len(self.n))
        candidates = np.flatnonzero((weights > 0.0) & (self.n > 0))
        candidates = candidates[candidates != own]
        if candidates.size:
            n = self.n[own] + self.n[candidates]
            s1 = self.s1[own] + self.s1[candidates]
            s2 = self.s2[own] + self.s2[candidates]
            gain = (niw_log_marginal(n, s1, s2, self.prior) - self.loglik[own]
                    - self.loglik[candidates])
            log_w = np.concatenate([[np.log(self.alpha + weights[own])],
                                    np.log(weights[candidates]) + gain])
        else:
            log_w = np.array([np.log(self.alpha + weights[own])])
        p = np.exp(log_w - log_w.max())
        choice = int(self.rng.choice(log_w.size, p=p / p.sum()))
        target = own if choice == 0 else int(candidates[choice - 1])
        group = np.flatnonzero(self.table == target)
        link_w = self.delta[i, group]
        if target == own:  # a self-link or a link inside its own part
            group = np.append(group, i)
            link_w = np.append(link_w, self.alpha)
        self.links[i] = int(self.rng.choice(group, p=link_w / link_w.sum()))
        if target != own:
            self._move(np.flatnonzero(self.table == own), own, target)


def _result(Z: np.ndarray, labels: np.ndarray, links: np.ndarray, log_posterior: float,
            trace: np.ndarray, prior: NIWPrior, scaler: Standardizer) -> PCGMMResult:
    """Components (NIW posterior means, physical units) of a seating."""
    table_of = tables(links)
    K = int(table_of.max()) + 1
    d = Z.shape[1]
    means = np.empty((K, d))
    covariances = np.empty((K, d, d))
    counts = np.bincount(table_of, minlength=K).astype(float)
    success = np.zeros(K, dtype=bool)
    for k in range(K):
        points = Z[table_of == k]
        n = counts[k]
        kappa_n, nu_n = prior.kappa + n, prior.dof + n
        mean = (prior.kappa * prior.mean + points.sum(0)) / kappa_n
        centred = points - points.mean(0)
        gap = points.mean(0) - prior.mean
        psi = prior.scale + centred.T @ centred + (prior.kappa * n / kappa_n) * np.outer(gap, gap)
        cov = psi / max(nu_n - d - 1.0, 1e-9)
        means[k] = scaler.inverse_transform(mean[None])[0]
        covariances[k] = cov * np.outer(scaler.scale_, scaler.scale_)
        success[k] = labels[table_of == k].mean() > 0.5
    return PCGMMResult(weights=counts / counts.sum(), means=means, covariances=covariances,
                       success=success, assignments=table_of, links=links,
                       log_posterior=float(log_posterior), trace=trace, scaler=scaler)
