# The sixth round's recipe (docs/experiments/carry-v1-round-6.md): PPO on
# the internal-force setpoint along x alone, started from a constant 8 N offset against the
# touch-down spike, with a reward that ranks policies as the episode's F^I peak does.
#   python -m training.train --config training/hyperparams/ppo_force_x.yaml --robots 2 \
#       --timesteps 60000 --out runs/force_x
# Four humanoids: add the offset of the second label,
#   --robots 4 --set "action_prior=['0:internal_force.x=-0.8','1:internal_force.x=0.8',
#                                  '2:internal_force.x=-0.8','3:internal_force.x=0.8']"
# SB3 only (the RLlib backend has no action_components or action_prior). Every key is
# ppo.yaml's, whose comments say what each one does; the comments here are on what differs
# (tests/test_training_recipes.py holds the file to ppo.yaml plus the run's overrides).
carry_v1: &carry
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
    # the spike term: -10·((e − 10 N)⁺ / 5 N)² per decision. Squared, it weighs the highest
    # spikes most. On training seeds 0–1 (team error) it is 23 % lower at a 7 N offset than
    # at 8 N, where the peak is 4 % lower; linear above 10 N it is 6 % lower, and ppo.yaml's
    # linear term above 5 N prefers a 5 N offset, whose peak is 18 % higher. The 10 N dead
    # band keeps the offset's own steady error (≈ 8 N) out of it
    internal_deadband: 10.0
    internal_scale: 5.0
    internal_spike_power: 2.0
    internal_spike_weight: 10.0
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
# carry_v2 (a robot's honest view, coop_envs/carry_v2.py): the same entry; the env id sets
# env_kwargs.version (training.train.ENV_VERSIONS)
carry_v2: *carry
