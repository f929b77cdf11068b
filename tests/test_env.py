"""GripperSinkage-v0: the Gymnasium environment of footstep choice and sinkage prediction."""

from __future__ import annotations

import math
import pickle
import subprocess
import sys
import warnings
from functools import partial

import gymnasium as gym
import numpy as np
import pytest

import sinkenv
from sinkenv.envs.gripper_sinkage import SOIL_CHOICES, GripperSinkageEnv

ENV_ID = "GripperSinkage-v0"
K = 5  # default candidates
INFO_KEYS = {"sinkage_mm", "expected_mm", "error_mm", "slope_deg", "speed", "load_N", "candidate",
             "failed", "gait_exceeded", "soil", "gravity", "backend", "step_wall_s",
             "reward_progress", "reward_error", "reward_depth", "reward_slow", "reward_failure"}


def rollout(env: gym.Env, policy, seed: int, steps: int = 10**9):
    """(observations, rewards, terminations) of one episode of ``policy(env, obs)``."""
    obs, _ = env.reset(seed=seed)
    out = ([obs], [], [])
    for _ in range(steps):
        obs, r, term, trunc, _ = env.step(policy(env, obs))
        out[0].append(obs), out[1].append(r), out[2].append(term)
        if term or trunc:
            break
    return out


# -- reference policies ----------------------------------------------------------------------
def unaware(env, obs):
    """The sinkage-unaware planner: the nearest foothold, no sinkage expected, fast steps."""
    return np.array([-1.0, -1.0, 1.0], dtype=np.float32)


def oracle(env, obs):
    """Knows the true (hidden) soil: the least-sinking foothold, its sinkage before scatter."""
    u = env.unwrapped
    z = [u.oracle_sinkage_mm(i, 1.0) for i in range(u.n_candidates)]
    i = int(np.argmin(z))
    return u.action_for(i, z[i], 1.0)


def nominal(env, obs):
    """A model-based planner that assumes the nominal soil (Toyoura) everywhere."""
    u = env.unwrapped
    z = [u.nominal_sinkage_mm(i, 1.0) for i in range(u.n_candidates)]
    i = int(np.argmin(z))
    return u.action_for(i, z[i], 1.0)


def inferring(env, obs):
    """Knows the soil only through the observation: the flattest foothold; the first step
    expects halfway between the two soils, later steps the soil the sinkage ratio points to
    (the measured-to-nominal ratio nearer to the one regolith would give, or to 1)."""
    u = env.unwrapped
    k = u.n_candidates
    i = int(np.argmin(obs[:k]))
    ratio = float(obs[k + 9])
    toyoura, regolith = u.model_sinkage_mm(i, 1.0, "toyoura"), u.model_sinkage_mm(i, 1.0, "regolith")
    if ratio == 0.0:  # no step measured yet
        z = 0.5 * (toyoura + regolith)
    else:
        z = regolith if ratio < 0.5 * (1.0 + regolith / toyoura) else toyoura
    return u.action_for(i, z, 1.0)


def mean_return(policy, episodes: int = 30, **kw) -> float:
    env = GripperSinkageEnv(**kw)
    return float(np.mean([sum(rollout(env, policy, seed=100 + e)[1]) for e in range(episodes)]))


# -- registration ---------------------------------------------------------------------------
def test_make_by_id_after_import_sinkenv():
    env = gym.make(ENV_ID)
    assert isinstance(env.unwrapped, GripperSinkageEnv)
    assert env.observation_space.shape == (K + 11,)
    env.close()


def test_make_with_module_prefix_in_a_fresh_interpreter_without_touching_mujoco():
    code = (
        "import sys, gymnasium as gym\n"
        "env = gym.make('sinkenv:GripperSinkage-v0')\n"
        "env.reset(seed=0)\n"
        "for _ in range(20):\n"
        "    *_, term, trunc, info = env.step(env.action_space.sample())\n"
        "    if term or trunc: env.reset()\n"
        "print(type(env.unwrapped).__name__, 'mujoco' in sys.modules)\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == ["GripperSinkageEnv", "False"]


def test_import_sinkenv_is_light():
    code = "import sys, sinkenv; print(sorted(m for m in ('mujoco', 'numba', 'torch') if m in sys.modules))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "[]"


def test_registering_again_does_not_warn():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        sinkenv._register_envs()
    assert ENV_ID in gym.registry


def test_env_soils_are_the_projects_soils():
    from sinkenv.soils import SOILS

    assert SOIL_CHOICES == SOILS


# -- API conformance ------------------------------------------------------------------------
def test_gymnasium_check_env_passes_without_warnings():
    from gymnasium.utils.env_checker import check_env

    env = gym.make(ENV_ID)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env.unwrapped)  # also renders each declared render mode (rgb_array)
    env.close()


@pytest.mark.parametrize("kw", [dict(gravity="random", observe_soil=True, n_candidates=1),
                                dict(soil="toyoura", step_speed_range=(0.3, 0.3), max_steps=3)])
def test_gymnasium_check_env_other_settings(kw):
    from gymnasium.utils.env_checker import check_env

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(GripperSinkageEnv(**kw), skip_render_check=True)


def test_sb3_check_env_passes_without_warnings():
    from stable_baselines3.common.env_checker import check_env

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(GripperSinkageEnv(), warn=True)


def test_spaces_are_float32_boxes_with_normalised_actions():
    env = GripperSinkageEnv()
    assert env.action_space == gym.spaces.Box(-1.0, 1.0, (3,), np.float32)
    assert env.observation_space.dtype == np.float32
    obs, _ = env.reset(seed=0)
    assert obs.dtype == np.float32 and env.observation_space.contains(obs)


def _make_by_prefix():
    return gym.make("sinkenv:GripperSinkage-v0")


def test_async_vector_env_with_spawned_workers():
    envs = gym.vector.AsyncVectorEnv([_make_by_prefix, _make_by_prefix], context="spawn")
    try:
        obs, _ = envs.reset(seed=[1, 2])
        assert obs.shape == (2, K + 11)
        assert not np.array_equal(obs[0], obs[1])  # seeds differ
        envs.action_space.seed(0)
        keys = set()
        for _ in range(5):
            obs, rew, term, trunc, info = envs.step(envs.action_space.sample())
            assert obs.shape == (2, K + 11) and np.isfinite(rew).all()
            keys |= set(info)  # a step that auto-resets a worker carries its reset info
        assert "sinkage_mm" in keys
    finally:
        envs.close()


def test_sb3_subproc_vec_env_with_spawned_workers():
    from stable_baselines3.common.vec_env import SubprocVecEnv

    venv = SubprocVecEnv([_make_by_prefix, partial(GripperSinkageEnv, soil="regolith")],
                         start_method="spawn")
    try:
        venv.seed(3)
        obs = venv.reset()
        assert obs.shape == (2, K + 11)
        for _ in range(5):
            obs, rew, done, infos = venv.step(np.zeros((2, 3), dtype=np.float32))
            assert obs.shape == (2, K + 11) and np.isfinite(rew).all()
        assert infos[1]["soil"] == "regolith"
    finally:
        venv.close()


# -- determinism and pickling ---------------------------------------------------------------
def _fixed_actions(n=40, seed=0):
    return list(np.random.default_rng(seed).uniform(-1, 1, size=(n, 3)).astype(np.float32))


def _replay(env, seed, actions):
    obs, _ = env.reset(seed=seed)
    trace = [obs]
    for a in actions:
        obs, r, term, trunc, info = env.step(a)
        trace += [obs, r, term, trunc, info["sinkage_mm"]]
        if term or trunc:
            trace.append(env.reset()[0])
    return trace


def _same(t1, t2) -> bool:
    return len(t1) == len(t2) and all(
        np.array_equal(a, b) if isinstance(a, np.ndarray) else a == b for a, b in zip(t1, t2))


def test_same_seed_same_actions_same_trajectory_and_other_seed_differs():
    actions = _fixed_actions()
    kw = dict(gravity="random", sinkage_noise=0.05, load_jitter=0.2)
    t1 = _replay(GripperSinkageEnv(**kw), 7, actions)
    t2 = _replay(GripperSinkageEnv(**kw), 7, actions)
    t3 = _replay(GripperSinkageEnv(**kw), 8, actions)
    assert _same(t1, t2)
    assert not _same(t1, t3)


def test_pickle_round_trip_keeps_settings_and_trajectory():
    env = GripperSinkageEnv(soil="regolith", gravity="moon", max_steps=12, n_candidates=4)
    env.reset(seed=1)
    env.step(np.zeros(3, np.float32))
    clone = pickle.loads(pickle.dumps(env))
    assert isinstance(clone, GripperSinkageEnv)
    assert (clone.soil, clone.max_steps, clone.n_candidates) == ("regolith", 12, 4)
    actions = _fixed_actions(20, seed=1)
    assert _same(_replay(env, 5, actions), _replay(clone, 5, actions))


# -- argument checking ----------------------------------------------------------------------
@pytest.mark.parametrize("kw, name", [
    (dict(backend="fem"), "backend"),
    (dict(soil="clay"), "soil"),
    (dict(gravity="jupiter"), "gravity"),
    (dict(gravity=-1.0), "gravity"),
    (dict(slope_range=(0, 50)), r"slope_range\[1\]"),
    (dict(slope_range=(-5, 10)), r"slope_range\[0\]"),
    (dict(slope_range=(30, 10)), "slope_range"),
    (dict(slope_range=5), "slope_range"),
    (dict(robot_mass=0.0), "robot_mass"),
    (dict(robot_mass=-20.0), "robot_mass"),
    (dict(robot_mass=1.0), "robot_mass"),  # 3.3 N per foot: below the 5 N preload
    (dict(robot_mass=float("nan")), "robot_mass"),
    (dict(legs_in_stance=0), "legs_in_stance"),
    (dict(legs_in_stance=7), "legs_in_stance"),
    (dict(legs_in_stance=2.5), "legs_in_stance"),
    (dict(load_jitter=-0.1), "load_jitter"),
    (dict(step_speed_range=(0, 2)), r"step_speed_range\[1\]"),
    (dict(step_speed_range=(0.8, 0.2)), "step_speed_range"),
    (dict(max_steps=0), "max_steps"),
    (dict(n_candidates=0), "n_candidates"),
    (dict(max_expected_mm=0), "max_expected_mm"),
    (dict(gait_tolerance_mm=-1), "gait_tolerance_mm"),
    (dict(sinkage_noise=-0.01), "sinkage_noise"),
    (dict(observe_soil="yes"), "observe_soil"),
    (dict(observe_gravity=None), "observe_gravity"),
    (dict(failure_penalty=-10), "failure_penalty"),
    (dict(render_mode="ansi"), "render_mode"),
    (dict(width=0), "width"),
    (dict(backend="rft", mount="gantry"), "mount"),
    (dict(backend="rft", pivot_height_mm=300), r"pivot_height_mm must be in \[0, 250\] mm"),
    (dict(mount="free"), r"mount 'free'.*simulated gripper"),  # bekker: a plate
    (dict(backend="rft", wrist="universal", pivot_height_mm=300),
     r"pivot_height_mm must be in \[0, 250\] mm"),
    (dict(pivot_height_mm=60), r"pivot_height_mm 60 mm.*wrist='universal'"),
    (dict(backend="rft", wrist="ball"), r"wrist must be one of"),
    (dict(backend="rft", wrist_stiffness=-1), r"wrist_stiffness must be in \[0, 100000\] N m/rad"),
    (dict(wrist_stiffness=1e4), r"wrist_stiffness 10000 N m/rad.*wrist='universal'"),
])
def test_bad_arguments_raise_naming_the_parameter(kw, name):
    with pytest.raises(ValueError, match=name):
        GripperSinkageEnv(**kw)


def test_bad_arguments_through_gym_make_also_raise():
    with pytest.raises(ValueError, match="soil"):
        gym.make(ENV_ID, soil="sand")


@pytest.mark.parametrize("action", [
    np.array([0.0, np.nan, 0.0], np.float32),
    np.array([np.inf, 0.0, 0.0], np.float32),
    [0.0, 0.0, float("-inf")],
    np.zeros(2, np.float32),
    np.zeros((3, 1), np.float32),
    ["a", "b", "c"],
])
def test_bad_actions_raise_naming_action(action):
    env = GripperSinkageEnv()
    env.reset(seed=0)
    with pytest.raises(ValueError, match="action"):
        env.step(action)


def test_step_before_reset_is_refused():
    with pytest.raises(RuntimeError, match="reset"):
        GripperSinkageEnv().step(np.zeros(3, np.float32))


def test_actions_outside_the_box_are_clipped():
    t1 = _replay(GripperSinkageEnv(), 3, [np.array([5.0, 7.0, 9.0], np.float32)] * 5)
    t2 = _replay(GripperSinkageEnv(), 3, [np.array([1.0, 1.0, 1.0], np.float32)] * 5)
    assert _same(t1, t2)


def test_out_of_fit_load_warns_once_at_construction():
    from sinkenv.terramechanics.bekker import OutOfRangeWarning

    with pytest.warns(OutOfRangeWarning, match="load"):
        env = GripperSinkageEnv(robot_mass=50.0)  # 163 N per foot, beyond twice the fit
    env.reset(seed=0)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        env.step(np.zeros(3, np.float32))


#: the distilled backend and nominal model, on a soil its campaign holds
DISTILLED = dict(backend="distilled", nominal="distilled", soil="toyoura")


def test_a_load_past_the_distilled_campaign_is_refused_naming_the_robot():
    with pytest.raises(ValueError, match=r"foot load \(robot_mass 50 kg.* outside the distilled"):
        GripperSinkageEnv(robot_mass=50.0, **DISTILLED)  # 147 to 180 N per foot; campaign: to 99 N


def test_slow_backends_construct_without_running_mujoco():
    for backend in ("rft", "dem"):
        env = GripperSinkageEnv(backend=backend, soil="toyoura")
        obs, info = env.reset(seed=0)
        assert info["backend"] == backend and env.observation_space.contains(obs)


# -- mechanics: actions, observations, rewards, episode end ---------------------------------
def test_info_carries_every_reward_term_and_they_sum_to_the_reward():
    env = GripperSinkageEnv()
    env.reset(seed=4)
    for a in _fixed_actions(30, seed=4):
        _, r, term, trunc, info = env.step(a)
        assert INFO_KEYS <= set(info)
        assert info["backend"] == "bekker"
        terms = [info[k] for k in ("reward_progress", "reward_error", "reward_depth",
                                   "reward_slow", "reward_failure")]
        assert r == pytest.approx(sum(terms))
        if term or trunc:
            env.reset()


def test_action_maps_to_candidate_expectation_and_speed():
    env = GripperSinkageEnv(soil="toyoura", max_expected_mm=60, step_speed_range=(0.2, 0.6))
    env.reset(seed=0)
    slopes = env.candidate_slopes_deg
    _, _, _, _, info = env.step(np.array([-1.0, 0.0, 1.0], np.float32))
    assert info["candidate"] == 0 and info["slope_deg"] == slopes[0]
    assert info["expected_mm"] == pytest.approx(30.0)
    assert info["speed"] == pytest.approx(0.6)
    env.reset(seed=0)
    _, _, _, _, info = env.step(np.array([1.0, -1.0, -1.0], np.float32))
    assert info["candidate"] == K - 1 and info["slope_deg"] == slopes[K - 1]
    assert info["expected_mm"] == 0.0 and info["speed"] == pytest.approx(0.2)
    env.reset(seed=0)
    a = env.action_for(2, 12.5, 0.4)
    _, _, _, _, info = env.step(a)
    assert info["candidate"] == 2
    assert info["expected_mm"] == pytest.approx(12.5, abs=1e-4)
    assert info["speed"] == pytest.approx(0.4, abs=1e-6)


def test_perfect_prediction_on_flat_ground_earns_progress_minus_depth():
    env = GripperSinkageEnv(soil="toyoura", slope_range=(0, 0), sinkage_noise=0.0, load_jitter=0.0)
    env.reset(seed=0)
    z = env.oracle_sinkage_mm(0, 1.0)
    assert z == pytest.approx(13.0, rel=0.08)  # the bench's 0-degree point at ~66 N (predicted)
    _, r, term, _, info = env.step(env.action_for(0, z, 1.0))
    assert not term and info["error_mm"] == pytest.approx(0.0, abs=1e-3)
    assert r == pytest.approx(1.0 - 0.02 * z, abs=1e-3)


def test_a_failing_slope_terminates_with_the_penalty():
    env = GripperSinkageEnv(soil="toyoura", slope_range=(41, 45))  # fails from 40.5 deg (peak)
    env.reset(seed=0)
    assert math.isinf(env.oracle_sinkage_mm(0, 0.5))
    obs, r, term, trunc, info = env.step(np.zeros(3, np.float32))
    assert term and not trunc and info["failed"]
    assert info["reward_failure"] == -10.0 and r <= -10.0
    assert math.isinf(info["sinkage_mm"]) and math.isfinite(r)
    assert env.observation_space.contains(obs)


def test_the_same_slope_holds_on_regolith():
    env = GripperSinkageEnv(soil="regolith", slope_range=(35, 36))  # regolith fails from 42 deg
    env.reset(seed=0)
    _, _, term, _, info = env.step(env.action_for(0, env.oracle_sinkage_mm(0, 0.0), 0.0))
    assert not info["failed"] and not term


def _distilled_soils() -> list[str]:
    from sinkenv.distilled import load_distilled

    return load_distilled().soils


@pytest.mark.parametrize("soil", _distilled_soils())
def test_distilled_slopes_fail_where_the_campaign_bed_kept_flowing(soil):
    from sinkenv.distilled import load_distilled

    fail = load_distilled().fail_from(soil, "slow", 9.81)  # midway past the last standing slope
    assert fail is not None
    kw = dict(DISTILLED, soil=soil, step_speed_range=(0.0, 0.0))
    env = GripperSinkageEnv(slope_range=(fail - 0.5, fail - 0.5), **kw)
    env.reset(seed=0)
    _, _, term, _, info = env.step(env.action_for(0, env.oracle_sinkage_mm(0, 0.0), 0.0))
    assert not info["failed"] and not term and np.isfinite(info["sinkage_mm"])
    env = GripperSinkageEnv(slope_range=(fail, fail + 0.5), **kw)
    env.reset(seed=0)
    _, _, term, _, info = env.step(env.action_for(0, 10.0, 0.0))
    assert info["failed"] and term and info["reward_failure"] == -10.0


def test_an_error_beyond_the_gait_tolerance_terminates():
    env = GripperSinkageEnv(soil="toyoura", slope_range=(0, 0), gait_tolerance_mm=8.0)
    env.reset(seed=0)
    _, r, term, _, info = env.step(np.array([-1.0, -1.0, 1.0], np.float32))  # expects 0 mm
    assert term and info["gait_exceeded"] and not info["failed"]
    assert info["error_mm"] < -8.0 and info["reward_failure"] == -10.0
    env = GripperSinkageEnv(soil="toyoura", slope_range=(0, 0), gait_tolerance_mm=20.0)
    env.reset(seed=0)
    _, _, term, _, info = env.step(np.array([-1.0, -1.0, 1.0], np.float32))
    assert not term and info["reward_failure"] == 0.0


def test_truncation_at_max_steps_through_gym_make():
    env = gym.make(ENV_ID, soil="toyoura", slope_range=(0, 0), max_steps=7)
    env.reset(seed=0)
    u = env.unwrapped
    for t in range(1, 8):
        obs, _, term, trunc, _ = env.step(u.action_for(0, u.oracle_sinkage_mm(0, 1.0), 1.0))
        assert not term and trunc == (t == 7)
    assert obs[K + 10] == pytest.approx(1.0)  # step fraction
    env.close()


def test_hidden_soil_is_not_in_the_observation_and_observed_soil_is():
    obs, info = GripperSinkageEnv(soil="random").reset(seed=0)
    assert info["soil"] in SOIL_CHOICES and obs[K + 2] == obs[K + 3] == 0.0
    obs, _ = GripperSinkageEnv(soil="regolith").reset(seed=0)
    assert (obs[K + 2], obs[K + 3]) == (0.0, 1.0)
    obs, _ = GripperSinkageEnv(soil="random", observe_soil=True).reset(seed=0)
    assert obs[K + 2] + obs[K + 3] == 1.0
    obs, _ = GripperSinkageEnv(gravity="moon").reset(seed=0)
    assert obs[K + 1] == pytest.approx(1.62 / 9.81)
    obs, _ = GripperSinkageEnv(gravity="moon", observe_gravity=False).reset(seed=0)
    assert obs[K + 1] == 0.0


def test_random_soil_and_gravity_vary_between_episodes():
    env = GripperSinkageEnv(soil="random", gravity="random")
    seen = {(i["soil"], i["gravity"]) for i in (env.reset(seed=s)[1] for s in range(40))}
    assert {s for s, _ in seen} == set(SOIL_CHOICES)
    assert {g for _, g in seen} == {9.81, 1.62, 3.71}


def test_reset_options_set_the_episode_soil_and_gravity():
    env = GripperSinkageEnv()
    _, info = env.reset(seed=0, options={"soil": "regolith", "gravity": "mars"})
    assert (info["soil"], info["gravity"]) == ("regolith", 3.71)
    with pytest.raises(ValueError, match="soil"):
        env.reset(options={"soil": "clay"})


def test_a_reset_into_a_gravity_the_distilled_campaign_lacks_is_refused_and_changes_nothing():
    env = GripperSinkageEnv(**DISTILLED)
    _, info = env.reset(seed=0)
    with pytest.raises(ValueError, match=r"options\['gravity'\] 3.71 m/s\^2 is outside the distilled"):
        env.reset(options={"gravity": "mars"})
    assert env.reset(seed=0)[1] == info  # the refused reset left the env as it was


def test_the_soil_ratio_observation_tells_the_soils_apart():
    ratios = {}
    for soil in SOIL_CHOICES:
        env = GripperSinkageEnv(soil=soil, slope_range=(0, 20))
        obs, _ = env.reset(seed=0)
        for _ in range(3):
            obs, *_ = env.step(env.action_for(0, env.oracle_sinkage_mm(0, 1.0), 1.0))
        ratios[soil] = float(obs[K + 9])
    assert ratios["toyoura"] == pytest.approx(1.0, abs=0.1)
    # Bekker at the two peak friction angles: regolith 0.69 of Toyoura (the DEM bench: 0.64)
    assert 0.55 < ratios["regolith"] < 0.85


def test_faster_entry_sinks_more_on_a_steep_slope_but_not_on_flat_ground():
    env = GripperSinkageEnv(soil="toyoura", slope_range=(38, 38))  # shear level 0.91
    env.reset(seed=0)
    assert env.oracle_sinkage_mm(0, 1.0) > 1.04 * env.oracle_sinkage_mm(0, 0.0)
    env = GripperSinkageEnv(soil="toyoura", slope_range=(0, 0))
    env.reset(seed=0)
    assert env.oracle_sinkage_mm(0, 1.0) == pytest.approx(env.oracle_sinkage_mm(0, 0.0))


# -- learning is meaningful -----------------------------------------------------------------
def test_predicting_sinkage_beats_ignoring_it_and_observation_approaches_the_oracle():
    r_unaware = mean_return(unaware)
    r_nominal = mean_return(nominal)
    r_inferring = mean_return(inferring)
    r_oracle = mean_return(oracle)
    assert r_unaware < 0.0 and r_oracle > r_unaware + 30.0  # unaware: fails within a few steps
    assert r_nominal < r_inferring - 10.0  # assuming Toyoura overpredicts regolith by 30 %
    assert r_inferring > 0.85 * r_oracle  # inferring the hidden soil from sinkage nearly matches


# -- docs and rendering ---------------------------------------------------------------------
def test_class_docstring_has_gymnasium_sections():
    doc = GripperSinkageEnv.__doc__
    for section in ("## Description", "## Action Space", "## Observation Space", "## Rewards",
                    "## Starting State", "## Episode End", "### Termination", "### Truncation",
                    "## Arguments", "## Version History"):
        assert section in doc, section
    import inspect

    for name in inspect.signature(GripperSinkageEnv).parameters:
        assert f"`{name}`" in doc, name


def _horizon_slant(frame: np.ndarray) -> float:
    """Difference of the sky's height at the left and right edges, as a fraction of the frame."""
    f = frame.astype(int)
    sky = f[..., 2] > f[..., 0] + 15  # the blue skybox; the ground is sand (red > blue) or grey
    return abs(int(sky[:, 2].sum()) - int(sky[:, -3].sum())) / frame.shape[0]


def test_rgb_array_shows_the_gripper_on_the_tilted_ground():
    env = GripperSinkageEnv(render_mode="rgb_array", soil="toyoura", slope_range=(0, 25),
                            width=160, height=120)
    seed = next(s for s in range(1000)  # an episode offering a flat and a steep foothold
                if env.reset(seed=s) and min(env.candidate_slopes_deg) < 2
                and max(env.candidate_slopes_deg) > 22)
    frames = []
    for pick in (np.argmin, np.argmax):  # the same (cached) scene, re-tilted
        env.reset(seed=seed)
        i = int(pick(env.candidate_slopes_deg))
        env.step(env.action_for(i, env.oracle_sinkage_mm(i, 1.0), 1.0))
        frames.append(env.render())
    flat, steep = frames
    assert flat.shape == (120, 160, 3) and flat.dtype == np.uint8
    white = (flat.min(axis=2) > 200).mean()  # the gripper's white fingers
    sand = ((flat[..., 0] > flat[..., 2] + 30) & (flat[..., 1] > flat[..., 2])).mean()  # ground
    assert white > 0.01 and sand > 0.2
    assert _horizon_slant(flat) < 0.1
    assert _horizon_slant(steep) > 0.3
    assert (steep.min(axis=2) > 200).mean() > 0.01  # the gripper is still in view
    env.close()


def test_rgb_array_lowers_the_gripper_by_the_sinkage():
    frames = {}
    for soil in ("toyoura", "regolith"):  # 13 mm and 4.5 mm on flat ground
        env = GripperSinkageEnv(render_mode="rgb_array", soil=soil, slope_range=(0, 0),
                                width=160, height=120)
        env.reset(seed=0)
        env.step(env.action_for(0, env.oracle_sinkage_mm(0, 1.0), 1.0))
        frames[soil] = (env.render().min(axis=2) > 200).mean()  # visible white finger area
        env.close()
    assert frames["toyoura"] < 0.9 * frames["regolith"]  # deeper: more of the fingers buried


def test_render_without_mode_returns_none():
    env = GripperSinkageEnv()
    env.reset(seed=0)
    with pytest.warns(UserWarning, match="render_mode"):
        assert env.render() is None


@pytest.mark.skipif(bool(__import__("os").environ.get("DISPLAY")), reason="a display is available")
def test_human_mode_needs_a_display():
    with pytest.raises(ValueError, match="render_mode"):
        GripperSinkageEnv(render_mode="human")


def test_mount_pivot_and_wrist_reach_the_simulated_gripper_of_every_footstep():
    env = GripperSinkageEnv(backend="rft", mount="free", pivot_height_mm=30, wrist_stiffness=1e3,
                            wrist="universal")
    fs = env.unwrapped._footstep("regolith")
    assert fs.name == "rft" and fs.soil == "regolith"
    assert fs.case_kw == {"mount": "free", "pivot_height": pytest.approx(0.03),
                          "wrist_stiffness": 1e3, "wrist": "universal"}
    default = GripperSinkageEnv(backend="rft")._footstep("toyoura")
    assert default.case_kw == {"mount": "turret", "pivot_height": None, "wrist_stiffness": None,
                               "wrist": "rigid"}
    assert pickle.loads(pickle.dumps(env)).unwrapped.mount == "free"


@pytest.mark.slow
def test_one_rft_footstep_runs_the_mujoco_gripper():  # about 10 s
    env = GripperSinkageEnv(backend="rft", soil="toyoura", slope_range=(0, 0))
    env.reset(seed=0)
    _, _, _, _, info = env.step(env.action_for(0, 13.0, 0.0))
    assert info["backend"] == "rft" and not info["failed"]
    assert 5.0 < info["sinkage_mm"] < 30.0 and info["step_wall_s"] > 0.0


def test_the_nominal_sinkage_of_each_candidate_can_be_observed_and_sorts_with_its_slope():
    from training.wrappers import SortedFootholds

    env = gym.make("GripperSinkage-v0", observe_nominal=True, slope_range=(0, 45))
    u = env.unwrapped
    k = u.n_candidates
    assert env.observation_space.shape == (2 * k + 11,)
    obs, _ = env.reset(seed=3)
    seen_fail = False
    for _ in range(20):  # some steps put a candidate past Toyoura's friction angle (40.5 deg)
        want = [min(u.nominal_sinkage_mm(i, 0.0) / u.max_expected_mm, 2.0) for i in range(k)]
        assert obs[-k:] == pytest.approx(want, rel=1e-6)
        seen_fail |= bool(np.any(obs[-k:] == 2.0))
        obs, *_ = env.step(u.action_for(int(np.argmin(obs[:k])), 10.0, 0.0))
    assert seen_fail  # a failing candidate reads 2 (its nominal sinkage is infinite)
    plain = gym.make("GripperSinkage-v0", slope_range=(0, 45))
    assert plain.reset(seed=3)[0] == pytest.approx(env.reset(seed=3)[0][:k + 11])
    wrapped = SortedFootholds(gym.make("GripperSinkage-v0", observe_nominal=True))
    obs, _ = wrapped.reset(seed=1)
    assert np.all(np.diff(obs[:k]) >= 0) and np.all(np.diff(obs[-k:]) >= 0)  # deeper with slope
