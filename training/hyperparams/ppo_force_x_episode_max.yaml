# Two humanoids on carry_v2 (docs/experiments/carry-v2-two-humanoids.md): ppo_force_x.yaml with
# the spike term on the episode's maximum. PPO on the internal-force setpoint along x, from an
# 8 N prior. Held out (seeds 1000–1009, 60 000 agent steps, final model.zip), F^I peak mean
# against the analytic controller's 20.0 N and the best constant's (7 N) 11.6 N: training
# seed 0 10.7 N (−46.3 % / −7.8 %), seed 1 9.3 N (−53.7 % / −20.5 %), seed 2 10.4 N
# (−47.7 % / −10.2 %), IQM 10.22 N [9.13, 10.70]; issue 30 asks ≥ 60 % / ≥ 25 % of the whole
# action space. With four humanoids the same term ended 10 % above its constant (run F4M0).
#   python -m training.train --env carry_v2 --robots 2 --timesteps 60000 --seed 0 \
#       --config training/hyperparams/ppo_force_x_episode_max.yaml --out runs/force_x_episode_max
# SB3 only (the RLlib backend has no action_components or action_prior). Every key is
# ppo_force_x.yaml's, whose comments say what each one does; the comments here are on what
# differs (tests/test_training_recipes.py holds the file to ppo_force_x.yaml plus the runs'
# overrides).
carry_v2:
  n_envs: 1
  num_envs: 1
  checkpoint_every: 10000
  eval_every: 10000
  eval_episodes: 3
  eval_seed: 100000
  normalize: {obs: true, reward: true, clip_obs: 10.0, clip_reward: 10.0}
  zero_init_action: true
  # the policy outputs the setpoint of the internal force along x on its robot label (F_AB,
  # F_CD), in the ego frame; the prior is added to it (training/action_map.py)
  action_components: [internal_force.x]
  action_prior: ['0:internal_force.x=-0.8', '1:internal_force.x=0.8']
  env_kwargs:
    max_cycles: 500
    hand_rotation_bound: 0.0
    start_ramp: 1.0
    # the spike term on the episode's running maximum of each label's error: a decision pays
    # only the rise of the maximum, −2·(g(M') − g(M)) with g(e) = ((e − 8 N)⁺ / 1 N)², so an
    # episode's terms sum to −2·g(its largest error), the quantity the F^I peak ranks by
    # (docs/design.md, "carry_v2"). ppo_force_x.yaml's per-step term above 10 N stayed within
    # 2 % of the constant on carry_v2 (run V2I0)
    internal_spike_mode: episode_max
    internal_deadband: 8.0
    internal_scale: 1.0
    internal_spike_power: 2.0
    internal_spike_weight: 2.0
    # graded up to the sole's half width: the carry walks at 40–60 mm, above the default 0.03
    zmp_margin_cap: 0.07
    # the effort term would count the prior as well, a steady pull towards zero
    effort_weight: 0.0
  ppo:
    policy: MlpPolicy
    n_steps: 512
    batch_size: 256
    n_epochs: 10
    learning_rate: 0.0001
    target_kl: 0.03
    # the setpoint acts through the force loop (≈ 2 s): a 2 s horizon and a credit half-life
    # of 23 decisions (0.46 s), not ppo.yaml's 0.4 s and 4.4 decisions
    gamma: 0.99
    gae_lambda: 0.98
    clip_range: 0.2
    ent_coef: 0.0
    vf_coef: 0.5
    max_grad_norm: 0.5
    # exploration noise held for 1 s (50 decisions), σ = e^-2.5 ≈ 0.08 of the 10 N bound
    use_sde: true
    sde_sample_freq: 50
    policy_kwargs:
      net_arch: {pi: [64, 64], vf: [256, 256]}
      activation_fn: Tanh
      log_std_init: -2.5
