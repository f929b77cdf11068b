"""The ``sinkenv`` command line: ``bench`` (the main job) and ``render``."""

from __future__ import annotations

import argparse
import json
import re
import sys
from pathlib import Path



def _slopes(text: str) -> list[float]:
    if text.strip().lower() == "all":
        return [float(s) for s in range(0, 40, 5)]
    try:
        out = [float(s) for s in text.split(",") if s.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(f"--slopes must be comma-separated numbers in deg, got {text!r}") from None
    if not out:
        raise argparse.ArgumentTypeError("--slopes must hold at least one slope in [0, 45] deg")
    return out


def _seeds(text: str) -> list[int]:
    from sinkenv.validation import parse_seeds

    try:
        return parse_seeds(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def _words(text: str) -> list[str]:
    return [w.strip() for w in text.split(",") if w.strip()]


def _numbers(text: str) -> list[float]:
    try:
        return [float(w) for w in _words(text)]
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected comma-separated numbers, got {text!r}") from None


#: ``sinkenv bench`` options that go to :class:`~sinkenv.bench.DEMSettings` under their own name
_DEM_FIELDS = ("young_scale", "time_compression", "fill_friction", "fill_rolling_friction",
               "gravity_scaling")
#: ``sinkenv bench`` options that set the simulation (None unless given)
DEM_ONLY_OPTIONS = ("radius_mm", *_DEM_FIELDS, "seeds", "seed", "footprints_mm", "timestep")


def _dem_settings(args: argparse.Namespace):
    from dataclasses import replace

    from sinkenv.bench import DEMSettings

    s = DEMSettings()
    kw = {}
    if args.radius_mm is not None:
        kw["radius"] = 1e-3 * args.radius_mm
    for name in _DEM_FIELDS:
        if getattr(args, name, None) is not None:
            kw[name] = getattr(args, name)
    seeds, seed = getattr(args, "seeds", None), getattr(args, "seed", None)
    if seeds is not None and seed is not None:
        raise ValueError("give either --seeds or --seed, not both")
    if seeds is not None or seed is not None:
        kw["seeds"] = tuple(seeds) if seeds is not None else (seed,)
    if getattr(args, "footprints_mm", None) is not None:
        kw["footprints"] = tuple(1e-3 * x for x in args.footprints_mm)
    return replace(s, **kw) if kw else s


def _cmd_bench(args: argparse.Namespace) -> int:
    from sinkenv.bench import BenchCase

    if args.backend == "distilled":
        return _report_bench(args, _distilled_runs(args), "distilled")
    dem = _dem_settings(args)
    cases = [BenchCase(slope_deg=s, entry=args.entry, gravity=args.gravity, backend=args.backend,
                       soil=args.soil, peak_load=args.peak_load, preload=args.preload,
                       rate=args.rate,
                       timestep=args.timestep, dem=dem, mount=args.mount,
                       pivot_height=None if args.pivot_height_mm is None
                       else 1e-3 * args.pivot_height_mm,
                       wrist_stiffness=args.wrist_stiffness, wrist=args.wrist)
             for s in args.slopes]
    from sinkenv.validation import check_int

    check_int("--workers", args.workers, 1, 1024)
    store = FootstepStore(_footsteps_path(args.json), _bench_request(args)) if args.json else None
    runs = [({"slope_deg": c.slope_deg, "entry": c.entry, "soil": c.soil, "gravity": c.gravity},
             (lambda c=c: run_ensemble(c, args.workers, not args.quiet, store))
             if args.backend == "dem" else (lambda c=c: c.run(progress=not args.quiet)))
            for c in cases]
    code = _report_bench(args, runs, f"{args.backend} ground")
    if store is not None:
        store.finish()
    return code


# -- a DEM case's footsteps: on worker processes, each kept as it finishes ------------------

def _footsteps_path(json_path: Path | None) -> Path | None:
    """Where ``sinkenv bench --json PATH`` keeps the finished footsteps of its unfinished
    cases: ``PATH.footsteps.json`` (removed when the run completes)."""
    return None if json_path is None else json_path.with_name(json_path.name + ".footsteps.json")


def _footstep_key(case, seed: int, offset: float) -> str:
    return f"{case.slope_deg:g}|{case.entry}|{case.soil}|{case.gravity}|{seed}|{offset!r}"


class FootstepStore:
    """The finished footsteps (one bed, one footprint) of ``sinkenv bench``'s unfinished DEM
    cases, written atomically after each, so a stopped run loses at most the footsteps under
    way, not the case. Kept for one request (options and code version, as the ``--json``
    file); a store of another request is set aside, not read. Each result is stored exactly
    (SI floats, repr-exact in JSON): a resumed case gives the bits an unbroken run gives."""

    def __init__(self, path: Path | None, request: dict):
        self.path, self.request = path, request
        self.done: dict[str, dict] = {}
        if path is not None and path.is_file():
            try:
                old = json.loads(path.read_text())
            except (OSError, json.JSONDecodeError):
                old = {}
            if old.get("request") == request:
                self.done = dict(old.get("footsteps", {}))

    def get(self, key: str):
        """The stored result of footstep ``key``: a BenchResult, a slope failure's message
        (str), or None."""
        d = self.done.get(key)
        if d is None:
            return None
        return d["slope_failure"] if "slope_failure" in d else _result_from_record(d["result"])

    def put(self, key: str, value) -> None:
        self.done[key] = ({"slope_failure": value} if isinstance(value, str)
                          else {"result": _result_record(value)})
        self._write()

    def _write(self) -> None:
        from sinkenv.io import write_json_atomic

        if self.path is not None:
            write_json_atomic(self.path, {"request": self.request, "footsteps": self.done})

    def finish(self) -> None:
        """The run is complete (its cases are in the ``--json`` file): remove the store."""
        if self.path is not None:
            self.path.unlink(missing_ok=True)


def _result_record(r) -> dict:
    from dataclasses import asdict

    return asdict(r)


def _result_from_record(d: dict):
    from sinkenv.bench.simulation import BenchResult, LoadCurve

    return BenchResult(**{**d, "curve": LoadCurve(**d["curve"])})


def _footstep(case, seed: int, offset: float):
    """One footstep of a DEM case (a worker's task): its BenchResult, or the slope failure's
    message where the bed failed."""
    from sinkenv.errors import SlopeFailure

    try:
        return case.simulate(False, offset, seed)[1]
    except SlopeFailure as exc:
        return str(exc)


def _one_thread() -> None:
    """A worker process's numba: one thread (the workers are the parallelism)."""
    import numba

    numba.set_num_threads(1)


def run_ensemble(case, workers: int = 1, progress: bool = False,
                 store: FootstepStore | None = None):
    """A DEM bench case's ensemble (every footprint on every bed seed), as
    :meth:`BenchCase.run <sinkenv.bench.BenchCase.run>` gives it, its footsteps run on
    ``workers`` processes of one numba thread each (1: here, on this process's threads) and
    kept in ``store`` as they finish (those it holds are not run again).

    Each footstep is deterministic on one CPU target at any thread count, so the result is
    the same bits whatever ``workers``. The footsteps go out footprint by footprint across
    the beds, so the first ``workers`` build different beds (a bed is built once, under its
    cache lock). A bed whose slope failed is recorded in ``failed_beds``; if every bed
    failed, :class:`~sinkenv.errors.SlopeFailure`."""
    import concurrent.futures as cf
    import multiprocessing

    from sinkenv.bench.cases import ensemble_result
    from sinkenv.errors import SlopeFailure
    from sinkenv.progress import phase_bar

    seeds, offsets = list(case.dem.seeds), list(case.dem.footprints)
    parallel = workers > 1
    # in parallel footprint by footprint across the beds (the first workers build different
    # beds); here bed by bed, each bed's preparation on a bar of its own first
    order = ([(s, x) for x in offsets for s in seeds] if parallel
             else [(s, x) for s in seeds for x in offsets])
    got = {}
    for s, x in order:
        v = store.get(_footstep_key(case, s, x)) if store is not None else None
        if v is not None:
            got[(s, x)] = v
    todo = [t for t in order if t not in got]

    def keep(t, v) -> None:
        got[t] = v
        if store is not None:
            store.put(_footstep_key(case, *t), v)

    def note(t, v) -> str:
        s, x = t
        if isinstance(v, str):
            return f"bed {s}: slope failure"
        prep = v.extras.get("prepare_s", 0.0)
        return (f"bed {s}, x {1e3 * x:+.0f} mm: {1e3 * v.sinkage_m:.2f} mm"
                + (f" (bed ready in {prep:.0f} s)" if prep > 5.0 else ""))

    if progress and todo:
        from sinkenv.bench.cases import ready_dem_kernels

        with phase_bar(1, "DEM kernels", unit="phase") as kernels:
            kernels.update(1, f"ready in {ready_dem_kernels():.0f} s (numba compiles them "
                              "once per machine and caches them)")
    with phase_bar(len(order), f"{case.slope_deg:g} deg, {case.entry} entry"
                   + (f", {workers} workers" if parallel else ""), enabled=progress,
                   unit="footprint") as bar:
        if got:
            bar.update(len(got), f"{len(got)} footprints kept from the last run")
        if not parallel:
            failed, prepared = {}, set()
            for t in todo:
                if t[0] in failed:  # the bed failed: its other footprints need no run
                    got[t] = failed[t[0]]
                    bar.update(1, note(t, got[t]))
                    continue
                if progress and t[0] not in prepared:
                    case._prepare_bed(t[0])
                    prepared.add(t[0])
                keep(t, _footstep(case, *t))
                if isinstance(got[t], str):
                    failed[t[0]] = got[t]
                bar.update(1, note(t, got[t]))
        else:
            ctx = multiprocessing.get_context("spawn")  # no fork of numba's OpenMP threads
            with cf.ProcessPoolExecutor(min(workers, len(todo)), mp_context=ctx,
                                        initializer=_one_thread) as pool:
                futures = {pool.submit(_footstep, case, *t): t for t in todo}
                try:
                    for f in cf.as_completed(futures):
                        t = futures[f]
                        keep(t, f.result())
                        bar.update(1, note(t, got[t]))
                except BaseException:  # a footstep failed (a blow-up): run no more of them
                    pool.shutdown(wait=False, cancel_futures=True)
                    raise
    by_seed, failures = {}, {}
    for s in seeds:
        vals = [got[(s, x)] for x in offsets]
        bad = [v for v in vals if isinstance(v, str)]
        if bad:
            failures[s] = bad[0]
        else:
            by_seed[s] = vals
    if not by_seed:
        raise SlopeFailure(f"every bed failed at {case.slope_deg:g} deg (seeds "
                           f"{list(failures)}): {next(iter(failures.values()))}")
    return ensemble_result(by_seed, offsets, failures)


def _distilled_runs(args: argparse.Namespace) -> list:
    """``sinkenv bench --backend distilled``: the bench protocol answered by the distilled
    model (no simulation; the DEM options do not apply and are refused)."""
    from sinkenv.backends import check_backend_restraint, distilled_bench_result

    dem_only = [f"--{k.replace('_', '-')}" for k in DEM_ONLY_OPTIONS
                if getattr(args, k, None) is not None]
    if dem_only:
        raise ValueError(f"{', '.join(dem_only)} set the simulation; the distilled backend "
                         "answers from its campaign (drop them)")
    if args.preload is not None or args.rate is not None:
        raise ValueError("--preload and --rate are the campaign's own for the distilled backend "
                         "(the planet's 5 N x g / 9.81 and the bench rate)")
    check_backend_restraint("distilled", args.mount, args.wrist,
                            None if args.pivot_height_mm is None else 1e-3 * args.pivot_height_mm,
                            args.wrist_stiffness)
    return [({"slope_deg": s, "entry": args.entry, "soil": args.soil, "gravity": args.gravity},
             lambda s=s: distilled_bench_result(s, args.entry, args.gravity, args.soil,
                                                args.peak_load)) for s in args.slopes]


#: ``sinkenv bench`` arguments that do not change a case's result (how it is reported)
_NOT_IN_REQUEST = ("json", "plot", "quiet", "slopes", "func", "verbose", "command", "workers")


def _bench_request(args: argparse.Namespace) -> dict:
    """What a ``sinkenv bench --json`` file's cases were run with: every option that changes a
    result, and the code version that computes it (the DEM scope for the DEM, else all). A
    file resumes only a run of the same request."""
    from sinkenv.io import code_version

    options = {k: v for k, v in sorted(vars(args).items()) if k not in _NOT_IN_REQUEST}
    options = json.loads(json.dumps(options, default=str))  # as the file stores them
    scope = "dem" if getattr(args, "backend", None) == "dem" else "all"
    return {"options": options, "code_version": code_version(scope), "scope": scope}


def _case_key(fields: dict) -> tuple:
    return (float(fields["slope_deg"]), fields["entry"], fields["soil"], str(fields["gravity"]))


def _resumed(path: Path | None, request: dict) -> dict:
    """The cases (and slope failures) a ``--json`` file already holds for this request, by
    case: {key: ("case", dict) | ("failed", dict)}. A file of another request is refused (a
    rerun must not overwrite results computed with other options or code)."""
    if path is None or not Path(path).is_file():
        return {}
    try:
        old = json.loads(Path(path).read_text())
    except (OSError, json.JSONDecodeError) as exc:
        raise ValueError(f"--json {path} exists and is not a sinkenv bench file ({exc}); give "
                         "another path or remove it") from None
    if old.get("request") != request:
        theirs = (old.get("request") or {}).get("code_version", "none recorded")
        raise ValueError(f"--json {path} holds a run of other options or code (its code "
                         f"version {theirs}, this one {request['code_version']}): give another "
                         "path, or remove it to start again")
    done = {}
    for c in old.get("cases", []):
        done[_case_key({**c, "gravity": c["gravity_arg"]})] = ("case", c)
    for f in old.get("failed", []):
        done[_case_key(f)] = ("failed", f)
    return done


def _report_bench(args: argparse.Namespace, runs: list, ground: str) -> int:
    """Run each ``(case fields, run)`` of ``sinkenv bench``; print the table, write the JSON
    and the plot. A slope failure is reported (stderr, the JSON's ``failed``), not a sinkage.

    With ``--json`` the file is rewritten (atomically) after every case, with the request it
    was run for, and a rerun of the same request resumes it: the cases it holds are not run
    again (a long ``--slopes all`` survives a stop, losing at most the case under way)."""
    from sinkenv.bench import format_table
    from sinkenv.bench.simulation import BenchResult
    from sinkenv.errors import SlopeFailure
    from sinkenv.io import provenance, write_json_atomic

    request = _bench_request(args) if args.json else None
    done = _resumed(args.json, request) if args.json else {}
    asked = {_case_key(fields) for fields, _ in runs}
    if done:
        print(f"resuming {args.json}: {len(done.keys() & asked)} of {len(runs)} cases already "
              "there", file=sys.stderr)
    results, dicts, failed = [], [], []
    # cases of the file that this run does not ask for (other slopes) stay in it
    kept = [v for k, v in done.items() if k not in asked]

    def save(complete: bool) -> None:
        if args.json:
            write_json_atomic(args.json, {
                "cases": dicts + [d for kind, d in kept if kind == "case"],
                "failed": failed + [d for kind, d in kept if kind == "failed"],
                "request": request, "complete": complete, "provenance": provenance()})

    for fields, run in runs:
        kind, old = done.get(_case_key(fields), (None, None))
        if kind == "case":
            results.append(BenchResult.from_dict(
                {k: v for k, v in old.items() if k != "gravity_arg"}))
            dicts.append(old)
        elif kind == "failed":
            failed.append(old)
            print(f"slope {fields['slope_deg']:g} deg: {old['error']} (from {args.json})",
                  file=sys.stderr)
        else:
            try:
                results.append(run())
                dicts.append({**results[-1].as_dict(), "gravity_arg": str(fields["gravity"])})
            except SlopeFailure as exc:
                failed.append({**fields, "slope_failed": True, "error": str(exc)})
                print(f"slope {fields['slope_deg']:g} deg: {exc}", file=sys.stderr)
            save(complete=False)
    print(format_table(results))
    for line in add_pooled_ci(args, dicts):
        print(line)
    if args.json:
        save(complete=True)
        print(f"wrote {args.json}")
    if args.plot:
        from sinkenv.plots import plot_load_sinkage
        plot_load_sinkage(dicts, args.plot, title=f"{args.entry} entry, {ground}, {args.soil}")
        print(f"wrote {args.plot}")
    return 0


#: the pooled bed scatter that ``sinkenv bench`` gives default DEM cases a pooled CI from
#: (written by ``benchmarks/campaign_plots.py --scatter-json``)
ENSEMBLE_SCATTER_FILE = "ensemble_scatter.json"
#: ``sinkenv bench`` options that change how much a case's beds scatter (any of them set: the
#: campaign's scatter does not apply); the bed seeds do not
_SCATTER_OPTIONS = tuple(o for o in DEM_ONLY_OPTIONS if o not in ("seeds", "seed")) + (
    "peak_load", "preload", "rate", "pivot_height_mm", "wrist_stiffness")


def pooled_ci_record(path: Path | None = None) -> dict | None:
    """The campaign's pooled bed scatter (``models/ensemble_scatter.json`` unless ``path``), or
    None where there is none."""
    from sinkenv.terramechanics.fitted import models_path

    path = Path(path) if path is not None else models_path(ENSEMBLE_SCATTER_FILE)
    return json.loads(path.read_text()) if path.is_file() else None


def add_pooled_ci(args: argparse.Namespace, dicts: list[dict]) -> list[str]:
    """Give each DEM case of ``dicts`` that the campaign's scatter record covers (the default
    restraint and settings but the bed seeds, its soil and gravity, an entry and a slope of the
    cases it pooled, its footprints a bed) the CI that scatter gives its number of beds,
    ``sinkage_ci_pooled_mm`` = ``t_df sd mean / sqrt(B)`` (:func:`~sinkenv.campaign_table.
    pooled_ci_percent`), beside its own CI over its beds. Returns the lines to print."""
    from sinkenv.campaign_table import pooled_ci_percent

    rec = pooled_ci_record()
    if (rec is None or args.backend != "dem" or args.mount != "turret" or args.wrist != "rigid"
            or any(getattr(args, o, None) is not None for o in _SCATTER_OPTIONS)
            or (args.soil, str(args.gravity)) != (rec["soil"], rec["gravity"])):
        return []
    lines = []
    for d in dicts:
        if (d.get("n_beds", 0) < 2 or d.get("footprints_per_bed") != rec["footprints_per_bed"]
                or d["entry"] not in rec["entries"]
                or not min(rec["slopes_deg"]) <= d["slope_deg"] <= max(rec["slopes_deg"])):
            continue
        pct = pooled_ci_percent(d["n_beds"], rec)
        d["sinkage_ci_pooled_mm"] = 1e-2 * pct * d["sinkage_mm"]
        d["ci_pooled"] = {k: rec[k] for k in ("sd", "df", "n_cases", "bartlett_p", "table",
                                              "rows", "date")}
        lines.append(f"{d['slope_deg']:g} deg {d['entry']}: {d['sinkage_mm']:.2f} +- "
                     f"{d['sinkage_ci_pooled_mm']:.2f} mm ({pct:.1f} %) with the campaign's "
                     f"pooled bed scatter ({100 * rec['sd']:.2f} % on {rec['df']} df, "
                     f"{rec['n_cases']} cases of {rec['table']}), its own beds' +- "
                     f"{d.get('sinkage_ci_mm', float('nan')):.2f}")
    return lines + ([stale] if lines and (stale := _stale_scatter_note(rec)) else [])


def _stale_scatter_note(rec: dict, root: Path | None = None) -> str | None:
    """A line saying that the scatter record was written from fewer rows than its campaign
    table (under ``root``, this checkout by default) holds now, with the command that rewrites
    it; None where it is current or the table is not there (an installed package)."""
    from sinkenv.campaign_table import read_results

    root = Path(__file__).resolve().parent.parent if root is None else root
    table = root / rec.get("table", "")
    if not rec.get("table") or not table.is_file():
        return None
    now = len(read_results(table))
    if now <= rec.get("rows", 0):
        return None
    return (f"(the pooled scatter is of {rec['rows']} rows of {rec['table']}, which holds {now} "
            f"now: rewrite it with `python benchmarks/campaign_plots.py {rec['table']} "
            "--scatter-json models/ensemble_scatter.json`)")


def _cmd_chart(args: argparse.Namespace) -> int:
    from sinkenv.chart import default_settings, dem_settings, run_chart
    from sinkenv.plots import plot_cost_error

    tables = []
    for item in args.campaign or []:
        table, _, label = item.partition("=")
        if Path(table).is_file():
            tables.append((Path(table), label))
    settings = default_settings() + (dem_settings() if args.dem_settings else [])
    out = run_chart(args.json, settings, progress=not args.quiet, retime=args.retime,
                    campaign=tables)
    print(f"{'backend':>7} {'setting':<28} {'s/step':>9} {'MAPE %':>7}  failed")
    for p in out["points"]:
        w = "-" if p["wall_s_per_step"] is None else f"{p['wall_s_per_step']:.3g}"
        print(f"{p['backend']:>7} {p['setting']:<28} {w:>9} {p['mape_percent']:7.1f}  "
              f"{','.join(f'{s:g}' for s in p['failed_slopes']) or '-'}")
    print(f"wrote {args.json}")
    if args.plot:
        plot_cost_error(out["points"], args.plot)
        print(f"wrote {args.plot}")
    return 0


def _cmd_sweep(args: argparse.Namespace) -> int:
    from sinkenv.sweep import grid, summary, sweep

    cases = grid(args.backend, args.slopes, args.entries, args.soils, args.gravities,
                 args.radii_mm, args.seeds, args.footprints_mm, args.peak_factor)
    rows = sweep(cases, args.out, address=args.address, workers=args.workers,
                 progress=not args.quiet)
    print(summary(rows))
    bad = sum(r["status"] == "error" for r in rows)
    print(f"{len(rows)} cases in {args.out} ({bad} errors)")
    return 0


def _cmd_recertify(args: argparse.Namespace) -> int:
    from sinkenv.campaign_table import certificates_path
    from sinkenv.sweep import VersionsDifferError, recertify

    try:
        cert = recertify(args.table, args.keys, args.rerun_errors, args.address, args.workers,
                         progress=not args.quiet)
    except VersionsDifferError as exc:
        print(exc, file=sys.stderr)
        return 1
    rows = ", ".join(f"{r['key']} ({r['wall_s']:.0f} s)" for r in cert["rows_rerun"])
    print(f"code version {cert['to']} gives the rows of {cert['from']} bit for bit ({rows}); "
          f"certified in {certificates_path(args.table)}")
    if cert.get("errors_superseded"):
        print(f"{len(cert['errors_superseded'])} error rows moved aside: the next sweep reruns them")
    return 0


def _cmd_fit_models(args: argparse.Namespace) -> int:
    from sinkenv.bench.cheap_models import fit_models

    fit_models(args.dem_json, args.sweep, args.only, args.target)
    return 0


def _cmd_distill(args: argparse.Namespace) -> int:
    from sinkenv.distilled import CV_F_STAR, CV_TARGETS, distill

    out = distill(args.sweep, args.model_class, args.out, args.entries)
    lo, hi = CV_F_STAR
    print(f"leave-one-slope-out against the DEM ensemble means, at {lo:g} to {hi:g} x the bench "
          f"peak (the env's loads); targets {CV_TARGETS['mean_abs_percent']:g} % mean, "
          f"{CV_TARGETS['max_abs_percent']:g} % max")
    for mc, cv in out["cross_validation"].items():
        mean, mx = cv["mean_abs_percent"], cv["max_abs_percent"]
        cover, floor = cv["coverage"], cv.get("noise_floor_percent")
        print(f"{mc:>6}: miss "
              + (f"{mean:.1f} % mean, {mx:.1f} % max, its 95 % band covers {100 * cover:.0f} %"
                 + (f" (the held-out means' own noise: {floor:.1f} %)" if floor else "")
                 if mean is not None else "- (no interior slope)"))
    kept = out["model_class"]
    print(f"kept {kept} (nearest both targets); its misses per held-out slope (mean / max "
          f"over the loads, and at the bench peak):")
    for h in out["cross_validation"][kept]["held_out"]:
        print(f"  {h['soil']} {h['gravity']:g} m/s^2 {h['entry']:>4} {h['slope_deg']:4g} deg: "
              f"{h['mean_abs_percent']:.1f} / {h['max_abs_percent']:.1f} %, at the peak "
              f"{h['peak_percent']:+.1f} %")
    print(f"wrote {out['path']}")
    return 0


def _cmd_calibrate(args: argparse.Namespace) -> int:
    from sinkenv.bench.fill_calibration import calibrate_fill_friction

    lo, hi = args.bracket
    out = calibrate_fill_friction(args.soil, _dem_settings(args), entry=args.entry, lo=lo, hi=hi,
                                  max_evals=args.max_evals, path=args.calibration_file,
                                  knob=args.knob)
    print(f"{args.soil}: {args.knob} {out[args.knob]:.4f} gives {out['sinkage_mm']:.2f} mm "
          f"at 0 deg (bench {out['target_mm']:.2f} mm), bed packing {out['packing_bulk']}")
    return 0


def _cmd_render(args: argparse.Namespace) -> int:
    import mujoco

    from sinkenv.bench.simulation import GripperBench
    from sinkenv.render import render_rgb, save_png, section_camera

    if not args.bed:
        bench = GripperBench(slope_deg=args.slope, clearance=0.002)
        mujoco.mj_forward(bench.model, bench.data)
        path = save_png(render_rgb(bench.model, bench.data, args.width, args.height), args.out)
        print(f"wrote {path}")
        return 0
    from sinkenv.bench import BenchCase
    from sinkenv.render import bed_section

    case = BenchCase(slope_deg=args.slope, entry="fast", backend="dem", soil=args.soil,
                     peak_load=args.load, dem=_dem_settings(args))
    bench, result = case.simulate(progress=True)
    mujoco.mj_forward(bench.model, bench.data)
    image = render_rgb(bench.model, bench.data, args.width, args.height,
                       camera=section_camera(bench.model, bench.data),
                       spheres=bed_section(bench.ground, bench.model, bench.data),
                       show_floor=False)
    path = save_png(image, args.out)
    print(f"wrote {path} (sinkage {1e3 * result.sinkage_m:.2f} mm at {result.peak_load_N:g} N, "
          f"slope {args.slope:g} deg; grains in front of the palm's vertical plane cut away)")
    return 0


def _cmd_repose(args: argparse.Namespace) -> int:
    import numba

    from sinkenv.io import write_json_atomic
    from sinkenv.repose import calibrate_rolling_friction, repose_angle
    from sinkenv.validation import check_range

    radius = 1e-3 * check_range("--radius-mm", args.radius_mm, 0.5, 20.0, "mm")
    if args.calibrate:
        from sinkenv.soils import calibration_path, calibration_key

        lo, hi = args.bracket
        out = calibrate_rolling_friction(args.soil, radius, lo=lo, hi=hi, seeds=tuple(args.seeds))
        out.update({"command": " ".join(["sinkenv", *sys.argv[1:]]),
                    "numba_threads": numba.get_num_threads(), "sinkenv_version": __import__("sinkenv").__version__})
        path = args.calibration_file or calibration_path()
        table = json.loads(path.read_text()) if path.is_file() else {"entries": {}}
        table["entries"][calibration_key(args.soil, radius)] = out
        write_json_atomic(path, table)
        print(f"{args.soil}: mu_r = {out['rolling_friction']:.4f} gives {out['angle_deg']:.2f} deg "
              f"(target {out['target_deg']:.0f}); wrote {path}")
        return 0
    res = repose_angle(args.soil, radius, tuple(args.seeds), rolling_friction=args.rolling_friction,
                       progress=not args.quiet, tube_radius_factor=args.tube_radius_factor,
                       fill_ratio=args.fill_ratio)
    ci = f" +- {res['ci_deg']:.2f} (95 % CI over {len(res['angles_deg'])} heaps)" if res["ci_deg"] else ""
    print(f"{res['soil']}: angle of repose {res['angle_deg']:.2f}{ci} deg (target {res['target_deg']:.0f}; "
          f"lifting cylinder, {res['n_particles']} particles of {res['particle_radius_mm']:g} mm radius, "
          f"mu_r = {res['rolling_friction']:.3g}, {res['wall_s']:.1f} s)")
    runs = res.pop("runs")
    if args.json:
        write_json_atomic(args.json, res)
        print(f"wrote {args.json}")
    if args.plot:
        from sinkenv.plots import plot_heap_profile

        plot_heap_profile(runs, args.plot, target_deg=res["target_deg"])
        print(f"wrote {args.plot}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="sinkenv", description="Sinkage of the SCAR-E gripper foot in granular soil.")
    ap.add_argument("-v", "--verbose", action="store_true",
                    help="log the grain-scale diagnostics too (each settling check of a bed)")
    sub = ap.add_subparsers(dest="command", required=True)

    b = sub.add_parser("bench", help="run the bench protocol (load-sinkage curves at given slopes)")
    b.add_argument("--slopes", type=_slopes, default=[0.0],
                   help="deg, comma-separated, or 'all' (0 to 35 in 5-deg steps)")
    b.add_argument("--entry", choices=["slow", "fast"], default="fast")
    b.add_argument("--soil", choices=["toyoura", "regolith"], default="toyoura")
    b.add_argument("--gravity", default="earth", help="earth | moon | mars | m/s^2")
    b.add_argument("--backend", choices=["dem", "rft", "bekker", "rigid", "distilled"],
                   default="dem",
                   help="sinkage model: dem (particles), rft (resistive force theory on the MuJoCo "
                        "gripper), bekker (closed form), rigid (MuJoCo's rigid floor), distilled "
                        "(the DEM campaign's model, models/distilled_model.json)")
    b.add_argument("--radius-mm", type=float, default=None, help="DEM particle radius (default 4)")
    b.add_argument("--young-scale", type=float, default=None, help="DEM Young's modulus factor")
    b.add_argument("--gravity-scaling", choices=("similar", "fixed"), default=None,
                   help="the DEM on other planets: 'similar' (the default) scales the softened "
                        "modulus with g and the protocol's speed-up with sqrt(g), so a lunar bed "
                        "is the Earth bed in grain units; 'fixed' keeps both (the study's E)")
    b.add_argument("--time-compression", type=float, default=None,
                   help="run the load law this many times faster (DEM)")
    b.add_argument("--seeds", type=_seeds, default=None,
                   help="DEM bed seeds, e.g. 0,1,2 or 0-4: independent beds of the ensemble "
                        "(default 0-3)")
    b.add_argument("--seed", type=int, default=None, help="one bed of this seed (= --seeds S)")
    b.add_argument("--footprints-mm", type=_numbers, default=None,
                   help="DEM footprint offsets on each bed along x, mm (default -30,0,30)")
    b.add_argument("--fill-friction", type=float, default=None,
                   help="bed packing knob (default: the calibrated value)")
    b.add_argument("--fill-rolling-friction", type=float, default=None,
                   help="the second packing knob: rolling friction while the bed is filled "
                        "(default: the calibrated value)")
    b.add_argument("--peak-load", type=float, default=None, help="N (default: 66 N x g/9.81)")
    b.add_argument("--preload", type=float, default=None,
                   help="N, the zero of sinkage (default: 5 N x g/9.81, as the peak scales)")
    b.add_argument("--rate", type=float, default=None,
                   help="fast-entry load rate, N/s (default: 6.4 N/s x g/9.81)")
    b.add_argument("--timestep", type=float, default=None, help="MuJoCo time step, s")
    b.add_argument("--mount", choices=["turret", "free"], default="turret",
                   help="palm held on the bench's turret (default), or free across the load axis "
                        "(the study's load law as a net force: the sand carries the downslope part)")
    b.add_argument("--wrist", choices=["rigid", "universal"], default="rigid",
                   help="rigid (default): the palm welded to the turret's slider, the bench as "
                        "built; universal: the study's model, a universal joint at the palm centre")
    b.add_argument("--pivot-height-mm", type=float, default=None,
                   help="with --wrist universal: the joint this far above the palm centre, mm "
                        "(default 0: the load acts at the gripper centre, as in the study's model)")
    b.add_argument("--wrist-stiffness", type=float, default=None,
                   help="with --wrist universal: N m/rad, a torsional spring on each wrist hinge "
                        "(default: the joint free)")
    b.add_argument("--json", type=Path, default=None)
    b.add_argument("--workers", type=int, default=1,
                   help="DEM: run the footsteps on N processes of one thread each (default 1: "
                        "one process on numba's threads); the same bits either way")
    b.add_argument("--plot", type=Path, default=None)
    b.add_argument("--quiet", action="store_true", help="no progress bar")
    b.set_defaults(func=_cmd_bench)

    sw = sub.add_parser("sweep", help="a grid of bench cases as Ray tasks (resumable results CSV)")
    sw.add_argument("--backend", choices=["dem", "rft", "bekker", "rigid"], default="dem")
    sw.add_argument("--slopes", type=_slopes, default=[0.0], help="deg, comma-separated, or 'all'")
    sw.add_argument("--entries", type=_words, default=["slow"], help="slow,fast")
    sw.add_argument("--soils", type=_words, default=["toyoura"], help="toyoura,regolith")
    sw.add_argument("--gravities", type=_words, default=["earth"], help="earth,moon,mars or m/s^2")
    sw.add_argument("--radii-mm", type=_numbers, default=[4.0], help="DEM particle radii, mm")
    sw.add_argument("--seeds", type=lambda t: [int(x) for x in _words(t)], default=[0])
    sw.add_argument("--footprints-mm", type=_numbers, default=[None],
                    help="a row per footprint at these offsets (mm along the bed's x); "
                         "default: a row per bed, its default footprints averaged")
    sw.add_argument("--peak-factor", type=float, default=1.0,
                    help="curves up to this multiple of the planet's bench peak (1.5: 99 N on Earth)")
    sw.add_argument("--out", type=Path, default=Path("sweep.csv"), help="results CSV (resumed)")
    sw.add_argument("--address", default=None,
                    help="an existing Ray cluster (e.g. auto, ray://host:10001); default: a local Ray")
    sw.add_argument("--workers", type=int, default=None, help="local Ray CPUs (default: all cores)")
    sw.add_argument("--quiet", action="store_true")
    sw.set_defaults(func=_cmd_sweep)

    rc = sub.add_parser("recertify", help="rerun some rows of a sweep table under this code: if "
                        "every one gives the same bits, the table takes this version's rows too")
    rc.add_argument("table", type=Path, help="a `sinkenv sweep` results CSV")
    rc.add_argument("--keys", type=_words, default=None,
                    help="the rows to rerun, by key, comma-separated (default: each entry's "
                         "quickest row on a tilted bed and the quickest slope failure)")
    rc.add_argument("--rerun-errors", action="store_true",
                    help="then move the old version's error rows aside (<stem>.superseded.csv), "
                         "so the next sweep runs them on this code")
    rc.add_argument("--address", default=None, help="an existing Ray cluster; default: a local Ray")
    rc.add_argument("--workers", type=int, default=None, help="local Ray CPUs (default: all cores)")
    rc.add_argument("--quiet", action="store_true")
    rc.set_defaults(func=_cmd_recertify)

    ch = sub.add_parser("chart", help="cost against error of every sinkage method (resumable)")
    ch.add_argument("--json", type=Path, default=Path("benchmarks/results/chart.json"),
                    help="results file; finished cases in it are not rerun")
    ch.add_argument("--plot", type=Path, default=None)
    ch.add_argument("--campaign", nargs="+", metavar="CSV[=LABEL]",
                    default=["benchmarks/results/campaign_toyoura_earth.csv=x5",
                             "benchmarks/results/campaign_x5_825c4ea/campaign_toyoura_earth.csv=x5 (old start)",
                             "benchmarks/results/campaign_x10/campaign_toyoura_earth.csv=x10"],
                    help="DEM campaign tables, each with a label (its load law's compression): "
                         "their points (the defaults' ensembles) and the distilled model's go "
                         "on the chart (a table that is absent is skipped)")
    ch.add_argument("--dem-settings", action="store_true",
                    help="also run the DEM at load-law compressions x20 / x10 / x5 and with the "
                         "free palm, one bed x 3 footprints each (hours where the beds are not cached)")
    ch.add_argument("--retime", action="store_true",
                    help="re-measure each setting's cost as one 0-degree footstep (run it on a quiet machine)")
    ch.add_argument("--quiet", action="store_true")
    ch.set_defaults(func=_cmd_chart)

    rp = sub.add_parser("repose", help="angle of repose by the lifting-cylinder test")
    rp.add_argument("--soil", choices=["toyoura", "regolith"], default="toyoura")
    rp.add_argument("--radius-mm", type=float, default=4.0, help="particle radius (the bench's)")
    rp.add_argument("--seeds", type=_seeds, default=[0],
                    help="seeds, e.g. 0,1,2 or 0-11: independent heaps; the angle is their mean "
                         "with its 95 %% CI")
    rp.add_argument("--rolling-friction", type=float, default=None, help="override mu_r")
    rp.add_argument("--tube-radius-factor", type=float, default=15.0, help="tube radius / particle radius")
    rp.add_argument("--fill-ratio", type=float, default=2.0, help="fill height / tube radius")
    rp.add_argument("--calibrate", action="store_true",
                    help="fit mu_r to the published angle and record it in models/repose_calibration.json")
    rp.add_argument("--calibration-file", type=Path, default=None)
    rp.add_argument("--bracket", type=lambda t: [float(x) for x in t.split(",")], default=[0.1, 1.0],
                    help="mu_r search interval for --calibrate, e.g. 0.2,0.4")
    rp.add_argument("--json", type=Path, default=None)
    rp.add_argument("--plot", type=Path, default=None)
    rp.add_argument("--quiet", action="store_true")
    rp.set_defaults(func=_cmd_repose)

    c = sub.add_parser("calibrate", help="fit the bed packing to the 0-degree bench sinkage (DEM)")
    c.add_argument("--soil", choices=["toyoura", "regolith"], default="toyoura")
    c.add_argument("--entry", choices=["slow", "fast"], default="slow")
    c.add_argument("--bracket", type=lambda t: [float(x) for x in t.split(",")], default=[0.05, 0.65],
                   help="the knob's search interval")
    c.add_argument("--knob", choices=["fill_friction", "fill_rolling_friction"],
                   default="fill_friction",
                   help="the packing knob fitted (fill_rolling_friction holds the fill friction "
                        "at its calibrated value)")
    c.add_argument("--max-evals", type=int, default=6)
    c.add_argument("--calibration-file", type=Path, default=None)
    for name in ("radius_mm", "young_scale", "time_compression"):
        c.add_argument("--" + name.replace("_", "-"), type=float, default=None)
    c.add_argument("--seed", type=int, default=None)
    c.set_defaults(func=_cmd_calibrate, fill_friction=None, fill_rolling_friction=None)

    fm = sub.add_parser("fit-models", help="fit the cheap models (Bekker, RFT) to the 0-degree "
                        "point; writes models/fast_backends.json")
    fm.add_argument("--dem-json", default=None,
                    help="a bench result JSON holding the DEM 0-degree slow Toyoura case "
                         "(default: the campaign's, benchmarks/results/bench_campaign.json)")
    fm.add_argument("--sweep", nargs="+", default=None,
                    help="`sinkenv sweep` results CSVs of one code version holding that case "
                         "(instead of --dem-json); with --target campaign a soil whose own "
                         "0-degree case is in them (the regolith) is fitted to it")
    fm.add_argument("--only", choices=("bekker", "rft"), default=None)
    fm.add_argument("--target", choices=("bench", "campaign"), default="bench",
                    help="bekker's k_phi': the bench's 0-degree point (bench), or with n the DEM "
                         "curve alone (campaign: every bench point a prediction)")
    fm.set_defaults(func=_cmd_fit_models)
    ds = sub.add_parser("distill", help="fit the distilled model to a DEM campaign (sweep CSVs); "
                        "writes models/distilled_model.json")
    ds.add_argument("--sweep", nargs="+", required=True, type=Path,
                    help="`sinkenv sweep` results CSVs of one code version")
    ds.add_argument("--model-class", choices=("auto", "table", "smooth", "power", "even"),
                    default="auto",
                    help="auto: the one nearest both leave-one-slope-out targets")
    ds.add_argument("--out", type=Path, default=None,
                    help="where to write the model (default: models/distilled_model.json)")
    ds.add_argument("--entries", type=lambda v: [x.strip() for x in v.split(",") if x.strip()],
                    default=None, help="the entries to fit, e.g. slow (default: every one the "
                                       "tables hold)")
    ds.set_defaults(func=_cmd_distill)
    r = sub.add_parser("render", help="offscreen PNG of the gripper in its resting pose")
    r.add_argument("--out", type=Path, required=True)
    r.add_argument("--slope", type=float, default=0.0, help="ground slope, deg")
    r.add_argument("--bed", action="store_true",
                   help="run a DEM fast entry and show the gripper sunk in the bed (a section)")
    r.add_argument("--load", type=float, default=None, help="peak load for --bed, N (default 66)")
    r.add_argument("--soil", choices=["toyoura", "regolith"], default="toyoura")
    for name in ("radius_mm", "young_scale", "time_compression", "fill_friction"):
        r.add_argument("--" + name.replace("_", "-"), type=float, default=None, help="DEM setting (see bench)")
    r.add_argument("--seed", type=int, default=None)
    r.add_argument("--width", type=int, default=960)
    r.add_argument("--height", type=int, default=720)
    r.set_defaults(func=_cmd_render)
    return ap


#: a list of numbers that starts with a negative one (``-30,0,30``): argparse would take it
#: for an option, because only a single number counts as a negative number there
_NEGATIVE_LIST = re.compile(r"-\d[\d.]*(,-?[\d.]+)+")


def _attach_negative_lists(argv: list[str]) -> list[str]:
    """``--footprints-mm -30,0,30`` as ``--footprints-mm=-30,0,30``, so that argparse reads it."""
    out: list[str] = []
    for arg in argv:
        if out and _NEGATIVE_LIST.fullmatch(arg) and out[-1].startswith("--") and "=" not in out[-1]:
            out[-1] = f"{out[-1]}={arg}"
        else:
            out.append(arg)
    return out


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    args = build_parser().parse_args(_attach_negative_lists(argv))
    if args.verbose:  # the diagnostics are logged at debug level by the sinkenv loggers
        import logging

        logging.basicConfig(format="%(name)s: %(message)s", stream=sys.stderr)
        logging.getLogger("sinkenv").setLevel(logging.DEBUG)
    try:
        return int(args.func(args))
    except (ValueError, RuntimeError, FileNotFoundError) as exc:
        print(f"sinkenv {args.command}: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    raise SystemExit(main())
