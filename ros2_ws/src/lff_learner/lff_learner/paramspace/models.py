"""The seven models of [GB12] Sect. 7 (math.md §6.4): a MultiDonut from a person's failed
attempts, and how each model changes with the robot's own failed trials.

Every model has a naught Gaussian fitted to the attempts ``theta_1 .. theta_S`` (in the order
they were made) with weights ``w_s`` (:mod:`.weights`):

    mu_0 = sum_s w_s theta_s / sum_s w_s,
    S_0  = sum_s w_s (theta_s - mu_0)(theta_s - mu_0)^T / sum_s w_s + diag((f r)^2),

``r`` the parameters' ranges and ``f`` the covariance floor (:attr:`ModelOptions.covariance_floor`,
5 %): a person who never varied a parameter still leaves the robot some room along it, and a
single attempt gives a proper Gaussian. Holes have covariances ``c_k h^2 S_0`` (``h`` =
:attr:`ModelOptions.hole_width`, 0.3: a hole is 0.39 deep at 0.3 naught standard deviations
from its failure, 0.86 at 0.6). The models ([GB12] numbers):

| # | name | weights | mean | holes |
|---|---|---|---|---|
| 1 | ``positive`` | uniform | mu_0 | none |
| 2 | ``fixed`` | uniform | mu_0 | at every attempt, ``c_k = 1`` |
| 3 | ``incremental`` | uniform | mu_0 | as 2, and a hole (``c = 1``) at every failed robot trial |
| 4 | ``growing`` | uniform | mu_0 | as 2; each failed robot trial ``x`` multiplies every hole's ``c_k`` by ``1 + g exp(-q_k(x) / 2)`` (``g`` = :attr:`ModelOptions.growth`, 1: a failure at a hole's centre doubles its covariance), at most up to the naught Gaussian's own (``c_k h^2 <= 1``) |
| 5 | ``weighted_linear``, ``weighted_exponential`` | linear, exponential | mu_0 | none |
| 6 | ``last`` | :attr:`ModelOptions.weights` (linear) | the last attempt ``theta_S`` | none |
| 7 | ``variable`` | :attr:`ModelOptions.weights` (linear) | mu_0 | at every attempt, ``c_k = mean(w) / w_s`` clipped to [1/4, 4] (:attr:`ModelOptions.width_ratio`) |

Model 7's "covariances of the holes scaled to match the weights": a weight says how near
success an attempt is taken to be, so a heavy (late, "less bad") attempt gets a narrow hole
(the robot may search close to it) and a light (early) one a wide hole (its whole neighbourhood
is taken to be bad); the mean scale is about 1, model 2's. Model 6's covariance is model 5's,
about the weighted mean, with only the mean moved. All models are truncated to the task's box.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lff_common import validation

from .multidonut import MultiDonut
from .weights import EXPONENTIAL_SCALE, WEIGHTINGS, attempt_weights

PARAMETER_METHOD = "multidonut"
"""The session method of parameter-space sessions (RunSession ``method``)."""
MODEL_NAMES = ("positive", "fixed", "incremental", "growing", "weighted_linear",
               "weighted_exponential", "last", "variable")
"""The models, in [GB12]'s order."""
PAPER_NUMBER = {"positive": 1, "fixed": 2, "incremental": 3, "growing": 4,
                "weighted_linear": 5, "weighted_exponential": 5, "last": 6, "variable": 7}
"""Each model's number in [GB12] Sect. 7."""
_HOLES_AT_ATTEMPTS = ("fixed", "incremental", "growing", "variable")


@dataclass(frozen=True)
class ModelOptions:
    """The models' settings (module notes); the defaults are the project's.

    Attributes
    ----------
    hole_width : h, a hole's standard deviation over the naught Gaussian's (> 0)
    covariance_floor : f, added to the naught's standard deviation as a fraction of each
        parameter's range (>= 0)
    growth : g of model 4 (>= 0)
    weights : the weighting of models 6 and 7 (``linear`` or ``exponential``)
    width_ratio : model 7's hole scales are clipped to [1 / width_ratio, width_ratio] (>= 1)
    exponential_scale : c of the exponential weights (> 0)
    """

    hole_width: float = 0.3
    covariance_floor: float = 0.05
    growth: float = 1.0
    weights: str = "linear"
    width_ratio: float = 4.0
    exponential_scale: float = EXPONENTIAL_SCALE

    def __post_init__(self) -> None:
        validation.positive(self.hole_width, "hole_width")
        validation.positive(self.covariance_floor, "covariance_floor", allow_zero=True)
        validation.positive(self.growth, "growth", allow_zero=True)
        validation.choice(self.weights, "weights", WEIGHTINGS[1:])
        if validation.real(self.width_ratio, "width_ratio") < 1.0:
            raise ValueError(f"width_ratio must be >= 1, got {self.width_ratio:g}")
        validation.positive(self.exponential_scale, "exponential_scale")


def check_model(name: str) -> str:
    """``name`` if it is a model (:data:`MODEL_NAMES`); ValueError naming them otherwise."""
    if name not in MODEL_NAMES:
        raise ValueError(f"model must be one of {', '.join(MODEL_NAMES)}; got {name!r}")
    return name


class ParameterModel:
    """One of the seven models over a person's attempts, updated by the robot's failures.

    Parameters
    ----------
    name : a model (:data:`MODEL_NAMES`)
    attempts : the person's failed attempts in the order made, shape (S, P), S >= 1
    lower, upper : the task's parameter box, shape (P,) each
    options : the models' settings

    Raises
    ------
    ValueError
        an unknown model, no attempts, attempts outside the box, or shapes that disagree
    """

    def __init__(self, name: str, attempts: np.ndarray, lower: np.ndarray, upper: np.ndarray,
                 options: ModelOptions = ModelOptions()) -> None:
        self.name = check_model(name)
        self.options = options
        self.lower = validation.float_array(lower, "lower", ndim=1)
        p = self.lower.size
        self.upper = validation.float_array(upper, "upper", shape=(p,))
        theta = validation.float_array(attempts, "attempts", shape=(None, p))
        if theta.shape[0] == 0:
            raise ValueError("attempts must hold at least one failed attempt")
        outside = ~np.all((theta >= self.lower) & (theta <= self.upper), axis=1)
        if outside.any():
            raise ValueError(f"attempts: attempt {int(np.argmax(outside)) + 1} lies outside the "
                             "parameter box")
        self.attempts = theta
        self.weights = attempt_weights(theta.shape[0], self.weighting,
                                       options.exponential_scale)
        w = self.weights / self.weights.sum()
        weighted_mean = w @ theta
        diff = theta - weighted_mean
        floor = (options.covariance_floor * (self.upper - self.lower)) ** 2
        self.covariance = np.einsum("s,si,sj->ij", w, diff, diff) + np.diag(floor)
        self.mean = theta[-1].copy() if name == "last" else weighted_mean
        self.hole_centres = theta.copy() if name in _HOLES_AT_ATTEMPTS else np.zeros((0, p))
        if name == "variable":
            ratio = options.width_ratio
            self.hole_scales = np.clip(self.weights.mean() / self.weights, 1.0 / ratio, ratio)
        else:
            self.hole_scales = np.ones(self.hole_centres.shape[0])
        self.robot_failures = np.zeros((0, p))
        self._distribution: MultiDonut | None = None

    @property
    def weighting(self) -> str:
        """The attempts' weighting (module notes)."""
        if self.name in ("weighted_linear", "weighted_exponential"):
            return self.name.split("_")[1]
        return self.options.weights if self.name in ("last", "variable") else "uniform"

    def distribution(self) -> MultiDonut:
        """The current MultiDonut, truncated to the box (built once per change)."""
        if self._distribution is None:
            h2 = self.options.hole_width ** 2
            self._distribution = MultiDonut(
                self.mean, self.covariance, self.hole_centres,
                self.hole_scales[:, None, None] * h2 * self.covariance, self.lower, self.upper)
        return self._distribution

    def observe(self, theta: np.ndarray) -> str:
        """Take in a failed robot trial at ``theta`` (shape (P,)); says what changed.

        Models 3 (a new hole) and 4 (holes widen) change; the others keep their distribution.
        """
        x = validation.float_array(theta, "theta", shape=(self.lower.size,))
        self.robot_failures = np.vstack([self.robot_failures, x])
        if self.name not in ("incremental", "growing"):
            return "unchanged (the model does not learn from the robot's trials)"
        distribution, self._distribution = self.distribution(), None
        if self.name == "incremental":
            self.hole_centres = np.vstack([self.hole_centres, x])
            self.hole_scales = np.append(self.hole_scales, 1.0)
            return f"a hole at the failure ({self.hole_centres.shape[0]} holes)"
        widest = 1.0 / self.options.hole_width ** 2  # c h^2 <= 1: no wider than the naught
        q = distribution.hole_distances(x)
        self.hole_scales = np.minimum(
            self.hole_scales * (1.0 + self.options.growth * np.exp(-0.5 * q)), widest)
        return (f"holes widened: scales {self.hole_scales.min():.2f} .. "
                f"{self.hole_scales.max():.2f}")
