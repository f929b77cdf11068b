"""Learning curve of a PPO run from its ``eval.csv`` (held-out evaluations during training)."""

from __future__ import annotations

import csv
import os
from pathlib import Path

COLOURS = {"unaware": "tab:red", "model_based": "tab:orange", "oracle": "tab:green"}


def read_eval_csv(path: str | os.PathLike) -> dict[str, list[float]]:
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    return {k: [float(r[k]) for r in rows] for k in (rows[0].keys() if rows else [])}


def plot_learning_curve(eval_csv: str | os.PathLike, out_png: str | os.PathLike,
                        baselines: dict | None = None, title: str | None = None) -> Path:
    """Two panels against env steps: held-out mean return and mean |sinkage error| (mm, over
    non-failed footsteps), with the reference planners' levels as dashed lines when
    ``baselines`` (``{name: summary dict}``) is given."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    d = read_eval_csv(eval_csv)
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 3.8))
    if d:
        t = [x / 1e6 for x in d["timesteps"]]
        a1.plot(t, d["mean_return"], "o-", color="tab:blue", label="PPO (deterministic)")
        a2.plot(t, d["mean_abs_error_mm"], "o-", color="tab:blue", label="PPO (deterministic)")
    for name, s in (baselines or {}).items():
        c = COLOURS.get(name, "grey")
        a1.axhline(s["mean_return"], ls="--", color=c, label=name)
        a2.axhline(s["mean_abs_error_mm"], ls="--", color=c, label=name)
    if baselines and "unaware" in baselines and "oracle" in baselines:
        target = min(0.1 * baselines["unaware"]["mean_abs_error_mm"],
                     baselines["oracle"]["mean_abs_error_mm"] + 1.0)
        a2.axhline(target, ls=":", color="black", label=f"target ({target:.2f} mm)")
    a1.set_xlabel("env steps (millions)")
    a1.set_ylabel("mean return (held-out episodes)")
    a2.set_xlabel("env steps (millions)")
    a2.set_ylabel("mean |sinkage error|, mm")
    a2.set_yscale("log")
    a1.legend(fontsize=8)
    a2.legend(fontsize=8)
    a1.grid(alpha=0.3)
    a2.grid(alpha=0.3, which="both")
    fig.suptitle(title or "PPO on GripperSinkage-v0 (bekker backend, hidden soil)")
    fig.tight_layout()
    out = Path(out_png)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out
