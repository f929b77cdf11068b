"""Figures people look at: load-sinkage curves against the reference."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from sinkenv.reference import bench_sinkage  # noqa: E402


def plot_load_sinkage(cases: list[dict], path: str | Path, title: str = "") -> Path:
    """Load-sinkage curves (one per case dict of ``BenchResult.as_dict``) and the measured points."""
    fig, ax = plt.subplots(figsize=(7, 4.5), constrained_layout=True)
    cmap = plt.get_cmap("viridis")
    slopes = sorted({c["slope_deg"] for c in cases})
    color = {s: cmap(i / max(len(slopes) - 1, 1)) for i, s in enumerate(slopes)}
    for c in cases:
        ax.plot(c["curve"]["load_N"], c["curve"]["sinkage_mm"], color=color[c["slope_deg"]],
                label=f"{c['slope_deg']:g} deg ({c['backend']}, {c['entry']})")
    ref = bench_sinkage()
    for s in slopes:
        if s in ref:
            ax.plot([66.0], [1e3 * ref[s]], "o", color=color[s], mec="k",
                    label=f"bench {s:g} deg (measured)")
    ax.set_xlabel("load beyond the gripper's weight [N]")
    ax.set_ylabel("sinkage from the 5 N zero [mm]")
    ax.set_title(title or "Load-sinkage curves")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, ncol=2)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=130)
    plt.close(fig)
    return path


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
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=130)
    plt.close(fig)
    return path
