"""The results table of a campaign: one CSV row per bench case, as data.

:mod:`sinkenv.sweep` writes it (one row per finished Ray task, the whole file rewritten
atomically); the cheap models' calibration (:mod:`sinkenv.bench.cheap_models`) reads it. Both
go through this module, so neither imports the other.

Columns: the case (``key`` and its fields; ``footprint_mm`` empty for a bed's whole default
set of footprints, ``peak_load_N`` the load the curve rises to), ``status``, ``sinkage_mm``
(at that peak), ``wall_s``, ``max_geom_depth_ratio``, ``packing_bulk``, ``runout_diameters``
(the tilted bed's surface run-out), ``curve`` (the load-sinkage curve as JSON),
``message``, ``worker`` (host:pid), ``finished_at``, ``code_version``
(:func:`sinkenv.io.code_version`, scope ``"dem"`` for the DEM and rigid backends: what can
change a DEM result). A table holds one code version only
(:class:`MixedVersionsError`).
"""

from __future__ import annotations

import csv
import io
import json
from pathlib import Path

from sinkenv.constants import gravity_value
from sinkenv.io import code_version, write_bytes_atomic


COLUMNS = ["key", "backend", "slope_deg", "entry", "soil", "gravity", "radius_mm", "seed",
           "footprint_mm", "peak_load_N", "status", "sinkage_mm", "wall_s",
           "max_geom_depth_ratio", "packing_bulk", "runout_diameters", "curve", "message",
           "worker", "finished_at", "code_version"]
#: columns that tables written before them lack (read as empty)
LATER_COLUMNS = ("footprint_mm", "peak_load_N", "runout_diameters", "code_version")


class MixedVersionsError(ValueError):
    """A results table would hold rows of two code versions (their figures are not comparable:
    another code gives the chaotic DEM another history, and may change the physics)."""


STATUSES = ("ok", "slope_failure", "error")


def _complete(row: dict) -> bool:
    """A row written whole: every column present (``code_version`` may be absent in tables
    written before it existed: :func:`check_one_version` refuses those), a known status, a
    full time stamp."""
    return (all(row.get(c) is not None for c in COLUMNS if c not in LATER_COLUMNS)
            and row["status"] in STATUSES and len(row["finished_at"]) == 19)


def check_one_version(rows: list[dict], path: Path, version: str | None = None) -> None:
    """Refuse to extend a table of another code version (rows of a table written before the
    column existed count as an unknown version)."""
    version = version or code_version()
    theirs = sorted({r.get("code_version") or "unknown" for r in rows})
    if theirs and theirs != [version]:
        raise MixedVersionsError(
            f"{path} holds rows of code version {', '.join(theirs)}; this code is {version}: "
            "a table must not mix versions (their DEM figures are not comparable). Write to "
            "a new --out file, or move the old one aside to rerun every case.")


def read_results(path: Path) -> list[dict]:
    """Whole rows of a results CSV (empty if the file does not exist). Our writes are atomic;
    a file torn by anything else loses only its incomplete rows, which are run again."""
    if not path.is_file():
        return []
    with path.open(newline="") as fh:
        return [r for r in csv.DictReader(fh) if _complete(r)]


def write_results(path: Path, rows: list[dict]) -> None:
    """Write the whole table atomically (a temporary file renamed over ``path``)."""
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=COLUMNS, extrasaction="ignore")
    w.writeheader()
    w.writerows(rows)
    write_bytes_atomic(path, buf.getvalue().encode())


def bench_case(row: dict) -> dict:
    """A sweep row as the case dict of ``sinkenv bench --json`` (for the calibrations)."""
    curve = json.loads(row["curve"]) if row.get("curve") else {"load_N": [], "sinkage_mm": []}

    return {"backend": row["backend"], "slope_deg": float(row["slope_deg"]),
            "entry": row["entry"], "soil": row["soil"], "gravity": gravity_value(row["gravity"]),
            "sinkage_mm": float(row["sinkage_mm"]) if row["sinkage_mm"] else None,
            "particle_radius_mm": float(row["radius_mm"]), "curve": curve,
            "packing_bulk": float(row["packing_bulk"]) if row.get("packing_bulk") else None}
