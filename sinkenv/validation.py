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


def parse_seeds(text: str, name: str = "--seeds") -> list[int]:
    """``"0,1,2"`` or ``"0-4"`` (or a mix, ``"0-2,7"``) as a list of distinct non-negative
    seeds; raises ValueError naming ``name`` and the accepted forms."""
    out: list[int] = []
    try:
        for part in (w.strip() for w in str(text).split(",")):
            if "-" in part:
                a, b = (int(x) for x in part.split("-"))
                out.extend(range(a, b + 1))
            elif part:
                out.append(int(part))
    except ValueError:
        raise ValueError(f"{name} must be integers like 0,1,2 or 0-4, got {text!r}") from None
    if not out or min(out) < 0 or len(set(out)) != len(out):
        raise ValueError(f"{name} must hold distinct non-negative seeds like 0,1,2 or 0-4, "
                         f"got {text!r}")
    return out
