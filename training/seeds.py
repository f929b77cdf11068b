"""Train the PPO baseline on several seeds and report each figure as mean +- sd over them.

One PPO run is one sample of a stochastic optimiser: a baseline's figures are a mean over
independent seeds, with their spread (issue 20: at least 3). For each seed this script runs
:func:`training.train_ppo.train` (every other argument as :class:`training.train_ppo.TrainConfig`
sets it), then :func:`training.evaluate.evaluate` on the same held-out episodes for every
seed, and writes one JSON::

    python training/seeds.py --seeds 0,1,2 --output models/ppo_gripper_sinkage \\
        --json training/results/ppo_seeds.json [--timesteps N --max-wall-s S --backend B ...]

Each seed's model is ``OUTPUT_seed<S>.zip``; ``--ship S`` also copies seed ``S``'s model (and
its normalisation) to ``OUTPUT.zip``, the one the package ships. A finished seed (its model and
its evaluation in the JSON) is not trained again: the script resumes.
"""

from __future__ import annotations

import dataclasses
import json
import shutil
import statistics
import sys
from pathlib import Path

if __package__ in (None, ""):  # run as a script: make ``training`` importable
    sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from training.evaluate import POLICY_ORDER, evaluate  # noqa: E402
from training.train_ppo import TrainConfig, stats_path, train  # noqa: E402

#: the evaluation figures aggregated over seeds
FIGURES = ("mean_abs_error_mm", "failure_rate", "mean_return")


def spread(values: list[float]) -> dict:
    """``{"mean", "sd", "values"}`` of one figure over seeds (sd: n - 1; 0 for one seed)."""
    return {"mean": statistics.fmean(values),
            "sd": statistics.stdev(values) if len(values) > 1 else 0.0, "values": values}


def summarise(per_seed: dict[str, dict]) -> dict:
    """Each PPO figure as mean +- sd over the seeds' evaluations, and each planner's (the
    planners do not learn: the same held-out episodes give them the same figures every seed,
    so theirs are taken from the first evaluation)."""
    evals = [per_seed[s]["evaluation"]["policies"] for s in sorted(per_seed, key=int)]
    out = {"ppo": {f: spread([e["ppo"][f] for e in evals]) for f in FIGURES}}
    for name in POLICY_ORDER[1:]:
        if name in evals[0]:
            out[name] = {f: evals[0][name][f] for f in FIGURES}
    return out


def main(argv: list[str] | None = None) -> int:
    p = TrainConfig.parser()
    p.description = __doc__.splitlines()[0]
    p.add_argument("--seeds", type=lambda s: [int(x) for x in s.split(",")], default=[0, 1, 2])
    p.add_argument("--json", type=Path, default=Path("training/results/ppo_seeds.json"))
    p.add_argument("--episodes", type=int, default=200, help="held-out evaluation episodes")
    p.add_argument("--ship", type=int, default=None,
                   help="copy this seed's model to OUTPUT.zip (the shipped one)")
    args = vars(p.parse_args(argv))
    seeds, out_json, episodes, ship = (args.pop(k) for k in ("seeds", "json", "episodes", "ship"))
    if len(set(seeds)) != len(seeds) or len(seeds) < 1:
        p.error(f"--seeds must be distinct, got {seeds}")
    if ship is not None and ship not in seeds:
        p.error(f"--ship {ship} is not one of --seeds {seeds}")
    base = TrainConfig(**args)
    doc = json.loads(out_json.read_text()) if out_json.is_file() else {}
    per_seed: dict[str, dict] = doc.get("seeds", {})

    for seed in seeds:
        output = f"{base.output}_seed{seed}"
        if str(seed) in per_seed and Path(output + ".zip").is_file():
            print(f"seed {seed}: done before, kept")
            continue
        cfg = dataclasses.replace(base, seed=seed, output=output, log_dir="")
        print(f"seed {seed}: training ({cfg.timesteps} steps at most, {cfg.max_wall_s:g} s cap)")
        summary = train(cfg)
        result = evaluate(output + ".zip", episodes, cfg.backend)
        per_seed[str(seed)] = {"train": summary, "evaluation": result}
        doc = {"config": dataclasses.asdict(base), "episodes": episodes, "seeds": per_seed,
               "summary": summarise(per_seed)}
        from sinkenv.io import write_json_atomic

        write_json_atomic(out_json, doc)  # each finished seed kept at once
        ppo = result["policies"]["ppo"]
        print(f"seed {seed}: error {ppo['mean_abs_error_mm']:.3f} mm, failure rate "
              f"{ppo['failure_rate']:.3f}, return {ppo['mean_return']:.2f}")

    summary = summarise({s: v for s, v in per_seed.items() if int(s) in seeds})
    for name, figs in summary.items():
        cells = [f"{f} {v['mean']:.3f} +- {v['sd']:.3f}" if isinstance(v, dict) else f"{f} {v:.3f}"
                 for f, v in figs.items()]
        print(f"{name:>12}: " + ", ".join(cells))
    if ship is not None:
        src = Path(f"{base.output}_seed{ship}.zip")
        shutil.copyfile(src, base.output + ".zip")
        shutil.copyfile(stats_path(src), stats_path(base.output + ".zip"))
        print(f"shipped seed {ship}: {base.output}.zip")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
