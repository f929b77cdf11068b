"""The bench's slow-entry footstep on this tree and on a previous commit, interleaved.

What a user feels of a DEM change is the footstep: the gripper loaded to 66 N on a cached bed
of the bench's sandbox. This script checks out ``--previous`` (default :data:`PREVIOUS_MAIN`,
the last main with the scalar pair kernel) in a git worktree, and runs the same footprints
in both trees, one process per footprint, alternating which tree goes first, so that drift
of the machine falls on both alike. Beds are prepared (and cached: each tree's beds have a
key of its own code) and the kernels loaded before anything is timed. It reports every
footprint's wall time and sinkage, the ratio of the summed wall times, and whether the two
trees' sinkages agree: their beds differ (a code change rebuilds every bed), so the check is
statistical, the difference of the means against its 95 % CI over footprints (Welch).

``--profile`` adds a run of this tree's footstep with timers on each stage (neighbour lists,
the DEM's fused steps, the checks, the geom contacts, the coupling's Python, MuJoCo and the
bench around it) and splits the fused steps into the pair kernel and the particle pass on the
final bed.

    python benchmarks/footstep_vs_previous.py [--slopes 0,25] [--seeds 0] [--profile]

Output: ``benchmarks/results/footstep_vs_previous.json`` (resumable: finished footprints are
kept, written atomically after each).
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
from scipy import stats

ROOT = Path(__file__).resolve().parents[1]
#: the last main before the blocked pair kernel became the default (and the strike-off a
#: scene operation): the peer this tree is timed against
PREVIOUS_MAIN = "950aa6b"
OUT = ROOT / "benchmarks" / "results" / "footstep_vs_previous.json"

#: run in either tree (only API both have): one footprint, its bed prepared and the kernels
#: loaded before the clock starts
WORKER = r"""
import json, sys, time
from sinkenv.bench.cases import BenchCase, ready_dem_kernels
slope, seed, dx, mode = float(sys.argv[1]), int(sys.argv[2]), float(sys.argv[3]), sys.argv[4]
case = BenchCase(slope_deg=slope, entry="slow")
case._prepare_bed(seed)
ready_dem_kernels()
if mode == "warm":  # compile or load the coupling's kernels too: a few steps, untimed
    from sinkenv.bench.simulation import GripperBench
    bench = GripperBench(slope, case.gravity, ground=case.ground(False, dx, seed),
                         timestep=case.timestep, wrist=case.wrist)
    for _ in range(5):
        bench._step(0.0)
    print(json.dumps({"warm": True}))
    sys.exit(0)
timers = {}
if mode == "profile":
    sys.path.insert(0, sys.argv[5])
    from footstep_profile import install, split_fused
    install(timers)
t0 = time.perf_counter()
bench, r = case.simulate(False, dx, seed)
wall = time.perf_counter() - t0
out = {"sinkage_mm": 1e3 * r.sinkage_m, "wall_s": wall, "bench_wall_s": r.wall_s,
       "prepare_s": r.extras.get("prepare_s"), "sim_time_s": r.sim_time_s,
       "n_particles": int(bench.ground.engine.n), "mj_steps": int(bench.ground.n_steps)}
if mode == "profile":
    out["stages_s"] = dict(timers)
    out["fused_split"] = split_fused(bench.ground.engine)
print(json.dumps(out))
"""


def worktree(rev: str) -> Path:
    """A git worktree of ``rev`` under the system's temp folder (made once, then reused)."""
    sha = subprocess.run(["git", "rev-parse", "--short", rev], cwd=ROOT, check=True,
                         capture_output=True, text=True).stdout.strip()
    path = Path(tempfile.gettempdir()) / f"sinkenv_worktree_{sha}"
    if not path.exists():
        subprocess.run(["git", "worktree", "add", "--detach", str(path), sha], cwd=ROOT,
                       check=True, capture_output=True)
    return path


def run_worker(tree: Path, slope: float, seed: int, dx: float, mode: str) -> dict:
    env = {**os.environ, "PYTHONPATH": str(tree)}
    args = [sys.executable, "-c", WORKER, str(slope), str(seed), str(dx), mode,
            str(ROOT / "benchmarks")]
    p = subprocess.run(args, cwd=tree, env=env, capture_output=True, text=True)
    if p.returncode != 0:
        raise RuntimeError(f"worker in {tree} failed ({p.returncode}):\n{p.stderr[-3000:]}")
    return json.loads(p.stdout.strip().splitlines()[-1])


def save(doc: dict) -> None:
    OUT.parent.mkdir(parents=True, exist_ok=True)
    tmp = OUT.with_suffix(".json.tmp")
    tmp.write_text(json.dumps(doc, indent=2))
    os.replace(tmp, OUT)


def compare(rows: list[dict], slope: float) -> dict:
    """Wall-time ratio and the sinkage difference (Welch 95 % CI over footprints) at a slope."""
    by = {t: [r for r in rows if r["tree"] == t and r["slope_deg"] == slope]
          for t in ("previous", "this")}
    if not all(by.values()):
        return {}
    w = {t: sum(r["wall_s"] for r in v) for t, v in by.items()}
    s = {t: np.array([r["sinkage_mm"] for r in v]) for t, v in by.items()}
    diff = float(s["this"].mean() - s["previous"].mean())
    out = {"wall_s": w, "speedup": w["previous"] / w["this"], "n_footprints": len(by["this"]),
           "sinkage_mm": {t: float(v.mean()) for t, v in s.items()}, "difference_mm": diff}
    if min(len(v) for v in s.values()) >= 2:
        va, vb = (v.var(ddof=1) / len(v) for v in (s["this"], s["previous"]))
        se = float(np.sqrt(va + vb))
        dof = (va + vb) ** 2 / (va**2 / (len(s["this"]) - 1) + vb**2 / (len(s["previous"]) - 1))
        half = float(stats.t.ppf(0.975, dof) * se) if se > 0 else 0.0
        out.update(difference_ci_mm=half, agree=bool(abs(diff) <= half))
    return out


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--previous", default=PREVIOUS_MAIN)
    ap.add_argument("--slopes", default="0,25")
    ap.add_argument("--seeds", default="0")
    ap.add_argument("--footprints-mm", default="-30,0,30")
    ap.add_argument("--profile", action="store_true")
    ap.add_argument("--report-only", action="store_true")
    a = ap.parse_args(argv)
    slopes = [float(v) for v in a.slopes.split(",")]
    seeds = [int(v) for v in a.seeds.split(",")]
    offsets = [1e-3 * float(v) for v in a.footprints_mm.split(",")]
    doc = json.loads(OUT.read_text()) if OUT.exists() else {}
    prev_sha = subprocess.run(["git", "rev-parse", "--short", a.previous], cwd=ROOT, check=True,
                              capture_output=True, text=True).stdout.strip()
    if doc.get("previous") != prev_sha:
        doc = {"previous": prev_sha, "rows": []}
    from sinkenv.io import provenance

    doc["provenance"] = provenance()
    trees = {"previous": worktree(prev_sha), "this": ROOT}
    done = {(r["tree"], r["slope_deg"], r["seed"], r["offset_mm"]) for r in doc["rows"]}
    if not a.report_only:
        for slope in slopes:
            for seed in seeds:
                for t, tree in trees.items():  # beds and kernels ready, untimed
                    run_worker(tree, slope, seed, offsets[0], "warm")
        k = 0
        for slope in slopes:
            for seed in seeds:
                for dx in offsets:
                    order = ["previous", "this"] if k % 2 == 0 else ["this", "previous"]
                    k += 1
                    for t in order:
                        key = (t, slope, seed, round(1e3 * dx, 3))
                        if key in done:
                            continue
                        r = run_worker(trees[t], slope, seed, dx, "time")
                        doc["rows"].append({"tree": t, "slope_deg": slope, "seed": seed,
                                            "offset_mm": key[3], **r})
                        print(f"{t:>8} {slope:4g} deg bed {seed} x {1e3 * dx:+4.0f} mm: "
                              f"{r['sinkage_mm']:6.2f} mm in {r['wall_s']:6.1f} s", flush=True)
                        save(doc)
        if a.profile:
            doc["profile"] = {f"{s:g}": run_worker(ROOT, s, seeds[0], 0.0, "profile")
                              for s in slopes}
    doc["comparison"] = {f"{s:g}": compare(doc["rows"], s) for s in slopes}
    save(doc)
    for s, c in doc["comparison"].items():
        if c:
            print(f"{s} deg: previous {c['wall_s']['previous']:.0f} s, this "
                  f"{c['wall_s']['this']:.0f} s, speed-up {c['speedup']:.3f}; sinkage "
                  f"{c['sinkage_mm']['previous']:.2f} -> {c['sinkage_mm']['this']:.2f} mm "
                  f"(difference {c['difference_mm']:+.2f} +- {c.get('difference_ci_mm', 0):.2f})")


if __name__ == "__main__":
    main()
