"""The tiny training budget the training tests share (a few hundred agent steps)."""

TINY = (
    "ppo.n_steps=16",
    "ppo.batch_size=32",
    "ppo.n_epochs=2",
    "ppo.policy_kwargs.net_arch=[16, 16]",
    "env_kwargs.max_cycles=10",
    "eval_every=64",
    "eval_episodes=1",
    "checkpoint_every=64",
)
"""``--set`` overrides of ``training/hyperparams/ppo.yaml`` for a run of seconds."""
