"""Velocity policies over a fitted state-velocity GMM, all with one call shape:

    velocity, info = policy.velocity(state, previous=None)

``state`` (D,) joint positions and ``velocity`` (D,) joint velocities are in physical units;
``previous`` is the policy's previous answer (None: first step of a trajectory); ``info`` holds
the GMR mean velocity, the exploration eps and the optimiser's iteration count.

- :class:`MeanPolicy`: the GMR expectation E~[v | xi] ([GB12] Eq. 4), learning from success.
- :class:`DonutPolicy`: a maximum of the Donut Mixture Model ([GB12] Eq. 16) with exploration from the
  conditional variance, found by BFGS with Start Check and Multi-way search ([MRM13]) or by gradient
  ascent ([GB12]), warm-started from the previous answer.
- :class:`BalancedMeanPolicy`: alpha E~[v | xi, theta+] + (1 - alpha) E~[v | xi, theta-]
  ([GB11] Eq. 9).

The GMMs live in standardised units (:mod:`lff_learner.scaling`): eps and the DMM maximisation are
computed there and only the answer is mapped back. A :class:`VelocityField` holds everything that
does not depend on the state, so a query costs a few small array operations, and every later
step of a DMM trajectory (a local ascent from the previous answer) is one compiled call
(:func:`lff_learner.kernels.dmm_step`).

First step (``first_step``): ``"random"`` draws the first velocity of a trajectory from the DMM
itself ([GB12] Algorithm 1, rejection sampling: :meth:`~lff_learner.donut.DonutFamily.sample`)
and ascends locally from the draw, so the draw chooses the maximum (the basin) the trajectory
follows and trials on one model differ; ``"mean"`` ([GB11]) starts at E~.

When Multi-way search runs (``multiway``): ``"first"`` (the default) starts the first step of a
trajectory that starts at the mean from every component's conditional mean as well and keeps the
best maximum (after a random first step it would only undo the draw); later steps ascend locally
from the previous answer. [GB11] warns that jumping between global maxima
from one step to the next makes jerky, unsafe velocities; the local, warm-started ascent keeps the
trajectory on one smooth branch. ``"always"`` searches globally at every step, ``"never"`` only
ascends from the first guess.

Start Check (``start_check``) applies to fresh starts (the first guess of a trajectory and the
Multi-way starts), not to the warm start: a warm start whose gradient vanishes is the previous
maximum and stays. A fresh start from which the optimiser would not move (the increase its first
step promises is below ``ftol``: a donut centre, where the gradient vanishes by symmetry) gets
two extra starts, one each way along the principal axis of the conditional covariance, at
max(lambda(eps), 1) standard deviations; all are ascended and the best kept.
"""
from __future__ import annotations

from dataclasses import asdict, dataclass, fields
from typing import Any, Mapping, NamedTuple, Protocol, Sequence

import numpy as np

from . import kernels
from .conditional import mixture_moments
from .dmm import EXPLORATION_NORMS, DonutMixture, component_log_norms, exploration
from .donut import GAMMA, LAMBDA_MAX, DonutFamily, donut_width
from .gmm import GaussianMixture
from .optimize import Maxima
from .power import N_BEST, SIGMA_FLOOR
from .scaling import Standardizer
from lff_common import validation

OPTIMIZERS = ("bfgs", "gradient")
FIRST_STEPS = ("mean", "random")
MULTIWAY = ("first", "always", "never")
# The inverse of minus the Hessian at a donut's peak is about this many conditional variances
# (the 1-D peak curvature stays within 0.2..0.9 per variance for eps in [0.05, 1]): BFGS's first
# step is then close to a Newton step.
BFGS_METRIC_SCALE = 2.0
# The warm metric of a compiled search that is not warm (kernels.dmm_ascend).
_NO_METRIC = np.empty((0, 0))


@dataclass(frozen=True)
class PolicyOptions:
    """Parameters of the velocity policies (validated on construction).

    Attributes
    ----------
    lambda_max : lambda*, the donut width at eps = 1 [conditional standard deviations]
    exploration_norm : norm of the conditional variance behind eps: "max_eig" | "frobenius" |
        "trace"
    optimizer : "bfgs" ([MRM13]) or "gradient" (plain gradient ascent, [GB12])
    first_step : first guess of a trajectory: "mean" (E~, [GB11]) or "random" (a draw from the
        DMM itself, [GB12] Algorithm 1: :meth:`~lff_learner.donut.DonutFamily.sample`)
    multiway : when Multi-way search runs: "first" (the first step, when it starts at the
        mean) | "always" | "never" (see the module notes)
    start_check : add moved starts next to fresh starts the optimiser would not leave ([MRM13])
    alpha : Balanced Mean mixing ratio in [0, 1] (weight of the first class)
    gamma : donut gamma > 1
    exploration : None (eps from the conditional variance) or a fixed eps in [0, 1]
    ftol : optimiser tolerance on the increase of log P_DMM its next step promises [nats]: the
        search stops once the density is within this fraction of a local maximum (1e-4: 0.01 %);
        the next control step continues the ascent from there. Flat-topped peaks (small eps) and
        the ring of maxima a donut has for D > 1 make tighter values cost iterations for
        velocity changes nobody can measure
    max_iter : optimiser iteration cap (250 as in [MRM13] Table I)
    learning_rate : gradient-ascent step, in units of the conditional covariance
    power_best : PoWER: the attempts its importance sampling keeps
        (:data:`~lff_learner.power.N_BEST`)
    power_sigma_floor : PoWER: the smallest exploration standard deviation of each parameter
        [standardised units] (:data:`~lff_learner.power.SIGMA_FLOOR`)
    """

    lambda_max: float = LAMBDA_MAX
    exploration_norm: str = "max_eig"
    optimizer: str = "bfgs"
    first_step: str = "mean"
    multiway: str = "first"
    start_check: bool = True
    alpha: float = 0.5
    gamma: float = GAMMA
    exploration: float | None = None
    ftol: float = 1e-4
    max_iter: int = 250
    learning_rate: float = 0.1
    power_best: int = N_BEST
    power_sigma_floor: float = SIGMA_FLOOR

    def __post_init__(self) -> None:
        validation.positive(self.lambda_max, "lambda_max")
        validation.choice(self.exploration_norm, "exploration_norm", EXPLORATION_NORMS)
        validation.choice(self.optimizer, "optimizer", OPTIMIZERS)
        validation.choice(self.first_step, "first_step", FIRST_STEPS)
        validation.choice(self.multiway, "multiway", MULTIWAY)
        if not isinstance(self.start_check, (bool, np.bool_)):
            raise ValueError(f"start_check must be a bool, got {self.start_check!r}")
        if not 0.0 <= validation.positive(self.alpha, "alpha", allow_zero=True) <= 1.0:
            raise ValueError(f"alpha must be in [0, 1], got {self.alpha!r}")
        if validation.positive(self.gamma, "gamma") <= 1.0:
            raise ValueError(f"gamma must be > 1, got {self.gamma!r}")
        if self.exploration is not None and not (
                0.0 <= validation.positive(self.exploration, "exploration", allow_zero=True) <= 1.0):
            raise ValueError(f"exploration must be None or in [0, 1], got {self.exploration!r}")
        validation.positive(self.ftol, "ftol")
        validation.count(self.max_iter, "max_iter", minimum=1)
        validation.positive(self.learning_rate, "learning_rate")
        validation.count(self.power_best, "power_best", minimum=1)
        validation.positive(self.power_sigma_floor, "power_sigma_floor")

    def to_dict(self) -> dict[str, Any]:
        """Plain JSON-ready values."""
        return asdict(self)

    @classmethod
    def from_dict(cls, values: Mapping[str, Any]) -> "PolicyOptions":
        """Options from a mapping; unknown keys raise ValueError naming them."""
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(values) - known)
        if unknown:
            raise ValueError(f"unknown policy option(s) {', '.join(unknown)}; known: "
                             f"{', '.join(sorted(known))}")
        return cls(**dict(values))


@dataclass(frozen=True)
class PolicyInfo:
    """What a velocity query found besides the velocity.

    Attributes
    ----------
    mean_velocity : (D,) GMR expectation E~[v | xi] [physical units/s]
    exploration : eps in [0, 1] from the conditional variance (math.md §4)
    iterations : optimiser iterations spent (0 for the mean policies; for a batched Multi-way
        search the lock-step count, that of the slowest start)
    """

    mean_velocity: np.ndarray
    exploration: float
    iterations: int


@dataclass(frozen=True)
class DonutSearch:
    """One maximisation of P_DMM from chosen starts (:meth:`DonutPolicy.maximize`).

    Attributes
    ----------
    dmm : the DMM at the state, in standardised velocity units (``log_density_and_grad``)
    exploration : eps at the state
    starts : (S', D) every start ascended, standardised: the given ones, then the Multi-way
        starts, then those Start Check added
    maxima : where each start ended (standardised), the lock-step iteration count
    """

    dmm: DonutMixture
    exploration: float
    starts: np.ndarray
    maxima: Maxima


@dataclass(frozen=True)
class _Query:
    """What one state gives the DMM search (standardised units)."""

    dmm: DonutMixture                # its radii are the donut's at ``eps``
    conditional: "FieldQuery"
    eps: float


class FieldQuery(NamedTuple):
    """The state-velocity GMM conditioned on one state (standardised velocity units).

    Attributes
    ----------
    log_rho, rho : (K,) log rho~ and rho~
    means : (K, D) mu~
    mean : (D,) E~ ([GB12] Eq. 4)
    variance : (D, D) V~
    spread : (D, D) sum_k rho~_k S~_k, the typical spread of one component at this state
    """

    log_rho: np.ndarray
    rho: np.ndarray
    means: np.ndarray
    mean: np.ndarray
    variance: np.ndarray
    spread: np.ndarray


class VelocityPolicy(Protocol):
    """The call shape every policy shares."""

    def velocity(self, state: object, previous: object = None) -> tuple[np.ndarray, PolicyInfo]:
        ...


class VelocityField:
    """A state-velocity GMM (standardised units) and its scaler, prepared for velocity queries.

    Parameters
    ----------
    mixture : fitted GaussianMixture over [xi, xidot] standardised, d = 2D
    scaler : the Standardizer that maps physical [xi, xidot] to the mixture's units
    """

    def __init__(self, mixture: GaussianMixture, scaler: Standardizer) -> None:
        d = mixture.n_features_in_
        if d % 2 or len(scaler.mean_) != d:
            raise ValueError(f"mixture and scaler must cover [state, velocity] of equal sizes; "
                             f"got a {d}-dimensional mixture and a {len(scaler.mean_)}-dimensional "
                             "scaler")
        n = d // 2
        self.n_dims = n
        self.conditioner = mixture.conditioner(np.arange(n))
        self.covariances = kernels.as_array(self.conditioner.covariances)
        self.precisions, self.log_norms = component_log_norms(self.covariances)
        self.state_mean, self.state_scale = scaler.mean_[:n], scaler.scale_[:n]
        self.velocity_mean, self.velocity_scale = scaler.mean_[n:], scaler.scale_[n:]
        # What the compiled queries take (:func:`lff_learner.kernels.field_query`).
        self.params = tuple(kernels.as_array(a) for a in (
            self.state_mean, self.state_scale, *self.conditioner.params, self.covariances,
            self.log_norms, self.precisions, self.velocity_mean, self.velocity_scale))

    def query(self, state: np.ndarray) -> FieldQuery:
        """The conditional mixture at a validated physical (D,) state (standardised velocity
        units)."""
        return FieldQuery(*kernels.field_query(self.params, kernels.as_array(state)))

    def to_physical(self, z: np.ndarray) -> np.ndarray:
        return z * self.velocity_scale + self.velocity_mean

    def to_standardised(self, velocity: np.ndarray) -> np.ndarray:
        return (velocity - self.velocity_mean) / self.velocity_scale


def _equal(value: object, array: np.ndarray) -> bool:
    """np.array_equal(value, array), in a quarter of its time for an array ``value`` (this runs
    at control rate)."""
    if type(value) is np.ndarray:
        return value.shape == array.shape and bool((value == array).all())
    return np.array_equal(value, array)


def _check_vector(value: object, name: str, n: int) -> np.ndarray:
    return validation.float_array(value, name, shape=(n,))


def _exploration(options: PolicyOptions, variance: np.ndarray) -> float:
    if options.exploration is not None:
        return float(options.exploration)
    return exploration(variance, options.exploration_norm)


class MeanPolicy:
    """The GMR expectation E~[v | xi] ([GB12] Eq. 4): the learning-from-success baseline.

    ``previous`` is validated and otherwise unused.
    """

    def __init__(self, field: VelocityField, options: PolicyOptions | None = None) -> None:
        self.field = field
        self.options = options or PolicyOptions()

    def velocity(self, state: object, previous: object = None) -> tuple[np.ndarray, PolicyInfo]:
        n = self.field.n_dims
        state = _check_vector(state, "state", n)
        if previous is not None:
            _check_vector(previous, "previous", n)
        query = self.field.query(state)
        velocity = self.field.to_physical(query.mean)
        return velocity, PolicyInfo(velocity, _exploration(self.options, query.variance), 0)


class DonutPolicy:
    """A maximum of the Donut Mixture Model P_DMM(v | xi) ([GB12] Eq. 16, math.md §4).

    Parameters
    ----------
    field : the prepared state-velocity GMM
    options : policy options (defaults: BFGS, Start Check, Multi-way on the first step, first
        guess at the mean, eps from the largest eigenvalue of V~)
    random_state : None, int or Generator for the ``first_step="random"`` draws

    Notes
    -----
    Warm start: when ``previous`` is this policy's own last answer, the search starts from the
    linear extrapolation of its last two answers (a predictor along the smooth path of maxima as
    the state moves), with BFGS's last estimate of the curvature; otherwise from ``previous``
    itself. Either way it is a local ascent in the basin of the previous answer, so the memory
    only saves iterations. A policy serves one trajectory at a time: create one per concurrent
    trajectory, or save its :attr:`warm_start` and :meth:`resume` it to try the next state of a
    trajectory more than once.

    The options are fixed at construction (the donut family and the compiled step's settings
    are derived from them): a policy with other options is another policy.
    """

    def __init__(self, field: VelocityField, options: PolicyOptions | None = None,
                 random_state: validation.RandomState = None) -> None:
        self.field = field
        self._options = o = options or PolicyOptions()
        self.family = DonutFamily(field.n_dims, o.gamma, o.lambda_max)
        self._rng = validation.random_state(random_state)
        # The options as the compiled step takes them (:func:`lff_learner.kernels.dmm_step`).
        self._settings = (EXPLORATION_NORMS.index(o.exploration_norm),
                          -1.0 if o.exploration is None else float(o.exploration),
                          OPTIMIZERS.index(o.optimizer), BFGS_METRIC_SCALE, float(o.ftol),
                          int(o.max_iter), float(o.learning_rate))
        # (last answer [physical], last answer, the one before or None [standardised], metric)
        self._memory: tuple[np.ndarray, np.ndarray, np.ndarray | None, np.ndarray] | None = None

    @property
    def options(self) -> PolicyOptions:
        """The policy's options (read-only)."""
        return self._options

    def velocity(self, state: object, previous: object = None) -> tuple[np.ndarray, PolicyInfo]:
        field, options = self.field, self._options
        n = field.n_dims
        state = _check_vector(state, "state", n)
        if previous is not None and options.multiway != "always":
            return self._step(state, previous)
        query = self._query(state)
        fresh = previous is None
        own, warm_metric = None, _NO_METRIC
        if fresh:
            q = query.conditional
            first = q.mean if options.first_step == "mean" else self.family.sample(
                q.rho, q.means, field.conditioner.cond_cholesky, query.dmm.r_a, query.dmm.r_b,
                self._rng)
        else:
            first, own = self._first_guess(previous)
            if own is not None:
                warm_metric = self._memory[3]
        # A random first step picks the basin the trajectory ascends in ([GB12] Algorithm 1);
        # a Multi-way search from it would only find the best maximum again.
        multiway = options.multiway == "always" or (options.multiway == "first" and fresh
                                                    and options.first_step == "mean")
        _, found = self._ascend(query, first[None, :], multiway, fresh, warm_metric)
        best = found.best()
        answer = found.x[best]
        velocity = field.to_physical(answer)
        # A copy: the caller may change the returned array before passing it back.
        self._memory = (velocity.copy(), answer, own, found.inverse_hessian[best])
        return velocity, PolicyInfo(field.to_physical(query.conditional.mean), query.eps,
                                    found.iterations)

    def _first_guess(self, previous: object) -> tuple[np.ndarray, np.ndarray | None]:
        """The warm start from ``previous`` (standardised) and, when it is this policy's own
        last answer, that answer (else None)."""
        memory = self._memory
        if memory is not None and _equal(previous, memory[0]):
            own = memory[1]
            return (own if memory[2] is None else 2.0 * own - memory[2]), own
        n = self.field.n_dims
        return self.field.to_standardised(_check_vector(previous, "previous", n)), None

    def _step(self, state: np.ndarray, previous: object) -> tuple[np.ndarray, PolicyInfo]:
        """A warm-started local ascent, in one compiled call (:func:`kernels.dmm_step`)."""
        first, own = self._first_guess(previous)
        warm = own is not None
        answer, velocity, mean, eps, iterations, metric = kernels.dmm_step(
            self.field.params, self.family.params, self._settings, kernels.as_array(state),
            kernels.as_array(first), kernels.as_array(self._memory[3]) if warm else _NO_METRIC)
        self._memory = (velocity.copy(), answer, own, metric)
        return velocity, PolicyInfo(mean, eps, iterations)

    @property
    def warm_start(self) -> object:
        """The memory of the last answer the next call may warm-start from (opaque; None before
        the first call), for :meth:`resume`."""
        return self._memory

    def resume(self, warm_start: object) -> None:
        """Go on from a saved :attr:`warm_start`, as if the last call had been the one that left
        it (None: as if no call had been made)."""
        self._memory = warm_start  # type: ignore[assignment]

    def maximize(self, state: object, starts: object) -> DonutSearch:
        """Ascend P_DMM(v | state) from chosen fresh starts, with this policy's optimiser, Start
        Check and, unless ``multiway`` is ``"never"``, the components' conditional means added
        (the search of a trajectory's first step, from starts the caller picks: how the
        optimiser study of [MRM13] Tables I-III drives it). The policy's memory is untouched.

        Parameters
        ----------
        state : (D,) joint positions [rad]
        starts : (S, D) first guesses of the velocity [rad/s]

        Returns
        -------
        DonutSearch : the DMM at this state, every start ascended and where each ended
        """
        n = self.field.n_dims
        state = _check_vector(state, "state", n)
        starts = validation.float_array(starts, "starts", shape=(None, n))
        if not len(starts):
            raise ValueError("starts must hold at least one velocity, got none")
        query = self._query(state)
        ascended, found = self._ascend(query, self.field.to_standardised(starts),
                                       self.options.multiway != "never", True, _NO_METRIC)
        return DonutSearch(query.dmm, query.eps, ascended, found)

    def _query(self, state: np.ndarray) -> "_Query":
        field, settings = self.field, self._settings
        *q, eps, r_a, r_b, params = kernels.dmm_query(field.params, self.family.params,
                                                      settings[0], settings[1],
                                                      kernels.as_array(state))
        q = FieldQuery(*q)
        dmm = DonutMixture(params[0], q.means, field.precisions, self.family, r_a, r_b)
        return _Query(dmm, q, eps)

    def _ascend(self, query: "_Query", starts: np.ndarray, multiway: bool, fresh: bool,
                warm_metric: np.ndarray) -> tuple[np.ndarray, Maxima]:
        """Ascend from ``starts`` (S, D) standardised (Start Check leaves the first alone unless
        ``fresh``; ``warm_metric`` its metric, or empty); returns every start ascended (after
        Multi-way and Start Check) and the maxima, in one compiled call
        (:func:`kernels.dmm_ascend`)."""
        dmm, conditional = query.dmm, query.conditional
        reach = max(donut_width(self.field.n_dims, dmm.r_a, dmm.r_b, self._options.gamma), 1.0)
        ascended, x, value, gradient, iterations, metrics = kernels.dmm_ascend(
            dmm.objective[1], conditional.means, conditional.spread, reach, self._settings,
            kernels.as_array(starts), multiway, self._options.start_check, fresh,
            kernels.as_array(warm_metric))
        return ascended, Maxima(x, value, gradient, int(iterations), metrics)


class BalancedMeanPolicy:
    """alpha E~[v | xi, theta+] + (1 - alpha) E~[v | xi, theta-] over two class models ([GB11] Eq. 9).

    Parameters
    ----------
    fields : the two classes' prepared GMMs (same scaler), first class weighted by alpha
    class_weights : (2,) total data weight behind each class; the info's mean velocity and eps are
        those of the pooled model (the two class mixtures weighted by their data), i.e. what
        learning from success on all the data would do
    options : alpha and exploration_norm are used
    """

    def __init__(self, fields: Sequence[VelocityField], class_weights: Sequence[float],
                 options: PolicyOptions | None = None) -> None:
        if len(fields) != 2 or fields[0].n_dims != fields[1].n_dims:
            raise ValueError("fields must be two VelocityFields of the same dimension")
        weights = validation.float_array(class_weights, "class_weights", shape=(2,))
        if (weights <= 0).any():
            raise ValueError("class_weights must be positive")
        self.fields = tuple(fields)
        self.options = options or PolicyOptions()
        self._pool = weights / weights.sum()
        self._mix = np.array([self.options.alpha, 1.0 - self.options.alpha])

    def velocity(self, state: object, previous: object = None) -> tuple[np.ndarray, PolicyInfo]:
        n = self.fields[0].n_dims
        state = _check_vector(state, "state", n)
        if previous is not None:
            _check_vector(previous, "previous", n)
        queries = [field.query(state) for field in self.fields]
        class_means = np.stack([q.mean for q in queries])
        class_vars = np.stack([q.variance for q in queries])
        pooled_mean, pooled_var = mixture_moments(self._pool, class_means, class_vars)
        to_physical = self.fields[0].to_physical
        velocity = to_physical(self._mix @ class_means)
        eps = _exploration(self.options, pooled_var)
        return velocity, PolicyInfo(to_physical(pooled_mean), eps, 0)
