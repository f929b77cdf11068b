"""Reference planners for ``GripperSinkage-v0`` and the metrics every policy is scored by.

Three planners bracket the PPO agent:

- ``unaware``: blind to sinkage. The nearest foothold (candidate 0), expects 0 mm, fast steps.
- ``model_based``: the nominal pressure-sinkage model (Reece-Bekker of Toyoura sand at the
  true load and gravity, :meth:`GripperSinkageEnv.nominal_sinkage_mm`); per step it picks the
  foothold and speed that maximise the immediate reward the model expects, and expects the
  model's sinkage. It does not know the (hidden) soil.
- ``oracle``: the same choice with the true sinkage (:meth:`oracle_sinkage_mm`: the backend
  on the true soil, before the measurement scatter). Its error is the scatter alone.
- ``informed``: the same choice with the env's fast model of the true soil
  (:meth:`informed_sinkage_mm`). Where the backend is that model it is the oracle; on the
  ``rft``/``dem`` backends it is the oracle's cheap stand-in (one simulation a footstep, not
  fifteen): its error there is the fast model's own against the simulation, plus the scatter.

A policy is a callable ``policy(env, obs) -> action``; ``env`` is the (wrapped) Gymnasium env.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

#: entry speeds the planners consider (0: the bench's slow entry, 1: its fast entry)
PLANNER_SPEEDS = (0.0, 0.5, 1.0)


def _expected_reward(u, z_mm: float, speed: float) -> float:
    """Immediate reward a planner expects for a footstep it believes sinks ``z_mm`` and for
    which it states exactly that depth: progress, minus the depth and slowness costs, minus the
    mean error and the chance of exceeding the gait tolerance that the env's lognormal scatter
    causes. ``-inf`` for a slope the planner believes fails."""
    if not math.isfinite(z_mm):
        return -math.inf
    sigma = u.sinkage_noise
    # |z (exp(sigma N) - 1)| ~ z sigma |N| for small sigma: mean z sigma sqrt(2 / pi)
    mean_err = z_mm * sigma * math.sqrt(2.0 / math.pi)
    # P(|z sigma N| > tol) = erfc(tol / (z sigma sqrt 2))
    p_exceed = math.erfc(u.gait_tolerance_mm / (z_mm * sigma * math.sqrt(2.0))) if z_mm * sigma > 0 else 0.0
    return (u.progress_reward * (1.0 - p_exceed) - mean_err / u.error_scale_mm
            - u.depth_cost * z_mm - u.slow_cost * (1.0 - speed) - u.failure_penalty * p_exceed)


def _plan(env, sinkage_fn):
    u = env.unwrapped
    best = (-math.inf, 0, 0.0, PLANNER_SPEEDS[-1])
    for i in range(u.n_candidates):
        for s in PLANNER_SPEEDS:
            z = sinkage_fn(u, i, s)
            r = _expected_reward(u, z, s)
            if r > best[0]:
                best = (r, i, z, s)
    _, i, z, s = best
    return u.action_for(i, z if math.isfinite(z) else 0.0, s)


def unaware(env, obs):
    """The sinkage-unaware planner: the nearest foothold, no sinkage expected, fast steps."""
    return env.unwrapped.action_for(0, 0.0, 1.0)


def model_based(env, obs):
    """The nominal (Toyoura) pressure-sinkage model's best foothold, speed and sinkage."""
    return _plan(env, lambda u, i, s: u.nominal_sinkage_mm(i, s))


def oracle(env, obs):
    """The true sinkage's best foothold, speed and sinkage (knows the hidden soil)."""
    return _plan(env, lambda u, i, s: u.oracle_sinkage_mm(i, s))


def informed(env, obs):
    """The fast model's best foothold, speed and sinkage on the true soil (knows the soil)."""
    return _plan(env, lambda u, i, s: u.informed_sinkage_mm(i, s))


PLANNERS = {"unaware": unaware, "model_based": model_based, "oracle": oracle,
            "informed": informed}


@dataclass
class Tally:
    """Footstep and episode statistics of one policy.

    Mean |error| and mean sinkage are over the footsteps that did not fail (a failed slope
    has no sinkage: ``inf`` in ``info``); ``failure_rate`` is the fraction of episodes ended by a
    failure (a failed slope or an error beyond the gait tolerance), ``slope_failure_rate`` the
    fraction of footsteps onto a slope that failed."""

    errors: list = field(default_factory=list)
    sinkages: list = field(default_factory=list)
    returns: list = field(default_factory=list)
    lengths: list = field(default_factory=list)
    footsteps: int = 0
    slope_failures: int = 0
    failed_episodes: int = 0
    wall_s: float = 0.0

    def add_step(self, info: dict) -> None:
        self.footsteps += 1
        if info["failed"]:
            self.slope_failures += 1
        else:
            self.errors.append(abs(float(info["error_mm"])))
            self.sinkages.append(float(info["sinkage_mm"]))

    def add_episode(self, ret: float, length: int, terminated: bool) -> None:
        self.returns.append(float(ret))
        self.lengths.append(int(length))
        self.failed_episodes += bool(terminated)

    def summary(self) -> dict:
        n = len(self.returns)
        return {
            "mean_abs_error_mm": float(np.mean(self.errors)) if self.errors else math.nan,
            "median_abs_error_mm": float(np.median(self.errors)) if self.errors else math.nan,
            "mean_sinkage_mm": float(np.mean(self.sinkages)) if self.sinkages else math.nan,
            "failure_rate": self.failed_episodes / n if n else math.nan,
            "slope_failure_rate": self.slope_failures / self.footsteps if self.footsteps else math.nan,
            "mean_return": float(np.mean(self.returns)) if n else math.nan,
            "std_return": float(np.std(self.returns)) if n else math.nan,
            "mean_episode_length": float(np.mean(self.lengths)) if n else math.nan,
            "episodes": n,
            "footsteps": self.footsteps,
            "wall_s": self.wall_s,
        }


def run_episodes(env, policy, seeds, max_footsteps: int | None = None, log=None) -> Tally:
    """Run ``policy`` for one episode per seed in ``seeds`` (``reset(seed=...)``); stop early
    after ``max_footsteps`` footsteps in all (for slow backends). ``log(msg)`` gets one line per
    footstep when given."""
    import time

    t0 = time.perf_counter()
    tally = Tally()
    for seed in seeds:
        obs, _ = env.reset(seed=int(seed))
        ret, n, done, terminated = 0.0, 0, False, False
        while not done:
            obs, r, terminated, truncated, info = env.step(policy(env, obs))
            ret += float(r)
            n += 1
            tally.add_step(info)
            if log is not None:
                log(f"seed {seed} step {n}: slope {info['slope_deg']:.1f} deg, sinkage "
                    f"{info['sinkage_mm']:.2f} mm, expected {info['expected_mm']:.2f} mm, "
                    f"error {info['error_mm']:.2f} mm, soil {info['soil']}, backend wall "
                    f"{info['step_wall_s']:.1f} s")
            done = terminated or truncated
            if max_footsteps is not None and tally.footsteps >= max_footsteps:
                break
        tally.add_episode(ret, n, bool(terminated))
        if max_footsteps is not None and tally.footsteps >= max_footsteps:
            break
    tally.wall_s = time.perf_counter() - t0
    return tally
