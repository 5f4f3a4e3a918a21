"""Aggregate statistics of several training runs, as deep-RL results are reported since
Agarwal et al. (2021), "Deep reinforcement learning at the edge of the statistical precipice"
(the method of their ``rliable`` library, written here in numpy):

* the **interquartile mean** (IQM) of a set of scores: the mean of the middle 50 %, after
  ``floor(n / 4)`` scores are cut from each end of the sorted set (``scipy.stats.trim_mean``
  with ``proportiontocut=0.25``, as rliable computes it). Robust to one outlying run, less
  noisy than the median. With fewer than four scores nothing is cut, and it is the mean;
* a **percentile bootstrap confidence interval** of it over runs: the runs (rows) are
  resampled with replacement, each resample keeping all of a run's episodes (columns)
  together, because the runs, not the episodes, are the independent draws of a training
  method. rliable stratifies the resampling by task; here there is one task per call.

With three runs a 95 % interval is wide and coarse: a resample of three runs can take only ten
distinct sets, so the interval's ends are among few values. That is the honest width of three
seeds, and why the runs' own numbers are reported beside it.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from scipy.stats import trim_mean

__all__ = ["bootstrap_interval", "interquartile_mean"]


def interquartile_mean(scores) -> float:
    """The IQM of all entries of ``scores`` (any shape, pooled): the mean after
    ``floor(n / 4)`` of the sorted entries are cut from each end.

    Raises:
        ValueError: ``scores`` is empty or holds NaN or inf.
    """
    values = np.asarray(scores, dtype=np.float64).ravel()
    if values.size == 0:
        raise ValueError("scores is empty: an IQM needs at least one score")
    if not np.all(np.isfinite(values)):
        raise ValueError("scores must be finite, got NaN or inf")
    return float(trim_mean(values, 0.25))


def bootstrap_interval(
    scores,
    statistic: Callable[[np.ndarray], float] = interquartile_mean,
    confidence: float = 0.95,
    resamples: int = 2000,
    seed: int = 0,
) -> tuple[float, float, float]:
    """``statistic`` of ``scores`` and its percentile bootstrap interval over runs.

    Args:
        scores: (runs,) or (runs, episodes): one row per training run.
        statistic: maps a (runs, episodes) array to a float; default the pooled IQM.
        confidence: the interval's coverage, in (0, 1).
        resamples: bootstrap resamples of the runs (with replacement).
        seed: of the resampling's generator, so that a report is reproducible.

    Returns:
        (point estimate, lower end, upper end).
    """
    table = np.asarray(scores, dtype=np.float64)
    if table.ndim == 1:
        table = table[:, None]
    if table.ndim != 2 or table.shape[0] == 0 or table.shape[1] == 0:
        raise ValueError(
            f"scores must be (runs,) or (runs, episodes) with at least one of each, got shape "
            f"{np.shape(scores)}"
        )
    if not np.all(np.isfinite(table)):
        raise ValueError("scores must be finite, got NaN or inf")
    if not 0.0 < confidence < 1.0:
        raise ValueError(f"confidence must lie in (0, 1), got {confidence}")
    if not (isinstance(resamples, int) and resamples >= 1):
        raise ValueError(f"resamples must be an integer ≥ 1, got {resamples!r}")
    rng = np.random.default_rng(seed)
    runs = table.shape[0]
    picks = rng.integers(0, runs, size=(resamples, runs))
    values = np.array([statistic(table[rows]) for rows in picks])
    tail = 50.0 * (1.0 - confidence)
    low, high = np.percentile(values, [tail, 100.0 - tail])
    return float(statistic(table)), float(low), float(high)
