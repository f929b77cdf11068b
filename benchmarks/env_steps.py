"""Environment steps per second of GripperSinkage-v0 with a fast backend, one process.

    python benchmarks/env_steps.py [--backend bekker|distilled] [--env-kwargs JSON]
                                   [--steps N] [--json PATH]

``--env-kwargs`` passes constructor arguments (for the distilled backend, a domain its
campaign holds, e.g. ``'{"soil": "toyoura", "gravity": "earth", "step_speed_range": [0, 0],
"slope_range": [0, 35]}'``).

Random actions are drawn before timing; the timed loop is ``env.step`` plus ``env.reset`` at
each episode end. Two figures: the raw environment (``env.unwrapped``, the target of at least
20 000 steps/s) and the same through ``gymnasium.make``'s wrappers (order enforcing and the
passive checker). Pin it to one core for a clean number, e.g. ``taskset -c 0 python ...``.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import time
from pathlib import Path

import gymnasium as gym
import numpy as np

import sinkenv  # noqa: F401  (registers GripperSinkage-v0)


def steps_per_s(env: gym.Env, actions: np.ndarray, seed: int = 0) -> float:
    """Steps per second of ``env`` over ``actions`` (resets at episode ends are timed too)."""
    env.reset(seed=seed)
    step, reset = env.step, env.reset
    t0 = time.perf_counter()
    for a in actions:
        _, _, terminated, truncated, _ = step(a)
        if terminated or truncated:
            reset()
    return len(actions) / (time.perf_counter() - t0)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--steps", type=int, default=200_000, help="timed steps per measurement")
    p.add_argument("--repeats", type=int, default=3, help="measurements; the best is reported")
    p.add_argument("--json", type=Path, default=None, help="write the result here")
    p.add_argument("--backend", choices=("bekker", "distilled"), default="bekker")
    p.add_argument("--env-kwargs", type=json.loads, default={},
                   help="constructor arguments of the env, as JSON")
    args = p.parse_args(argv)
    if args.steps < 1 or args.repeats < 1:
        p.error("--steps and --repeats must be positive")

    kwargs = {k: tuple(v) if isinstance(v, list) else v for k, v in args.env_kwargs.items()}
    wrapped = gym.make("GripperSinkage-v0", backend=args.backend, **kwargs)
    raw = wrapped.unwrapped
    rng = np.random.default_rng(0)
    actions = rng.uniform(-1.0, 1.0, size=(args.steps, 3)).astype(np.float32)
    actions = list(actions)  # one float32 (3,) array per step, as a policy would hand over
    steps_per_s(raw, actions[:1000])  # warm-up
    raw_sps = max(steps_per_s(raw, actions) for _ in range(args.repeats))
    wrapped_sps = max(steps_per_s(wrapped, actions) for _ in range(args.repeats))
    wrapped.close()

    print(f"GripperSinkage-v0, backend {args.backend} {kwargs or ''}, {args.steps} steps x "
          f"{args.repeats} (best), one process")
    print(f"  raw env (env.unwrapped):       {raw_sps:10.0f} steps/s  ({1e6 / raw_sps:.1f} us/step)")
    print(f"  through gymnasium.make:        {wrapped_sps:10.0f} steps/s  ({1e6 / wrapped_sps:.1f} us/step)")
    print(f"  target >= 20000 steps/s for the raw env: {'met' if raw_sps >= 20_000 else 'NOT met'}")
    if args.json is not None:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps({
            "steps_per_s": raw_sps, "steps_per_s_wrapped": wrapped_sps, "backend": args.backend,
            "env_kwargs": args.env_kwargs,
            "steps": args.steps, "repeats": args.repeats, "python": platform.python_version(),
            "cpu_affinity": len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else None,
        }, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
