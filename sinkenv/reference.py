"""The study's published measurements (``sinkenv/data``, a copy of ``shared/reference``)."""

from __future__ import annotations

import csv
from functools import lru_cache
from importlib import resources


@lru_cache(maxsize=None)
def bench_sinkage() -> dict[float, float]:
    """Measured sinkage at 66 N by slope, slow entry, silica sand: ``{slope_deg: sinkage_m}``."""
    text = (resources.files("sinkenv.data") / "bench_sinkage.csv").read_text()
    return {float(r["slope_deg"]): float(r["max_sinkage_mm"]) * 1e-3 for r in csv.DictReader(text.splitlines())}
