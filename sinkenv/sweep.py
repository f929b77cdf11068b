"""Campaigns that outgrow one machine: a grid of bench cases as Ray tasks (``sinkenv sweep``).

The grid is the product of slopes x entries x soils x gravities x particle radii x seeds for
one backend. Each case is a Ray task (``num_cpus=1``; numba threads pinned to 1 inside it),
on a local Ray by default (the machine's cores, or ``workers``) or on an existing cluster
(``address``, Ray's own cluster, e.g. ``ray://head:10001`` or ``auto``). As each case
finishes its row is added to the results CSV, rewritten atomically, so an interrupted sweep
loses nothing finished and a rerun skips every case already in the file. A failing case is a
row too (``status`` ``slope_failure`` or ``error`` with its message), and does not stop the
sweep.

A row is one bed of one case: its default footprints averaged, or (``footprints_mm``) one
footprint each, the unit a campaign as data wants; ``peak_factor`` raises the curves past
the bench's peak. The table's columns and format are :mod:`sinkenv.campaign_table`'s;
``code_version`` is :func:`sinkenv.io.code_version` in the scope that can change the
case's result (``"dem"`` for the DEM and rigid backends: the package less its cheap models,
env, plotting and CLI). A sweep refuses to add rows to a table whose rows carry another code
version (:class:`~sinkenv.campaign_table.MixedVersionsError`): start a new file, or, for a
change that should not move a result, rerun some of its rows under the new code
(:func:`recertify`, ``sinkenv recertify``: the same bits, or nothing certified).

A table's bed is one realization. A bed is a chaotic history of its seed, so another CPU
target (numba compiles for the host: AVX-512 on one machine, AVX2 on the next), numba or libm
builds another bed from the same seed and code; footprints and entries of a case are means and
pairs over one bed, so a sweep sends each case the packing of its bed's rows in the table
(:func:`~sinkenv.campaign_table.bed_fingerprints`), and a worker whose bed differs runs nothing
on it: the row (status :data:`~sinkenv.campaign_table.OTHER_BED`) is kept in
``<stem>.other_beds.csv``, out of the table, for a sweep on the machine kind the table's rows
came from.

The sweep is what calibrates the fast backends: ``sinkenv fit-models --sweep
sweep.csv`` takes the DEM's 0-degree slow Toyoura case from it (:func:`~sinkenv.campaign_table.bench_case`).
"""

from __future__ import annotations

import itertools
import json
import math
import os
import socket
import time
from dataclasses import asdict, dataclass
from pathlib import Path

from sinkenv.campaign_table import (COLUMNS, OTHER_BED, bed_fingerprints, bed_of, bed_targets,
                                    check_one_version, other_beds_path, peak_factor_of,
                                    read_other_beds, read_results, runout_from_message,
                                    version_of, write_datasheet, write_results)
from sinkenv.io import code_version, git_commit


@dataclass(frozen=True)
class SweepCase:
    """One bench case of a sweep (the fields that make it, as given on the command line)."""

    backend: str
    slope_deg: float
    entry: str
    soil: str
    gravity: str
    radius_mm: float
    seed: int
    #: one footprint (mm along the bed's x); None: the bed's default footprints, averaged
    footprint_mm: float | None = None
    #: the load the curve rises to, as a multiple of the planet's bench peak (66 N x g / 9.81)
    peak_factor: float = 1.0

    @property
    def key(self) -> str:
        return (f"{self.backend}|{self.soil}|{self.gravity}|{self.slope_deg:g}|{self.entry}|"
                f"{self.radius_mm:g}|{self.seed}"
                + ("" if self.footprint_mm is None else f"|x{self.footprint_mm:g}")
                + ("" if self.peak_factor == 1.0 else f"|peak{self.peak_factor:g}"))

    @property
    def scope(self) -> str:
        """The :func:`~sinkenv.io.code_version` scope that can change this case's result."""
        return "dem" if self.backend in ("dem", "rigid") else "all"


def grid(backend: str, slopes, entries, soils, gravities, radii_mm, seeds,
         footprints_mm=(None,), peak_factor: float = 1.0) -> list[SweepCase]:
    """Every combination, in a stable order; validated cheaply up front (names, not ranges:
    a case with an out-of-range value is recorded as an error row like any failing case).
    ``footprints_mm``: a row per footprint (mm along the bed's x), or ``(None,)`` for a row
    per bed with its default footprints averaged; ``peak_factor``: the curves rise to this
    multiple of the planet's bench peak (1.5: 99 N on Earth, the env's payload range)."""
    from sinkenv.bench import BACKENDS

    if backend not in BACKENDS:
        raise ValueError(f"backend must be one of {BACKENDS}, got {backend!r}")
    for name, values in (("slopes", slopes), ("entries", entries), ("soils", soils),
                         ("gravities", gravities), ("radii_mm", radii_mm), ("seeds", seeds)):
        if not values:
            raise ValueError(f"{name} must hold at least one value")
    if not footprints_mm:
        raise ValueError("footprints_mm must hold at least one value (None: the defaults)")
    if not (isinstance(peak_factor, (int, float)) and 0.2 <= peak_factor <= 3.0):
        raise ValueError(f"peak_factor must be in [0.2, 3], got {peak_factor!r}")
    return [SweepCase(backend, float(s), e, so, str(g), float(r), int(sd),
                      None if x is None else float(x), float(peak_factor))
            for s, e, so, g, r, sd, x in itertools.product(slopes, entries, soils, gravities,
                                                           radii_mm, seeds, footprints_mm)]


def spread_beds(cases: list[SweepCase]) -> list[SweepCase]:
    """The cases in an order that keeps workers off each other's beds: within each case of the
    grid (all but seed and footprint), one footprint of each bed in turn, so that two workers
    start by building two beds rather than one waiting on the other's bed lock. Cases keep
    their grid order; only the beds and footprints of one case are interleaved."""
    groups: dict[tuple, dict[int, list[SweepCase]]] = {}
    for c in cases:
        case = (c.backend, c.slope_deg, c.entry, c.soil, c.gravity, c.radius_mm, c.peak_factor)
        groups.setdefault(case, {}).setdefault(c.seed, []).append(c)
    out: list[SweepCase] = []
    for beds in groups.values():
        queues = list(beds.values())
        while any(queues):
            out += [q.pop(0) for q in queues if q]
    return out


def _num(value) -> str:
    """A number as its exact repr, anything else (absent) as an empty cell."""
    return repr(float(value)) if isinstance(value, (int, float)) else ""


def _row(case: SweepCase, **fields) -> dict:
    """A results row of ``case``: its own columns (``footprint_mm`` empty for the default
    footprints), every other column of the table empty, the code version of its scope and the
    CPU target numba compiles for here (:func:`host_target`), then ``fields``."""
    cols = {k: v for k, v in asdict(case).items() if k != "peak_factor"}
    cols["footprint_mm"] = "" if case.footprint_mm is None else repr(case.footprint_mm)
    return {**dict.fromkeys(COLUMNS, ""), **cols, "key": case.key,
            "code_version": code_version(case.scope), "numba_target": host_target()[1],
            **fields}


def _measured(row: dict, r) -> None:
    """Fill ``row``'s measured columns from a bench result (finished, or partial: its curve
    ends where the run stopped, and ``sinkage_mm`` stays empty)."""
    row["max_geom_depth_ratio"] = _num(r.extras.get("max_geom_depth_ratio"))
    row["packing_bulk"] = _num(r.extras.get("packing_bulk"))
    row["runout_diameters"] = _num(r.extras.get("runout_diameters"))
    row["curve"] = json.dumps({"load_N": r.curve.load_N,
                               "sinkage_mm": [1e3 * z for z in r.curve.sinkage_m]})


def _other_bed(bc, case: SweepCase, packing: str) -> str | None:
    """Why the bed ``bc`` stands on here is not the table's bed of packing ``packing`` (its
    fingerprint, :func:`~sinkenv.campaign_table.bed_fingerprints`), or None where it is. The
    bed is prepared (or loaded from the cache) as the run would; a bed that cannot be built
    here, or fails its slope here, is another bed too (the table's stood)."""
    from sinkenv.beds import prepare_bed

    cpu, target = host_target()
    where = f"on this machine ({cpu}, numba target {target})"
    spec = bc.dem.bed_spec(bc.soil, bc.slope_deg, bc.gravity, case.seed)  # a bug here raises
    try:
        bed = prepare_bed(spec)
    except Exception as exc:  # noqa: BLE001  (the table's bed was built and stood)
        return (f"bed {case.seed} at {case.slope_deg:g} deg {where} did not give the table's "
                f"bed (packing {packing}): {type(exc).__name__}: {exc}")
    got = _num(bed.info.get("packing_bulk"))
    if got == packing:
        return None
    return (f"bed {case.seed} at {case.slope_deg:g} deg {where} has packing {got or 'none'}, "
            f"the table's rows on it {packing}: another realization of the seed (another CPU "
            "target, numba or libm); run this case where the table's rows on the bed were run")


def run_case(case: SweepCase, bed_packing: str | None = None) -> dict:
    """Run one case; never raises: the outcome is a row. ``bed_packing``: the fingerprint of
    the case's bed in the table (:func:`~sinkenv.campaign_table.bed_fingerprints`); a bed of
    another packing here is not run on but returned as a row of status
    :data:`~sinkenv.campaign_table.OTHER_BED`, for the sweep to keep out of the table."""
    from dataclasses import replace

    from sinkenv.bench import BenchCase, DEMSettings
    from sinkenv.errors import SlopeFailure

    try:
        import numba

        numba.set_num_threads(1)
    except Exception:  # noqa: BLE001  (numba missing or already fixed: not the case's fault)
        pass
    row = _row(case, status="ok", worker=f"{socket.gethostname()}:{os.getpid()}")
    t0 = time.perf_counter()
    try:
        from sinkenv.bench.load_law import bench_peak_load

        dem = replace(DEMSettings(), radius=1e-3 * case.radius_mm, seeds=(case.seed,))
        if case.footprint_mm is not None:
            dem = replace(dem, footprints=(1e-3 * case.footprint_mm,))
        peak = (None if case.peak_factor == 1.0
                else case.peak_factor * bench_peak_load(case.gravity))
        bc = BenchCase(slope_deg=case.slope_deg, entry=case.entry, gravity=case.gravity,
                       backend=case.backend, soil=case.soil, dem=dem, peak_load=peak)
        row["peak_load_N"] = repr(float(bc.peak_N))
        why = _other_bed(bc, case, bed_packing) if bed_packing and case.backend == "dem" else None
        if why is not None:  # not the table's bed: nothing is run on it
            row["status"], row["message"] = OTHER_BED, why
        else:
            r = bc.run()
            row["sinkage_mm"] = repr(1e3 * r.sinkage_m)
            _measured(row, r)
    except SlopeFailure as exc:
        row["status"], row["message"] = "slope_failure", str(exc)
        row["runout_diameters"] = _num(runout_from_message(str(exc)))
    except Exception as exc:  # noqa: BLE001  (recorded; the sweep goes on)
        row["status"], row["message"] = "error", f"{type(exc).__name__}: {exc}"
        partial = getattr(exc, "partial", None)
        if partial is not None and case.footprint_mm is not None:
            # a row of one footprint keeps its curve up to the stop (a row of a bed's mean
            # over footprints has no partial mean to keep)
            _measured(row, partial)
    row["wall_s"] = repr(time.perf_counter() - t0)
    row["finished_at"] = time.strftime("%Y-%m-%dT%H:%M:%S")
    return row


def sweep(cases: list[SweepCase], path: Path, address: str | None = None,
          workers: int | None = None, progress: bool = True,
          stop_after: int | None = None) -> list[dict]:
    """Run the cases not yet in ``path`` as Ray tasks; return all rows.

    ``stop_after`` stops (as an interruption would) once that many new cases have finished:
    nothing unfinished is written (the tasks still running stop with a Ray the sweep
    started, and run out, unread, on a cluster of the caller's)."""
    ray = _ray()
    from tqdm import tqdm

    rows = read_results(path)
    expected = {scope: code_version(scope) for scope in sorted({c.scope for c in cases})}
    for version in expected.values():
        check_one_version(rows, path, version)
    done = {r["key"] for r in rows}
    todo = [c for c in cases if c.key not in done]
    plan = [dict(asdict(c), key=c.key) for c in cases]
    commit = git_commit()  # the datasheet's, once: the sweep refuses code changed under it
    if not todo:
        if rows:
            write_datasheet(rows, path, plan, commit)
        return rows
    prints = bed_fingerprints(rows)
    # on a local Ray the workers compile for this machine's target: a bed whose rows were
    # compiled for another is known to be another realization here without building it
    targets, here = (bed_targets(rows), host_target()[1]) if address is None else ({}, "")
    diverted = [row for c in todo if (row := _on_another_target(c, targets, here)) is not None]
    for row in diverted:
        file_row(row, rows, path, plan, commit)
    todo = [c for c in todo if c.key not in {r["key"] for r in diverted}]
    if not todo:
        _say_diverted(diverted, path)
        return rows
    started_here = _start_ray(address, workers)
    remote = ray.remote(num_cpus=1)(run_case)
    pending = {remote.remote(c, prints.get(bed_of(asdict(c)))): c for c in spread_beds(todo)}
    finished = 0
    try:
        with tqdm(total=len(cases), initial=len(cases) - len(todo), desc="sweep", unit="case",
                  disable=not progress) as bar:
            while pending:
                ready, _ = ray.wait(list(pending), num_returns=1)
                for ref in ready:
                    case = pending.pop(ref)
                    try:
                        row = ray.get(ref)
                    except Exception as exc:  # noqa: BLE001  (a worker died: record it)
                        row = _row(case, status="error",
                                   message=f"worker: {type(exc).__name__}: {exc}",
                                   finished_at=time.strftime("%Y-%m-%dT%H:%M:%S"))
                    check_row_version(row, expected[case.scope], path, len(rows))
                    if not file_row(row, rows, path, plan, commit):
                        diverted.append(row)
                    finished += 1
                    bar.update(1)
                if stop_after is not None and finished >= stop_after:
                    break
    finally:
        # The cases not yet finished are not written. On a Ray the sweep started they stop
        # with it; on a cluster of the caller's they run out (their results dropped): Ray's
        # cancel races a task's reply (2.61: a force-kill can abort the driver on a check
        # failure, seen once in the suite on 2026-12-25; a plain cancel can interrupt the
        # worker's next task instead)
        if started_here:
            ray.shutdown()
    _say_diverted(diverted, path)
    return rows


def _on_another_target(case: SweepCase, targets: dict[tuple, set[str]],
                       target: str) -> dict | None:
    """The :data:`~sinkenv.campaign_table.OTHER_BED` row of ``case`` where no row of the table
    on its bed was compiled for ``target``, this machine's (``targets``:
    :func:`~sinkenv.campaign_table.bed_targets`), so that no bed need be built to know it is
    another realization here; else None. A row whose target is not recorded may be of this
    host's target (only its bed's packing can tell), but never of a target pinned by
    ``NUMBA_CPU_NAME``: no campaign pinned one before the column existed."""
    theirs = targets.get(bed_of(asdict(case)))
    if not theirs or target in theirs:
        return None
    if "" in theirs and not os.environ.get("NUMBA_CPU_NAME"):
        return None
    known = ", ".join(sorted(t or "a host not recorded" for t in theirs))
    return _row(case, status=OTHER_BED, finished_at=time.strftime("%Y-%m-%dT%H:%M:%S"),
                message=f"the table's rows on bed {case.seed} at {case.slope_deg:g} deg were "
                        f"compiled for {known}, this machine's for {target}: another "
                        "realization of the bed here; run where they were")


def _say_diverted(diverted: list[dict], path: Path) -> None:
    if diverted:
        import sys

        print(f"{len(diverted)} cases not run here: their beds on this machine are other "
              f"realizations than the table's (kept in {other_beds_path(path)}; run them on "
              "the machine kind the table's rows came from): "
              f"{', '.join(r['key'] for r in diverted)}", file=sys.stderr)


def file_row(row: dict, rows: list[dict], path: Path, plan: list[dict] | None,
             commit: str) -> bool:
    """Add a finished ``row`` to the table ``rows`` at ``path`` (rewritten atomically, with
    its datasheet) and return True; or, for a row refused on another realization of its bed
    (:data:`~sinkenv.campaign_table.OTHER_BED`), keep it in the side file
    (:func:`~sinkenv.campaign_table.other_beds_path`, the case's latest refusal; one that
    repeats the kept row's message leaves the file as it is, so a resumed sweep does not
    restamp its set-aside cases) and return
    False: the table never holds footprints of two realizations of one bed. A row whose bed
    had no rows when its task was sent (so it ran unchecked) is checked here, against the
    rows filed since (two machines of a cluster may have built the bed)."""
    known = bed_fingerprints(rows).get(bed_of(row)) if row.get("packing_bulk") else None
    if row["status"] != OTHER_BED and known is not None and known != row["packing_bulk"]:
        row = dict(row, status=OTHER_BED,
                   message=f"ran on a bed of packing {row['packing_bulk']} (worker "
                           f"{row.get('worker') or '?'}), "
                           f"where the table's rows on the bed have {known}: another "
                           "realization of the seed, run where the table's were")
    if row["status"] == OTHER_BED:
        side = other_beds_path(path)
        kept = read_other_beds(side)
        if any(r["key"] == row["key"] and r.get("message") == row.get("message") for r in kept):
            return False  # refused for the same reason before: its row (and date) stays
        write_results(side, [r for r in kept if r["key"] != row["key"]] + [row])
        return False
    rows.append(row)
    write_results(path, rows)
    write_datasheet(rows, path, plan, commit)
    return True


def _ray():
    try:
        import ray
    except ImportError:
        raise RuntimeError("sinkenv sweep needs Ray: pip install 'sinkenv[sweep]' (or ray)") from None
    return ray


def _start_ray(address: str | None, workers: int | None) -> bool:
    """Start Ray unless it runs already (then its resources are the caller's): a cluster at
    ``address``, or a local one of ``workers`` CPUs, numba pinned to one thread a task.
    Returns whether it was started here (and so should be shut down here)."""
    ray = _ray()
    if ray.is_initialized():
        return False
    if address:
        ray.init(address=address, log_to_driver=False)
    else:
        ray.init(num_cpus=workers or os.cpu_count(), include_dashboard=False,
                 log_to_driver=False, runtime_env={"env_vars": {"NUMBA_NUM_THREADS": "1"}})
    return True


class CodeChangedError(RuntimeError):
    """The package changed on disk while a sweep ran: a finished case was computed by another
    code version than the table's."""


def check_row_version(row: dict, expected: str, path: Path, kept: int) -> None:
    """Refuse a row computed by another code version than the sweep started with (the source
    was edited while the sweep ran, and a worker hashed the new files): the row is not written,
    and the sweep stops with the ``kept`` rows it has."""
    if row.get("code_version") != expected:
        raise CodeChangedError(
            f"the package changed while the sweep ran: case {row['key']} was computed by code "
            f"version {row.get('code_version')}, the table {path} is {expected}. Its {kept} "
            "finished rows are kept; that row is not written. Restore the code and rerun the "
            "sweep to go on, or rerun it on the new code into a new --out file")


def summary(rows: list[dict]) -> str:
    """A short table of the rows."""
    lines = [f"{'case':<52} {'status':>13} {'sinkage mm':>10} {'wall s':>8}"]
    for r in rows:
        z = r.get("sinkage_mm") or ""
        z = f"{float(z):.3f}" if z else "-"
        w = r.get("wall_s") or ""
        w = f"{float(w):.2f}" if w and math.isfinite(float(w)) else "-"
        lines.append(f"{r['key']:<52} {r['status']:>13} {z:>10} {w:>8}")
    return "\n".join(lines)


# --- recertifying a table under new code -------------------------------------------------
#
# A table refuses rows of another code version, and a DEM tranche costs a day of two cores.
# Most code changes (a refactor, a fix in an error path, a new option off by default) do not
# move any result, and the DEM is bit-reproducible on one kind of CPU (same seeds and numba
# target, any thread count: ``tests/test_dem_engine.py``). So a change can be shown not to
# move a table's results by rerunning some of its rows under the new code: every compared
# field the same bits, or the certificate is refused. The check is a sample, not a proof
# (the rows picked cover each entry on a tilted bed and a slope failure); a change meant to
# move results starts a new table.

#: the columns a rerun must reproduce exactly (as the CSV writes them: exact reprs)
CERTIFIED_FIELDS = ("status", "peak_load_N", "sinkage_mm", "curve", "max_geom_depth_ratio",
                    "packing_bulk", "runout_diameters")


class VersionsDifferError(RuntimeError):
    """A row rerun under the new code did not give the same bits: the versions are not equal."""


def case_of_row(row: dict) -> SweepCase:
    """The :class:`SweepCase` a results row was run as (checked against the row's key)."""
    peak = peak_factor_of(row["key"])
    case = SweepCase(row["backend"], float(row["slope_deg"]), row["entry"], row["soil"],
                     row["gravity"], float(row["radius_mm"]), int(row["seed"]),
                     float(row["footprint_mm"]) if row.get("footprint_mm") else None,
                     float(peak) if peak else 1.0)
    if case.key != row["key"]:
        raise ValueError(f"row {row['key']!r} does not say the case it was run as ({case.key!r})")
    return case


def rows_to_rerun(rows: list[dict]) -> list[dict]:
    """The rows a recertification reruns by default: for each entry, its quickest ``ok`` row
    on a tilted bed (the tilt, rest and run-out path, and the entry's schedule), else on a
    flat one; and the quickest slope failure, if the table has one."""
    def quickest(rs):
        return min(rs, key=lambda r: float(r["wall_s"] or "inf"), default=None)

    picked = []
    for entry in sorted({r["entry"] for r in rows}):
        ok = [r for r in rows if r["entry"] == entry and r["status"] == "ok"]
        picked.append(quickest([r for r in ok if float(r["slope_deg"]) > 0]) or quickest(ok))
    picked.append(quickest([r for r in rows if r["status"] == "slope_failure"]))
    return [r for r in picked if r is not None]


def host_target() -> tuple[str, str]:
    """This machine's CPU (its model name) and the target numba compiles for: what bit-for-bit
    reproduction is tied to."""
    from sinkenv.io import provenance

    info = provenance()
    cpu = info["cpu"] or info["machine"]
    target = os.environ.get("NUMBA_CPU_NAME")
    if target and target != "generic" and os.environ.get("NUMBA_CPU_FEATURES") is None:
        # numba adds the host's features to a named CPU unless NUMBA_CPU_FEATURES is given
        # (x86-64-v3 on a znver4 host would still use AVX-512): the code is the host's too
        target += "+host-features"
    if not target:
        try:
            import llvmlite.binding as llvm

            target = llvm.get_host_cpu_name()
        except Exception:  # noqa: BLE001  (no llvmlite: say so rather than guess)
            target = "unknown"
    return cpu, target


def _compiled_like_here(row: dict, target: str) -> bool:
    """Whether this machine, compiling for ``target`` (:func:`host_target`), can give ``row``'s
    bits: the row was compiled for it, or (on the host target) its target is not recorded,
    which only a rerun tells."""
    theirs = row.get("numba_target") or ""
    return theirs == target or (not theirs and not os.environ.get("NUMBA_CPU_NAME"))


def _differences(old: dict, new: dict) -> list[str]:
    out = []
    for f in CERTIFIED_FIELDS:
        a, b = old.get(f) or "", new.get(f) or ""
        if a != b:
            out.append(f"{f}: table {a[:80]!r}, rerun {b[:80]!r}")
    if old["status"] == "slope_failure" and old.get("message") != new.get("message"):
        out.append(f"message: table {old.get('message')!r}, rerun {new.get('message')!r}")
    return out


def recertify(path: Path, keys: list[str] | None = None, rerun_errors: bool = False,
              address: str | None = None, workers: int | None = None,
              progress: bool = True) -> dict:
    """Show that this code gives the rows of the table ``path`` that an older code version
    gave, by rerunning some of them (``keys``, or :func:`rows_to_rerun`) as Ray tasks, and
    record it: a certificate in :func:`~sinkenv.campaign_table.certificates_path` (written
    atomically), after which the table takes rows of this version beside the old ones
    (:func:`~sinkenv.campaign_table.check_one_version`) and a fit reads them as one campaign.

    Every rerun row must match its table row in :data:`CERTIFIED_FIELDS` exactly (a slope
    failure's message too), or :class:`VersionsDifferError` names the rows and fields that
    moved and nothing is certified. The reruns are not lost either way: they are appended to
    ``<stem>.reruns.csv``. A table whose rows are of several older versions that its
    certificates already show equal is one campaign: the rows of its latest version are the
    ones rerun. ``rerun_errors``: after certifying, move the old versions' ``error`` rows to
    ``<stem>.superseded.csv`` (an error path may be what changed), so the next sweep of the
    table runs them on this code. Returns the certificate."""
    from sinkenv.campaign_table import certificates_path, equivalent_versions, read_certificates
    from sinkenv.io import write_json_atomic

    ray = _ray()
    from tqdm import tqdm

    path = Path(path)
    rows = read_results(path)
    if not rows:
        raise ValueError(f"{path} holds no finished rows to recertify")
    scopes = {case_of_row(r).scope for r in rows}
    if len(scopes) != 1:
        raise ValueError(f"{path} holds rows of two code scopes ({sorted(scopes)}): one backend a table")
    new = code_version(scopes.pop())
    certificates = read_certificates(path)
    same = equivalent_versions(new, certificates)
    old_versions = sorted({version_of(r) for r in rows} - same)
    if not old_versions:
        raise ValueError(f"every row of {path} is of this code version ({new}) or certified "
                         "equal to it: nothing to recertify")
    # versions that earlier certificates show equal are one campaign: its latest version is
    # the one rerun (a certificate from it links the new one to all of them)
    if not set(old_versions) <= equivalent_versions(old_versions[0], certificates):
        raise ValueError(f"{path} holds rows of {len(old_versions)} other versions not certified "
                         f"equal ({', '.join(old_versions)}): recertify one table of one "
                         "version at a time")
    latest = max((r for r in rows if version_of(r) in old_versions),
                 key=lambda r: r.get("finished_at") or "")
    old = version_of(latest)
    old_rows = [r for r in rows if version_of(r) == old]
    errors_of_class = [r for r in rows if version_of(r) in old_versions
                       and r["status"] == "error"]
    by_key = {r["key"]: r for r in old_rows}
    if keys:
        missing = [k for k in keys if k not in by_key]
        if missing:
            raise ValueError(f"keys must be rows of {path} of version {old}; not found: {missing}")
        chosen = [by_key[k] for k in keys]
    else:
        target = host_target()[1]
        chosen = rows_to_rerun([r for r in old_rows if _compiled_like_here(r, target)])
    if not chosen:
        raise ValueError(f"{path} has no ok or slope-failure row of version {old} compiled for "
                         f"this machine's target ({host_target()[1]}) to rerun: recertify "
                         "where its rows were run, or give --keys")

    started_here = _start_ray(address, workers)
    remote = ray.remote(num_cpus=1)(run_case)
    prints = bed_fingerprints(rows)
    try:
        # each rerun first checks that its bed here is the table's (quick: no footstep)
        refs = [remote.remote(case_of_row(r), prints.get(bed_of(r))) for r in chosen]
        reruns = []
        for ref in tqdm(refs, desc="recertify", unit="case", disable=not progress):
            reruns.append(ray.get(ref))
    finally:
        if started_here:
            ray.shutdown()
    elsewhere = [n for n in reruns if n["status"] == OTHER_BED]
    if elsewhere:
        raise ValueError(f"this machine builds other beds than the table's, so nothing can be "
                         f"certified here (recertify on the machine kind the rows came from):\n"
                         + "\n".join(f"  {n['key']}: {n['message']}" for n in elsewhere))
    side = path.with_name(path.stem + ".reruns.csv")
    write_results(side, read_results(side) + reruns)

    moved = {r["key"]: _differences(r, n) for r, n in zip(chosen, reruns)}
    moved = {k: d for k, d in moved.items() if d}
    if moved:
        raise VersionsDifferError(
            f"this code ({new}) does not reproduce {len(moved)} of the {len(chosen)} rows of "
            f"{path} rerun (version {old}); nothing certified, the reruns are in {side}:\n"
            + "\n".join(f"  {k}: " + "; ".join(d) for k, d in moved.items()))
    cpu, target = host_target()
    cert = {"from": old, "to": new, "fields": list(CERTIFIED_FIELDS),
            "rows_rerun": [{"key": r["key"], "wall_s": float(n["wall_s"])}
                           for r, n in zip(chosen, reruns)],
            "date": time.strftime("%Y-%m-%dT%H:%M:%S"), "commit": git_commit(),
            "cpu": cpu, "numba_target": target}
    errors = errors_of_class if rerun_errors else []
    if rerun_errors:
        cert["errors_superseded"] = [r["key"] for r in errors]
    write_json_atomic(certificates_path(path), {"certificates": certificates + [cert]})
    if errors:
        gone = path.with_name(path.stem + ".superseded.csv")
        write_results(gone, read_results(gone) + errors)  # kept before the table loses them
        rows = [r for r in rows if r not in errors]
        write_results(path, rows)
    write_datasheet(rows, path, None, git_commit())
    return cert
