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
(:class:`MixedVersionsError`), or versions that its certificates show equal: rows of the
older one rerun under the newer gave the same bits (:func:`read_certificates`,
:func:`sinkenv.sweep.recertify`).
"""

from __future__ import annotations

import csv
import io
from collections import Counter
import json
import re
from pathlib import Path

from sinkenv.constants import gravity_value
from sinkenv.io import code_version, write_bytes_atomic


COLUMNS = ["key", "backend", "slope_deg", "entry", "soil", "gravity", "radius_mm", "seed",
           "footprint_mm", "peak_load_N", "status", "sinkage_mm", "wall_s",
           "max_geom_depth_ratio", "packing_bulk", "runout_diameters", "curve", "message",
           "worker", "finished_at", "code_version", "numba_target"]
#: columns that tables written before them lack (read as empty). ``numba_target``: the CPU
#: numba compiled the row's kernels for (the host's, e.g. ``znver3``, or ``NUMBA_CPU_NAME``),
#: which the row's bits are tied to; recorded since 2026-12-22
LATER_COLUMNS = ("footprint_mm", "peak_load_N", "runout_diameters", "code_version",
                 "numba_target")


def version_of(row: dict) -> str:
    """The code version a row records (``"unknown"`` for rows written before the column)."""
    return row.get("code_version") or "unknown"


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


#: a row that :func:`sinkenv.sweep.run_case` refused because the bed it would stand on here
#: is another realization than the table's (never a status of a table's row: the sweep keeps
#: such rows in :func:`other_beds_path`)
OTHER_BED = "other_bed"


def bed_of(row: dict) -> tuple:
    """The bed a row stands on: (backend, soil, gravity, slope, grain radius, seed). Every
    footprint and entry of a case shares it."""
    return (row["backend"], row["soil"], row["gravity"], float(row["slope_deg"]),
            float(row["radius_mm"]), int(row["seed"]))


def bed_fingerprints(rows: list[dict]) -> dict[tuple, str]:
    """Each bed's fingerprint in a table: the ``packing_bulk`` of its earliest row that has
    one (the exact repr the CSV keeps).

    A bed is a chaotic history of its seed: another CPU target (numba compiles for the host:
    AVX-512 on one machine, AVX2 on another), another numba or another libm gives another
    bed for the same seed and code. Footprints and entries of one case are means and pairs
    over *one* bed, so a row on another realization must not join them; its bed's packing,
    the same float to the last bit for every row of one realization, tells the two apart."""
    out: dict[tuple, tuple[str, str]] = {}
    for r in rows:
        pack = r.get("packing_bulk") or ""
        if not pack:
            continue
        b = bed_of(r)
        if b not in out or r["finished_at"] < out[b][1]:
            out[b] = (pack, r["finished_at"])
    return {b: v[0] for b, v in out.items()}


def bed_targets(rows: list[dict]) -> dict[tuple, set[str]]:
    """The CPU targets (``numba_target``) the rows on each bed were compiled for; ``""`` for
    rows written before the column was (their target is not recorded)."""
    out: dict[tuple, set[str]] = {}
    for r in rows:
        if r.get("packing_bulk"):
            out.setdefault(bed_of(r), set()).add(r.get("numba_target") or "")
    return out


def rows_on_other_beds(rows: list[dict]) -> list[dict]:
    """The rows whose bed's packing differs from their bed's fingerprint
    (:func:`bed_fingerprints`): footprints of another realization of the same seed."""
    prints = bed_fingerprints(rows)
    return [r for r in rows if r.get("packing_bulk") and r["packing_bulk"] != prints[bed_of(r)]]


def other_beds_path(path: Path) -> Path:
    """``<stem>.other_beds.csv``: rows a sweep ran on another realization of a table's bed
    (:data:`OTHER_BED`), kept beside the table and out of it."""
    path = Path(path)
    return path.with_name(path.stem + ".other_beds.csv")


def certificates_path(path: Path) -> Path:
    """Where the version certificates of the results table ``path`` live: beside it,
    ``<stem>.versions.json`` (:func:`sinkenv.sweep.recertify` writes them)."""
    path = Path(path)
    return path.with_name(path.stem + ".versions.json")


def read_certificates(path: Path) -> list[dict]:
    """The certificates of the table ``path`` (empty if it has none): each says that code
    versions ``from`` and ``to`` gave bit-identical rows when rows of ``from`` were rerun
    under ``to`` (``rows_rerun``), on the CPU it names."""
    f = certificates_path(path)
    return json.loads(f.read_text())["certificates"] if f.is_file() else []


def equivalent_versions(version: str, certificates: list[dict]) -> set[str]:
    """``version`` and every version that ``certificates`` link it to, directly or through a
    chain (a certificate is a claim of equal results, so it links both ways)."""
    linked, todo = {version}, [version]
    while todo:
        v = todo.pop()
        for c in certificates:
            for a, b in ((c["from"], c["to"]), (c["to"], c["from"])):
                if a == v and b not in linked:
                    linked.add(b)
                    todo.append(b)
    return linked


def check_one_version(rows: list[dict], path: Path, version: str | None = None) -> None:
    """Refuse to extend a table of another code version (rows of a table written before the
    column existed count as an unknown version). Rows of a version that the table's
    certificates (:func:`read_certificates`) show equal to ``version`` are of the same
    version for this purpose."""
    version = version or code_version()
    theirs = sorted({version_of(r) for r in rows}
                    - equivalent_versions(version, read_certificates(path)))
    if theirs:
        raise MixedVersionsError(
            f"{path} holds rows of code version {', '.join(theirs)}; this code is {version}: "
            "a table must not mix versions (their DEM figures are not comparable). Write to "
            "a new --out file, move the old one aside to rerun every case, or, if the change "
            "should not move any result, rerun some of its rows with `sinkenv recertify` "
            "(bit for bit, or refused).")


def read_results(path: Path) -> list[dict]:
    """Whole rows of a results CSV (empty if the file does not exist). Our writes are atomic;
    a file torn by anything else loses only its incomplete rows, which are run again."""
    if not path.is_file():
        return []
    with path.open(newline="") as fh:
        return [r for r in csv.DictReader(fh) if _complete(r)]


def read_campaign(paths) -> tuple[list[dict], str]:
    """The finished rows of several campaign tables (one per soil and gravity, say) and their
    one code version. Refuses an empty table and tables of two versions: rows of two codes
    are two chaotic histories, and maybe two physics, so one fit never mixes them; unless
    the tables' certificates (:func:`read_certificates`) show the versions gave bit-identical
    rows, and then the version returned names them all, joined by ``=``."""
    rows, versions, certificates = [], set(), []
    for p in paths:
        got = read_results(Path(p))
        if not got:
            raise ValueError(f"sweep {p} holds no finished rows")
        rows += got
        versions |= {version_of(r) for r in got}
        certificates += read_certificates(Path(p))
    first = sorted(versions)[0]
    if not versions <= equivalent_versions(first, certificates):
        raise ValueError(f"the sweeps hold rows of {len(versions)} code versions "
                         f"({', '.join(sorted(versions))}): fit one campaign at a time")
    return rows, "=".join(sorted(versions))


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


def _values(rows: list[dict], column: str) -> list[str]:
    """The distinct non-empty values of ``column``, numbers in numeric order."""
    def text(v) -> str:  # rows read back hold strings, rows just run their own types
        if v is None:
            return ""
        try:
            return f"{float(v):g}"
        except ValueError:
            return str(v)

    vals = {text(r.get(column)) for r in rows} - {""}
    try:
        return sorted(vals, key=float)
    except ValueError:
        return sorted(vals)


def peak_factor_of(key: str) -> str | None:
    """The ``peak_factor`` a row's key names (``...|peak1.5``), as written; None for 1."""
    return next((p[4:] for p in key.split("|") if p.startswith("peak")), None)


def regenerate_command(rows: list[dict], path: Path) -> str:
    """The ``sinkenv sweep`` command that makes (or resumes) the grid these rows span."""
    def joined(column: str) -> str:
        return ",".join(_values(rows, column))

    cmd = [f"sinkenv sweep --backend {joined('backend')} --slopes {joined('slope_deg')}",
           f"--entries {joined('entry')} --soils {joined('soil')} --gravities {joined('gravity')}",
           f"--radii-mm {joined('radius_mm')} --seeds {joined('seed')}"]
    if joined("footprint_mm"):
        cmd.append(f"--footprints-mm={joined('footprint_mm')}")
    factors = sorted({f for f in (peak_factor_of(r["key"]) for r in rows) if f})
    if factors:
        cmd.append(f"--peak-factor {','.join(factors)}")
    cmd.append(f"--out {path.as_posix()}")
    return " ".join(cmd)


def datasheet(rows: list[dict], path: Path, commit: str | None = None,
              planned: list[dict] | None = None) -> str:
    """A Markdown datasheet of a results table: what was run, the code version, the wall time,
    how to regenerate it, the cases (rows, mean sinkage at the peak), which rows are slope
    failures and which are errors. ``planned``: the sweep's whole grid (each a dict of the
    case's fields and ``key``), when it is known; the command then makes all of it."""
    path = Path(path)
    status = {s: [r for r in rows if r["status"] == s] for s in STATUSES}
    counts = Counter(version_of(r) for r in rows)
    versions = (sorted(counts) if len(counts) < 2
                else [f"{v} ({n} rows)" for v, n in sorted(counts.items())])
    wall = sum(float(r["wall_s"]) for r in rows if r.get("wall_s") not in (None, "")
               and float(r["wall_s"]) == float(r["wall_s"]))
    stamps = sorted(r["finished_at"] for r in rows)
    lines = [f"# {path.name}: a campaign as data", "",
             f"{len(rows)} rows" + _plan_phrase(rows, planned)
             + f": {len(status['ok'])} ok, {len(status['slope_failure'])} slope "
             f"failures, {len(status['error'])} errors. One row per bed and footprint of a case "
             "(columns: `sinkenv/campaign_table.py`); `curve` holds the load-sinkage curve as JSON.",
             "",
             f"- Code version (`sinkenv.io.code_version`, the scope that can change the rows): "
             f"{', '.join(versions)}" + (f"; datasheet written at commit {commit}" if commit else ""),
             *certificate_lines(path),
             "- Compiled for (the CPU target numba built the kernels for; a bed is one "
             "realization of its seed on one target): " + ", ".join(
                 f"{t or 'not recorded'} ({n} rows)"
                 for t, n in sorted(Counter(r.get("numba_target") or "" for r in rows).items())),
             f"- Wall time: {wall / 3600:.2f} h summed over the rows"
             + (f", finished {stamps[0]} to {stamps[-1]}" if stamps else ""),
             "- Regenerate or resume (finished rows are kept; code of another version is refused "
             "unless rows rerun under it gave the same bits, `sinkenv recertify`):", "",
             f"      {regenerate_command(list(planned or []) + rows, path)}" if rows else "", "",
             "## Cases", "",
             "| backend | soil | gravity | entry | slope, deg | peak load, N | rows ok / failed / error | "
             "sinkage at the peak, mean of the ok rows, mm |", "|---|---|---|---|---|---|---|---|"]
    cases: dict[tuple, list[dict]] = {}
    for r in rows:
        k = (r["backend"], r["soil"], r["gravity"], r["entry"], float(r["slope_deg"]),
             r.get("peak_load_N") or "")
        cases.setdefault(k, []).append(r)
    for k in sorted(cases, key=lambda k: (k[:4], k[4])):
        rs = cases[k]
        ok = [float(r["sinkage_mm"]) for r in rs if r["status"] == "ok" and r["sinkage_mm"]]
        counts = " / ".join(str(sum(r["status"] == s for r in rs)) for s in STATUSES)
        peak = f"{float(k[5]):.1f}" if k[5] else "-"
        mean = f"{sum(ok) / len(ok):.2f}" if ok else "-"
        lines.append(f"| {k[0]} | {k[1]} | {k[2]} | {k[3]} | {k[4]:g} | {peak} | {counts} | {mean} |")
    lines += entries_section(rows)
    lines += scatter_section(rows)
    lines += ["", "## Slope failures", ""]
    def runout(r: dict) -> str:
        x = r.get("runout_diameters") or runout_from_message(r.get("message") or "")
        return f"{float(x):.2f}" if x else "-"

    lines += [f"- `{r['key']}`: surface run-out {runout(r)} diameters; {r.get('message') or ''}"
              .rstrip("; ") for r in status["slope_failure"]] or ["None."]
    lines += ["", "## Errors", ""]

    def kept(r: dict) -> str:
        if not r.get("curve"):
            return ""
        load = json.loads(r["curve"])["load_N"]
        return f" (its curve kept up to {load[-1]:.1f} N, where it stopped)" if load else ""

    lines += [f"- `{r['key']}`: {r.get('message') or ''}{kept(r)}"
              for r in status["error"]] or ["None."]
    in_table = {r["key"] for r in rows}  # a case since run where its bed is the table's is done
    elsewhere = [r for r in read_other_beds(other_beds_path(path)) if r["key"] not in in_table]
    if elsewhere:
        lines += ["", "## Cases to run on another machine", "",
                  "Where they were last tried, their beds were (built and compared, or known "
                  "from the target the table's rows record) other realizations of their seeds "
                  f"than the table's rows on them (`{other_beds_path(path).name}`, "
                  "`sinkenv.campaign_table.bed_fingerprints`): a sweep on the machine kind the "
                  "table's rows came from runs them.", ""]
        lines += [f"- `{r['key']}` ({r['finished_at']}): {r.get('message') or ''}"
                  for r in elsewhere]
    return "\n".join(lines) + "\n"


def read_other_beds(path: Path) -> list[dict]:
    """The rows of an other-beds file (:func:`other_beds_path`; status :data:`OTHER_BED`,
    which :func:`read_results` does not take as a table's)."""
    if not path.is_file():
        return []
    with path.open(newline="") as fh:
        return [r for r in csv.DictReader(fh) if r.get("status") == OTHER_BED]


def _plan_phrase(rows: list[dict], planned: list[dict] | None) -> str:
    """How the rows stand to the last sweep's grid: "of the N planned" when that grid holds
    them all; otherwise (a sweep of a part first, `PRIORITY` in `campaign_tranches.sh`) how
    many of its cases are done and how many rows came from other sweeps into the same table."""
    if not planned:
        return ""
    keys = {p["key"] for p in planned}
    mine = sum(r["key"] in keys for r in rows)
    if mine == len(rows):
        return f" of the {len(planned)} planned"
    return (f" ({mine} of the {len(planned)} cases of the last sweep's grid, {len(rows) - mine} "
            "from other sweeps into this table)")


def _by_planet(rows: list[dict]):
    """(soil, gravity, its rows, the planet's bench peak in N: 66 N x g / 9.81) for each soil and
    gravity the rows with a curve hold, in order: the datasheet's sections are per planet."""
    from sinkenv.constants import BENCH_PEAK_LOAD

    for soil, gravity in sorted({(r["soil"], r["gravity"]) for r in rows if r.get("curve")}):
        mine = [r for r in rows if r["soil"] == soil and r["gravity"] == gravity]
        yield soil, gravity, mine, BENCH_PEAK_LOAD * gravity_value(gravity) / gravity_value("earth")


def entries_section(rows: list[dict]) -> list[str]:
    """The datasheet's "fast against slow" lines: at each slope of each soil and gravity, the
    paired difference at the planet's bench peak (:func:`entry_difference`); nothing where no
    bed has both entries."""
    out = []
    for soil, gravity, mine, peak in _by_planet(rows):
        for slope in sorted({float(r["slope_deg"]) for r in mine}):
            d = entry_difference(mine, slope, peak)
            if d is None:
                continue
            ci = f" +- {d['diff_ci_percent']:.1f}" if d["n_beds"] > 1 else " (no CI)"
            out.append(f"| {soil} | {gravity} | {slope:g} | {d['n_beds']} | {d['slow_mm']:.2f} | "
                       f"{d['fast_mm']:.2f} | {d['diff_percent']:+.1f}{ci} |")
    if not out:
        return []
    return ["", "## Fast entry against slow", "",
            "At the planet's bench peak (66 N x g / 9.81), paired by footprint (both entries run on "
            "the same beds and offsets): per bed the mean of its footprints' 100 (fast / slow - 1), "
            "then the mean over beds with its 95 % CI over beds "
            "(`sinkenv.campaign_table.paired_difference`). A fast row is read where its rise "
            "to the table's peak passes the bench peak, faster than the bench protocol's rise "
            "that ends there: on the x5 Toyoura beds that reading is 4 % (flat) to 5 to 8 % "
            "(5 to 20 deg) shallower than the bench protocol's fast entry "
            "(docs/validation.md, \"The campaign's fast rows are read on a rise to 99 N\").", "",
            "| soil | gravity | slope, deg | beds | slow, mm | fast, mm | fast - slow, % of slow |",
            "|---|---|---|---|---|---|---|"] + out


def scatter_section(rows: list[dict]) -> list[str]:
    """The datasheet's "scatter" lines: for each soil and gravity, the bed means' scatter at the
    planet's bench peak pooled over its cases (:func:`pooled_bed_scatter`) and the CI it gives a
    case of the table's own number of beds (the one most of its cases have), beside the t
    factor a case's CI over those beds alone takes; nothing where fewer than two cases have
    two beds."""
    from collections import Counter

    from sinkenv.stats import t_factor

    out = []
    for soil, gravity, mine, peak in _by_planet(rows):
        means = bed_means(mine, peak, whole_beds=True)
        s = pooled_bed_scatter(means)
        if s is not None:
            beds = Counter(len(v) for v in means.values() if len(v) >= 2).most_common(1)[0][0]
            out.append(f"| {soil} | {gravity} | {s['n_cases']} | {100 * s['sd']:.2f} | {s['df']} | "
                       f"{s['bartlett_p']:.2f} | {beds} | +-{pooled_ci_percent(beds, s):.1f} | "
                       f"{t_factor(beds):.2f} |")
    if not out:
        return []
    return ["", "## Scatter of the bed means", "",
            "At the planet's bench peak: each case's bed means (beds with all their footprints) "
            "relative to its mean, pooled over the cases "
            "(`sinkenv.campaign_table.pooled_bed_scatter`; Bartlett's test of equal scatter: a "
            "small p says not to pool), and the 95 % CI that gives a case of the table's beds "
            "(B, the number most of its cases have), against the t factor of a CI over its own "
            "B beds alone.", "",
            "| soil | gravity | cases | sd, % of the mean | degrees of freedom | Bartlett p | "
            "beds a case (B) | pooled CI of B beds, % | t on its own B |",
            "|---|---|---|---|---|---|---|---|---|"] + out


def certificate_lines(path: Path) -> list[str]:
    """The datasheet's lines on the table's version certificates (none without any)."""
    return [f"- Versions certified equal: {c['from']} = {c['to']} ({len(c['rows_rerun'])} rows of "
            f"{c['from']} rerun under {c['to']} gave the same bits in "
            f"{', '.join('`' + f + '`' for f in c['fields'])}; {c['date']}, CPU {c['cpu']}, "
            f"numba target {c['numba_target']}: "
            + ", ".join(f"`{r['key']}`" for r in c["rows_rerun"]) + ")"
            for c in read_certificates(path)]


def datasheet_path(path: Path) -> Path:
    """Where the datasheet of the results table ``path`` lives: beside it, ``.md``."""
    return Path(path).with_suffix(".md")


def write_datasheet(rows: list[dict], path: Path, planned: list[dict] | None = None,
                    commit: str | None = None) -> Path:
    """Write :func:`datasheet` beside ``path`` (atomically); ``commit`` the checkout's
    (:func:`sinkenv.io.git_commit` when not given)."""
    from sinkenv.io import git_commit

    out = datasheet_path(path)
    write_bytes_atomic(out, datasheet(rows, path, commit or git_commit(), planned).encode())
    return out


_RUNOUT = re.compile(r"run-out ([0-9.]+(?:[eE][+-]?[0-9]+)?) particle diameters")


def runout_from_message(message: str) -> float | None:
    """The surface run-out (particle diameters) a slope failure's message states
    (:func:`sinkenv.slope_verdict.slope_failure` writes it there), or None. A failed case
    returns no result, so its run-out reaches the table through the message."""
    m = _RUNOUT.search(message)
    return float(m.group(1)) if m else None


def sinkage_at(row: dict, load: float) -> float:
    """A finished row's sinkage at ``load`` N, mm, read off its curve (linear between points)."""
    import numpy as np

    c = json.loads(row["curve"])
    if not c["load_N"][0] <= load <= c["load_N"][-1]:
        raise ValueError(f"load {load:g} N is outside the row's curve "
                         f"[{c['load_N'][0]:g}, {c['load_N'][-1]:g}] N ({row['key']})")
    return float(np.interp(load, c["load_N"], c["sinkage_mm"]))


def paired_difference(slow: dict, fast: dict) -> dict | None:
    """The fast entry against the slow one, paired by footprint: the one statistic for both
    the campaign's datasheet (:func:`entry_difference`) and the compression study
    (``benchmarks/compression_summary.py``).

    ``slow`` and ``fast`` map a footprint ``(seed, offset)`` to its sinkage (mm; the offset
    may be None for a bed's averaged row). The two entries run on the same beds and offsets,
    so a footprint is the pair (its patch of the bed is shared, which cancels most of the
    bed's and the patch's own scatter); footprints without a partner are left out. Per bed:
    the mean of its pairs' differences ``fast - slow`` (mm) and of their ratios ``100 (fast /
    slow - 1)`` (%); then the mean over beds with its Student-t 95 % CI (the bed is the
    independent unit, as in :func:`sinkenv.stats.nested_summary`; ``nan`` with one bed).
    Returns ``diff_mm``, ``diff_ci_mm``, ``diff_percent``, ``diff_ci_percent``, ``slow_mm``
    and ``fast_mm`` (the paired footprints' means over beds), ``n_beds``, ``n_pairs``; None
    where no footprint has both entries."""
    import numpy as np

    from sinkenv.stats import mean_ci

    beds: dict = {}
    for fp in sorted(set(slow) & set(fast), key=str):
        beds.setdefault(fp[0], []).append((float(slow[fp]), float(fast[fp])))
    if not beds:
        return None
    pairs = [np.array(beds[b]) for b in sorted(beds)]
    d_mm, ci_mm = mean_ci([float(np.mean(p[:, 1] - p[:, 0])) for p in pairs])
    d_pc, ci_pc = mean_ci([float(np.mean(100.0 * (p[:, 1] / p[:, 0] - 1.0))) for p in pairs])
    return {"diff_mm": d_mm, "diff_ci_mm": ci_mm, "diff_percent": d_pc, "diff_ci_percent": ci_pc,
            "slow_mm": float(np.mean([p[:, 0].mean() for p in pairs])),
            "fast_mm": float(np.mean([p[:, 1].mean() for p in pairs])),
            "n_beds": len(pairs), "n_pairs": int(sum(len(p) for p in pairs))}


def entry_difference(rows: list[dict], slope_deg: float, load: float) -> dict | None:
    """The fast entry against the slow one at ``slope_deg`` and ``load`` N, the campaign's rows
    paired by footprint (:func:`paired_difference`; a row without a footprint offset is its
    bed's mean and pairs with the same bed's); None where no footprint has both entries."""
    by: dict[str, dict] = {"slow": {}, "fast": {}}
    for r in rows:
        if (r["status"] == "ok" and float(r["slope_deg"]) == float(slope_deg)
                and r["entry"] in by):
            x = r.get("footprint_mm")  # empty in a bed's averaged row
            fp = (str(r["seed"]), None if x in (None, "") else str(x))
            by[r["entry"]][fp] = sinkage_at(r, load)
    return paired_difference(by["slow"], by["fast"])


def bed_footprints(rows: list[dict], load: float) -> dict[tuple[float, str], list[list[float]]]:
    """Each case's finished footprints at ``load`` N, keyed ``(slope_deg, entry)``, grouped by
    bed seed (mm). A table of one soil and gravity."""
    beds: dict[tuple[float, str], dict[str, list[float]]] = {}
    for r in rows:
        if r["status"] == "ok":
            case = beds.setdefault((float(r["slope_deg"]), r["entry"]), {})
            case.setdefault(str(r["seed"]), []).append(sinkage_at(r, load))
    return {k: [v for _, v in sorted(b.items())] for k, b in sorted(beds.items())}


def bed_means(rows: list[dict], load: float, whole_beds: bool = False
              ) -> dict[tuple[float, str], list[float]]:
    """Each case's bed means at ``load`` N, keyed ``(slope_deg, entry)``: per bed seed the mean
    of its finished footprints' sinkages read there (mm; :func:`bed_footprints`).
    ``whole_beds``: only beds with as many finished footprints as the table's fullest bed (a
    mean of fewer footprints scatters more: a bed still being run, or one a footprint of which
    stopped, would not measure the same thing)."""
    cases = bed_footprints(rows, load)
    full = max((len(v) for b in cases.values() for v in b), default=0)
    return {k: [sum(v) / len(v) for v in b if not whole_beds or len(v) == full]
            for k, b in cases.items()}


def pooled_components(cases: dict) -> dict | None:
    """The two variance components, relative to each case's mean, pooled over the cases whose
    beds all have the same number F >= 2 of footprints and that have >= 2 beds (``cases``:
    :func:`bed_footprints`; :func:`sinkenv.stats.nested_summary` per case, its squares weighted
    by their degrees of freedom, B - 1 between beds and B (F - 1) within). Returns ``sd_bed``,
    ``sd_footprint`` (fractions), ``n_cases``; None where no case qualifies. A bed mean of F
    footprints then scatters by ``sqrt(sd_bed^2 + sd_footprint^2 / F)``."""
    from sinkenv.stats import nested_summary

    vb = wb = vf = wf = 0.0
    n = 0
    for beds in cases.values():
        sizes = {len(v) for v in beds}
        if len(beds) < 2 or len(sizes) != 1 or min(sizes) < 2:
            continue
        s, b, f = nested_summary(beds), len(beds), sizes.pop()
        vb += (s["sd_bed"] / s["mean"]) ** 2 * (b - 1)
        wb += b - 1
        vf += (s["sd_footprint"] / s["mean"]) ** 2 * b * (f - 1)
        wf += b * (f - 1)
        n += 1
    if not n:
        return None
    return {"sd_bed": (vb / wb) ** 0.5, "sd_footprint": (vf / wf) ** 0.5, "n_cases": n}


def pooled_bed_scatter(cases: dict, level: float = 0.95) -> dict | None:
    """The scatter of bed means relative to their case's mean, pooled over the cases of a
    table (``cases``: bed means per case, :func:`bed_means`; cases of one bed are left out).

    A case's CI over its own 3 beds has 2 degrees of freedom (t = 4.30); if the bed means of
    every case scatter by the same fraction of their mean, the cases' squared relative
    deviations pool into one estimate of that fraction with sum(B - 1) degrees of freedom:
    ``sd = sqrt(sum_cases sum_beds (m_b / m - 1)^2 / sum_cases (B - 1))``. Its CI for a case of
    B beds is ``t_{df} sd / sqrt(B)`` of the case's mean (:func:`pooled_ci_percent`). The
    assumption is tested, not taken: ``bartlett_p`` is Bartlett's test of equal variances of the
    cases' relative bed means (a small p says the scatter differs between cases and the pooled
    CI should not be used). Give it whole beds (``bed_means(..., whole_beds=True)``): a bed mean
    of fewer footprints scatters more. Returns ``sd`` (a fraction), ``df``,
    ``n_cases``, ``bartlett_p``, ``level``; None with fewer than two cases of two beds."""
    import numpy as np
    from scipy import stats as st

    rel = [np.asarray(v, float) / float(np.mean(v)) for v in cases.values() if len(v) >= 2]
    if len(rel) < 2:
        return None
    df = sum(len(r) - 1 for r in rel)
    sd = float(np.sqrt(sum(float(((r - 1.0) ** 2).sum()) for r in rel) / df))
    p = float(st.bartlett(*rel).pvalue) if all(np.ptp(r) > 0 for r in rel) else float("nan")
    return {"sd": sd, "df": int(df), "n_cases": len(rel), "bartlett_p": p, "level": level}


def pooled_ci_percent(n_beds: int, scatter: dict) -> float:
    """Half-width of the CI of a case of ``n_beds`` beds with the pooled scatter
    (:func:`pooled_bed_scatter`), in per cent of its mean: ``100 t_{df} sd / sqrt(n_beds)``."""
    from scipy import stats as st

    t = float(st.t.ppf(0.5 * (1.0 + scatter["level"]), scatter["df"]))
    return 100.0 * t * scatter["sd"] / n_beds ** 0.5
