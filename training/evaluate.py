"""Score the PPO agent against the reference planners on held-out seeds.

    python training/evaluate.py --model models/ppo_gripper_sinkage.zip [--episodes 200]
        [--backend bekker|distilled|rft|dem] [--nominal bekker|distilled] [--max-footsteps N]
        [--policies ppo,unaware,model_based,oracle,informed] [--json PATH]

Episodes use seeds ``--seed-start`` (default 1 000 000, held out from training and from the
training-time evaluations) onwards, one per episode, the same for every policy. Printed and
written (JSON ``{"policies": {name: {...}}, ...}``) per policy:

- ``mean_abs_error_mm``: mean |expected - measured sinkage| over the footsteps that did not
  fail (a failed slope has no sinkage); ``median_abs_error_mm`` likewise;
- ``mean_sinkage_mm``: mean measured sinkage over the same footsteps;
- ``failure_rate``: fraction of episodes ended by a failure (a failed slope, or an error
  beyond the gait tolerance); ``slope_failure_rate``: fraction of footsteps onto a failing slope;
- ``mean_return``, ``std_return``, ``mean_episode_length``, ``episodes``, ``footsteps``, ``wall_s``.

With a slow backend (``rft``, ``dem``: seconds to minutes per footstep) ``--max-footsteps``
stops each policy after that many footsteps in all (its last episode is then cut short: its
return is partial), ``--max-steps`` shortens the episodes, ``--slope-range`` narrows the
candidate slopes and ``--soil`` fixes the (still hidden) soil; each footstep is logged as it
completes. The oracle asks the backend for every candidate at 3 speeds (15 runs a footstep):
leave it out there and score ``informed`` beside the agent (the fast model of the true soil:
the oracle's stand-in, one run a footstep; ``--policies ppo,informed``). ``--nominal`` must be
the nominal model the agent was trained with (its soil-ratio input is measured against it).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

if __package__ in (None, ""):  # run as a script: make ``training`` importable
    sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from training.policies import PLANNERS, run_episodes  # noqa: E402
from training.train_ppo import TEST_SEED, git_commit, load_agent  # noqa: E402

DEFAULT_MODEL = Path(__file__).resolve().parent.parent / "models" / "ppo_gripper_sinkage.zip"
POLICY_ORDER = ("ppo", "unaware", "model_based", "oracle")


def evaluate(model: str | None = str(DEFAULT_MODEL), episodes: int = 200, backend: str = "bekker",
             seed_start: int = TEST_SEED, policies=POLICY_ORDER, max_footsteps: int | None = None,
             env_kwargs: dict | None = None, log=None) -> dict:
    """``{"policies": {name: summary}, "backend", "episodes", "seeds", ...}``."""
    import gymnasium as gym
    import torch

    import sinkenv  # noqa: F401

    torch.set_num_threads(1)
    kwargs = {"backend": backend, **(env_kwargs or {})}
    if "ppo" in policies and model is not None:  # the agent's own inputs, unless set here
        from training.train_ppo import ObsNormaliser, stats_path

        for k, v in ObsNormaliser(stats_path(model)).env_kwargs.items():
            kwargs.setdefault(k, v)
    env = gym.make("GripperSinkage-v0", **kwargs)
    seeds = list(range(seed_start, seed_start + episodes))
    table = {}
    for name in policies:
        if name == "ppo":
            if model is None:
                raise ValueError("policy 'ppo' needs --model")
            policy, _ = load_agent(model)
        elif name in PLANNERS:
            policy = PLANNERS[name]
        else:
            raise ValueError(f"unknown policy {name!r}; choose from {('ppo', *PLANNERS)}")
        lg = (lambda msg, n=name: log(f"[{n}] {msg}")) if log is not None else None
        table[name] = run_episodes(env, policy, seeds, max_footsteps=max_footsteps, log=lg).summary()
    env.close()
    return {"policies": table, "model": model, "backend": backend, "env_kwargs": kwargs,
            "episodes": episodes, "seeds": [seeds[0], seeds[-1]], "max_footsteps": max_footsteps,
            "commit": git_commit(),
            "notes": "mean_abs_error_mm, median_abs_error_mm and mean_sinkage_mm are over non-failed "
                     "footsteps; failure_rate is the fraction of episodes ended by a failed slope or "
                     "an error beyond the gait tolerance; slope_failure_rate is per footstep"}


def format_table(result: dict) -> str:
    rows = ["| policy | mean abs error (mm) | mean sinkage (mm) | failure rate | mean return | footsteps |",
            "|---|---|---|---|---|---|"]
    for name, s in result["policies"].items():
        rows.append(f"| {name} | {s['mean_abs_error_mm']:.3f} | {s['mean_sinkage_mm']:.2f} | "
                    f"{s['failure_rate']:.3f} | {s['mean_return']:.2f} | {s['footsteps']} |")
    return "\n".join(rows)


def _finite(x):
    """NaN/inf -> None (JSON null), recursively."""
    if isinstance(x, float) and not math.isfinite(x):
        return None
    if isinstance(x, dict):
        return {k: _finite(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_finite(v) for v in x]
    return x


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--model", default=str(DEFAULT_MODEL), help="PPO model zip (its _vecnormalize.json beside it)")
    p.add_argument("--episodes", type=int, default=200)
    p.add_argument("--backend", default="bekker", choices=("bekker", "distilled", "rft", "dem"))
    p.add_argument("--nominal", default=None, choices=("bekker", "distilled"),
                   help="the env's nominal sinkage model: the one the agent was trained with "
                        "(default: the env's)")
    p.add_argument("--seed-start", type=int, default=TEST_SEED)
    p.add_argument("--policies", default=",".join(POLICY_ORDER))
    p.add_argument("--max-footsteps", type=int, default=None, help="per policy, for slow backends")
    p.add_argument("--bed-seed", type=int, default=None,
                   help="the dem backend's bed (default 0, a bed of the campaign: a DEM-truth "
                        "evaluation of the distilled model takes another, e.g. 10)")
    p.add_argument("--max-steps", type=int, default=None, help="footsteps per episode (env's max_steps)")
    p.add_argument("--slope-range", default=None, help="LO,HI deg: the candidates' slopes (env's slope_range)")
    p.add_argument("--soil", default=None, choices=("toyoura", "regolith"),
                   help="fix the episodes' soil (still hidden from the agent, as in training)")
    p.add_argument("--json", default=None, help="write the result here")
    p.add_argument("--verbose", action="store_true", help="log every footstep")
    a = p.parse_args(argv)
    env_kwargs = {}
    if a.nominal is not None:
        env_kwargs["nominal"] = a.nominal
    if a.bed_seed is not None:
        env_kwargs["bed_seed"] = a.bed_seed
    if a.max_steps is not None:
        env_kwargs["max_steps"] = a.max_steps
    if a.slope_range is not None:
        lo, hi = (float(x) for x in a.slope_range.split(","))
        env_kwargs["slope_range"] = (lo, hi)
    if a.soil is not None:
        env_kwargs.update(soil=a.soil, observe_soil=False)
    verbose = a.verbose or a.backend in ("rft", "dem")
    result = evaluate(a.model, a.episodes, a.backend, a.seed_start,
                      [s.strip() for s in a.policies.split(",") if s.strip()],
                      a.max_footsteps, env_kwargs, log=(lambda m: print(m, flush=True)) if verbose else None)
    print(f"backend {a.backend}, {a.episodes} episodes (seeds {result['seeds'][0]}..{result['seeds'][1]}), "
          f"errors and sinkage over non-failed footsteps")
    print(format_table(result))
    if a.json:
        Path(a.json).parent.mkdir(parents=True, exist_ok=True)
        Path(a.json).write_text(json.dumps(_finite(result), indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
