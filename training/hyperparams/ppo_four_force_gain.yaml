# Four humanoids on carry_v2 (docs/experiments/carry-v2-four-humanoids.md): PPO on the
# internal-force setpoint along x and the force-law gain, started from the best constant
# measured on training seeds 0–2 (7 N on F_AB and F_CD, gains × 1.95), with the spike term's
# dead band at 8 N and its weight at 50. Held out (seeds 1000–1009, training seed 0): −55.0 %
# against the analytic controller, but only −2.3 % against the constant it starts from
# (−53.9 %): it does not meet issue 30's 15 % below the best constant. Under the "datasheet"
# sensor faults both the constant and the policy are unstable (F^I ≈ 1 000 N): clean sensors only.
#   python -m training.train --env carry_v2 --config training/hyperparams/ppo_four_force_gain.yaml \
#       --robots 4 --timesteps 200000 --seed 0 --out runs/four_force_gain
# SB3 only (the RLlib backend has no action_components or action_prior). Every key is
# ppo_force_x.yaml's, whose comments say what each one does; the comments here are on what
# differs (tests/test_training_recipes.py holds the file to ppo_force_x.yaml plus the run's
# overrides).
carry_v2:
  n_envs: 1
  # one process stepping 16 teams together (CarryBatch): 64 slots, 4 096 agent steps a rollout
  num_envs: 16
  checkpoint_every: 50000
  eval_every: 50000
  eval_episodes: 3
  eval_seed: 100000
  normalize: {obs: true, reward: true, clip_obs: 10.0, clip_reward: 10.0}
  zero_init_action: true
  # With four humanoids the peak moves to the label between the pairs, F_(AB)(CD), once the x
  # offset lowers F_AB and F_CD; no internal-force residual reaches that label (it acts on
  # the agent's robot label), the force-law gain does (every label of the agent's hands)
  action_components: [internal_force.x, force_gain]
  action_prior: ['0:internal_force.x=-0.7', '1:internal_force.x=0.7',
                 '2:internal_force.x=-0.7', '3:internal_force.x=0.7',
                 '0:force_gain=1.0', '1:force_gain=1.0', '2:force_gain=1.0', '3:force_gain=1.0']
  env_kwargs:
    max_cycles: 500
    hand_rotation_bound: 0.0
    start_ramp: 1.0
    # at the prior the spike term above 10 N read −0.15 per episode (seed 100000), below the
    # ZMP term's differences between policies: flat. Above 8 N it ranks the constants as the
    # episode's largest error does, and weight 50 makes it ≈ −100 per episode at the prior
    internal_deadband: 8.0
    internal_scale: 5.0
    internal_spike_power: 2.0
    internal_spike_weight: 50.0
    zmp_margin_cap: 0.07
    effort_weight: 0.0
    # the gain residual scales the force law's gains by 1 + a · bound: 0.95 lets the prior's
    # a = 1 reach × 1.95 (the bound must stay below 1 so that the gains stay positive)
    force_gain_bound: 0.95
  ppo:
    policy: MlpPolicy
    # 64 decisions (1.28 s) per slot and rollout, 4 096 agent steps over the 64 slots
    n_steps: 64
    batch_size: 256
    n_epochs: 10
    learning_rate: 0.0001
    target_kl: 0.03
    gamma: 0.99
    gae_lambda: 0.98
    clip_range: 0.2
    ent_coef: 0.0
    vf_coef: 0.5
    max_grad_norm: 0.5
    use_sde: true
    sde_sample_freq: 50
    policy_kwargs:
      net_arch: {pi: [64, 64], vf: [256, 256]}
      activation_fn: Tanh
      log_std_init: -2.5
