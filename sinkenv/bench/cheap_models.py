"""Fit the fast backends to what the project may fit, and record it in ``models/fast_backends.json``.

Bekker (Reece form): ``n`` is the shape of the DEM's 0-degree slow-entry load-sinkage curve
(least squares over its load levels, with a free modulus), then ``k_phi'`` makes the model hit
the 0-degree bench point (12.98 mm at 66 N) with that ``n``. The slope law's friction angle is
the soil's peak friction angle (:mod:`sinkenv.terramechanics.strength`, from its source, not
fitted). Regolith: ``k_phi'`` scaled by Vesic's ``N_gamma`` ratio at the two peak angles; its
density is the regolith grain density times the Toyoura bed's packing.
Nothing at 15, 25 or 35 degrees is used.

RFT: the medium scaling factor ``xi`` makes the RFT bench run hit the 0-degree point
(:func:`calibrate_rft`, regula falsi on the MuJoCo run): the bench's, or with ``target
"campaign"`` the DEM campaign's 0-degree ensemble at 66 N (then no bench point is fitted).

With ``target "campaign"``, a soil whose own 0-degree slow case on Earth is in the campaign
(the regolith's tranche) gets its own fit from it (Bekker ``n`` and ``k_phi'``, RFT ``xi``)
in place of the Vesic-ratio prediction from Toyoura's.
"""

from __future__ import annotations

import json
import math
import time
from pathlib import Path

import numpy as np

from sinkenv.constants import BENCH_PEAK_LOAD, GRIPPER_DIAMETER, PRELOAD, gravity_value
from sinkenv.campaign_table import read_campaign
from sinkenv.io import git_commit, write_json_atomic
from sinkenv.reference import bench_sinkage
from sinkenv.terramechanics import rft_ground
from sinkenv.terramechanics.fitted import fast_backends_path, load_fast_backends

#: where the campaign keeps the DEM case the Bekker shape is fitted to
DEFAULT_DEM_JSON = "benchmarks/results/bench_campaign.json"


#: what ``k_phi'`` is fitted to: the bench's 0-degree point (with ``n`` the DEM curve's shape),
#: or the DEM campaign's 0-degree curve alone (``n`` and ``k_phi'`` together; no bench point)
BEKKER_TARGETS = ("bench", "campaign")


def campaign_case(rows: list[dict], soil: str = "toyoura") -> dict:
    """The DEM campaign's 0-degree slow case of ``soil`` on Earth as a bench case dict: the
    ensemble mean curve over beds (:func:`sinkenv.distilled.ensemble_curves`, rows per bed or
    per footprint), its value at the bench's 66 N, the mean bed packing, and the settings a
    sweep case runs at (:class:`~sinkenv.bench.cases.DEMSettings`' defaults but the radius and
    the seed: the rows' code version fixes them)."""
    from sinkenv.bench.cases import DEMSettings
    from sinkenv.distilled import campaign_cases

    mine = [r for r in rows if r["status"] == "ok" and r["backend"] == "dem"
            and float(r["slope_deg"]) == 0.0 and r["entry"] == "slow" and r["soil"] == soil
            and abs(gravity_value(r["gravity"]) - 9.81) < 1e-9]
    if not mine:
        raise ValueError(f"the campaign holds no finished DEM 0-degree slow {soil} row on Earth")
    (case,) = campaign_cases(mine)  # the default restraint, as every sweep case runs
    offsets = sorted({float(r["footprint_mm"]) for r in mine if r.get("footprint_mm")})
    return dict(case, packing_bulk=float(np.mean([float(r["packing_bulk"]) for r in mine])),
                particle_radius_mm=float(mine[0]["radius_mm"]),
                young_scale=DEMSettings.young_scale,
                time_compression=DEMSettings.time_compression,
                footprint_offsets_mm=offsets or None, rows=len(mine))


def _shape_fit(dem_case: dict) -> tuple[float, float, float]:
    """(load scale k N, exponent n, rms miss m) of ``z = b ((W/k)^(1/n) - (W0/k)^(1/n))``
    fitted to a DEM case's load-sinkage curve by least squares (Reece's form with the plate
    of the gripper's diameter, zero at the preload W0)."""
    from scipy.optimize import least_squares

    loads = np.asarray(dem_case["curve"]["load_N"], float)
    sink = 1e-3 * np.asarray(dem_case["curve"]["sinkage_mm"], float)
    b = GRIPPER_DIAMETER

    def shape(p, w):
        k, n = math.exp(p[0]), p[1]
        return b * ((w / k) ** (1 / n) - (PRELOAD / k) ** (1 / n))

    fit = least_squares(lambda p: shape(p, loads) - sink, [math.log(1e3), 1.0],
                        bounds=([-10, 0.3], [30, 3.0]))
    return math.exp(float(fit.x[0])), float(fit.x[1]), float(np.sqrt(np.mean(fit.fun ** 2)))


def _case_record(dem_case: dict) -> dict:
    return {k: dem_case.get(k) for k in ("sinkage_mm", "particle_radius_mm", "young_scale",
                                         "time_compression", "packing_bulk",
                                         "footprint_offsets_mm", "n_beds", "rows")}


def fit_bekker(dem_case: dict, soils_materials: dict | None = None, target: str = "bench",
               own: dict[str, dict] | None = None) -> dict:
    """Bekker parameters from a DEM 0-degree slow case (a ``sinkenv bench --json`` case dict,
    or :func:`campaign_case`). ``target`` ``"bench"``: ``n`` the curve's shape, ``k_phi'`` the
    bench's 0-degree point; ``"campaign"``: both from the DEM curve (least squares), every bench
    point a prediction. ``own``: other soils' own 0-degree slow campaign cases (``{"regolith":
    case}``, target ``"campaign"`` only), each fitted the same way in place of the prediction
    from Toyoura's (Vesic's bearing ratio)."""
    if target not in BEKKER_TARGETS:
        raise ValueError(f"target must be one of {BEKKER_TARGETS}, got {target!r}")
    own = own or {}
    if own and target != "campaign":
        raise ValueError("a soil's own campaign case (own) is fitted with target 'campaign' only")
    from sinkenv.dem.materials import load_material
    from sinkenv.terramechanics.bekker import regolith_bearing_ratio
    from sinkenv.terramechanics.strength import peak_friction

    if dem_case["slope_deg"] != 0.0 or dem_case["entry"] != "slow" or dem_case["soil"] != "toyoura":
        raise ValueError("the Bekker shape is fitted to the DEM's 0-degree slow Toyoura case only")
    for soil, case in own.items():
        if soil != "regolith" or case["slope_deg"] != 0.0 or case["entry"] != "slow" \
                or case["soil"] != soil:
            raise ValueError(f"own must map 'regolith' to its 0-degree slow case, got {soil!r}")
    b = GRIPPER_DIAMETER
    g = 9.81
    area = math.pi * b ** 2 / 4
    k_scale, n, rms = _shape_fit(dem_case)
    toy = load_material("toyoura")
    phi = {soil: peak_friction(soil) for soil in ("toyoura", "regolith")}
    packing = float(dem_case["packing_bulk"])
    rho = packing * toy.density
    if target == "bench":
        z_bench = bench_sinkage()[0.0]
        # z(W) = b (W / (A rho g b k)) ** (1/n): solve z(66) - z(5) = z_bench for k
        c = b * ((BENCH_PEAK_LOAD / (area * rho * g * b)) ** (1 / n)
                 - (PRELOAD / (area * rho * g * b)) ** (1 / n))
        k_phi = (c / z_bench) ** n
        fitted = {"n": "shape of the DEM 0-deg slow-entry curve (least squares)",
                  "k_phi": "0-deg bench point, 12.98 mm at 66 N"}
        predicted = "every slope > 0, every other soil and gravity"
    else:  # the shape fit's load scale is k = A rho g b k_phi'
        k_phi = k_scale / (area * rho * g * b)
        fitted = {"n": "the DEM campaign's 0-deg slow-entry ensemble curve (least squares)",
                  "k_phi": "the same curve, with n (no bench point)"}
        predicted = ("every bench point (0 deg included), every slope and gravity"
                     + ("" if own else ", the regolith"))
    ratio = regolith_bearing_ratio()
    reg = load_material("regolith")
    regolith = {"k_phi": float(k_phi * ratio), "density": packing * reg.density,
                "friction_angle_deg": phi["regolith"].angle_deg,
                "friction_angle_source": phi["regolith"].source,
                "note": f"k_phi' x N_gamma({phi['regolith'].angle_deg:g})/"
                        f"N_gamma({phi['toyoura'].angle_deg:g}) = x{ratio:.3f} (Vesic 1973, at "
                        "the peak friction angles), n Toyoura's; not validated: no regolith "
                        "bench point"}
    if "regolith" in own:
        case = own["regolith"]
        k_r, n_r, rms_r = _shape_fit(case)
        rho_r = float(case["packing_bulk"]) * reg.density
        regolith = {"n": n_r, "k_phi": k_r / (area * rho_r * g * b), "density": rho_r,
                    "friction_angle_deg": phi["regolith"].angle_deg,
                    "friction_angle_source": phi["regolith"].source,
                    "fitted": "n and k_phi': the regolith's own DEM campaign 0-deg slow "
                              "ensemble curve on Earth (least squares)",
                    "dem_curve_rms_mm": 1e3 * rms_r, "dem_case": _case_record(case),
                    "vesic_prediction_k_phi": float(k_phi * ratio)}
    return {
        "form": "Reece: p = rho g b k_phi' (z/b)^n, slope law 1 - (tan(beta)/tan(phi))^2",
        "target": target, "fitted": fitted, "predicted": predicted,
        "dem_curve_rms_mm": 1e3 * rms,
        "dem_case": _case_record(dem_case),
        "toyoura": {"n": n, "k_phi": float(k_phi), "density": rho,
                    "friction_angle_deg": phi["toyoura"].angle_deg,
                    "friction_angle_source": phi["toyoura"].source},
        "regolith": regolith,
    }


def calibrate_rft(bracket: tuple[float, float] = (0.3, 0.8), tol_mm: float = 0.05,
                  max_evals: int = 6, campaign: dict | None = None, soil: str = "toyoura") -> dict:
    """Fit ``xi`` so the RFT bench (slow entry, 0 deg, 66 N, Earth) gives the measured 12.98 mm,
    or, given ``campaign`` (:func:`campaign_case`), the DEM campaign's 0-degree sinkage at 66 N
    of ``soil`` (the regolith's needs its campaign case: it has no bench point).

    Without its own fit, the regolith's ``xi`` is Toyoura's times
    :func:`~sinkenv.terramechanics.rft_ground.soil_factor` (a prediction, computed where it is
    used, as for the Bekker backend)."""
    from sinkenv.bench.cases import BenchCase
    from sinkenv.fitting import expand_bracket, regula_falsi

    if soil != "toyoura" and campaign is None:
        raise ValueError(f"soil {soil!r} has no bench point: its xi needs its campaign case")
    if campaign is not None and campaign.get("soil", soil) != soil:
        raise ValueError(f"the campaign case is of {campaign['soil']!r}, not soil {soil!r}")
    target = 1e3 * bench_sinkage()[0.0] if campaign is None else float(campaign["sinkage_mm"])
    evals: list[tuple[float, float]] = []

    def residual(xi: float) -> float:
        z = 1e3 * BenchCase(slope_deg=0.0, entry="slow", backend="rft", soil=soil,
                            rft_xi=xi).run().sinkage_m
        print(f"  {soil} xi = {xi:.4f}: {z:.3f} mm")
        return target - z  # increasing in xi: a larger xi resists more

    if soil != "toyoura":  # start from the prediction's neighbourhood, and move from there
        guess = rft_ground.soil_factor(soil) * float(np.mean(bracket))
        # (the regolith's DEM campaign sinks less than the prediction: its xi lies above 2 x it)
        bracket = expand_bracket(residual, guess / 2.0, guess * 2.0, evals, what="xi")
    xi, res = regula_falsi(residual, bracket[0], bracket[1], tol_mm, max_evals + len(evals),
                           evals, what="xi")
    out = {"xi": float(xi), "sinkage_mm": float(target - res), "target_mm": target,
           "evaluations": [{"xi": x, "sinkage_mm": target - r} for x, r in evals],
           "target": "bench" if campaign is None else "campaign",
           "fitted": ({"xi": "0-deg bench point, slow entry, 12.98 mm at 66 N"}
                      if campaign is None else
                      {"xi": f"the DEM campaign's 0-deg slow {soil} ensemble at 66 N "
                             f"({target:.2f} mm, {campaign.get('n_beds')} beds); no bench point"})}
    if soil != "toyoura":
        return dict(out, soil=soil)
    return dict(out,
                predicted=("every slope > 0 (slope law), other soils and gravities"
                           if campaign is None else "every bench point (0 deg included), every "
                           "slope, soil and gravity"),
                soil_factor={s: rft_ground.soil_factor(s) for s in ("toyoura", "regolith")},
                element_spacing_m=rft_ground.ELEMENT_SPACING, omega_dt=rft_ground.OMEGA_DT)


def update(section: str, entry: dict, path: Path | None = None) -> Path:
    """Write one backend's section into the fast-backend table (atomically)."""
    path = path or fast_backends_path()
    table = json.loads(path.read_text()) if path.is_file() else {}
    entry = dict(entry, commit=git_commit(), date=time.strftime("%Y-%m-%d"))
    table[section] = entry
    load_fast_backends.cache_clear()
    return write_json_atomic(path, table)


def _sweeps(sweep) -> list[Path]:
    if sweep is None:
        return []
    return [Path(sweep)] if isinstance(sweep, (str, Path)) else [Path(x) for x in sweep]


def _own_cases(rows: list[dict]) -> dict[str, dict]:
    """The other soils' own 0-degree slow Earth cases in the campaign rows (``{}`` if none)."""
    out = {}
    for soil in ("regolith",):
        try:
            out[soil] = campaign_case(rows, soil)
        except ValueError:
            pass
    return out


def fit_models(dem_json: str | Path | None = None, sweep=None,
               only: str | None = None, target: str = "bench") -> dict:
    """Fit Bekker (on the DEM's 0-degree slow Toyoura case of ``dem_json``, a bench JSON,
    default :data:`DEFAULT_DEM_JSON`, or of ``sweep``, one or several campaign tables of one
    code version: its ensemble over the tables' beds and footprints, :func:`campaign_case`;
    ``k_phi'`` to ``target``, see :func:`fit_bekker`) and RFT (its ``xi`` to the same
    ``target``), or the one named by ``only``; write each section into
    ``models/fast_backends.json``. With ``target "campaign"``, a soil whose own 0-degree case
    is in the tables (the regolith) is fitted to it too. Returns the sections."""
    if only not in (None, "bekker", "rft"):
        raise ValueError(f"only must be 'bekker', 'rft' or None, got {only!r}")
    if target not in BEKKER_TARGETS:
        raise ValueError(f"target must be one of {BEKKER_TARGETS}, got {target!r}")
    sweeps = _sweeps(sweep)
    if target == "campaign" and not sweeps:
        raise ValueError("target 'campaign' needs the campaign table (sweep)")
    rows = read_campaign(sweeps)[0] if sweeps else []
    own = _own_cases(rows) if target == "campaign" else {}
    out = {}
    if only in (None, "bekker"):
        if sweeps:
            cases = [campaign_case(rows)]
            source = ", ".join(str(x) for x in sweeps)
        else:
            source = dem_json or DEFAULT_DEM_JSON
            cases = json.loads(Path(source).read_text())["cases"]
            cases = cases.values() if isinstance(cases, dict) else cases
        from sinkenv.bench.cases import default_restraint

        case = next((c for c in cases if c.get("slope_deg") == 0.0 and c.get("entry") == "slow"
                     and c.get("soil") == "toyoura" and c.get("backend") == "dem"
                     and default_restraint(c) and abs(c.get("gravity", 0) - 9.81) < 1e-9), None)
        if case is None:
            raise ValueError(f"{source} holds no DEM 0-degree slow Toyoura case on Earth at the "
                             "default restraint: nothing to fit the Bekker shape to")
        entry = fit_bekker(case, target=target, own=own)
        entry["source"] = str(source)
        for soil in ("toyoura", *own):
            print(f"bekker {soil}: n = {entry[soil]['n']:.4f}, k_phi' = {entry[soil]['k_phi']:.4g}")
        print(f"  DEM curve rms {entry['dem_curve_rms_mm']:.3f} mm")
        update("bekker", entry)
        out["bekker"] = entry
    if only in (None, "rft"):
        entry = calibrate_rft(campaign=campaign_case(rows) if target == "campaign" else None)
        print(f"rft: xi = {entry['xi']:.4g} ({entry['sinkage_mm']:.3f} mm at 0 deg)")
        if own:
            entry["soils"] = {}
        for soil, case in own.items():
            mine = calibrate_rft(campaign=case, soil=soil)
            mine["predicted_xi"] = entry["xi"] * rft_ground.soil_factor(soil)
            entry["soils"][soil] = mine
            print(f"rft {soil}: xi = {mine['xi']:.4g} (prediction from Toyoura's "
                  f"{mine['predicted_xi']:.4g})")
        update("rft", entry)
        out["rft"] = entry
    return out
