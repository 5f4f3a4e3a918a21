"""Reward terms of the carrying environment (MuJoCo Playground style: one line each, unscaled).

Over one decision step (its control periods k, each ending with the metrics of
:mod:`coop_envs.metrics`), agent i gets

    r_i = Σ_term w_term · term_i,    term_i = (1 − β) · individual_i + β · team

for the terms that have an individual version (β = ``team_ratio``), and the team value alone
for ``tracking``. With e_r the object position error at the end of the step, e_f the internal-
force error ‖f^I − f^I,des‖ (individual: the largest over the labels that involve the robot's
hands, :func:`~coop_envs.envs.observations.own_labels`, e.g. F12 and F_AB for robot 0 of two;
team: the largest over the basis' internal wrenches, as the metric's team peak), m_i the
robot's ZMP margin, a_i its action and p = ``internal_spike_power``:

=====================  ==============================================================  ==========
term                   unscaled value                                                  team value
=====================  ==============================================================  ==========
``tracking``           exp(−(e_r / tracking_scale)²)                                   (team only)
``internal_spike``     −(max_k max(0, e_f,k − deadband) / internal_scale)^p            worst pair
``internal_moment``    −(max_k max(0, e_m,k − m_deadband) / m_scale)^p, ``carry_v2``     worst pair
                       only (e_m the internal-moment error ‖m^I − m^I,des‖)
``internal_rate``      −max_k |e_f,k − e_f,k−1| / (T_c · internal_rate_scale)          worst pair
``zmp_margin``         min(m, cap)/cap for m ≥ 0, −slope·min(−m, cap)/cap below         mean
                       (m = min_k m_k: the penalty saturates at −slope)
``fall``               −1 if the robot fell, else 0                                    −1 if any
``effort``             −mean(a_i²) (a_i the clipped action in [−1, 1]^22)              (individual)
=====================  ==============================================================  ==========

With ``internal_spike_mode="episode_max"`` the ``internal_spike`` term is instead the rise of
the episode's running maximum: with M_l the largest e_f of label l in the episode's periods
before this step (0 at its start, after the settle), M'_l = max(M_l, max_k e_f,l,k) and
g(e) = ((e − deadband)⁺ / internal_scale)^p,

    individual_i = −(max_{l own} g(M'_l) − max_{l own} g(M_l)),
    team = −(max_l g(M'_l) − max_l g(M_l)),

so that a step that sets no new maximum costs nothing and the term's sum over an episode is
−g of the episode's largest error: the penalty ranks policies exactly as the episode's peak
does, where the per-step mode charges every spike.

(m_deadband, m_scale: ``internal_moment_deadband``, ``internal_moment_scale``.) The moment
term exists because three of each agent's actions set m^I,des: without it ``carry_v1`` pays
for what they do to the forces only. :func:`terms_of` gives a version's terms.

Every weighted term is reported as ``infos[agent]["reward_<term>"]``; they sum to the reward.
A robot without a valid ZMP in the whole step (both feet unloaded) gets ``zmp_margin`` 0.
Nothing before the environment's ``settle_time`` counts: the episode starts after it.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

__all__ = ["TERMS", "TERMS_V2", "RewardInput", "reward_terms", "team_reward_terms", "terms_of"]

TERMS = ("tracking", "internal_spike", "internal_rate", "zmp_margin", "fall", "effort")
"""The terms of ``carry_v1``."""
TERMS_V2 = (
    "tracking",
    "internal_spike",
    "internal_moment",
    "internal_rate",
    "zmp_margin",
    "fall",
    "effort",
)
"""The terms of ``carry_v2``: ``carry_v1``'s and the internal-moment term."""


def terms_of(config) -> tuple[str, ...]:
    """The reward terms of ``config``'s version (:class:`~coop_envs.envs.config.EnvConfig`)."""
    return TERMS if config.version == 1 else TERMS_V2


class RewardInput(NamedTuple):
    """What the reward needs from one decision step; for k teams at once every field has a
    leading team axis (``position_error`` (k,))."""

    position_error: float  # e_r at the end of the step [m]
    force_error: np.ndarray  # (K + 1, L) ‖f^I − f^I,des‖ per internal wrench [N]; row 0 is the
    # previous step's last period (for the rate), rows 1… this step's periods
    margins: np.ndarray  # (K, n) ZMP margins [m], NaN without a valid ZMP
    fell: np.ndarray  # (n,) bool
    actions: np.ndarray  # (n, 22) clipped actions
    moment_error: np.ndarray | None = None  # (K, L) ‖m^I − m^I,des‖ of this step's periods
    # [N·m]; read by carry_v2 only
    force_error_max: np.ndarray | None = None  # (L,) each label's largest ‖f^I − f^I,des‖ in
    # the episode before this step [N]; read by internal_spike_mode "episode_max" only


def tracking(error: float, scale: float) -> float:
    return float(np.exp(-((error / scale) ** 2)))


def internal_spike(
    force_error: np.ndarray, deadband: float, scale: float, power: float = 1.0
) -> np.ndarray:
    excess = np.max(np.maximum(force_error - deadband, 0.0), axis=-2) / scale
    return -(excess**power)  # x**1 is x exactly (IEEE 754 pow)


def internal_rate(force_error: np.ndarray, period: float, scale: float) -> np.ndarray:
    return -np.max(np.abs(np.diff(force_error, axis=-2)), axis=-2) / (period * scale)


def zmp_margin(margin: np.ndarray, cap: float, slope: float) -> np.ndarray:
    return np.where(margin >= 0, np.minimum(margin, cap), slope * np.maximum(margin, -cap)) / cap


def fall(fell: np.ndarray) -> np.ndarray:
    return -fell.astype(float)


def effort(actions: np.ndarray) -> np.ndarray:
    return -np.mean(actions**2, axis=-1)


def reward_terms(x: RewardInput, config, own_labels: np.ndarray) -> dict[str, np.ndarray]:
    """Weighted terms, each (n,): ``{term: w_term · term_i}`` (module docstring);
    ``own_labels`` (n, m): the labels that involve each robot's hands. With a leading team
    axis on every field of ``x`` (k teams of one configuration), each term is (k, n) and row
    b is team b's terms alone, bit for bit (:func:`team_reward_terms`)."""
    if np.ndim(x.fell) == 2:
        return team_reward_terms(x, config, own_labels)
    teams = RewardInput(*(None if field is None else np.asarray(field)[None] for field in x))
    return {k: v[0] for k, v in team_reward_terms(teams, config, own_labels).items()}


def team_reward_terms(x: RewardInput, config, own_labels: np.ndarray) -> dict[str, np.ndarray]:
    """:func:`reward_terms` of k teams, every field of ``x`` with a leading team axis; each
    term (k, n). The team values reduce over each team's robots or labels, the tracking term
    takes each team's error as a Python float (as one team does)."""
    c = config
    beta = c.team_ratio
    n = x.fell.shape[1]

    def mix(individual: np.ndarray, team: np.ndarray) -> np.ndarray:  # (k, n), (k,)
        return (1.0 - beta) * individual + beta * team[:, None]

    if c.internal_spike_mode == "episode_max":
        if x.force_error_max is None:
            raise ValueError(
                'internal_spike_mode "episode_max" needs RewardInput.force_error_max (L,) [N]'
            )
        before = np.asarray(x.force_error_max)[:, None]  # (k, 1, L)
        after = np.maximum(before, x.force_error[:, 1:].max(axis=1, keepdims=True))
        spike_after = internal_spike(
            after, c.internal_deadband, c.internal_scale, c.internal_spike_power
        )  # (k, L)
        spike_before = internal_spike(
            before, c.internal_deadband, c.internal_scale, c.internal_spike_power
        )
        individual_spike = spike_after[:, own_labels].min(axis=2) - spike_before[:, own_labels].min(
            axis=2
        )
        team_spike = spike_after.min(axis=1) - spike_before.min(axis=1)
    else:
        spike = internal_spike(
            x.force_error[:, 1:], c.internal_deadband, c.internal_scale, c.internal_spike_power
        )  # (k, L)
        individual_spike, team_spike = spike[:, own_labels].min(axis=2), spike.min(axis=1)
    rate = internal_rate(x.force_error, c.control_period, c.internal_rate_scale)  # (k, L)
    worst = np.nanmin(np.where(np.isfinite(x.margins), x.margins, np.inf), axis=1)  # (k, n)
    margin = np.where(
        np.isfinite(worst), zmp_margin(worst, c.zmp_margin_cap, c.zmp_negative_slope), 0.0
    )
    fell = fall(x.fell)
    moment = None
    if c.version >= 2:
        if x.moment_error is None:
            raise ValueError("carry_v2's reward needs RewardInput.moment_error (K, L) [N·m]")
        moment = internal_spike(
            x.moment_error,
            c.internal_moment_deadband,
            c.internal_moment_scale,
            c.internal_spike_power,
        )  # (k, L)
    scale = c.tracking_scale
    track = [tracking(float(error), scale) for error in np.asarray(x.position_error).tolist()]
    unscaled = {
        "tracking": np.repeat(np.array(track)[:, None], n, axis=1),
        "internal_spike": mix(individual_spike, team_spike),
        "internal_rate": mix(rate[:, own_labels].min(axis=2), rate.min(axis=1)),
        "zmp_margin": mix(margin, margin.mean(axis=1)),
        "fall": mix(fell, fell.min(axis=1)),
        "effort": effort(x.actions),
    }
    if moment is not None:
        unscaled["internal_moment"] = mix(moment[:, own_labels].min(axis=2), moment.min(axis=1))
        unscaled = {k: unscaled[k] for k in TERMS_V2}
    return {k: getattr(c, f"{k}_weight") * v for k, v in unscaled.items()}
