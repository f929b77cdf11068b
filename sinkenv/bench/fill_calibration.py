"""Calibration of the DEM bed against the one bench point the project may fit: 0 degrees.

What is fitted: the *packing* of the prepared bed, through the sliding friction the grains
have while they are deposited (``fill_friction``, :mod:`sinkenv.beds`). The study does not
publish how densely its sandbox was filled, and the sinkage of a foot in sand depends on
that first of all; every material parameter stays the study's (rolling friction: the
repose-angle calibration, :mod:`sinkenv.soils`). The target is the measured slow-entry
sinkage at 66 N on flat ground (12.98 mm); the 15, 25 and 35 degree points are *not* used,
they are predictions.

Each evaluation (a bed built with one fill friction, then the bench run on it) is recorded in
``models/bench_calibration.json`` as soon as it finishes, so an interrupted calibration
resumes where it stopped.
"""

from __future__ import annotations

import json
import sys
import time
from dataclasses import asdict, replace
from pathlib import Path

from sinkenv.beds import CODE_VERSION
from sinkenv.bench import BenchCase, DEMSettings, bench_calibration_path, calibrated_fill_friction
from sinkenv.bench.cases import reload_calibration
from sinkenv.fitting import NotBracketed, regula_falsi
from sinkenv.io import git_commit, write_json_atomic
from sinkenv.reference import bench_sinkage
from sinkenv.soils import calibration_key




#: the bed preparation's packing knobs (:class:`sinkenv.beds.BedSpec`)
KNOBS = ("fill_friction", "fill_rolling_friction")


def calibrate_fill_friction(soil: str = "toyoura", settings: DEMSettings | None = None,
                            entry: str = "slow", lo: float = 0.05, hi: float = 0.65,
                            tol: float = 0.02, max_evals: int = 6,
                            path: Path | None = None, progress: bool = True,
                            knob: str = "fill_friction") -> dict:
    """Fit the packing knob ``knob`` (``fill_friction``, or ``fill_rolling_friction`` with the
    fill friction held at its setting or calibrated value) so the 0-degree sinkage at 66 N
    matches the bench (within ``tol``, relative); records every evaluation in ``path``
    (default the installed ``bench_calibration.json``) and returns the entry. If even the
    bracket's ends do not reach the target (the knob saturates), the end closest to it is
    kept and the entry says ``"saturated": true``."""
    if knob not in KNOBS:
        raise ValueError(f"knob must be one of {KNOBS}, got {knob!r}")
    settings = settings or DEMSettings()
    if knob == "fill_rolling_friction" and settings.fill_friction is None:
        settings = replace(settings, fill_friction=calibrated_fill_friction(soil, settings.radius))
    path = Path(path) if path is not None else bench_calibration_path()
    target = bench_sinkage()[0.0]
    key = calibration_key(soil, settings.radius)
    table = json.loads(path.read_text()) if path.is_file() else {"entries": {}, "progress": {}}
    table.setdefault("progress", {})
    fixed = json.loads(json.dumps(asdict(replace(settings, **{knob: None}))))  # as stored
    prog = table["progress"].get(key)
    if (prog is None or prog.get("settings") != fixed or prog.get("entry") != entry
            or prog.get("bed_code") != CODE_VERSION
            or prog.get("knob", "fill_friction") != knob):  # another set-up: start over
        prog = {"settings": fixed, "entry": entry, "bed_code": CODE_VERSION, "knob": knob,
                "evaluations": []}
    evals = [(e[knob], e["sinkage_mm"] / (1e3 * target) - 1.0) for e in prog["evaluations"]]

    def f(value: float) -> float:
        t0 = time.perf_counter()
        res = BenchCase(slope_deg=0.0, entry=entry, soil=soil, backend="dem",
                        dem=replace(settings, **{knob: value})).run(progress=progress)
        prog["evaluations"].append({knob: value, "sinkage_mm": 1e3 * res.sinkage_m,
                                    "sinkage_ci_mm": res.extras.get("sinkage_ci_mm"),
                                    "packing_bulk": res.extras.get("packing_bulk"),
                                    "wall_s": time.perf_counter() - t0})
        table["progress"][key] = prog
        write_json_atomic(path, table)
        if progress:
            print(f"  {knob} = {value:.4f}: {1e3 * res.sinkage_m:.3f} mm "
                  f"(target {1e3 * target:.2f})", flush=True)
        return res.sinkage_m / target - 1.0

    saturated = False
    try:
        value, resid = regula_falsi(f, lo, hi, tol, max_evals, evals,
                                    what=f"{soil}: the {1e3 * target:.2f} mm flat-ground sinkage")
    except NotBracketed:
        # the knob saturates before the target: only the bracket's ends were evaluated;
        # keep the one closest to it, and say so
        saturated = True
        ends = [e for e in prog["evaluations"] if e[knob] in (lo, hi)]
        value = min(ends, key=lambda e: abs(e["sinkage_mm"] - 1e3 * target))[knob]
    best = next(e for e in prog["evaluations"] if e[knob] == value)
    saturated = saturated and abs(best["sinkage_mm"] / (1e3 * target) - 1.0) > tol
    ff = value if knob == "fill_friction" else settings.fill_friction
    entry_out = {
        "soil": soil, "radius_mm": 1e3 * settings.radius, "knob": knob, "fill_friction": ff,
        "fill_rolling_friction": value if knob == "fill_rolling_friction" else None,
        "sinkage_mm": best["sinkage_mm"], "sinkage_ci_mm": best.get("sinkage_ci_mm"),
        "target_mm": 1e3 * target,
        "packing_bulk": best["packing_bulk"], "entry": entry, "settings": fixed,
        "bed_code": CODE_VERSION,
        "fitted_to": "bench slow-entry sinkage at 66 N, 0 deg (12.98 mm) only",
        "saturated": saturated,
        "evaluations": prog["evaluations"], "command": " ".join(["sinkenv", *sys.argv[1:]]),
        "commit": git_commit(),
    }
    table["entries"][key] = entry_out
    write_json_atomic(path, table)
    reload_calibration()
    return entry_out
