# PPO hyperparameters keyed by env id (python -m training.train --env ID).
# ppo: keyword arguments of stable_baselines3.PPO (policy_kwargs.activation_fn by torch.nn name).
# env_kwargs: keyword arguments of coop_envs.carry_v0.parallel_env (coop_envs.envs.EnvConfig);
#   --robots overrides n_robots.
# n_envs: environment copies, one subprocess each; each copy gives n_robots slots (parameter
#   sharing), so a rollout holds n_envs · n_robots · n_steps agent steps.
# checkpoint_every, eval_every: in agent steps (SB3's num_timesteps); eval_episodes on seeds
#   eval_seed, eval_seed + 1, ... (kept apart from the training seeds and the held-out ones).
carry_v0:
  n_envs: 2
  checkpoint_every: 50000
  eval_every: 25000
  eval_episodes: 2
  eval_seed: 100000
  env_kwargs:
    max_cycles: 500
  ppo:
    policy: MlpPolicy
    n_steps: 256
    batch_size: 256
    n_epochs: 10
    learning_rate: 0.0003
    gamma: 0.99
    gae_lambda: 0.95
    clip_range: 0.2
    ent_coef: 0.0
    vf_coef: 0.5
    max_grad_norm: 0.5
    policy_kwargs:
      net_arch: [256, 256]
      activation_fn: Tanh
      # a residual starts near zero: the analytic controller plus small exploration
      log_std_init: -1.0
