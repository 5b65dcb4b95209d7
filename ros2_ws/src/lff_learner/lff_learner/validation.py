"""Boundary checks shared by the learning library: arrays, weights and random generators.

Every public function of the library validates its inputs with these helpers, so bad input raises
a ``ValueError`` that names the argument and the expected value instead of yielding NaN later.
"""
from __future__ import annotations

from typing import Union

import numpy as np

RandomState = Union[None, int, np.random.Generator]


def check_random_state(random_state: RandomState,
                       name: str = "random_state") -> np.random.Generator:
    """A numpy Generator from ``None`` (fresh entropy), an int seed or an existing Generator.

    A Generator is returned as is (not copied), so successive calls consume its stream.
    """
    if isinstance(random_state, np.random.Generator):
        return random_state
    if random_state is None:
        return np.random.default_rng()
    if isinstance(random_state, (int, np.integer)) and not isinstance(random_state, bool):
        if random_state < 0:
            raise ValueError(f"{name} must be a non-negative int seed, got {random_state}")
        return np.random.default_rng(int(random_state))
    raise ValueError(f"{name} must be None, an int seed or a numpy Generator, "
                     f"got {type(random_state).__name__}")


def as_finite_array(value: object, name: str, *, ndim: int | None = None,
                    shape: tuple[int | None, ...] | None = None) -> np.ndarray:
    """``value`` as a float64 array, checked for dimension count, shape and finiteness.

    Parameters
    ----------
    value : array-like
    name : argument name used in error messages
    ndim : required number of dimensions (None: any)
    shape : required shape; None entries match any length (implies ``ndim``)
    """
    try:
        array = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be an array of numbers: {exc}") from None
    if shape is not None:
        ndim = len(shape)
    if ndim is not None and array.ndim != ndim:
        raise ValueError(f"{name} must have {ndim} dimension(s), got shape {array.shape}")
    if shape is not None:
        for axis, (got, want) in enumerate(zip(array.shape, shape)):
            if want is not None and got != want:
                raise ValueError(f"{name} must have shape {_shape_text(shape)}, got {array.shape} "
                                 f"(axis {axis})")
    if not np.isfinite(array).all():
        raise ValueError(f"{name} contains NaN or infinite values")
    return array


def check_sample_weight(sample_weight: object, n_samples: int,
                        name: str = "sample_weight") -> np.ndarray:
    """Non-negative finite weights of shape (n_samples,), not all zero; ``None`` gives ones."""
    if sample_weight is None:
        return np.ones(n_samples)
    weights = as_finite_array(sample_weight, name, shape=(n_samples,))
    if (weights < 0).any():
        raise ValueError(f"{name} must be non-negative, got minimum {weights.min():g}")
    if not weights.sum() > 0:
        raise ValueError(f"{name} must not be all zero")
    return weights


def check_choice(value: object, name: str, choices: tuple[str, ...]) -> str:
    """``value`` when it is one of ``choices``."""
    if value not in choices:
        raise ValueError(f"{name} must be one of {', '.join(map(repr, choices))}; got {value!r}")
    return str(value)


def check_positive(value: object, name: str, *, allow_zero: bool = False) -> float:
    """``value`` as a finite float, > 0 (or >= 0 with ``allow_zero``)."""
    try:
        number = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number, got {value!r}") from None
    if not np.isfinite(number) or number < 0 or (number == 0 and not allow_zero):
        bound = ">= 0" if allow_zero else "> 0"
        raise ValueError(f"{name} must be a finite number {bound}, got {value!r}")
    return number


def check_count(value: object, name: str, minimum: int = 1) -> int:
    """``value`` as an int >= ``minimum``."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < minimum:
        raise ValueError(f"{name} must be an int >= {minimum}, got {value!r}")
    return int(value)


def _shape_text(shape: tuple[int | None, ...]) -> str:
    inner = ", ".join("n" if s is None else str(s) for s in shape)
    return f"({inner},)" if len(shape) == 1 else f"({inner})"
