"""One-parameter calibration by bracketed regula falsi (shared by the repose and bench fits),
and a geometric search for the bracket where only a guess of the root is known."""

from __future__ import annotations

from collections.abc import Callable


class NotBracketed(RuntimeError):
    """The search interval does not contain the root."""


def expand_bracket(f: Callable[[float], float], lo: float, hi: float,
                   evals: list[tuple[float, float]], factor: float = 2.0, max_steps: int = 4,
                   what: str = "target") -> tuple[float, float]:
    """A bracket ``[lo, hi]`` (``0 < lo < hi``) of the root of an increasing ``f``, grown from a
    guess: while ``f(hi) < 0`` the bracket moves up (``lo, hi = hi, factor * hi``), while
    ``f(lo) > 0`` down, at most ``max_steps`` moves. Every ``(x, f(x))`` goes to ``evals``, for
    :func:`regula_falsi` to reuse. Raises :class:`NotBracketed`, naming ``what``, the bracket
    reached and its residuals, if the root is still outside."""
    if not 0.0 < lo < hi:
        raise ValueError(f"expand_bracket needs 0 < lo < hi, got [{lo}, {hi}]")
    known = dict(evals)

    def g(x: float) -> float:
        if x not in known:
            known[x] = f(x)
            evals.append((x, known[x]))
        return known[x]

    for _ in range(max_steps):
        if g(hi) < 0:
            lo, hi = hi, factor * hi
        elif g(lo) > 0:
            lo, hi = lo / factor, lo
        else:
            return lo, hi
    if g(lo) > 0 or g(hi) < 0:
        raise NotBracketed(f"{what} not bracketed by [{lo}, {hi}] after {max_steps} moves of x"
                           f"{factor:g} (residuals {g(lo):.4g}, {g(hi):.4g})")
    return lo, hi


def regula_falsi(f: Callable[[float], float], lo: float, hi: float, tol: float,
                 max_evals: int, evals: list[tuple[float, float]] | None = None,
                 what: str = "target") -> tuple[float, float]:
    """Root of an increasing ``f`` in ``[lo, hi]``: ``(x, f(x))`` of the evaluation closest to 0.

    Stops when ``|f| <= tol`` (an end of the bracket included: no point is evaluated past one
    that already meets the tolerance) or after ``max_evals`` evaluations; new points stay at least
    10 % of the bracket away from its ends (so a flat end cannot stall it). ``evals``
    collects every ``(x, f(x))``; pre-filled entries are reused instead of re-evaluated
    (a resumed calibration). Raises :class:`NotBracketed` if ``[lo, hi]`` does not bracket the root.
    """
    evals = [] if evals is None else evals
    known = dict(evals)

    def g(x: float) -> float:
        if x in known:
            return known[x]
        y = f(x)
        evals.append((x, y))
        known[x] = y
        return y

    flo, fhi = g(lo), g(hi)
    if flo > 0 or fhi < 0:
        raise NotBracketed(f"{what} not bracketed by [{lo}, {hi}] (residuals {flo:.4g}, {fhi:.4g})")
    while len(known) < max_evals and min(abs(flo), abs(fhi)) > tol:
        mid = lo + (hi - lo) * (-flo) / (fhi - flo)
        mid = min(max(mid, lo + 0.1 * (hi - lo)), hi - 0.1 * (hi - lo))
        fm = g(mid)
        if abs(fm) <= tol:
            break
        if fm < 0:
            lo, flo = mid, fm
        else:
            hi, fhi = mid, fm
    return min(known.items(), key=lambda e: abs(e[1]))
