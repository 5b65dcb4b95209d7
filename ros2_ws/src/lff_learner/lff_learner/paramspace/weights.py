"""Weights of a person's attempts under "the human improves over time" ([GB12] Sect. 7).

[GB12] weighs later attempts as "less bad" than earlier ones, "linear or exponential", without
formulas. This project's (math.md §6.4), for attempts s = 1 .. S in the order they were made:

- ``uniform``: ``w_s = 1`` (no improvement assumed: models 1-4);
- ``linear``: ``w_s = s / S``, from 1/S for the first attempt to 1 for the last;
- ``exponential``: ``w_s = exp(-(S - s) / (c S))``, ``c`` = :data:`EXPONENTIAL_SCALE`: the weight
  falls by e every quarter of the attempts counted back from the last, so the last quarter
  carries most of it whatever S is.
"""
from __future__ import annotations

import numpy as np

from lff_common import validation

WEIGHTINGS = ("uniform", "linear", "exponential")
EXPONENTIAL_SCALE = 0.25
"""c of the exponential weights, a fraction of the number of attempts."""


def attempt_weights(n: int, weighting: str, scale: float = EXPONENTIAL_SCALE) -> np.ndarray:
    """The weights of ``n`` attempts in order (module notes), shape (n,), largest 1.

    Raises
    ------
    ValueError
        n < 1, an unknown weighting, or a scale that is not positive
    """
    count = validation.count(n, "n", minimum=1)
    validation.choice(weighting, "weighting", WEIGHTINGS)
    c = validation.positive(scale, "scale")
    s = np.arange(1, count + 1, dtype=float)
    if weighting == "uniform":
        return np.ones(count)
    if weighting == "linear":
        return s / count
    return np.exp(-(count - s) / (c * count))
