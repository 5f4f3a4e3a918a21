# PPO hyperparameters keyed by env id (python -m training.train --env ID).
# ppo: keyword arguments of stable_baselines3.PPO (policy_kwargs.activation_fn by torch.nn name).
# env_kwargs: keyword arguments of coop_envs.carry_v1.parallel_env (coop_envs.envs.EnvConfig;
#   the env id sets its version: carry_v1 1, carry_v2 2);
#   --robots overrides n_robots.
# n_envs: environment processes; num_envs: teams per process, stepped together as one batch
#   (coop_envs.envs.batch.CarryBatch). Each team gives n_robots slots (parameter sharing), so a
#   rollout holds n_envs · num_envs · n_robots · n_steps agent steps.
# checkpoint_every, eval_every: in agent steps (SB3's num_timesteps); eval_episodes on seeds
#   eval_seed, eval_seed + 1, ... (kept apart from the training seeds and the held-out ones).
# normalize: SB3 VecNormalize of observations and returns (statistics saved beside the model).
# zero_init_action: the action head starts at zero, so the policy starts as the analytic
#   controller exactly (python -m training.train's docstring says why).
# action_components (default null: all 22): the components the policy outputs, the others zero;
#   action_prior (default null): AGENT:COMPONENT=VALUE residuals added to the policy's output,
#   e.g. ['0:internal_force.x=-0.3', '1:internal_force.x=0.3'] (training/action_map.py; SB3 only).
# rllib: what only the RLlib backend has (--backend rllib; training/rllib_backend.py has the
#   table of how the sections above map to RLlib). The RLlib backend reads ppo (not target_kl),
#   num_envs (copies per env runner), normalize.obs/clip_obs (not normalize.reward: RLlib has no
#   return normaliser), zero_init_action, the eval and checkpoint keys; not n_envs.
carry_v1: &carry
  n_envs: 2
  num_envs: 1
  checkpoint_every: 50000
  eval_every: 50000
  eval_episodes: 3
  eval_seed: 100000
  normalize: {obs: true, reward: true, clip_obs: 10.0, clip_reward: 10.0}
  zero_init_action: true
  env_kwargs:
    max_cycles: 500
    # the analytic controller's internal-force error stays below ≈15 N after the grasp settles:
    # penalise from 5 N so that the reward sees the peaks a residual could remove
    internal_deadband: 5.0
    # no hand-rotation residual: its exploration noise alone tripled the spike penalty and it
    # has no lever on the peak (the inter-robot force F^I_AB along x at each touch-down)
    hand_rotation_bound: 0.0
    # the object reference's speed rises over 1 s instead of a step: the step's one-period
    # internal-force transient (≈ 18 N along z at 2.005 s) is beyond any residual and was the
    # floor of the peak (docs/design.md, "The path's start"); 0 is the step of rounds 1–3
    start_ramp: 1.0
  ppo:
    policy: MlpPolicy
    n_steps: 512
    batch_size: 256
    n_epochs: 10
    # Small policy steps. Adam moves each weight of the zero-initialised action head by about
    # lr per gradient step, so the action mean moves by ≈ fan-in · lr: with SB3's defaults
    # (lr 3e-4, a 256-wide layer) that was ≈ 0.6 σ of the exploration noise per step,
    # approx_kl 0.7 and 73 % of the samples clipped. A 64-wide policy head, lr 1e-4 and an
    # early stop of the epochs at target_kl keep each update inside the trust region; the value
    # network keeps its own 256-wide layers.
    learning_rate: 0.0001
    target_kl: 0.03
    # a hand-reference pulse's internal-force spike follows it within ≈ 0.1 s: a 0.4 s horizon
    # (1/(1 − gamma) = 20 decisions of 20 ms) lowers the variance of the advantages against
    # the 2 s of gamma 0.99. The internal-force setpoint acts through the force loop (≈ 2 s),
    # beyond it: the fifth and sixth rounds trained that lever with gamma 0.99 and gae_lambda
    # 0.98 (ppo_force_x.yaml; docs/experiments/carry-v1-round-6.md)
    gamma: 0.95
    gae_lambda: 0.9
    clip_range: 0.2
    ent_coef: 0.0
    vf_coef: 0.5
    max_grad_norm: 0.5
    policy_kwargs:
      net_arch: {pi: [64, 64], vf: [256, 256]}
      activation_fn: Tanh
      # a residual starts at zero (zero_init_action) with small exploration: σ = e^-3 ≈ 0.05
      # of the bounds, ≈ 0.025 mm (≈ 2.5 N) of hand residual horizontally. At σ = e^-2 the
      # noise alone cost 3.5× the analytic controller's spike penalty and 12× its rate penalty
      # (measured on seed 100000), which is what PPO then learned to compensate.
      log_std_init: -3.0
  rllib:
    # shared: one module for every humanoid (as SB3's parameter sharing); per_agent: one each
    policies: shared
    # what the value function reads (--critic): local, the agent's own observation (independent
    # PPO); central, the env's state() (MAPPO: the physics, the ground truth and the analytic
    # controller's state, coop_envs/envs/state.py), appended to each agent's observation by
    # training/rllib_env.py
    critic: local
    # env runners, one CPU each (--num-env-runners); 0 samples in the training process
    num_env_runners: 2
    # CPUs of a local Ray instance; null: one per env runner, at most the machine's cores
    num_cpus: null
    # the returns are not normalised here, so no clip of the squared value error in practice
    # (RLlib's default 10 assumes returns of order one; at σ = 1 a 10-step episode returned
    # ≈ −16 per agent)
    vf_clip_param: 1000.0
    # SB3's target_kl stops the epochs early; RLlib has only a KL penalty, off as in SB3
    use_kl_loss: false
    kl_coeff: 0.2
    kl_target: 0.01
# carry_v2 (a robot's honest view, coop_envs/carry_v2.py): the same entry; the env id sets
# env_kwargs.version (training.train.ENV_VERSIONS)
carry_v2: *carry
