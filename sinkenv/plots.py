"""Figures people look at: load-sinkage curves against the reference."""

from __future__ import annotations

import math

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from sinkenv.reference import bench_sinkage  # noqa: E402


def _save(fig, path) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=130)
    plt.close(fig)
    return path


def plot_load_sinkage(cases: list[dict], path: str | Path, title: str = "") -> Path:
    """Load-sinkage curves (one per case dict of ``BenchResult.as_dict``) and the measured points."""
    fig, ax = plt.subplots(figsize=(7, 4.5), constrained_layout=True)
    cmap = plt.get_cmap("viridis")
    slopes = sorted({c["slope_deg"] for c in cases})
    color = {s: cmap(i / max(len(slopes) - 1, 1)) for i, s in enumerate(slopes)}
    for c in cases:
        load, sink = c["curve"]["load_N"], c["curve"]["sinkage_mm"]
        ax.plot(load, sink, color=color[c["slope_deg"]], ls="--" if c["entry"] == "fast" else "-",
                label=f"{c['slope_deg']:g} deg ({c['backend']}, {c['entry']})")
        band = c["curve"].get("sinkage_ci_mm")
        if band is not None:  # an ensemble's mean curve: its 95 % CI over beds
            ax.fill_between(load, [m - b for m, b in zip(sink, band)],
                            [m + b for m, b in zip(sink, band)], color=color[c["slope_deg"]],
                            alpha=0.2, lw=0)
    ref = bench_sinkage()
    for s in slopes:
        if s in ref:
            ax.plot([66.0], [1e3 * ref[s]], "o", color=color[s], mec="k",
                    label=f"bench {s:g} deg (measured)")
    ax.set_xlabel("load beyond the gripper's weight [N]")
    ax.set_ylabel("sinkage from the 5 N zero [mm]")
    band = any("sinkage_ci_mm" in c["curve"] for c in cases)
    ax.set_title((title or "Load-sinkage curves") + (" (bands: 95 % CI over beds)" if band else ""))
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, ncol=2)
    return _save(fig, path)


def plot_heap_profile(results: list, path: str | Path, target_deg: float | None = None) -> Path:
    """Heap surface profiles of repose tests (``ReposeResult`` with ``profile``) and their fits."""
    fig, ax = plt.subplots(figsize=(7, 4), constrained_layout=True)
    for r in results:
        p = r.profile
        rho_mm, z_mm = 1e3 * p["rho"], 1e3 * p["surface"]
        line = ax.plot(rho_mm, z_mm, ".", ms=4, label=f"{r.soil}: surface (mean of sectors)")[0]
        slope, icpt = p["fit"]
        x = rho_mm[p["fitted"]]
        ax.plot(x, 1e3 * (icpt + slope * x / 1e3), "-", color=line.get_color(),
                label=f"{r.soil}: fit {r.angle_deg:.1f} deg")
    if target_deg is not None:
        ax.plot([], [], " ", label=f"published angle {target_deg:.0f} deg")
    ax.set_xlabel("distance from the heap axis [mm]")
    ax.set_ylabel("surface height [mm]")
    ax.set_title("Lifting-cylinder heaps")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    return _save(fig, path)


def plot_sinkage_vs_slope(cases: list[dict], path: str | Path, title: str = "",
                          failed_slopes: list[float] = (), bench: bool = True,
                          peak_N: float = 66.0) -> Path:
    """Sinkage at the peak (``peak_N``) against slope, one line per (backend, entry, soil,
    gravity, mount, wrist pivot height, wrist spring), with the bench's points (``bench``:
    they are Toyoura on Earth at 66 N); slopes whose bed failed are marked on the axis."""
    fig, ax = plt.subplots(figsize=(10.5, 4.6), constrained_layout=True)
    groups: dict[tuple, list[dict]] = {}
    for c in cases:
        groups.setdefault((c["backend"], c["entry"], c.get("soil", "-"), round(c["gravity"], 2),
                           c.get("mount", "turret"), c.get("wrist", "universal"),
                           c.get("pivot_height_mm", 0.0), c.get("wrist_stiffness_N_m_rad", 0.0)),
                          []).append(c)
    for (backend, entry, soil, g, mount, joint, pivot, wrist), cs in sorted(groups.items()):
        cs = sorted(cs, key=lambda c: c["slope_deg"])
        style = ("^--" if mount != "turret" else "v-." if wrist else "D:" if pivot
                 else "s-" if joint == "rigid" else "x:")
        x, y = [c["slope_deg"] for c in cs], [c["sinkage_mm"] for c in cs]
        err = [c.get("sinkage_ci_mm") for c in cs]
        label = (f"{backend}, {entry} entry, {soil}, g = {g:g}, {mount} mount, "
                 + ("rigid wrist" if joint == "rigid" else "universal joint")
                 + (f", pivot {pivot:g} mm up" if pivot else "")
                 + (f", spring {wrist:g} N m/rad" if wrist else ""))
        if any(e is not None for e in err):  # an ensemble: mean +- 95 % CI over beds
            ax.errorbar(x, y, yerr=[e or 0.0 for e in err], fmt=style, capsize=3,
                        label=label + " (mean +- 95 % CI)")
        else:
            ax.plot(x, y, style, label=label)
    if bench:
        ref = bench_sinkage()
        ax.plot(list(ref), [1e3 * v for v in ref.values()], "ko", ms=8, mfc="none", mew=2,
                label="bench (measured, slow entry)")
    if failed_slopes:
        ax.plot(list(failed_slopes), [0.0] * len(failed_slopes), "rx", ms=10, mew=2,
                clip_on=False, label="DEM bed failed when tilted (no sinkage)")
        ax.set_ylim(bottom=0.0)
    ax.set_xlabel("slope [deg]")
    ax.set_ylabel(f"sinkage at {peak_N:.3g} N [mm]")
    ax.set_title(title or "Sinkage against slope")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))  # beside: no data hidden
    return _save(fig, path)


def plot_gravity_comparison(cases: list[dict], path: str | Path, title: str = "") -> Path:
    """Load-sinkage curves of several gravities on one axis: load as a fraction of the
    peak (the robot's weight on one foot), i.e. the Earth curve with its forces scaled by
    g / 9.81, as the study compared the Moon with the Earth."""
    fig, ax = plt.subplots(figsize=(6.5, 5.4), constrained_layout=True)
    for c in sorted(cases, key=lambda c: -c["gravity"]):
        peak = c["peak_load_N"]
        ax.plot([f / peak for f in c["curve"]["load_N"]], c["curve"]["sinkage_mm"],
                label=f"{c.get('soil', '-')}, g = {c['gravity']:g} m/s$^2$ (peak {peak:.1f} N, "
                      f"zero at {c.get('preload_N', 5.0):.2g} N)")
    ax.set_xlabel("load / peak load (Earth curve: forces x g/9.81)")
    ax.set_ylabel("sinkage from the preload [mm]")
    ax.set_title(title or "Same robot, other gravities")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.14))  # off the curves
    return _save(fig, path)


def _label_offset(placed: list[tuple[float, float]], x: float, y: float, x_rel: float,
                  y_abs: float, step: float) -> float:
    """Vertical offset (points) of the label of (x, y), log-x axes: stacked ``step`` higher
    for every label already placed within ``x_rel`` (relative) and ``y_abs`` of it, so nearby
    labels do not print over each other; records (x, y) in ``placed``."""
    n = sum(1 for (px, py) in placed if abs(px / x - 1) < x_rel and abs(py - y) < y_abs)
    placed.append((x, y))
    return 4 + step * n


def _convergence_label(key: str) -> tuple[str, str]:
    """(family, readable label) of a convergence case key such as ``radius=0.0033``."""
    if key == "baseline":
        return "baseline", "baseline (4 mm, E x0.1, time x10, sandbox)"
    name, _, value = key.partition("=")
    if name == "radius":
        return name, f"radius {1e3 * float(value):g} mm"
    if name == "young_scale":
        return name, f"E x{float(value):g}"
    if name == "time_compression":
        return name, f"time x{float(value):g}"
    if name == "depth":
        return name, f"depth {1e3 * float(value):g} mm"
    if name == "box":
        a, b = (float(x) for x in value.strip("()").split(","))
        return name, f"box {1e3 * a:g} x {1e3 * b:g} mm"
    return name, f"{name} {value}"


def plot_convergence(cases: dict, path: str | Path, tolerance: float = 0.03,
                     reference_mm: float | None = None, title: str | None = None) -> Path:
    """Convergence study: sinkage against wall time per case (bed cached), coloured by the
    setting varied, with the baseline's +-``tolerance`` band and the bench's value."""
    colours = {"baseline": "k", "seed": "0.5", "radius": "tab:green", "young_scale": "tab:red",
               "time_compression": "tab:blue", "box": "tab:purple", "depth": "tab:brown"}
    fig, ax = plt.subplots(figsize=(8.5, 5.0), constrained_layout=True)
    base = cases.get("baseline", {})
    if "sinkage_mm" in base:
        b = base["sinkage_mm"]
        ax.axhspan(b * (1 - tolerance), b * (1 + tolerance), color="0.88",
                   label=f"baseline +-{100 * tolerance:g} %")
    if reference_mm is not None:
        ax.axhline(reference_mm, color="k", ls="--", lw=1, label=f"bench {reference_mm:g} mm")
    placed: list[tuple[float, float]] = []
    seen: set[str] = set()
    refused = []
    ys = [c["sinkage_mm"] for c in cases.values() if "sinkage_mm" in c]
    near = 0.05 * (max(ys) - min(ys)) if len(ys) > 1 else 0.25  # labels this close get stacked
    for key, c in sorted(cases.items(), key=lambda kv: kv[1].get("sinkage_mm", 0.0)):
        fam, label = _convergence_label(key)
        if "sinkage_mm" not in c:
            refused.append(label)
            continue
        x, y = c["wall_s"], c["sinkage_mm"]
        ax.plot(x, y, "o", ms=8, color=colours.get(fam, "tab:olive"),
                label=None if fam in seen else fam.replace("_", " "))
        seen.add(fam)
        dy = _label_offset(placed, x, y, 0.3, near, 12)
        ax.annotate(label, (x, y), fontsize=8, xytext=(8, dy), textcoords="offset points",
                    arrowprops=dict(arrowstyle="-", lw=0.5, color="0.5") if dy > 4 else None)
    ax.set_xscale("log")
    ax.margins(x=0.15)
    ax.set_xlabel("wall time of the run, 3 footprints, bed cached [s] (2 cores)")
    ax.set_ylabel("sinkage at 66 N [mm]")
    t = title or "DEM convergence: each setting varied alone around the baseline"
    if refused:
        t += "\nno result: " + ", ".join(refused)
    ax.set_title(t, fontsize=10)
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8, loc="best")
    return _save(fig, path)


def plot_slope_ratios(rows: list[tuple[str, float, str]], path: str | Path,
                      bench_ratio: float | None = None, theory_ratio: float | None = None,
                      title: str = "") -> Path:
    """The 25-degree to flat ratio of each variant ``(label, ratio, kind)``: bars in two
    panels, ``kind`` "sinkage" (with the bench's sinkage ratio) and "pressure" (a punch's
    resistance, with a continuum theory's bearing-capacity ratio); 1 = no change."""
    kinds = [k for k in ("sinkage", "pressure") if any(r[2] == k for r in rows)]
    counts = [sum(r[2] == k for r in rows) for k in kinds]
    fig, axes = plt.subplots(len(kinds), 1, figsize=(8.5, 0.36 * len(rows) + 1.2 * len(kinds) + 0.6),
                             gridspec_kw={"height_ratios": counts}, constrained_layout=True,
                             squeeze=False)
    top = max([r[1] for r in rows] + [bench_ratio or 0.0, 1.0]) * 1.12
    xlabels = {"sinkage": "sinkage at 66 N, 25 deg / flat (above 1: softer on the slope)",
               "pressure": "punch pressure, 25 deg / flat (below 1: weaker on the slope)"}
    for ax, kind in zip(axes[:, 0], kinds):
        sub = [r for r in rows if r[2] == kind]
        ys = list(range(len(sub)))
        ax.barh(ys, [r[1] for r in sub], color="tab:blue" if kind == "sinkage" else "tab:orange",
                alpha=0.75)
        for y, (_, r, _) in zip(ys, sub):
            ax.annotate(f"{r:.2f}", (r, y), xytext=(4, -3), textcoords="offset points", fontsize=8)
        ax.set_yticks(ys, [r[0] for r in sub], fontsize=8)
        ax.invert_yaxis()
        ax.axvline(1.0, color="0.4", lw=1, label="no change with slope")
        ref = bench_ratio if kind == "sinkage" else theory_ratio
        if ref is not None:
            name = "bench" if kind == "sinkage" else "continuum, (1 - tan 25)^2"
            ax.axvline(ref, color="k" if kind == "sinkage" else "tab:red",
                       ls="--" if kind == "sinkage" else ":", lw=1.2, label=f"{name}: {ref:.2f}")
        ax.set_xlim(0, top)
        ax.set_xlabel(xlabels[kind], fontsize=9)
        ax.grid(alpha=0.3, axis="x")
        ax.legend(fontsize=8, loc="lower right" if kind == "sinkage" else "upper right")
    if title:
        axes[0, 0].set_title(title, fontsize=10)
    return _save(fig, path)


def plot_cost_error(points: list[dict], path, title: str = "") -> Path:
    """Wall time per footstep (log x) against mean error over the bench's points: filled, a
    failed slope counted as a 100 % miss; hollow, over the slopes where the method gives a
    number."""
    colours = {"bekker": "tab:green", "rft": "tab:orange", "dem": "tab:blue", "rigid": "tab:gray",
               "distilled": "tab:purple"}
    fig, ax = plt.subplots(figsize=(8.5, 5.0), constrained_layout=True)
    placed: list[tuple[float, float]] = []
    notes = []
    for p in points:
        x = p["wall_s_per_step"]
        if x is None:
            continue
        y, c = p["mape_percent"], colours.get(p["backend"], "k")
        ax.scatter(x, y, s=60, color=c, zorder=3)
        y2 = p.get("mape_percent_where_defined")
        if y2 is not None and p["failed_slopes"]:
            ax.scatter(x, y2, s=60, facecolor="none", edgecolor=c, zorder=3)
            ax.plot([x, x], [y2, y], color=c, lw=0.8, ls=":")
        note = f"{p['backend']}: {p['setting']}"
        if p.get("cv_mean_abs_percent") is not None:
            note += (f"\n(held-out DEM slopes: {p['cv_mean_abs_percent']:.1f} % mean, "
                     f"{p['cv_max_abs_percent']:.1f} % max)")
        # two lines: below, clear of a point a decade to the right at a similar height
        dy = -40 if "\n" in note else _label_offset(placed, x, y, 0.5, 6.0, 11)
        notes.append((note, x, y, dy))
    ax.set_xscale("log")
    lo, hi = ax.get_xlim()
    ax.set_xlim(lo, hi * 60)
    fig.canvas.draw()  # the labels' extents: right of the point, or left where that overflows
    box = ax.get_window_extent()
    for note, x, y, dy in notes:
        label = ax.annotate(note, (x, y), textcoords="offset points", xytext=(7, dy), fontsize=8)
        if label.get_window_extent().x1 > box.x1:
            label.set_position((-7, dy))
            label.set_horizontalalignment("right")
    ax.set_xlabel("wall time of one footstep (5 N to 66 N, slow entry), s")
    ax.set_ylabel("mean |error| over the bench's 0/15/25/35 deg points, %")
    ax.axhline(13.5, color="k", lw=0.8, ls="--")
    # in the middle of the axis (log x), where no method's point sits
    ax.text(math.sqrt(lo * hi * 60), 14.5, "the study's commercial MBD+DEM: 13.5 %, flat "
            "ground only, 9 h per run", fontsize=8, ha="center")
    ax.set_ylim(bottom=0)
    ax.grid(True, which="both", alpha=0.3)
    ax.set_title(title or "Cost against error of every sinkage method (filled: a failed slope "
                 "counts 100 %; hollow: where defined)", fontsize=10)
    return _save(fig, path)


def plot_failure_map(slopes, loads, grids: dict, measured: dict, states, path,
                     *, phi_peak: float) -> Path:
    """Slope-by-load map of each method's state, with the cases actually run as markers
    (see ``benchmarks/failure_map.py``); ``phi_peak`` the slope law's friction angle, deg."""
    import numpy as np
    from matplotlib.colors import ListedColormap

    colours = ["#7fc97f", "#fdc086", "#beaed4", "#e7298a", "#bdbdbd"][: len(states)]
    cmap = ListedColormap(colours)
    names = list(grids) + [m for m in measured if m not in grids]
    fig, axes = plt.subplots(1, len(names), figsize=(4.6 * len(names), 4.6), sharey=True,
                             constrained_layout=True)
    for ax, name in zip(axes, names):
        if name in grids:
            idx = np.array([[states.index(x) for x in row] for row in grids[name]])
            ax.pcolormesh(slopes, loads, idx, cmap=cmap, vmin=-0.5, vmax=len(states) - 0.5,
                          shading="nearest")
        for p in measured.get(name, []):
            c = colours[states.index(p["state"])]
            ax.scatter(p["slope_deg"], p["load_N"], marker="o" if p["state"] == "ok" else "X",
                       s=70, color=c, edgecolor="k", zorder=3)
            if "sinkage_mm" in p and name != "dem":
                ax.annotate(f"{p['sinkage_mm']:.0f} mm", (p["slope_deg"], p["load_N"]),
                            textcoords="offset points", xytext=(6, -3), fontsize=8)
        ax.set_title(name + ("" if name in grids else " (measured cases only)")
                     + (" (+ cases run)" if name in grids and name in measured else ""))
        ax.set_xlim(slopes[0] - 1, slopes[-1] + 1)
        ax.set_yscale("log")
        ax.set_xlabel("slope, deg")
        ax.axhline(66.0, color="k", lw=0.8, ls=":")
        ax.axvline(34.0, color="k", lw=0.8, ls="--")
        ax.axvline(phi_peak, color="k", lw=0.8, ls="-.")
    axes[0].set_ylabel("vertical load on the foot, N")
    handles = [plt.Rectangle((0, 0), 1, 1, color=c) for c in colours]
    fig.legend(handles, states, loc="outside right center")
    fig.suptitle("Where each sinkage method fails (Toyoura, Earth; dotted 66 N, dashed: repose "
                 f"34 deg, dash-dot: peak friction angle {phi_peak:.1f} deg)")
    return _save(fig, path)
