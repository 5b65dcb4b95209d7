"""Argument checks shared by the library: each raises ValueError naming the argument."""
from __future__ import annotations

import math
from collections.abc import Iterable
from typing import Any

import numpy as np


def float_array(value: Any, name: str, *, ndim: int, finite: bool = True,
                columns: int | None = None) -> np.ndarray:
    """``value`` as a float64 array of ``ndim`` dimensions.

    Parameters
    ----------
    value : array-like
    name : argument name used in the error message
    ndim : required number of dimensions
    finite : reject NaN and infinities
    columns : required size of the last axis (e.g. 3 for positions), None for any

    Raises
    ------
    ValueError
        wrong dimensions, wrong last-axis size, non-numeric or (with ``finite``) non-finite values
    """
    try:
        array = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be numeric, got {type(value).__name__}: {exc}") from None
    if array.ndim != ndim:
        raise ValueError(f"{name} must have {ndim} dimension(s), got shape {array.shape}")
    if columns is not None and array.shape[-1] != columns:
        raise ValueError(f"{name} must have {columns} columns, got shape {array.shape}")
    if finite and not np.all(np.isfinite(array)):
        bad = np.argwhere(~np.isfinite(array))[0]
        raise ValueError(f"{name} must be finite, got {array[tuple(bad)]} at index {tuple(bad)}")
    return array


def positive(value: Any, name: str) -> float:
    """``value`` as a finite float > 0."""
    number = real(value, name)
    if number <= 0.0:
        raise ValueError(f"{name} must be > 0, got {number}")
    return number


def real(value: Any, name: str) -> float:
    """``value`` as a finite float (bools are rejected)."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.number)):
        raise ValueError(f"{name} must be a real number, got {value!r}")
    number = float(value)
    if not math.isfinite(number):
        raise ValueError(f"{name} must be finite, got {number}")
    return number


def unit_interval_or_nan(value: Any, name: str) -> float:
    """``value`` as a float in [0, 1], or NaN for "unknown"."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.number)):
        raise ValueError(f"{name} must be a number in [0, 1] or NaN, got {value!r}")
    number = float(value)
    if not (math.isnan(number) or 0.0 <= number <= 1.0):
        raise ValueError(f"{name} must be in [0, 1] or NaN (unknown), got {number}")
    return number


def flag(value: Any, name: str) -> bool:
    """``value`` as a bool (Python or numpy bool only: 0/1 and strings are rejected)."""
    if not isinstance(value, (bool, np.bool_)):
        raise ValueError(f"{name} must be a bool, got {value!r}")
    return bool(value)


def text(value: Any, name: str, *, allow_empty: bool = True) -> str:
    """``value`` as a str."""
    if not isinstance(value, str):
        raise ValueError(f"{name} must be a str, got {value!r}")
    if not allow_empty and not value:
        raise ValueError(f"{name} must not be empty")
    return value


def names(value: Iterable[Any], name: str) -> tuple[str, ...]:
    """``value`` as a non-empty tuple of distinct, non-empty strings."""
    if isinstance(value, str):
        raise ValueError(f"{name} must be a sequence of names, not the single string {value!r}")
    try:
        items = tuple(value)
    except TypeError:
        raise ValueError(f"{name} must be a sequence of names, got {value!r}") from None
    if not items:
        raise ValueError(f"{name} must name at least one item")
    for item in items:
        text(item, f"each entry of {name}", allow_empty=False)
    duplicates = sorted({item for item in items if items.count(item) > 1})
    if duplicates:
        raise ValueError(f"{name} must not repeat names, got {', '.join(duplicates)} twice")
    return items


def choice(value: Any, name: str, allowed: Iterable[Any]) -> Any:
    """``value`` if it is one of ``allowed``."""
    options = tuple(allowed)
    if value not in options:
        raise ValueError(f"{name} must be one of {', '.join(map(repr, options))}, got {value!r}")
    return value


def count(value: Any, name: str, *, minimum: int = 0) -> int:
    """``value`` as an int >= ``minimum`` (bools are rejected)."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise ValueError(f"{name} must be an integer, got {value!r}")
    if value < minimum:
        raise ValueError(f"{name} must be >= {minimum}, got {value}")
    return int(value)
