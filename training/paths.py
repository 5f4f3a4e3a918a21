"""Where the files of a training run lie, for :mod:`training.train` (which writes them) and
:mod:`training.evaluate` (which reads them)."""

from __future__ import annotations

from pathlib import Path

__all__ = ["normalizer_path"]


def normalizer_path(model_path: str | Path) -> Path:
    """Where the ``VecNormalize`` statistics of a saved model lie: ``NAME.vecnormalize.pkl``
    beside ``NAME.zip``, or SB3's ``PREFIX_vecnormalize_N_steps.pkl`` beside a checkpoint
    ``PREFIX_N_steps.zip``."""
    model_path = Path(model_path)
    stem = model_path.stem
    parts = stem.rsplit("_", 2)
    if len(parts) == 3 and parts[2] == "steps" and parts[1].isdigit():
        return model_path.with_name(f"{parts[0]}_vecnormalize_{parts[1]}_steps.pkl")
    return model_path.with_name(f"{stem}.vecnormalize.pkl")
