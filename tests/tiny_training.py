"""The tiny training budget the training tests share (a few hundred agent steps)."""

TINY = (
    "ppo.n_steps=16",
    "ppo.batch_size=32",
    "ppo.n_epochs=2",
    "ppo.policy_kwargs.net_arch=[16, 16]",
    "env_kwargs.max_cycles=10",
    "env_kwargs.settle_time=0.0",
    "eval_every=64",
    "eval_episodes=1",
    "checkpoint_every=64",
)
"""``--set`` overrides of ``training/hyperparams/ppo.yaml`` for a run of seconds (no settle:
the reset would otherwise simulate 0.3 s before each 0.2 s episode)."""

TINY_RLLIB = (
    "ppo.n_steps=20",
    "ppo.batch_size=20",
    "ppo.n_epochs=2",
    "ppo.policy_kwargs.net_arch=[16, 16]",
    "env_kwargs.max_cycles=10",
    "eval_every=40",
    "eval_episodes=1",
    "checkpoint_every=40",
)
"""The same for the RLlib backend: 40 agent steps (20 env steps of two humanoids) per
iteration (RLlib's train batch is ``n_steps`` env steps per runner)."""
