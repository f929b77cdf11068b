"""Argument checks that name the parameter and its allowed range."""

from __future__ import annotations

import math


def check_finite(name: str, value) -> float:
    """Return ``value`` as float, or raise ValueError naming ``name`` if it is not a finite number."""
    if isinstance(value, bool):
        raise ValueError(f"{name} must be a finite number, got {value!r}")
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a finite number, got {value!r}") from None
    if not math.isfinite(v):
        raise ValueError(f"{name} must be a finite number, got {value!r}")
    return v


def check_range(name: str, value, lo: float, hi: float, unit: str = "") -> float:
    """Return ``value`` as float if ``lo <= value <= hi``, else raise ValueError naming ``name``."""
    v = check_finite(name, value)
    if not lo <= v <= hi:
        u = f" {unit}" if unit else ""
        raise ValueError(f"{name} must be in [{lo:g}, {hi:g}]{u}, got {value!r}")
    return v


def check_int(name: str, value, lo: int, hi: int) -> int:
    """Return ``value`` as int if it is an integer (not a bool) in ``[lo, hi]``, else raise
    ValueError naming ``name`` and the range."""
    import operator

    try:
        if isinstance(value, bool):
            raise TypeError
        v = operator.index(value)
    except TypeError:
        raise ValueError(f"{name} must be an integer in [{lo}, {hi}], got {value!r}") from None
    if not lo <= v <= hi:
        raise ValueError(f"{name} must be an integer in [{lo}, {hi}], got {value!r}")
    return v
