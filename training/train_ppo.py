"""Train the baseline PPO agent (stable-baselines3) on ``GripperSinkage-v0``.

Every argument lives in :class:`TrainConfig`; the command line mirrors it field by field::

    python training/train_ppo.py --timesteps 2000000 --n-envs 8 --seed 0 \
        --output models/ppo_gripper_sinkage

writes ``OUTPUT.zip`` (the policy), ``OUTPUT_vecnormalize.json`` (the observation
normalisation, read by :func:`load_agent`), and a run folder (``--log-dir``, by default
``OUTPUT_run/``) with the
VecNormalize pickle, the CSV logs (``progress.csv``: SB3's training log; ``eval.csv``: the
held-out evaluations), ``evaluations.npz`` (EvalCallback's), the best model, the config
and the learning-curve plot.

The training envs are seeded ``seed .. seed + n_envs - 1``; the evaluation env is seeded
:data:`EVAL_SEED` (re-seeded before every evaluation, so each evaluation sees the same
held-out episodes); :mod:`training.evaluate` uses seeds from :data:`TEST_SEED` on, far from
both.
"""

from __future__ import annotations

import argparse
import csv
import dataclasses
import json
import math
import os
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

if __package__ in (None, ""):  # run as a script: make ``training`` importable
    sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

#: seeds of the evaluation env during training (held out from the training envs' seeds)
EVAL_SEED = 500_000
#: first seed of the final evaluation (:mod:`training.evaluate`)
TEST_SEED = 1_000_000
ENV_ID = "GripperSinkage-v0"


@dataclass
class TrainConfig:
    """Every argument of a training run (the command line sets each field)."""

    timesteps: int = 6_500_000  #: environment steps in all
    n_envs: int = 8  #: parallel envs (footsteps per rollout step)
    backend: str = "bekker"  #: sinkage backend of the training envs
    #: the envs' nominal sinkage model (the agent's soil-ratio input is measured against it;
    #: evaluate with the same one)
    nominal: str = "bekker"
    #: show the agent each candidate's nominal sinkage (the env's observe_nominal)
    observe_nominal: bool = True
    #: the expected-sinkage action as a ratio to the chosen foothold's nominal sinkage
    #: (training.wrappers.NominalRelative): with both, no failed episode in 200 where the
    #: agent predicting the depth itself failed 1.5 % (docs/training.md)
    nominal_relative: bool = True
    seed: int = 0  #: seed of the algorithm and of the training envs (seed + rank)
    output: str = "models/ppo_gripper_sinkage"  #: path of the model, without .zip
    #: logs, curves, best model, VecNormalize pickle; "" = OUTPUT_run beside the model
    log_dir: str = ""
    vec_env: str = "dummy"  #: "dummy" (one process) or "subproc"
    threads: int = 1  #: torch threads
    # PPO
    n_steps: int = 1024  #: steps per env per rollout
    batch_size: int = 2048  #: minibatch size
    n_epochs: int = 10
    learning_rate: float = 5e-4  #: initial rate, decayed linearly to lr_final_frac of it
    lr_final_frac: float = 0.1
    gamma: float = 0.95  #: episodes are 50 footsteps and the reward mostly immediate
    gae_lambda: float = 0.9
    clip_range: float = 0.2
    ent_coef: float = 0.0
    vf_coef: float = 0.5
    max_grad_norm: float = 0.5
    net_arch: list = field(default_factory=lambda: [64, 64])
    log_std_init: float = -2.0  #: initial log std of the expected-sinkage and speed actions
    #: initial log std of the foothold action (its reward is flat within a candidate's bin, so
    #: it needs wide exploration while the expected sinkage needs a narrow one)
    log_std_foothold: float = 0.0
    #: the agent sees the footholds sorted by slope and picks a rank (training/wrappers.py)
    sorted_footholds: bool = True
    #: fraction of training during which an error beyond the gait tolerance does not end the
    #: episode (its penalty stays; training/wrappers.py GaitCurriculum); 0: never
    curriculum_frac: float = 0.0
    # normalisation
    norm_obs: bool = True
    norm_reward: bool = True
    clip_obs: float = 10.0
    # evaluation and logs
    max_wall_s: float = 900.0  #: stop training after this many seconds (0: no limit)
    eval_freq: int = 250_000  #: env steps between held-out evaluations (all envs together)
    eval_episodes: int = 50
    progress_bar: bool = True
    verbose: int = 0

    @classmethod
    def parser(cls) -> argparse.ArgumentParser:
        p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                    formatter_class=argparse.ArgumentDefaultsHelpFormatter)
        for f in dataclasses.fields(cls):
            default = f.default if f.default is not dataclasses.MISSING else f.default_factory()
            flag = "--" + f.name.replace("_", "-")
            if isinstance(default, bool):
                p.add_argument(flag, type=_bool, default=default, metavar="{true,false}")
            elif isinstance(default, list):
                p.add_argument(flag, type=lambda s: [int(x) for x in s.split(",")],
                               default=default, help="comma-separated")
            else:
                p.add_argument(flag, type=type(default), default=default)
        return p

    @classmethod
    def from_args(cls, argv=None) -> "TrainConfig":
        return cls(**vars(cls.parser().parse_args(argv)))


def _bool(s: str) -> bool:
    if s.lower() in ("1", "true", "yes", "on"):
        return True
    if s.lower() in ("0", "false", "no", "off"):
        return False
    raise argparse.ArgumentTypeError(f"expected true or false, got {s!r}")


def git_commit() -> str:
    try:
        out = subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True,
                             cwd=Path(__file__).resolve().parent, timeout=10)
        return out.stdout.strip() or "unknown"
    except (OSError, subprocess.SubprocessError):
        return "unknown"


# -- normalisation statistics as JSON (no pickle needed to evaluate) --------------------------
#: the env arguments an agent's observation depends on: recorded with its normalisation, and
#: applied by :func:`training.evaluate.evaluate` (an agent must be scored on the inputs it learnt)
OBS_ENV_KWARGS = ("nominal", "observe_nominal")


def save_normalisation(vec_normalize, path: str | os.PathLike, sorted_footholds: bool = False,
                       env_kwargs: dict | None = None, nominal_relative: bool = False) -> None:
    """The observation statistics of ``vec_normalize`` (whether the agent's observation and
    foothold action go through :class:`training.wrappers.SortedFootholds`, and the env
    arguments of :data:`OBS_ENV_KWARGS` it was trained with) as JSON."""
    rms = vec_normalize.obs_rms
    Path(path).write_text(json.dumps({
        "obs_mean": np.asarray(rms.mean, dtype=float).tolist(),
        "obs_var": np.asarray(rms.var, dtype=float).tolist(),
        "count": float(rms.count),
        "clip_obs": float(vec_normalize.clip_obs),
        "epsilon": float(vec_normalize.epsilon),
        "norm_obs": bool(vec_normalize.norm_obs),
        "sorted_footholds": bool(sorted_footholds),
        "nominal_relative": bool(nominal_relative),
        "env_kwargs": {k: v for k, v in (env_kwargs or {}).items() if k in OBS_ENV_KWARGS},
    }, indent=1) + "\n")


class ObsNormaliser:
    """VecNormalize's observation transform, frozen, from :func:`save_normalisation`'s file."""

    def __init__(self, path: str | os.PathLike):
        d = json.loads(Path(path).read_text())
        self.mean = np.asarray(d["obs_mean"], dtype=np.float64)
        self.std = np.sqrt(np.asarray(d["obs_var"], dtype=np.float64) + d["epsilon"])
        self.clip = d["clip_obs"]
        self.enabled = d.get("norm_obs", True)
        self.sorted_footholds = bool(d.get("sorted_footholds", False))
        self.nominal_relative = bool(d.get("nominal_relative", False))
        #: what the observation was made with (files before it existed: the env's defaults then)
        self.env_kwargs = dict(d.get("env_kwargs", {}))

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        if not self.enabled:
            return np.asarray(obs, dtype=np.float32)
        return np.clip((np.asarray(obs, dtype=np.float64) - self.mean) / self.std,
                       -self.clip, self.clip).astype(np.float32)


def stats_path(model_path: str | os.PathLike) -> Path:
    """``models/x.zip`` -> ``models/x_vecnormalize.json``."""
    p = Path(model_path)
    stem = p.name[:-4] if p.name.endswith(".zip") else p.name
    return p.with_name(stem + "_vecnormalize.json")


def load_agent(model_path: str | os.PathLike, device: str = "cpu"):
    """The trained agent as a planner ``policy(env, obs) -> action`` (deterministic), and the
    PPO model. Reads ``model_path`` and its ``_vecnormalize.json`` beside it."""
    from stable_baselines3 import PPO

    from training.wrappers import relative_to_absolute, sort_obs, unsort_action

    model = PPO.load(str(model_path), device=device)
    norm = ObsNormaliser(stats_path(model_path))

    def ppo(env, obs):
        if len(obs) != len(norm.mean):
            raise ValueError(f"the agent {model_path} was trained on {len(norm.mean)} observations "
                             f"(env {norm.env_kwargs or 'defaults'}); this env gives {len(obs)}")
        if norm.sorted_footholds:
            obs, perm = sort_obs(obs, env.unwrapped.n_candidates,
                                 bool(getattr(env.unwrapped, "observe_nominal", False)))
        action, _ = model.predict(norm(obs), deterministic=True)
        action = unsort_action(action, perm) if norm.sorted_footholds else action
        return relative_to_absolute(action, env) if norm.nominal_relative else action

    return ppo, model


# -- evaluation on held-out seeds, with the sinkage error ---------------------------------------
def _eval_callback_class():
    from stable_baselines3.common.callbacks import EvalCallback

    class HeldOutEvalCallback(EvalCallback):
        """EvalCallback that re-seeds its env before each evaluation (the same held-out
        episodes every time) and also records the mean |sinkage error| over non-failed
        footsteps and the failure rate, in ``eval.csv``."""

        def __init__(self, *args, eval_seed: int, csv_path: str, **kwargs):
            super().__init__(*args, **kwargs)
            self.eval_seed = eval_seed
            self.csv_path = csv_path
            self._errors: list[float] = []
            self._failed = 0
            self._t0 = time.perf_counter()
            with open(csv_path, "w", newline="") as f:
                csv.writer(f).writerow(["timesteps", "wall_s", "mean_return", "std_return",
                                        "mean_abs_error_mm", "failure_rate", "mean_ep_length"])

        def _log_success_callback(self, locals_, globals_):
            super()._log_success_callback(locals_, globals_)
            info = locals_["info"]
            if "failed" in info:
                if not info["failed"]:
                    self._errors.append(abs(float(info["error_mm"])))
                if locals_["done"] and not info.get("TimeLimit.truncated", False):
                    self._failed += bool(info["failed"] or info["gait_exceeded"])

        def _on_step(self) -> bool:
            due = self.eval_freq > 0 and self.n_calls % self.eval_freq == 0
            if due:
                self.eval_env.seed(self.eval_seed)
                self._errors, self._failed = [], 0
            n_before = len(self.evaluations_results)
            cont = super()._on_step()
            if due and len(self.evaluations_results) > n_before:
                rets = self.evaluations_results[-1]
                err = float(np.mean(self._errors)) if self._errors else math.nan
                fr = self._failed / len(rets)
                self.logger.record("eval/mean_abs_error_mm", err)
                self.logger.record("eval/failure_rate", fr)
                with open(self.csv_path, "a", newline="") as f:
                    csv.writer(f).writerow([self.num_timesteps, round(time.perf_counter() - self._t0, 2),
                                            float(np.mean(rets)), float(np.std(rets)), err, fr,
                                            float(np.mean(self.evaluations_length[-1]))])
            return cont

    return HeldOutEvalCallback


def _save_stats_callback(venv, path, sorted_footholds: bool, env_kwargs: dict,
                         nominal_relative: bool):
    from stable_baselines3.common.callbacks import BaseCallback

    class SaveStats(BaseCallback):
        """Saves the normalisation beside EvalCallback's best model, when it saves one."""

        def _on_step(self) -> bool:
            save_normalisation(venv, path, sorted_footholds, env_kwargs, nominal_relative)
            return True

    return SaveStats()


def _wall_clock_callback(max_wall_s: float):
    from stable_baselines3.common.callbacks import BaseCallback

    class WallClock(BaseCallback):
        """Stops training once ``max_wall_s`` seconds have passed since it started."""

        def _on_training_start(self) -> None:
            self.t0 = time.perf_counter()

        def _on_step(self) -> bool:
            return time.perf_counter() - self.t0 < max_wall_s

    return WallClock()


def _curriculum_callback(until: int):
    from stable_baselines3.common.callbacks import BaseCallback

    class EndCurriculum(BaseCallback):
        """Switches the training envs' GaitCurriculum off after ``until`` env steps."""

        def __init__(self):
            super().__init__()
            self.done = False

        def _on_step(self) -> bool:
            if not self.done and self.num_timesteps >= until:
                self.training_env.env_method("set_wrapper_attr", "soft", False)
                self.done = True
                self.logger.record("train/curriculum_ended_at", self.num_timesteps)
            return True

    return EndCurriculum()


def train(cfg: TrainConfig) -> dict:
    """Train, save the model and its normalisation, and return a summary dict."""
    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.logger import configure
    from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv, VecNormalize

    import sinkenv  # noqa: F401  (registers the env id)

    torch.set_num_threads(cfg.threads)
    out = Path(cfg.output[:-4] if cfg.output.endswith(".zip") else cfg.output)
    run_dir = Path(cfg.log_dir) if cfg.log_dir else out.with_name(out.name + "_run")
    run_dir.mkdir(parents=True, exist_ok=True)
    out.parent.mkdir(parents=True, exist_ok=True)
    env_kwargs = {"backend": cfg.backend, "nominal": cfg.nominal,
                  "observe_nominal": cfg.observe_nominal}
    if cfg.vec_env not in ("dummy", "subproc"):
        raise ValueError(f"vec_env must be 'dummy' or 'subproc', got {cfg.vec_env!r}")
    vec_cls = DummyVecEnv if cfg.vec_env == "dummy" else SubprocVecEnv
    import gymnasium as gym

    from training.wrappers import GaitCurriculum, agent_wrapper

    wrapper = agent_wrapper(cfg.sorted_footholds, cfg.nominal_relative)
    curriculum = cfg.curriculum_frac > 0.0

    def make_train_env(**kwargs):
        env = gym.make(ENV_ID, **kwargs)
        return GaitCurriculum(env) if curriculum else env

    venv = make_vec_env(make_train_env, n_envs=cfg.n_envs, seed=cfg.seed, vec_env_cls=vec_cls,
                        env_kwargs=env_kwargs, wrapper_class=wrapper)
    venv = VecNormalize(venv, norm_obs=cfg.norm_obs, norm_reward=cfg.norm_reward,
                        clip_obs=cfg.clip_obs, gamma=cfg.gamma)
    eval_env = make_vec_env(ENV_ID, n_envs=1, seed=EVAL_SEED, vec_env_cls=DummyVecEnv,
                            env_kwargs=env_kwargs, wrapper_class=wrapper)
    eval_env = VecNormalize(eval_env, norm_obs=cfg.norm_obs, norm_reward=False,
                            clip_obs=cfg.clip_obs, gamma=cfg.gamma, training=False)

    lr0, lr1 = cfg.learning_rate, cfg.learning_rate * cfg.lr_final_frac

    def lr_schedule(progress_remaining: float) -> float:
        return lr1 + (lr0 - lr1) * progress_remaining

    model = PPO("MlpPolicy", venv, n_steps=cfg.n_steps, batch_size=cfg.batch_size,
                n_epochs=cfg.n_epochs, learning_rate=lr_schedule, gamma=cfg.gamma,
                gae_lambda=cfg.gae_lambda, clip_range=cfg.clip_range, ent_coef=cfg.ent_coef,
                vf_coef=cfg.vf_coef, max_grad_norm=cfg.max_grad_norm,
                policy_kwargs={"net_arch": list(cfg.net_arch), "log_std_init": cfg.log_std_init},
                seed=cfg.seed, device="cpu", verbose=cfg.verbose)
    import torch as th

    with th.no_grad():
        model.policy.log_std[0] = cfg.log_std_foothold
    model.set_logger(configure(str(run_dir), ["csv"] + (["stdout"] if cfg.verbose else [])))
    eval_cb = _eval_callback_class()(
        eval_env, eval_seed=EVAL_SEED, csv_path=str(run_dir / "eval.csv"),
        callback_on_new_best=_save_stats_callback(venv, run_dir / "best_model_vecnormalize.json",
                                                  cfg.sorted_footholds, env_kwargs,
                                                  cfg.nominal_relative),
        n_eval_episodes=cfg.eval_episodes, eval_freq=max(cfg.eval_freq // cfg.n_envs, 1),
        log_path=str(run_dir), best_model_save_path=str(run_dir), deterministic=True,
        verbose=cfg.verbose)
    callbacks = [eval_cb]
    if cfg.max_wall_s > 0:
        callbacks.append(_wall_clock_callback(cfg.max_wall_s))
    if curriculum:
        callbacks.append(_curriculum_callback(int(cfg.curriculum_frac * cfg.timesteps)))
    commit = git_commit()
    (run_dir / "config.json").write_text(json.dumps(
        {**dataclasses.asdict(cfg), "commit": commit, "argv": sys.argv}, indent=1) + "\n")

    t0 = time.perf_counter()
    model.learn(total_timesteps=cfg.timesteps, callback=callbacks, progress_bar=cfg.progress_bar)
    wall = time.perf_counter() - t0

    model.save(str(out))
    venv.save(str(run_dir / "vecnormalize.pkl"))
    save_normalisation(venv, stats_path(str(out) + ".zip"), cfg.sorted_footholds, env_kwargs,
                       cfg.nominal_relative)
    summary = {"model": str(out) + ".zip", "stats": str(stats_path(str(out) + ".zip")),
               "run_dir": str(run_dir), "timesteps": int(model.num_timesteps), "train_wall_s": wall,
               "steps_per_s": model.num_timesteps / wall, "torch_threads": torch.get_num_threads(),
               "commit": commit, "config": dataclasses.asdict(cfg)}
    (run_dir / "summary.json").write_text(json.dumps(summary, indent=1) + "\n")
    from training.plot_curve import plot_learning_curve
    from training.policies import PLANNERS, run_episodes

    import gymnasium as gym

    base_env = gym.make(ENV_ID, **env_kwargs)
    seeds = range(EVAL_SEED, EVAL_SEED + cfg.eval_episodes)
    # where the backend is the nominal model the informed planner is the oracle: one line
    planners = {k: v for k, v in PLANNERS.items() if k != "informed" or cfg.backend != cfg.nominal}
    baselines = {name: run_episodes(base_env, p, seeds).summary() for name, p in planners.items()}
    base_env.close()
    plot_learning_curve(run_dir / "eval.csv", run_dir / "learning_curve.png", baselines=baselines)
    venv.close()
    eval_env.close()
    return summary


def main(argv=None) -> int:
    cfg = TrainConfig.from_args(argv)
    s = train(cfg)
    print(f"trained {s['timesteps']} steps in {s['train_wall_s']:.1f} s "
          f"({s['steps_per_s']:.0f} steps/s, {s['torch_threads']} torch thread(s)); "
          f"saved {s['model']} and {s['stats']}; logs in {s['run_dir']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
