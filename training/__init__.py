"""Training residual policies for ``carry_v1`` with Stable-Baselines3 (PPO, parameter sharing).

* :mod:`training.vec_env` — every humanoid of a PettingZoo ParallelEnv is one slot of an SB3
  VecEnv, over environment copies in subprocesses; time-outs stay distinct from terminations
  (``TimeLimit.truncated``, ``terminal_observation``) and SB3's ``seed()`` seeds the copies.
* :mod:`training.train` — ``python -m training.train``: PPO from ``hyperparams/ppo.yaml`` (keyed
  by env id), progress bar, TensorBoard, checkpoints, evaluation on the internal-wrench and ZMP
  metrics, the resolved configuration beside the model.
* :mod:`training.evaluate` — ``python -m training.evaluate``: a trained policy against the zero
  residual (the analytic controller) on the same seeds, with ``baselines.evaluate``'s metrics,
  markdown table and plots.
* :mod:`training.paths` — where a run's files lie (the normaliser statistics beside a model).
* :mod:`training.checkpoints` — checkpoints a killed run resumes from (``--resume``): model,
  normaliser, generators and callback state, written atomically; damaged files refused by name.
"""
