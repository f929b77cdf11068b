# rl-zoo3 hyperparameters of the baseline PPO agent: training/train_ppo.py's TrainConfig
# defaults, run from the repository root (so that `training` is importable):
#   python -m rl_zoo3.train --algo ppo --env sinkenv:GripperSinkage-v0 --gym-packages sinkenv \
#       --conf-file training/hyperparams/ppo.yml --env-kwargs observe_nominal:True
# (the zoo takes env arguments on its command line only: train_ppo.py's observe_nominal)
# Differences from train_ppo.py: the zoo's linear schedule decays to 0 (train_ppo: to 10 %),
# the zoo has no per-dimension initial log std (train_ppo starts the foothold action at
# log std 0, the others at -2), no 15-minute wall-clock stop, and its own EvalCallback seeds.
# The key is the env id as written after --env; both forms work (sinkenv registers the
# "sinkenv:" id too, so rl-zoo3's registry check accepts it).
sinkenv:GripperSinkage-v0: &gripper_sinkage
  n_envs: 8
  n_timesteps: !!float 6.5e6
  policy: 'MlpPolicy'
  env_wrapper:
    - training.wrappers.NominalRelative
    - training.wrappers.SortedFootholds
  normalize: "{'norm_obs': True, 'norm_reward': True, 'clip_obs': 10.0}"
  n_steps: 1024
  batch_size: 2048
  n_epochs: 10
  learning_rate: lin_5e-4
  gamma: 0.95
  gae_lambda: 0.9
  clip_range: 0.2
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
  policy_kwargs: "dict(net_arch=[64, 64], log_std_init=-2.0)"

GripperSinkage-v0: *gripper_sinkage
