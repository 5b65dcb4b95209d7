"""Gaussian mixture with weighted EM and BIC model selection ([GB12] Sect. 2.1, math.md §1).

Follows scikit-learn's estimator conventions: hyper-parameters in ``__init__``, fitted state in
attributes with a trailing underscore, ``random_state`` accepting an int or a numpy Generator.

Every point carries a weight w_n and EM maximises sum_n w_n log p(x_n): an integer weight acts
exactly like that many copies of the point, a zero weight like no point at all. Densities are
computed in log space from Cholesky factors of the covariances.
"""
from __future__ import annotations

from typing import Any, Iterable

import numpy as np
from scipy import linalg

from .conditional import LOG_2PI, ConditionalMixture, GaussianConditioner
from .kmeans import weighted_kmeans
from .scaling import weighted_mean_std
from lff_common import validation

# Added to every component's mass in the M-step so an emptied component keeps finite parameters.
_MIN_MASS = 10.0 * np.finfo(float).eps


def n_parameters(n_components: int, n_features: int) -> int:
    """Free parameters of a full-covariance mixture: (K-1) + K (d + d(d+1)/2) (math.md §1)."""
    d = n_features
    return (n_components - 1) + n_components * (d + d * (d + 1) // 2)


class GaussianMixture:
    """Full-covariance Gaussian mixture fitted by weighted EM.

    Parameters
    ----------
    n_components : K, the number of components
    reg_covar : ridge added to the diagonal of every covariance, relative to the weighted variance
        of that data dimension (one value for every dimension, or one per dimension) (on standardised data it equals scikit-learn's absolute
        ``reg_covar``); it keeps a cluster of identical points from making a covariance singular
        and makes the fit equivariant to rescaling a dimension. It is fixed by the first fit
        (``covariance_floor_``): a fit warm-started from a model (``init``) adds that model's
        floor, in absolute units, never one measured anew on the data it is given
    tol : EM stops when the weighted mean log-likelihood per unit weight [nats] changes by less
        than this between iterations (0: run ``max_iter`` iterations)
    max_iter : cap on EM iterations per initialisation
    n_init : number of weighted K-means initialisations (each followed by EM); the fit with the
        highest log-likelihood is kept. Ignored when ``init`` is a model
    init : ``"kmeans"`` (weighted K-means seeding) or a fitted :class:`GaussianMixture` with the
        same K and dimension to start EM from (sample-and-merge, warm starts)
    random_state : None, int seed or numpy Generator for the K-means seeding

    Attributes
    ----------
    weights_ : (K,) mixture weights rho_k, summing to 1
    means_ : (K, d)
    covariances_ : (K, d, d)
    precisions_cholesky_ : (K, d, d) upper factors U_k = L_k^-T with S_k = L_k L_k^T
    converged_ : bool, EM met ``tol`` before ``max_iter``
    n_iter_ : int, EM iterations of the kept fit
    log_likelihood_ : sum_n w_n log p(x_n) of the fitted data at the final parameters [nats]
    total_weight_ : sum of the fitted data's weights (N_eff of the BIC)
    n_points_ : number of fitted points with positive weight
    n_features_in_ : d
    covariance_floor_ : (d,) the ridge on the diagonal of every covariance [data units^2];
        None for a mixture made from parameters without one
    """

    def __init__(self, n_components: int = 1, *, reg_covar: float = 1e-6, tol: float = 1e-3,
                 max_iter: int = 100, n_init: int = 1, init: "str | GaussianMixture" = "kmeans",
                 random_state: validation.RandomState = None) -> None:
        self.n_components = n_components
        self.reg_covar = reg_covar
        self.tol = tol
        self.max_iter = max_iter
        self.n_init = n_init
        self.init = init
        self.random_state = random_state

    def get_params(self) -> dict[str, Any]:
        """The hyper-parameters given to ``__init__``."""
        return {"n_components": self.n_components, "reg_covar": self.reg_covar, "tol": self.tol,
                "max_iter": self.max_iter, "n_init": self.n_init, "init": self.init,
                "random_state": self.random_state}

    @classmethod
    def from_parameters(cls, weights: object, means: object, covariances: object,
                        floor: object = None, **params: Any) -> "GaussianMixture":
        """A fitted mixture with the given parameters (no data: ``log_likelihood_``,
        ``total_weight_`` and ``n_points_`` are 0, ``n_iter_`` is 0).

        Parameters
        ----------
        weights : (K,) positive, summing to 1 (to 1e-8)
        means : (K, d)
        covariances : (K, d, d) symmetric positive definite
        floor : (d,) the covariance floor they contain (``covariance_floor_``), None if unknown
        **params : hyper-parameters as for ``__init__`` (K is taken from ``weights``)
        """
        weights = validation.float_array(weights, "weights", ndim=1)
        k = len(weights)
        means = validation.float_array(means, "means", shape=(k, None))
        d = means.shape[1]
        covariances = validation.float_array(covariances, "covariances", shape=(k, d, d))
        if (weights <= 0).any() or abs(weights.sum() - 1.0) > 1e-8:
            raise ValueError("weights must be positive and sum to 1")
        if not np.allclose(covariances, np.swapaxes(covariances, 1, 2), rtol=1e-10, atol=1e-14):
            raise ValueError("covariances must be symmetric")
        model = cls(k, **params)
        # As given (they sum to 1 within 1e-8): renormalising would change a loaded model's
        # answers in the last bits against the model that was saved.
        model._set_parameters(weights, means, covariances)
        model.converged_, model.n_iter_ = True, 0
        model.log_likelihood_, model.total_weight_, model.n_points_ = 0.0, 0.0, 0
        model.covariance_floor_ = None if floor is None else validation.float_array(
            floor, "floor", shape=(d,))
        return model

    # -- fitting -----------------------------------------------------------------------------

    def fit(self, X: object, sample_weight: object = None) -> "GaussianMixture":
        """Fit by weighted EM.

        Parameters
        ----------
        X : (N, d) finite data
        sample_weight : (N,) non-negative weights, not all zero; None: all ones

        Returns
        -------
        self

        Raises
        ------
        ValueError
            Non-finite data, bad shapes or weights, a constant dimension, fewer points of
            positive weight than free parameters, or bad hyper-parameters.
        """
        X = validation.float_array(X, "X", ndim=2)
        weights = validation.sample_weight(sample_weight, len(X))
        k = validation.count(self.n_components, "n_components", minimum=1)
        validation.positive(self.tol, "tol", allow_zero=True)
        validation.count(self.max_iter, "max_iter", minimum=1)
        n_points, d = int((weights > 0).sum()), X.shape[1]
        relative = validation.float_array(self.reg_covar, "reg_covar")
        if relative.shape not in ((), (d,)) or (relative < 0).any():
            raise ValueError(f"reg_covar must be one value >= 0 or {d} of them, got "
                             f"{self.reg_covar!r}")
        needed = n_parameters(k, d)
        if n_points < needed:
            raise ValueError(f"X has {n_points} points of positive weight, fewer than the "
                             f"{needed} free parameters of {k} full-covariance components in "
                             f"{d} dimensions: give more data or fewer components")
        mean, std = weighted_mean_std(X, weights)
        floor = getattr(self.init, "covariance_floor_", None)
        ridge = relative * std ** 2 if floor is None else floor
        starts = self._initial_parameters(X, weights, k, ridge, (X - mean) / std)
        best = None
        for start in starts:
            result = _run_em(X, weights, start, ridge, float(self.tol), int(self.max_iter))
            if best is None or result[-1] > best[-1]:
                best = result
        assert best is not None
        (w, mu, cov), self.n_iter_, self.converged_, self.log_likelihood_ = best
        self._set_parameters(w, mu, cov)
        self.covariance_floor_ = ridge
        self.total_weight_ = float(weights.sum())
        self.n_points_ = n_points
        return self

    def _initial_parameters(self, X: np.ndarray, weights: np.ndarray, k: int, ridge: np.ndarray,
                            standardised: np.ndarray) -> Iterable[tuple[np.ndarray, ...]]:
        if isinstance(self.init, GaussianMixture):
            source = self.init
            if not hasattr(source, "means_"):
                raise ValueError("init must be a fitted GaussianMixture")
            if source.means_.shape != (k, X.shape[1]):
                raise ValueError(f"init has {source.means_.shape[0]} components in "
                                 f"{source.means_.shape[1]} dimensions; this fit needs {k} in "
                                 f"{X.shape[1]}")
            return [(source.weights_, source.means_, source.covariances_)]
        if self.init != "kmeans":
            raise ValueError("init must be 'kmeans' or a fitted GaussianMixture, "
                             f"got {self.init!r}")
        n_init = validation.count(self.n_init, "n_init", minimum=1)
        rng = validation.random_state(self.random_state)
        # Seeding on per-dimension standardised data keeps a dimension measured in large units
        # from dominating the K-means distances.
        return (_m_step(X, weights, np.eye(k)[weighted_kmeans(standardised, weights, k, rng)],
                        ridge) for _ in range(n_init))

    def _set_parameters(self, weights: np.ndarray, means: np.ndarray,
                        covariances: np.ndarray) -> None:
        self.weights_, self.means_, self.covariances_ = weights, means, covariances
        self.precisions_cholesky_ = _precision_cholesky(covariances)
        self.n_features_in_ = means.shape[1]

    # -- evaluation --------------------------------------------------------------------------

    def _check_X(self, X: object) -> np.ndarray:
        if not hasattr(self, "means_"):
            raise ValueError("this GaussianMixture is not fitted yet: call fit first")
        return validation.float_array(X, "X", shape=(None, self.n_features_in_))

    def _log_joint(self, X: np.ndarray) -> np.ndarray:
        return _log_gaussian(X, self.means_, self.precisions_cholesky_) + np.log(self.weights_)

    def score_samples(self, X: object) -> np.ndarray:
        """log p(x_n) of each row of (N, d) ``X``: (N,) [nats]."""
        return _logsumexp(self._log_joint(self._check_X(X)))

    def score(self, X: object, sample_weight: object = None) -> float:
        """Weighted mean log-likelihood sum_n w_n log p(x_n) / sum_n w_n [nats]."""
        X = self._check_X(X)
        weights = validation.sample_weight(sample_weight, len(X))
        return float(np.average(_logsumexp(self._log_joint(X)), weights=weights))

    def predict_proba(self, X: object) -> np.ndarray:
        """Responsibilities p(k | x_n): (N, K), rows summing to 1."""
        log_joint = self._log_joint(self._check_X(X))
        return np.exp(log_joint - _logsumexp(log_joint)[:, None])

    def n_parameters(self) -> int:
        """Free parameters of this mixture (math.md §1)."""
        return n_parameters(self.n_components, self.n_features_in_)

    def bic(self, X: object, sample_weight: object = None) -> float:
        """BIC = -2 sum_n w_n log p(x_n) + p ln(sum_n w_n) (math.md §1); lower is better.

        Weights count points: N_eff = sum of weights, so pass weights on the scale of point counts.
        """
        X = self._check_X(X)
        weights = validation.sample_weight(sample_weight, len(X))
        log_likelihood = float(weights @ _logsumexp(self._log_joint(X)))
        return -2.0 * log_likelihood + self.n_parameters() * float(np.log(weights.sum()))

    def sample(self, n_samples: int = 1, random_state: validation.RandomState = None, *,
               without_floor: bool = False,
               matched: bool = False) -> tuple[np.ndarray, np.ndarray]:
        """Draw ``n_samples`` points.

        Parameters
        ----------
        without_floor : draw from the covariances less ``covariance_floor_`` (what the data gave
            EM), so that a refit of the draws that adds the floor again does not add it twice
        matched : representative draws: each component gets its share of the points by weight
            (largest remainders) instead of a multinomial count, and the draws of a component
            with more than d of them are shifted and whitened so that their mean and (maximum
            likelihood) covariance are exactly the component's. Points that stand for the
            mixture in a refit then carry no Monte-Carlo error in its weights and first two
            moments, so repeated refits of such draws do not random-walk away from it

        Returns
        -------
        X : (n_samples, d)
        labels : (n_samples,) the component of each draw, in increasing order
        """
        if not hasattr(self, "means_"):
            raise ValueError("this GaussianMixture is not fitted yet: call fit first")
        n_samples = validation.count(n_samples, "n_samples", minimum=1)
        rng = validation.random_state(random_state)
        d = self.n_features_in_
        shares = self.weights_ / self.weights_.sum()
        if matched:
            counts = np.floor(shares * n_samples).astype(int)
            counts[np.argsort(counts - shares * n_samples)[:n_samples - counts.sum()]] += 1
        else:
            counts = rng.multinomial(n_samples, shares)
        labels = np.repeat(np.arange(self.n_components), counts)
        covariances = self.covariances_
        if without_floor and self.covariance_floor_ is not None:
            covariances = covariances - np.diag(self.covariance_floor_)
            # what EM estimated is positive semi-definite; keep the draws defined at the edge
            covariances = covariances + 1e-12 * np.eye(d)
        chol = np.linalg.cholesky(covariances)
        noise = rng.standard_normal((n_samples, d))
        if matched:
            for k in np.flatnonzero(counts > d):
                rows = labels == k
                z = noise[rows] - noise[rows].mean(axis=0)
                spread = np.linalg.cholesky(z.T @ z / counts[k])
                noise[rows] = linalg.solve_triangular(spread, z.T, lower=True).T
        return self.means_[labels] + np.einsum("nde,ne->nd", chol[labels], noise), labels

    def conditioner(self, in_dims: object) -> GaussianConditioner:
        """A :class:`GaussianConditioner` for repeated queries given the dims ``in_dims``."""
        if not hasattr(self, "means_"):
            raise ValueError("this GaussianMixture is not fitted yet: call fit first")
        return GaussianConditioner(self.weights_, self.means_, self.covariances_, in_dims)

    def condition(self, in_dims: object, x: object) -> ConditionalMixture:
        """The mixture over the remaining dims given the values ``x`` of dims ``in_dims``.

        Parameters
        ----------
        in_dims : indices of the conditioning dims (a of them)
        x : (a,) or (M, a) their values

        Returns
        -------
        ConditionalMixture with weights (K,) or (M, K), means (K, b) or (M, K, b), covariances
        (K, b, b) (math.md §2); its ``mean()`` is the GMR expectation.
        """
        return self.conditioner(in_dims)(x)


def select_by_bic(X: object, sample_weight: object = None, k_range: Iterable[int] = range(1, 9),
                  n_init: int = 5, random_state: validation.RandomState = None, *, reg_covar: float = 1e-6,
                  tol: float = 1e-3, max_iter: int = 100
                  ) -> tuple[GaussianMixture, dict[int, float]]:
    """Fit one mixture per K (each the best of ``n_init`` K-means restarts) and keep the one of
    minimum BIC (math.md §1).

    K whose free parameters outnumber the points of positive weight are skipped.

    Parameters
    ----------
    X : (N, d) data; sample_weight : (N,) weights (point counts, see ``GaussianMixture.bic``)
    k_range : candidate component counts
    n_init : restarts per K
    random_state : None, int or Generator; one stream serves all fits, in order of ``k_range``
    reg_covar, tol, max_iter : as for :class:`GaussianMixture`

    Returns
    -------
    best : the fitted mixture of minimum BIC
    table : {K: BIC} of every K tried
    """
    X = validation.float_array(X, "X", ndim=2)
    weights = validation.sample_weight(sample_weight, len(X))
    ks = sorted({validation.count(k, "k_range entries", minimum=1) for k in k_range})
    if not ks:
        raise ValueError("k_range must hold at least one component count")
    n_points = int((weights > 0).sum())
    feasible = [k for k in ks if n_parameters(k, X.shape[1]) <= n_points]
    if not feasible:
        raise ValueError(f"X has {n_points} points of positive weight, fewer than the "
                         f"{n_parameters(ks[0], X.shape[1])} free parameters of the smallest K "
                         f"({ks[0]}) in {X.shape[1]} dimensions")
    rng = validation.random_state(random_state)
    best, table = None, {}
    log_n = float(np.log(weights.sum()))
    for k in feasible:
        model = GaussianMixture(k, reg_covar=reg_covar, tol=tol, max_iter=max_iter,
                                n_init=n_init, random_state=rng).fit(X, weights)
        table[k] = -2.0 * model.log_likelihood_ + model.n_parameters() * log_n
        if best is None or table[k] < table[best.n_components]:
            best = model
    assert best is not None
    return best, table


# -- EM internals ------------------------------------------------------------------------------

def _logsumexp(a: np.ndarray) -> np.ndarray:
    top = a.max(axis=-1)
    return top + np.log(np.exp(a - top[..., None]).sum(axis=-1))


def _precision_cholesky(covariances: np.ndarray) -> np.ndarray:
    try:
        chol = np.linalg.cholesky(covariances)
    except np.linalg.LinAlgError:
        raise ValueError("a component covariance is not positive definite; raise reg_covar "
                         "or give data that is not degenerate") from None
    eye = np.broadcast_to(np.eye(covariances.shape[-1]), covariances.shape)
    return np.swapaxes(np.linalg.solve(chol, eye), 1, 2)


def _log_gaussian(X: np.ndarray, means: np.ndarray, prec_chol: np.ndarray) -> np.ndarray:
    """log N(x_n | mu_k, S_k): (N, K), from the precision Cholesky factors in one product."""
    k, d = means.shape
    stacked = prec_chol.transpose(1, 0, 2).reshape(d, k * d)
    white = (X @ stacked).reshape(len(X), k, d) - np.einsum("kd,kde->ke", means, prec_chol)
    log_det = np.log(np.diagonal(prec_chol, axis1=1, axis2=2)).sum(1)
    return log_det - 0.5 * (d * LOG_2PI + (white * white).sum(-1))


def _m_step(X: np.ndarray, weights: np.ndarray, resp: np.ndarray,
            ridge: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Weighted maximisation step from responsibilities (N, K); returns weights, means, covs."""
    mass = resp * weights[:, None]
    nk = mass.sum(0) + _MIN_MASS
    means = (mass.T @ X) / nk[:, None]
    centred = X[None, :, :] - means[:, None, :]                          # (K, N, d)
    covariances = (np.swapaxes(centred * mass.T[:, :, None], 1, 2) @ centred) / nk[:, None, None]
    covariances += np.diag(ridge)
    return nk / nk.sum(), means, covariances


def _run_em(X: np.ndarray, weights: np.ndarray, start: tuple[np.ndarray, ...],
            ridge: np.ndarray, tol: float, max_iter: int):
    """EM from ``start``; returns (params, n_iter, converged, log_likelihood at params).

    Converged: an iteration changed the mean log-likelihood by less than ``tol`` (the loop then
    stops after that iteration's M-step), or the last M-step did: a warm start at a converged
    model is converged after one iteration, also with ``max_iter`` 1."""
    total = weights.sum()
    params = start
    prec_chol = _precision_cholesky(params[2])
    previous, converged, n_iter = -np.inf, False, 0
    for n_iter in range(1, max_iter + 1):
        log_joint = _log_gaussian(X, params[1], prec_chol) + np.log(params[0])
        log_norm = _logsumexp(log_joint)
        current = float(weights @ log_norm) / total
        params = _m_step(X, weights, np.exp(log_joint - log_norm[:, None]), ridge)
        prec_chol = _precision_cholesky(params[2])
        if abs(current - previous) < tol:
            converged = True
            break
        previous = current
    log_likelihood = float(weights @ _logsumexp(_log_gaussian(X, params[1], prec_chol)
                                                + np.log(params[0])))
    converged = converged or abs(log_likelihood / total - current) < tol
    return params, n_iter, converged, log_likelihood
