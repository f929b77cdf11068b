"""The PPO baseline (training/): the pipeline end to end on a tiny budget, the shipped model,
the reference planners, the evaluation's JSON, and the rl-zoo3 hyperparameter file."""

import importlib.util
import json
import math
import subprocess
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

ROOT = Path(__file__).resolve().parent.parent
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from training.evaluate import DEFAULT_MODEL, POLICY_ORDER, evaluate, main as evaluate_main  # noqa: E402
from training.policies import PLANNERS, run_episodes  # noqa: E402
from training.train_ppo import (  # noqa: E402
    EVAL_SEED, TEST_SEED, ObsNormaliser, TrainConfig, load_agent, save_normalisation, stats_path, train)

HAVE_RICH = importlib.util.find_spec("rich") is not None and importlib.util.find_spec("tqdm") is not None


@pytest.fixture(autouse=True)
def _one_thread():
    import torch

    n = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(n)


def test_tiny_training_runs_end_to_end(tmp_path):
    cfg = TrainConfig(timesteps=2048, n_envs=2, n_steps=256, batch_size=256, n_epochs=2,
                      eval_freq=1024, eval_episodes=3, output=str(tmp_path / "agent"),
                      progress_bar=HAVE_RICH)
    s = train(cfg)
    model, stats = Path(s["model"]), Path(s["stats"])
    assert model.is_file() and stats.is_file() and stats == stats_path(model)
    run = Path(s["run_dir"])
    for name in ("progress.csv", "eval.csv", "evaluations.npz", "vecnormalize.pkl", "config.json",
                 "summary.json", "learning_curve.png", "best_model.zip"):
        assert (run / name).is_file(), name
    rows = (run / "eval.csv").read_text().strip().splitlines()
    assert len(rows) == 1 + 2  # header, evaluations at 1024 and 2048 steps
    assert s["timesteps"] >= 2048
    cfg_saved = json.loads((run / "config.json").read_text())
    assert cfg_saved["seed"] == 0 and cfg_saved["n_envs"] == 2 and "commit" in cfg_saved
    # the saved agent runs as a planner in the evaluation
    res = evaluate(str(model), episodes=3, policies=("ppo", "unaware"))
    assert set(res["policies"]) == {"ppo", "unaware"}
    assert res["policies"]["ppo"]["episodes"] == 3
    assert math.isfinite(res["policies"]["ppo"]["mean_return"])


def test_normalisation_file_matches_vecnormalize(tmp_path):
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import VecNormalize

    venv = VecNormalize(make_vec_env("GripperSinkage-v0", n_envs=2, seed=3), clip_obs=5.0)
    venv.reset()
    for _ in range(50):
        obs, *_ = venv.step(np.stack([venv.action_space.sample() for _ in range(2)]))
    save_normalisation(venv, tmp_path / "s.json")
    norm = ObsNormaliser(tmp_path / "s.json")
    raw = venv.get_original_obs()
    np.testing.assert_allclose(norm(raw[0]), venv.normalize_obs(raw)[0], rtol=1e-5, atol=1e-5)
    assert not np.allclose(norm(raw[0]), raw[0])
    venv.close()


def test_config_command_line():
    cfg = TrainConfig.from_args(["--timesteps", "10", "--net-arch", "32,16", "--progress-bar", "false",
                                 "--learning-rate", "1e-3", "--backend", "rft"])
    assert cfg.timesteps == 10 and cfg.net_arch == [32, 16] and cfg.progress_bar is False
    assert cfg.learning_rate == 1e-3 and cfg.backend == "rft" and cfg.n_envs == TrainConfig().n_envs
    with pytest.raises(SystemExit):
        TrainConfig.from_args(["--progress-bar", "maybe"])


def test_reference_planners_order():
    env = gym.make("GripperSinkage-v0")
    seeds = range(TEST_SEED, TEST_SEED + 30)
    s = {n: run_episodes(env, p, seeds).summary() for n, p in PLANNERS.items()}
    # the unaware planner expects no sinkage: its error is the whole sinkage, and it falls
    assert s["unaware"]["mean_abs_error_mm"] == pytest.approx(s["unaware"]["mean_sinkage_mm"])
    assert s["unaware"]["failure_rate"] > 0.9
    # the oracle's error is the 5 % measurement scatter alone (about 0.5 mm on ~10 mm sinkage,
    # more on the few steps where every candidate is steep)
    assert s["oracle"]["median_abs_error_mm"] < 1.0
    assert s["oracle"]["mean_abs_error_mm"] < min(s["model_based"]["mean_abs_error_mm"],
                                                  0.1 * s["unaware"]["mean_abs_error_mm"])
    assert s["oracle"]["failure_rate"] < 0.1
    assert s["oracle"]["mean_return"] > s["model_based"]["mean_return"] > s["unaware"]["mean_return"] + 10
    # the nominal model overpredicts on the regolith episodes (by about 30 %): its error is
    # several times the oracle's, and where it exceeds the gait's tolerance the episode ends
    assert s["model_based"]["mean_abs_error_mm"] > 3 * s["oracle"]["mean_abs_error_mm"]
    assert 0.0 < s["model_based"]["failure_rate"] < 0.5
    # where the backend is the env's fast model, the informed planner is the oracle
    assert s["informed"] == {**s["oracle"], "wall_s": s["informed"]["wall_s"]}
    env.close()


def test_shipped_model_loads_and_beats_unaware():
    assert DEFAULT_MODEL.is_file() and stats_path(DEFAULT_MODEL).is_file()
    res = evaluate(str(DEFAULT_MODEL), episodes=40, policies=("ppo", "unaware"))
    ppo, unaware = res["policies"]["ppo"], res["policies"]["unaware"]
    assert ppo["mean_abs_error_mm"] < 0.2 * unaware["mean_abs_error_mm"]
    assert ppo["mean_return"] > unaware["mean_return"] + 20
    assert ppo["failure_rate"] < unaware["failure_rate"]


def test_evaluate_json(tmp_path):
    out = tmp_path / "eval.json"
    assert evaluate_main(["--episodes", "4", "--json", str(out)]) == 0
    d = json.loads(out.read_text())
    assert list(d["policies"]) == list(POLICY_ORDER)
    for s in d["policies"].values():
        for key in ("mean_abs_error_mm", "mean_sinkage_mm", "failure_rate", "mean_return"):
            assert isinstance(s[key], float), key
        assert 0.0 <= s["failure_rate"] <= 1.0
    assert d["seeds"] == [TEST_SEED, TEST_SEED + 3] and d["backend"] == "bekker"
    assert TEST_SEED > EVAL_SEED + 10_000


def test_zoo_hyperparameters_match_config():
    yaml = pytest.importorskip("yaml")
    hp = yaml.safe_load((ROOT / "training" / "hyperparams" / "ppo.yml").read_text())
    assert hp["GripperSinkage-v0"] == hp["sinkenv:GripperSinkage-v0"]
    h, c = hp["sinkenv:GripperSinkage-v0"], TrainConfig()
    for key in ("n_envs", "n_steps", "batch_size", "n_epochs", "gamma", "gae_lambda", "clip_range",
                "ent_coef", "vf_coef", "max_grad_norm"):
        assert h[key] == getattr(c, key), key
    assert h["learning_rate"].startswith("lin_") and float(h["learning_rate"][4:]) == c.learning_rate
    pk = eval(h["policy_kwargs"], {"dict": dict})
    assert pk == {"net_arch": c.net_arch, "log_std_init": c.log_std_init}
    assert h["n_timesteps"] == c.timesteps
    assert h["env_wrapper"] == (["training.wrappers.NominalRelative"] * c.nominal_relative
                                + ["training.wrappers.SortedFootholds"] * c.sorted_footholds)
    assert c.observe_nominal  # the zoo's command line gives it: --env-kwargs observe_nominal:True
    assert eval(h["normalize"]) == {"norm_obs": c.norm_obs, "norm_reward": c.norm_reward, "clip_obs": c.clip_obs}


@pytest.mark.slow
def test_rl_zoo3_trains_a_few_hundred_steps(tmp_path):
    pytest.importorskip("rl_zoo3")
    cmd = [sys.executable, "-m", "rl_zoo3.train", "--algo", "ppo", "--env", "sinkenv:GripperSinkage-v0",
           "--gym-packages", "sinkenv", "--conf-file", str(ROOT / "training" / "hyperparams" / "ppo.yml"),
           "-n", "512", "-f", str(tmp_path), "--seed", "0", "--eval-freq", "-1", "--device", "cpu",
           "--hyperparams", "n_envs:2", "n_steps:128", "batch_size:64", "n_epochs:1",
           "--env-kwargs", "observe_nominal:True"]
    env = {**__import__("os").environ, "OMP_NUM_THREADS": "1"}
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=300, cwd=ROOT, env=env)
    assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-2000:]
    zips = list(tmp_path.rglob("*.zip"))
    assert any(z.name == "sinkenv:GripperSinkage-v0.zip" or z.name.endswith("GripperSinkage-v0.zip")
               for z in zips), zips
    assert list(tmp_path.rglob("vecnormalize.pkl"))


def test_seeds_trains_each_seed_reports_mean_and_sd_resumes_and_ships(tmp_path, monkeypatch):
    import training.seeds as seeds

    out, js = tmp_path / "agent", tmp_path / "seeds.json"
    tiny = ["--timesteps", "1024", "--n-envs", "2", "--n-steps", "256", "--batch-size", "256",
            "--n-epochs", "1", "--eval-freq", "1024", "--eval-episodes", "2",
            "--progress-bar", "false", "--output", str(out), "--json", str(js), "--episodes", "3"]
    assert seeds.main(["--seeds", "0,1", "--ship", "1"] + tiny) == 0
    doc = json.loads(js.read_text())
    assert set(doc["seeds"]) == {"0", "1"}
    err = doc["summary"]["ppo"]["mean_abs_error_mm"]
    vals = [doc["seeds"][s]["evaluation"]["policies"]["ppo"]["mean_abs_error_mm"] for s in "01"]
    assert err["values"] == vals and err["mean"] == pytest.approx(np.mean(vals))
    assert err["sd"] == pytest.approx(np.std(vals, ddof=1))
    assert (tmp_path / "agent.zip").read_bytes() == (tmp_path / "agent_seed1.zip").read_bytes()
    assert stats_path(tmp_path / "agent.zip").is_file()
    # a rerun keeps the finished seeds and trains only the new one
    trained = []
    monkeypatch.setattr(seeds, "train", lambda cfg: trained.append(cfg.seed) or pytest.fail("retrained"))
    assert seeds.main(["--seeds", "0,1"] + tiny) == 0
    assert trained == []


def test_the_relative_action_states_the_nominal_sinkage_times_its_ratio():
    from training.wrappers import RELATIVE_RANGE, NominalRelative, agent_wrapper

    env = NominalRelative(gym.make("GripperSinkage-v0", sinkage_noise=0.0, soil="toyoura"))
    env.reset(seed=0)
    u = env.unwrapped
    for a in ([-0.5, 0.0, 1.0], [0.9, 0.5, -1.0], [0.1, -1.0, 0.3]):
        i, _, speed = u.decode_action(np.array(a, dtype=np.float32))
        want = u.nominal_sinkage_mm(i, speed) * RELATIVE_RANGE ** a[1]
        _, _, _, _, info = env.step(np.array(a, dtype=np.float32))
        assert info["candidate"] == i and info["speed"] == pytest.approx(speed)
        assert info["expected_mm"] == pytest.approx(min(want, u.max_expected_mm), rel=1e-5)
        if a[1] == 0.0:  # Toyoura's own model, no scatter: a ratio of 1 is exact
            assert info["error_mm"] == pytest.approx(0.0, abs=1e-4)
        env.reset(seed=1)
    assert agent_wrapper(False, False) is None
    both = agent_wrapper(True, True)(gym.make("GripperSinkage-v0"))
    assert type(both).__name__ == "SortedFootholds" and type(both.env).__name__ == "NominalRelative"
