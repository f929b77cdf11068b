"""One chart of cost against error for every sinkage method (``sinkenv chart``).

Each point is a backend at one setting. Its cost is the wall time of one footstep (one load
cycle from the 5 N preload to 66 N; for the DEM, one footprint on a cached bed, bed
preparation excluded and reported apart); its error is the mean absolute percentage
difference from the bench's four measured points (0, 15, 25, 35 deg; slow entry, as
measured). A method that reports a slope failure where the bench measured a sinkage scores
100 % at that point (and the point lists it under ``failed_slopes``).

What each backend was fitted to is in the README: only the 0-degree point (and the repose
angles), so the 15, 25 and 35 degree errors are predictions for every method. Two points come
from data rather than runs of their own: the DEM campaign (``sinkenv sweep``: the defaults'
ensembles, read at 66 N) and the model distilled from it, which was fitted to the campaign
only, so all four bench points are predictions for it too.

Every finished case is written atomically to the results file; a rerun resumes.
"""

from __future__ import annotations

import json
import math
import time
import warnings
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path

from tqdm import tqdm

from sinkenv.bench import BenchCase, DEMSettings
from sinkenv.errors import SlopeFailure
from sinkenv.io import write_json_atomic
from sinkenv.reference import bench_sinkage


@dataclass(frozen=True)
class ChartSetting:
    backend: str
    label: str
    dem: DEMSettings = field(default_factory=DEMSettings)
    mount: str = "turret"
    wrist: str = "rigid"


def default_settings() -> list[ChartSetting]:
    """The points run by the chart itself: the fast backends and the rigid floor (seconds in
    all). The DEM's points come from its campaigns (``campaign``), which run the defaults'
    ensembles at every slope; :func:`dem_settings` adds DEM runs of other resolutions."""
    return [ChartSetting("bekker", "closed form"), ChartSetting("rft", "2 mm elements"),
            ChartSetting("rigid", "no soil")]


def dem_settings() -> list[ChartSetting]:
    """The DEM at three load-law time scalings on one bed (seed 0) and 3 footprints, the rigid
    wrist (compression 20, 10 = the default until 2026-12-21, 5 = the default since; particle
    size would need the repose calibration redone at each size), and at x10 with the palm
    free across the load axis (README, "How the load is held"). Each is named by its
    compression, so a change of the default does not relabel a measured point. Hours on 2
    cores where the beds are not cached (``sinkenv chart --dem-settings``)."""
    one_bed = replace(DEMSettings(), seeds=(0,))
    return [*[ChartSetting("dem", f"time x{k:g}, 1 bed x 3 footprints",
                           replace(one_bed, time_compression=k)) for k in (20.0, 10.0, 5.0)],
            ChartSetting("dem", "time x10, 1 bed x 3 footprints, free palm",
                         replace(one_bed, time_compression=10.0), mount="free")]


def _key(s: ChartSetting, slope: float) -> str:
    return f"{s.backend}|{s.label}|{slope:g}"


#: the backends whose runs depend on a fit in ``models/fast_backends.json``
FITTED_BACKENDS = ("bekker", "rft")


def stamp_of(setting: ChartSetting) -> dict:
    """What a run's result depends on beyond its key: the code (the DEM scope for the DEM,
    whose runs take hours: a change outside it does not move them; the whole package for the
    backends that rerun in seconds), the restraint, and a fitted backend's fit
    (:func:`fit_of`). A finished run whose stamp differs from today's is run again."""
    from sinkenv.io import code_version

    stamp = {"code": code_version("dem" if setting.backend == "dem" else "all"),
             "mount": setting.mount, "wrist": setting.wrist}
    fit = fit_of(setting.backend)
    return stamp | ({"fit": fit} if fit else {})


def fit_of(backend: str) -> str | None:
    """A short hash of ``backend``'s section of ``models/fast_backends.json`` (None for a
    backend with no fit there): a chart run records it, and a run of another fit is stale."""
    if backend not in FITTED_BACKENDS:
        return None
    import hashlib

    from sinkenv.terramechanics.fitted import load_fast_backends

    section = json.dumps(load_fast_backends()[backend], sort_keys=True)
    return hashlib.sha256(section.encode()).hexdigest()[:16]


def run_point(setting: ChartSetting, slope: float) -> dict:
    """One bench case (slow entry, 66 N, Earth, Toyoura) of the chart, with its stamp
    (:func:`stamp_of`) and, for the DEM, the resolution it ran at."""
    extra = {"dem": asdict(setting.dem)} if setting.backend == "dem" else {}
    return run_bench_point(setting, slope) | {"stamp": stamp_of(setting)} | extra


def run_bench_point(setting: ChartSetting, slope: float) -> dict:
    """The bench case of :func:`run_point`, run."""
    case = BenchCase(slope_deg=slope, entry="slow", backend=setting.backend, dem=setting.dem,
                     mount=setting.mount, wrist=setting.wrist)
    t0 = time.perf_counter()
    try:
        r = case.run()
    except SlopeFailure as exc:
        return {"slope_deg": slope, "failed": True, "error": str(exc),
                "total_wall_s": time.perf_counter() - t0}
    n_steps = (len(setting.dem.footprints) * len(setting.dem.seeds) if setting.backend == "dem"
               else 1)
    return {"slope_deg": slope, "failed": False, "sinkage_mm": 1e3 * r.sinkage_m,
            "wall_s_per_step": r.wall_s / n_steps, "prepare_s": r.extras.get("prepare_s", 0.0),
            "total_wall_s": time.perf_counter() - t0}


def summarise(setting: ChartSetting, runs: list[dict]) -> dict:
    ref = bench_sinkage()
    errs, walls, failed = [], [], []
    for r in runs:
        z_ref = 1e3 * ref[r["slope_deg"]]
        if r["failed"]:
            errs.append(100.0)
            failed.append(r["slope_deg"])
        else:
            errs.append(100.0 * abs(r["sinkage_mm"] - z_ref) / z_ref)
            walls.append(r["wall_s_per_step"])
    defined = [e for e, r in zip(errs, runs) if not r["failed"]]
    return {"backend": setting.backend, "setting": setting.label,
            "wall_s_per_step": sum(walls) / len(walls) if walls else None,
            "mape_percent": sum(errs) / len(errs), "failed_slopes": failed,
            "mape_percent_where_defined": sum(defined) / len(defined) if defined else None,
            "errors_percent": dict(zip([f"{r['slope_deg']:g}" for r in runs], errs)),
            "sinkage_mm": {f"{r['slope_deg']:g}": r.get("sinkage_mm") for r in runs}}


def time_footstep(setting: ChartSetting, repeats: int = 1) -> float:
    """Best wall time (s) of one 0-degree slow-entry footstep (one footprint, cached bed)."""
    one = replace(setting.dem, footprints=(0.0,), seeds=(setting.dem.seed,))
    case = BenchCase(slope_deg=0.0, entry="slow", backend=setting.backend, dem=one,
                     mount=setting.mount, wrist=setting.wrist)
    case.run()  # warm: compile, load the bed
    best = math.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        case.run()
        best = min(best, time.perf_counter() - t0)
    return best


class IncompleteCampaign(ValueError):
    """A campaign table without a slow Toyoura case on Earth at every bench slope (yet)."""


def campaign_point(rows: list[dict], label: str = "") -> dict:
    """The DEM at the defaults as the campaign ran it (``sinkenv sweep`` rows: beds x
    footprints, curves to 1.5 x the peak), read at the bench's 66 N on each bench slope's
    ensemble mean curve. Cost: the median wall time of a row (one footprint on a cached bed,
    to 99 N: an upper bound of the 66-N footstep's). ``label`` names the campaign (say, its
    load law's compression), before its beds and footprints."""
    from statistics import median

    from sinkenv.distilled import campaign_cases

    ref = bench_sinkage()
    cases = {c["slope_deg"]: c for c in campaign_cases(rows)
             if c["soil"] == "toyoura" and c["entry"] == "slow" and abs(c["gravity"] - 9.81) < 1e-9}
    missing = [a for a in sorted(ref) if a not in cases]
    if missing:
        raise IncompleteCampaign(f"the campaign holds no slow Toyoura case on Earth at {missing} "
                                 "deg: the chart needs every bench slope")
    runs = [{"slope_deg": a, "failed": True, "error": "every bed kept flowing"}
            if cases[a]["failed"] else
            {"slope_deg": a, "failed": False, "sinkage_mm": cases[a]["sinkage_mm"],
             "wall_s_per_step": median(float(r["wall_s"]) for r in rows
                                       if r["status"] == "ok" and float(r["slope_deg"]) == a
                                       and r["entry"] == "slow")}
            for a in sorted(ref)]
    beds = max(c["n_beds"] for c in cases.values())
    fps = len({r["footprint_mm"] for r in rows})
    what = f"the campaign{' ' + label if label else ''}: {beds} beds x {fps} footprints, to 99 N"
    return summarise(ChartSetting("dem", what), runs)


def distilled_point(model=None, repeats: int = 20000) -> dict:
    """The distilled model (``models/distilled_model.json`` unless ``model``) on the chart: its
    error against the bench's points (slow entry, 66 N), its cost the mean wall time of one
    footstep call (``repeats`` of them), and its leave-one-slope-out miss against the DEM
    (the model's own provenance) under ``cv_mean_abs_percent`` / ``cv_max_abs_percent``."""
    from sinkenv.distilled import load_distilled

    model = model if model is not None else load_distilled()
    runs = []
    for a in sorted(bench_sinkage()):
        z, _, failed = model.sinkage(66.0, a, 9.81, 0.0, "toyoura")
        t0 = time.perf_counter()
        for _ in range(repeats):
            model.sinkage(66.0, a, 9.81, 0.0, "toyoura")
        wall = (time.perf_counter() - t0) / repeats
        runs.append({"slope_deg": a, "failed": True, "error": "the campaign's slope failure"}
                    if failed else
                    {"slope_deg": a, "failed": False, "sinkage_mm": 1e3 * z,
                     "wall_s_per_step": wall})
    tables = model.provenance.get("sweeps") or []
    source = ", ".join(Path(t).parent.name if Path(t).parent.name != "results" else Path(t).stem
                       for t in tables) or "the campaign"
    point = summarise(ChartSetting("distilled", f"{model.model_class}, from {source}"), runs)
    cv = model.provenance.get("cross_validation", {}).get(model.model_class, {})
    point.update(cv_mean_abs_percent=cv.get("mean_abs_percent"),
                 cv_max_abs_percent=cv.get("max_abs_percent"))
    return point


def run_chart(path: Path, settings: list[ChartSetting] | None = None,
              progress: bool = True, retime: bool = False,
              campaign: Path | list | None = None) -> dict:
    """Run (or resume) every point; return ``{"points": [...], "runs": {...}}``.

    A finished run is kept while its stamp (:func:`stamp_of`: code, restraint, fit) is
    today's; others are run again (runs of settings not asked for are left in the file).
    ``retime``: measure each setting's cost again as one 0-degree footstep on a quiet machine
    (:func:`time_footstep`, recorded under ``"timings"``); the chart then uses that, not the
    mean wall time of the error runs (which a busy machine inflates). A refit keeps the
    timing (it changes parameters, not the work of a footstep). ``campaign``: DEM campaign
    tables, a path or ``(path, label)`` each, whose points (and the distilled model's) join
    the chart."""
    settings = settings or default_settings()
    slopes = sorted(bench_sinkage())
    old = json.loads(path.read_text()) if path.is_file() else {}
    done = old.get("runs", {})
    timings = old.get("timings", {})
    for s in settings:
        stamp = stamp_of(s)
        for k in [k for a in slopes if (k := _key(s, a)) in done and done[k].get("stamp") != stamp]:
            del done[k]
    todo = [(s, a) for s in settings for a in slopes if _key(s, a) not in done]
    for s, a in tqdm(todo, desc="chart", unit="case", disable=not progress):
        done[_key(s, a)] = run_point(s, a)
        write_json_atomic(path, {"points": [], "runs": done, "timings": timings})
    if retime:
        for s in tqdm(settings, desc="timing", unit="setting", disable=not progress):
            reps = 3 if s.backend in ("bekker", "rigid", "rft") else 1
            timings[f"{s.backend}|{s.label}"] = time_footstep(s, reps)
            write_json_atomic(path, {"points": [], "runs": done, "timings": timings})
    points = [summarise(s, [done[_key(s, a)] for a in slopes]) for s in settings]
    for p in points:
        t = timings.get(f"{p['backend']}|{p['setting']}")
        if t is not None:
            p["wall_s_per_step_runs"] = p["wall_s_per_step"]
            p["wall_s_per_step"] = t
    tables = [] if campaign is None else [campaign] if isinstance(campaign, (str, Path)) \
        else list(campaign)
    if tables:  # the DEM at the defaults, and the model distilled from it
        from sinkenv.campaign_table import read_results

        for t in tables:
            table, label = (t, "") if isinstance(t, (str, Path)) else t
            try:
                points.append(campaign_point(read_results(Path(table)), label))
            except IncompleteCampaign as exc:  # a campaign still running: its point later
                warnings.warn(f"{table} is left off the chart: {exc}", stacklevel=2)
        try:
            points.append(distilled_point())
        except FileNotFoundError:  # no model fitted yet: the campaigns' points alone
            pass
    out = {"points": points, "runs": done, "timings": timings}
    write_json_atomic(path, out)
    return out
