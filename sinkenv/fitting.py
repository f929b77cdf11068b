"""One-parameter calibration by bracketed regula falsi (shared by the repose and bench fits)."""

from __future__ import annotations

from collections.abc import Callable


class NotBracketed(RuntimeError):
    """The search interval does not contain the root."""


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
