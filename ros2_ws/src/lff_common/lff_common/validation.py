"""Boundary checks, one vocabulary for every package: each takes ``(value, name, ...)``, returns
the value in its checked form and raises ``ValueError`` naming the argument and what it expects.

Library functions validate their inputs with these, so bad input fails at the boundary with a
message a user can act on, instead of turning into NaN three calls later.
"""
from __future__ import annotations

import math
from collections.abc import Iterable
from typing import Any, Union

import numpy as np

#: What a seeded function accepts: None (fresh entropy), an int seed or a Generator.
RandomState = Union[None, int, np.random.Generator]


def real(value: Any, name: str) -> float:
    """``value`` as a finite float (bools and strings are rejected)."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.number)):
        raise ValueError(f"{name} must be a real number, got {value!r}")
    number = float(value)
    if not math.isfinite(number):
        raise ValueError(f"{name} must be finite, got {number}")
    return number


def positive(value: Any, name: str, *, allow_zero: bool = False) -> float:
    """``value`` as a finite float > 0 (>= 0 with ``allow_zero``)."""
    number = real(value, name)
    if number < 0.0 or (number == 0.0 and not allow_zero):
        raise ValueError(f"{name} must be {'>= 0' if allow_zero else '> 0'}, got {number:g}")
    return number


def bounded(value: Any, name: str, low: float, high: float) -> float:
    """``value`` as a finite float in [low, high]."""
    number = real(value, name)
    if not low <= number <= high:
        raise ValueError(f"{name} must be in [{low:g}, {high:g}], got {number:g}")
    return number


def unit_interval_or_nan(value: Any, name: str) -> float:
    """``value`` as a float in [0, 1], or NaN for "unknown"."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.number)):
        raise ValueError(f"{name} must be a number in [0, 1] or NaN, got {value!r}")
    number = float(value)
    if not (math.isnan(number) or 0.0 <= number <= 1.0):
        raise ValueError(f"{name} must be in [0, 1] or NaN (unknown), got {number}")
    return number


def count(value: Any, name: str, *, minimum: int = 0, maximum: int | None = None) -> int:
    """``value`` as an int in [minimum, maximum] (bools are rejected)."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise ValueError(f"{name} must be an integer, got {value!r}")
    if value < minimum:
        raise ValueError(f"{name} must be >= {minimum}, got {value}")
    if maximum is not None and value > maximum:
        raise ValueError(f"{name} must be <= {maximum}, got {value}")
    return int(value)


def flag(value: Any, name: str) -> bool:
    """``value`` as a bool (Python or numpy bool only: 0/1 and strings are rejected)."""
    if not isinstance(value, (bool, np.bool_)):
        raise ValueError(f"{name} must be a bool (true or false), got {value!r}")
    return bool(value)


def text(value: Any, name: str, *, allow_empty: bool = True) -> str:
    """``value`` as a str."""
    if not isinstance(value, str):
        raise ValueError(f"{name} must be a string, got {value!r}")
    if not allow_empty and not value:
        raise ValueError(f"{name} must not be empty")
    return value


def choice(value: Any, name: str, allowed: Iterable[Any]) -> Any:
    """``value`` if it is one of ``allowed``."""
    options = tuple(allowed)
    if value not in options:
        raise ValueError(f"{name} must be one of {', '.join(map(str, options))}; got {value!r}")
    return value


def names(value: Iterable[Any], name: str, *, allow_empty: bool = False) -> tuple[str, ...]:
    """``value`` as a tuple of distinct, non-empty strings (non-empty unless ``allow_empty``)."""
    if isinstance(value, str):
        raise ValueError(f"{name} must be a sequence of names, not the single string {value!r}")
    try:
        items = tuple(value)
    except TypeError:
        raise ValueError(f"{name} must be a sequence of names, got {value!r}") from None
    if not items and not allow_empty:
        raise ValueError(f"{name} must name at least one item")
    for item in items:
        text(item, f"each entry of {name}", allow_empty=False)
    duplicates = sorted({item for item in items if items.count(item) > 1})
    if duplicates:
        raise ValueError(f"{name} must not repeat names, got {', '.join(duplicates)} twice")
    return items


def float_array(value: Any, name: str, *, ndim: int | None = None,
                shape: tuple[int | None, ...] | None = None, columns: int | None = None,
                finite: bool = True) -> np.ndarray:
    """``value`` as a float64 array, checked for dimensions, shape and finiteness.

    Parameters
    ----------
    value : array-like
    name : argument name used in the error message
    ndim : required number of dimensions (None: any; implied by ``shape``)
    shape : required shape; None entries match any length
    columns : required size of the last axis (e.g. 3 for positions)
    finite : reject NaN and infinities
    """
    try:
        array = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be an array of numbers, got {type(value).__name__}: "
                         f"{exc}") from None
    if shape is not None:
        ndim = len(shape)
    if ndim is not None and array.ndim != ndim:
        raise ValueError(f"{name} must have {ndim} dimension(s), got shape {array.shape}")
    if shape is not None:
        for axis, (got, want) in enumerate(zip(array.shape, shape)):
            if want is not None and got != want:
                raise ValueError(f"{name} must have shape {_shape_text(shape)}, got "
                                 f"{array.shape} (axis {axis})")
    if columns is not None and (array.ndim == 0 or array.shape[-1] != columns):
        raise ValueError(f"{name} must have {columns} columns, got shape {array.shape}")
    if finite and not np.isfinite(array).all():
        bad = np.argwhere(~np.isfinite(array))[0]
        raise ValueError(f"{name} must be finite (no NaN or infinite values), got "
                         f"{array[tuple(bad)]} at index {tuple(int(i) for i in bad)}")
    return array


def sample_weight(value: Any, n_samples: int, name: str = "sample_weight") -> np.ndarray:
    """Non-negative finite weights of shape (n_samples,), not all zero; ``None`` gives ones."""
    if value is None:
        return np.ones(n_samples)
    weights = float_array(value, name, shape=(n_samples,))
    if (weights < 0).any():
        raise ValueError(f"{name} must be non-negative, got minimum {weights.min():g}")
    if not weights.sum() > 0:
        raise ValueError(f"{name} must not be all zero")
    return weights


def random_state(value: RandomState, name: str = "random_state") -> np.random.Generator:
    """A numpy Generator from ``None`` (fresh entropy), an int seed >= 0 or a Generator.

    A Generator is returned as is (not copied), so successive calls consume its stream.
    """
    if isinstance(value, np.random.Generator):
        return value
    if value is None:
        return np.random.default_rng()
    if isinstance(value, (int, np.integer)) and not isinstance(value, (bool, np.bool_)):
        if value < 0:
            raise ValueError(f"{name} must be a non-negative int seed, got {value}")
        return np.random.default_rng(int(value))
    raise ValueError(f"{name} must be None, an int seed or a numpy Generator, "
                     f"got {type(value).__name__}")


def _shape_text(shape: tuple[int | None, ...]) -> str:
    inner = ", ".join("n" if s is None else str(s) for s in shape)
    return f"({inner},)" if len(shape) == 1 else f"({inner})"
