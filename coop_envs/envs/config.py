"""Configuration of the carrying environment: one frozen dataclass, validated at construction.

Every keyword argument of :func:`coop_envs.carry_v1.parallel_env` and of the Gymnasium ids is a
field of :class:`EnvConfig`; invalid combinations raise :class:`EnvConfigError` with a message
that says what was wrong and what would be valid.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields

from coop_envs.controllers.carry import CONTROLLERS, CarryConfig
from coop_envs.cooperation.path import PathError, make_path
from coop_envs.envs.faults import SENSOR_FAULT_PRESETS, SensorFaults, SensorFaultsError
from coop_envs.metrics import SETTLE_S
from coop_envs.sim.scene import ConfigError, SceneConfig

__all__ = [
    "ACTION_SIZE",
    "HOLD_MODES",
    "OUT_OF_RANGE",
    "RENDER_MODES",
    "SPIKE_MODES",
    "V2_ONLY",
    "VERSIONS",
    "EnvConfig",
    "EnvConfigError",
]

ACTION_SIZE = 22  # per agent: 2 hands × 6D + (Δx, Δy, Δψ) + a 6D internal wrench + a gain
HOLD_MODES = ("hold", "interpolate")
OUT_OF_RANGE = ("clip", "error")
RENDER_MODES = ("human", "rgb_array")
SPIKE_MODES = ("step", "episode_max")
"""How the ``internal_spike`` term counts spikes (:mod:`coop_envs.envs.rewards`): the worst of
each decision step, or the rise of the episode's running maximum."""
VERSIONS = (1, 2)
"""The environment versions: 1 is ``carry_v1``, 2 is ``carry_v2`` (module :mod:`coop_envs.carry_v2`
says what changed)."""
V2_ONLY = (
    "internal_moment_weight",
    "internal_moment_deadband",
    "internal_moment_scale",
    "max_internal_moment",
)
"""The fields only ``version=2`` reads; under version 1 they must keep their defaults."""


class EnvConfigError(ValueError):
    """An :class:`EnvConfig` field is invalid; the message says which and what would be valid."""


def _integer_ratio(upper: float, lower: float) -> int | None:
    ratio = upper / lower
    n = round(ratio)
    return n if n >= 1 and abs(ratio - n) <= 1e-9 * ratio else None


def _per_axis(value, name: str) -> tuple[float, float, float]:
    """One finite number ≥ 0 or three of them (x, y, z) → a 3-tuple of floats."""
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        value = (value, value, value)
    try:
        values = tuple(float(v) for v in value)
    except (TypeError, ValueError):
        values = ()
    if len(values) != 3 or not all(math.isfinite(v) and v >= 0 for v in values):
        raise EnvConfigError(
            f"{name} must be a finite number ≥ 0 or three of them (x, y, z), got {value!r}"
        )
    return values


def _range(value, name: str, low: float = -math.inf) -> tuple[float, float]:
    pair = tuple(float(v) for v in value)
    if len(pair) != 2 or not all(math.isfinite(v) for v in pair) or not low <= pair[0] <= pair[1]:
        raise EnvConfigError(
            f"{name} must be 2 finite numbers (low, high) with {low:g} ≤ low ≤ high, got {value}"
        )
    return pair


@dataclass(frozen=True)
class EnvConfig:
    """The carrying task, its timing, action scaling, reward, termination and randomisation.

    Version:
        version: 1 (``carry_v1``, the default) or 2 (``carry_v2``): which observation,
            reward terms, termination checks and state the environment builds
            (:mod:`coop_envs.carry_v2` lists the differences). The physics and the controller
            are the same in both; a zero action is the analytic controller in both.

    Task and physics:
        n_robots: 2 (facing each other) or 4 (two such pairs side by side).
        controller: the analytic team controller the residual acts on, one of
            ``"symmetry"``, ``"position_only"``, ``"leader_follower"``.
        robot: ``"hrp2_like"``, ``"hoap2_like"`` or ``"g1"`` (the Unitree G1, extra ``[g1]``).
        object_size: full box edges (x, y, z) [m]; None: the scene's default.
        object_mass: nominal object mass [kg] (what the controller assumes); None: the scene's
            default (2.5 kg per HRP-2).
        speed: object reference speed along its path [m/s], starting ``start_time`` after
            the first period.
        path: the object's reference path: ``"straight"`` (along +x), ``"arc"`` (radius
            ``path_radius`` [m], positive turns left) or ``"waypoints"`` (``waypoints``: rows
            ``(x [m], y [m], ψ [rad])`` in the initial object frame, or their text
            ``"x,y,ψ;…"``), :mod:`coop_envs.cooperation.path`.
        start_time: when the reference starts moving [s]; None: the team controller's own
            (``carry_config.start_time``, or :class:`CarryConfig`'s default).
        start_ramp: the time over which the reference's speed rises from 0 to ``speed`` [s]
            (a smoothstep, :mod:`coop_envs.cooperation.path`); 0: a step; None: the team
            controller's own (:class:`CarryConfig`'s default is 0; docs/design.md, "The path's
            start", says what the step costs).
        timestep: physics step [s].
        control_period: the analytic controller's period [s], an integer multiple of
            ``timestep`` (walking needs a few ms).
        decision_period: the agents' period [s], an integer multiple of ``control_period``.
        residual_mode: ``"hold"`` (zero-order hold of the residual over the decision period) or
            ``"interpolate"`` (linear from the previous residual to the new one).
        settle_time: how long the analytic controller runs alone at each reset before the
            agents' first decision [s], an integer multiple of ``control_period`` (0: none).
            The default is the metrics' settle time (docs/design.md, "Settle time"): the
            grasp's landing transient of ≈ 450 N, which no agent can act on, is then neither
            rewarded nor penalised.
        carry_config: gains of the team controller (its walking period is set to
            ``control_period``); None: the defaults.

    Action scaling (an action component of 1 means the bound):
        hand_position_bound [m]: one number, or (x, y, z) in the ego frame (x forward, z up);
        hand_rotation_bound [rad],
        footstep_position_bound [m], footstep_yaw_bound [rad], internal_force_bound [N],
        internal_moment_bound [N·m], force_gain_bound (a fraction of the force law's gains
        K_F, in [0, 1): the gain action a scales them by 1 + a·bound).
        The hand bounds are small because the hands hold the object firmly: the grasp is
        ≈1e6 N/m stiff vertically and ≈1e5 N/m horizontally (measured, see
        :mod:`coop_envs.controllers.symmetry`), so a hand-reference residual of δ moves the
        internal force by about K·δ until the force loop integrates it away. The defaults
        (0.5 mm, 0.5 mm, 0.1 mm; 2 mrad) let one unit of action change the internal force by
        ≈50–100 N: with 2 cm a policy's exploration noise alone (σ ≈ 0.1) tore the grasp with
        ≈1 kN internal-force peaks.
        out_of_range: ``"clip"`` (finite components outside [−1, 1] are clipped) or ``"error"``
            (they raise ``ValueError``). NaN/inf always raise.

    Reward (weights multiply the unscaled terms of :mod:`coop_envs.envs.rewards`):
        tracking_weight, internal_spike_weight, internal_rate_weight, zmp_margin_weight,
        fall_weight, effort_weight; team_ratio in [0, 1]: each term that has an individual
        version is ``(1 − team_ratio)·individual + team_ratio·team``.
        tracking_scale: object position error at which the tracking term is e⁻¹ [m].
        internal_deadband: internal-force error below which there is no penalty [N];
        internal_scale: error above the dead band that costs 1 [N];
        internal_spike_power: exponent p ≥ 1 of the spike term, −((e − deadband)⁺/scale)^p.
            1 (the default) sums the exceedances, which weighs a long spike like a high one;
            2 weighs the highest spikes most and so ranks policies much as the episode's peak
            does (docs/experiments/carry-v1-round-6.md);
        internal_spike_mode: ``"step"`` (the default) charges each decision step its worst
            spike; ``"episode_max"`` charges only the rise of the episode's running maximum
            of the error, so that the term's sum over an episode is the spike penalty of the
            episode's largest error, the quantity the F^I peak ranks policies by
            (:mod:`coop_envs.envs.rewards`; ``state()`` of ``carry_v2`` then holds the running
            maximum, the observation does not);
        internal_rate_scale: rate of the internal-force error that costs 1 [N/s].
        internal_moment_weight, internal_moment_deadband [N·m], internal_moment_scale [N·m]
            (version 2 only): the ``internal_moment`` term, the spike term's shape on the
            internal-moment error ‖m^I − m^I,des‖ (same power). The defaults (10 N·m, 10 N·m)
            sit at the analytic controller's per-label peaks of 5–11 N·m (two humanoids) and
            below the 39 N·m of F_(AB)(CD) (four), 20 s carries of
            ``tests/golden/compare``.
        zmp_margin_cap: margin beyond which there is no more reward [m]. The carry walks at
            minimum margins of 40–60 mm, so with the default 0.03 the term is the same at
            every step of a normal carry and only a near-fall moves it; 0.07 (about the
            sole's half width) makes it grade the margin itself
            (docs/experiments/carry-v1-round-5.md);
        zmp_negative_slope: penalty per ``zmp_margin_cap`` of ZMP outside the polygon, which
            saturates there [–].

    Termination and truncation:
        max_internal_force: the grasp is overloaded when any internal force ‖f^I‖ exceeds it [N]
            (10 kN by default: two orders of magnitude above the 40–100 N internal-force peaks of
            the analytic controller, so that only a grasp being torn ends an episode).
        max_internal_moment (version 2 only): likewise for any internal moment ‖m^I‖ [N·m]
            (2000 N·m by default: well over an order of magnitude above the 5–39 N·m peaks).
        fall_height_fraction, fall_tilt_limit: :class:`~coop_envs.metrics.FallCriterion`.
        max_cycles: truncation after this many decision steps (after ``settle_time``).

    Randomisation at each reset (from the seed; draws in the order of
    :func:`baselines.evaluate.run_carry` first, the extras after):
        mass_factor_range: the real object mass is the nominal one times U(low, high).
        push_force: a horizontal push on the object [N], for ``push_duration`` [s], in a random
            direction at a random time in the middle third of the episode
            (:attr:`episode_duration`, from the reset); 0 disables it.
        grasp_offset: each object-side grasp point moved by U(−a, a) per axis [m] (a firm grasp
            made at a slightly wrong place: it loads the grasp with an internal wrench).
        initial_joint_noise: each robot's joints moved by U(−a, a) [rad] (legs by two thirds
            of it), the robot then re-grounded.
        sensor_faults: what stands between the true sensors and the controller's view of
            them (and so the observation's): None (the default: the reading untouched), a
            :class:`~coop_envs.envs.faults.SensorFaults`, or the name of a preset
            (``"datasheet"``: F/T noise, bias, drift and dropouts, encoder noise and
            quantisation, IMU noise and bias, one control period of latency, sized from an
            ATI Mini45, a 17-bit encoder and an Xsens MTi; made for ``control_period``).
            The metrics keep reading the true sensors. Its random stream is seeded from the
            reset's generator after the draws above.

    Rendering: render_mode: None, ``"human"`` or ``"rgb_array"``; render_width, render_height.
    """

    version: int = 1
    n_robots: int = 2
    controller: str = "symmetry"
    robot: str = "hrp2_like"
    object_size: tuple[float, float, float] | None = None
    object_mass: float | None = None
    speed: float = 0.1
    path: str = "straight"
    path_radius: float = 3.0
    waypoints: tuple | str = ()
    start_time: float | None = None
    start_ramp: float | None = None
    timestep: float = 0.001
    control_period: float = 0.005
    decision_period: float = 0.02
    residual_mode: str = "hold"
    settle_time: float = SETTLE_S
    carry_config: CarryConfig | None = None
    hand_position_bound: float | tuple[float, float, float] = (5e-4, 5e-4, 1e-4)
    hand_rotation_bound: float = 2e-3
    footstep_position_bound: float = 0.05
    footstep_yaw_bound: float = 0.1
    internal_force_bound: float = 10.0
    internal_moment_bound: float = 1.0
    force_gain_bound: float = 0.5
    out_of_range: str = "clip"
    tracking_weight: float = 1.0
    internal_spike_weight: float = 1.0
    internal_rate_weight: float = 0.1
    zmp_margin_weight: float = 0.5
    fall_weight: float = 10.0
    effort_weight: float = 0.01
    team_ratio: float = 0.5
    tracking_scale: float = 0.05
    internal_deadband: float = 20.0
    internal_scale: float = 50.0
    internal_spike_power: float = 1.0
    internal_spike_mode: str = "step"
    internal_rate_scale: float = 2000.0
    internal_moment_weight: float = 1.0
    internal_moment_deadband: float = 10.0
    internal_moment_scale: float = 10.0
    zmp_margin_cap: float = 0.03
    zmp_negative_slope: float = 10.0
    max_internal_force: float = 10000.0
    max_internal_moment: float = 2000.0
    fall_height_fraction: float = 0.6
    fall_tilt_limit: float = 0.7
    max_cycles: int = 500
    mass_factor_range: tuple[float, float] = (0.9, 1.1)
    push_force: float = 20.0
    push_duration: float = 0.1
    grasp_offset: float = 0.0
    initial_joint_noise: float = 0.0
    sensor_faults: SensorFaults | str | None = None
    render_mode: str | None = None
    render_width: int = 640
    render_height: int = 480
    scene_config: SceneConfig = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        self._check_version()
        self._check_team()
        self._check_periods()
        self._check_modes()
        self._check_action_and_reward()
        self._check_episode()
        self._check_perturbation_and_path()
        self._check_sensor_faults()
        self._set_scene_config()

    def _check_version(self) -> None:
        """The version, and the version-2-only fields at their defaults under version 1."""
        if not (isinstance(self.version, int) and not isinstance(self.version, bool)) or (
            self.version not in VERSIONS
        ):
            raise EnvConfigError(f"version must be one of {list(VERSIONS)}, got {self.version!r}")
        if self.version == 1:
            defaults = {f.name: f.default for f in fields(self)}
            changed = [name for name in V2_ONLY if getattr(self, name) != defaults[name]]
            if changed:
                raise EnvConfigError(
                    f"{changed} are read only by version 2 (carry_v2, the internal-moment "
                    "term and limit); pass version=2 or leave them at their defaults"
                )

    def _check_team(self) -> None:
        """The controller, the team's size and the object's mass."""
        if self.controller not in CONTROLLERS:
            raise EnvConfigError(
                f"controller must be one of {list(CONTROLLERS)}, got {self.controller!r}"
            )
        if self.n_robots not in (2, 4):
            raise EnvConfigError(f"n_robots must be 2 or 4, got {self.n_robots!r}")
        if self.object_mass is not None and not (
            math.isfinite(self.object_mass) and self.object_mass > 0
        ):
            raise EnvConfigError(
                f"object_mass must be a positive number of kg (or None), got {self.object_mass}"
            )

    def _check_periods(self) -> None:
        """The physics, control and decision periods and the settle time: positive, each an
        integer multiple of the next shorter."""
        for name in ("timestep", "control_period", "decision_period"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise EnvConfigError(f"{name} must be a positive number of seconds, got {value!r}")
        for upper, lower in (("control_period", "timestep"), ("decision_period", "control_period")):
            a, b = getattr(self, upper), getattr(self, lower)
            if _integer_ratio(a, b) is None:
                k = max(1, math.floor(a / b))
                raise EnvConfigError(
                    f"{upper} ({a} s) must be an integer multiple of {lower} ({b} s), "
                    f"e.g. {k * b:.6g} s or {(k + 1) * b:.6g} s"
                )
        if not (
            isinstance(self.settle_time, (int, float))
            and math.isfinite(self.settle_time)
            and self.settle_time >= 0
        ):
            raise EnvConfigError(
                f"settle_time must be a number of seconds ≥ 0, got {self.settle_time!r}"
            )
        if self.settle_time > 0 and _integer_ratio(self.settle_time, self.control_period) is None:
            k = max(1, math.floor(self.settle_time / self.control_period))
            raise EnvConfigError(
                f"settle_time ({self.settle_time} s) must be an integer multiple of "
                f"control_period ({self.control_period} s), e.g. {k * self.control_period:.6g} s"
            )

    def _check_modes(self) -> None:
        """The residual's hold mode, the out-of-range rule, the render mode and the carry
        configuration."""
        if self.residual_mode not in HOLD_MODES:
            raise EnvConfigError(
                f"residual_mode must be one of {list(HOLD_MODES)}, got {self.residual_mode!r}"
            )
        if self.out_of_range not in OUT_OF_RANGE:
            raise EnvConfigError(
                f"out_of_range must be one of {list(OUT_OF_RANGE)}, got {self.out_of_range!r}"
            )
        if self.render_mode is not None and self.render_mode not in RENDER_MODES:
            raise EnvConfigError(
                f"render_mode must be None or one of {list(RENDER_MODES)}, got {self.render_mode!r}"
            )
        if self.carry_config is not None and not isinstance(self.carry_config, CarryConfig):
            raise EnvConfigError(
                "carry_config must be a CarryConfig or None, got "
                f"{type(self.carry_config).__name__}"
            )

    def _check_action_and_reward(self) -> None:
        """The action bounds and the reward's weights and scales (``hand_position_bound`` made
        per axis)."""
        object.__setattr__(
            self, "hand_position_bound", _per_axis(self.hand_position_bound, "hand_position_bound")
        )
        nonnegative = (
            "hand_rotation_bound",
            "footstep_position_bound",
            "footstep_yaw_bound",
            "internal_force_bound",
            "internal_moment_bound",
            "force_gain_bound",
            "tracking_weight",
            "internal_spike_weight",
            "internal_rate_weight",
            "zmp_margin_weight",
            "fall_weight",
            "effort_weight",
            "internal_deadband",
            "internal_moment_weight",
            "internal_moment_deadband",
            "zmp_negative_slope",
            "push_force",
            "push_duration",
            "grasp_offset",
            "initial_joint_noise",
        )
        for name in nonnegative:
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0):
                raise EnvConfigError(f"{name} must be a finite number ≥ 0, got {value!r}")
        positive = (
            "tracking_scale",
            "internal_scale",
            "internal_rate_scale",
            "internal_moment_scale",
            "zmp_margin_cap",
            "max_internal_force",
            "max_internal_moment",
        )
        for name in positive:
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise EnvConfigError(f"{name} must be a finite number > 0, got {value!r}")
        if not (
            isinstance(self.internal_spike_power, (int, float))
            and math.isfinite(self.internal_spike_power)
            and self.internal_spike_power >= 1.0
        ):
            raise EnvConfigError(
                "internal_spike_power must be a finite number ≥ 1 (1: the exceedance, 2: its "
                f"square), got {self.internal_spike_power!r}"
            )
        if self.internal_spike_mode not in SPIKE_MODES:
            raise EnvConfigError(
                f"internal_spike_mode must be one of {list(SPIKE_MODES)}, got "
                f"{self.internal_spike_mode!r}"
            )
        if self.force_gain_bound >= 1.0:
            raise EnvConfigError(
                f"force_gain_bound must be < 1 (the gains stay positive), got "
                f"{self.force_gain_bound}"
            )
        if not 0.0 <= self.team_ratio <= 1.0:
            raise EnvConfigError(f"team_ratio must lie in [0, 1], got {self.team_ratio}")

    def _check_episode(self) -> None:
        """The fall criterion, the episode's length and the rendered image's size."""
        if not 0.0 < self.fall_height_fraction < 1.0:
            raise EnvConfigError(
                f"fall_height_fraction must lie in (0, 1), got {self.fall_height_fraction}"
            )
        if not 0.0 < self.fall_tilt_limit <= math.pi / 2:
            raise EnvConfigError(
                f"fall_tilt_limit must lie in (0, π/2], got {self.fall_tilt_limit}"
            )
        if not (isinstance(self.max_cycles, int) and self.max_cycles >= 1):
            raise EnvConfigError(f"max_cycles must be an integer ≥ 1, got {self.max_cycles!r}")
        for name in ("render_width", "render_height"):
            value = getattr(self, name)
            if not (isinstance(value, int) and value >= 1):
                raise EnvConfigError(f"{name} must be an integer ≥ 1 pixel, got {value!r}")

    def _check_perturbation_and_path(self) -> None:
        """The drawn mass range (made a pair), the speed, the start time and the path."""
        object.__setattr__(
            self, "mass_factor_range", _range(self.mass_factor_range, "mass_factor_range", 0.0)
        )
        if self.mass_factor_range[0] <= 0.0:
            raise EnvConfigError(
                f"mass_factor_range must be positive (a mass cannot be ≤ 0), got "
                f"{self.mass_factor_range}"
            )
        if not (math.isfinite(self.speed) and abs(self.speed) <= 0.5):
            raise EnvConfigError(f"speed must be a finite |v| ≤ 0.5 m/s, got {self.speed}")
        if self.start_time is not None and not (
            math.isfinite(self.start_time) and self.start_time >= 0
        ):
            raise EnvConfigError(f"start_time must be ≥ 0 s, got {self.start_time}")
        try:
            ramp = 0.0 if self.start_ramp is None else self.start_ramp
            make_path(self.path, self.speed, 0.0, self.path_radius, self.waypoints, ramp)
        except PathError as error:
            raise EnvConfigError(str(error)) from None

    def _check_sensor_faults(self) -> None:
        """``sensor_faults``: None, a SensorFaults, or a preset's name (made the preset's
        SensorFaults for ``control_period``)."""
        value = self.sensor_faults
        if isinstance(value, str):
            try:
                value = SensorFaults.preset(value, self.control_period)
            except SensorFaultsError:
                raise EnvConfigError(
                    f"sensor_faults must be None, a SensorFaults or one of the presets "
                    f"{list(SENSOR_FAULT_PRESETS)}, got {value!r}"
                ) from None
            object.__setattr__(self, "sensor_faults", value)
        elif value is not None and not isinstance(value, SensorFaults):
            raise EnvConfigError(
                f"sensor_faults must be None, a SensorFaults or one of the presets "
                f"{list(SENSOR_FAULT_PRESETS)}, got {type(value).__name__}"
            )

    def _set_scene_config(self) -> None:
        """``scene_config``: the scene these fields make, checked by the scene itself."""
        try:
            scene = SceneConfig(
                n_robots=self.n_robots,
                robot=self.robot,
                object_size=self.object_size,
                object_mass=self.object_mass,
                timestep=self.timestep,
                control_period=self.control_period,
            )
        except ConfigError as error:
            raise EnvConfigError(str(error)) from error
        object.__setattr__(self, "scene_config", scene)

    @property
    def substeps(self) -> int:
        """Physics steps per control period."""
        return _integer_ratio(self.control_period, self.timestep)

    @property
    def periods_per_decision(self) -> int:
        """Control periods per decision step."""
        return _integer_ratio(self.decision_period, self.control_period)

    @property
    def settle_periods(self) -> int:
        """Control periods of ``settle_time``."""
        return 0 if self.settle_time == 0 else _integer_ratio(self.settle_time, self.control_period)

    @property
    def episode_duration(self) -> float:
        """From the reset to truncation: ``settle_time`` and ``max_cycles`` decision periods
        [s]."""
        return self.settle_time + self.max_cycles * self.decision_period

    @classmethod
    def from_kwargs(cls, **kwargs) -> EnvConfig:
        """An :class:`EnvConfig` from keyword arguments; unknown names raise a clear error."""
        known = {f.name for f in fields(cls) if f.init}
        unknown = sorted(set(kwargs) - known)
        if unknown:
            raise EnvConfigError(
                f"unknown keyword argument(s) {unknown}; valid ones are {sorted(known)}"
            )
        return cls(**kwargs)
