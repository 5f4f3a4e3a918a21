"""Training residual policies with Stable-Baselines3 (a later issue fills this package)."""
