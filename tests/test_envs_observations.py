"""Observation layout and values against their sources (sensors, the controller's estimates
and plan), and the rule that no simulator ground truth reaches the agents."""

import numpy as np
import pytest

from coop_envs.controllers.carry import carry_basis
from coop_envs.envs.config import EnvConfig
from coop_envs.envs.core import CarryCore
from coop_envs.envs.observations import (
    PREVIEW_TIMES,
    TIME_CAP,
    agent_roles,
    label_order,
    observation_bounds,
    observation_size,
    observation_structure,
    observe,
)
from coop_envs.envs.parallel_env import CarryParallelEnv


@pytest.mark.parametrize(("n", "size"), [(2, 153), (4, 177)])
def test_structure_is_contiguous(n, size):
    structure = observation_structure(n)
    assert observation_size(n) == size
    stop = 0
    for s in structure.values():
        assert s.start == stop
        stop = s.stop
    assert stop == size
    assert structure["internal_error"].stop - structure["internal_error"].start == 6 * (2 * n - 1)
    low, high = observation_bounds(n)
    assert low.shape == high.shape == (size,) and np.all(low < high)


def test_each_robot_sees_its_own_labels_first():
    two = carry_basis(2).labels  # ("12", "34", "AB")
    assert [two[k] for k in label_order(two, 0)] == ["12", "AB", "34"]
    assert [two[k] for k in label_order(two, 1)] == ["34", "AB", "12"]
    four = carry_basis(4).labels
    assert [four[k] for k in label_order(four, 0)] == [
        "12", "AB", "(AB)(CD)", "CD", "34", "56", "78"
    ]  # fmt: skip
    assert [four[k] for k in label_order(four, 3)] == [
        "78", "CD", "(AB)(CD)", "AB", "12", "34", "56"
    ]  # fmt: skip


def _walking_core(periods: int) -> tuple[CarryCore, np.ndarray]:
    core = CarryCore(EnvConfig(max_cycles=200))
    core.reset(np.random.default_rng(0))
    roles = agent_roles(core)
    for _ in range(periods):
        core.control_step()
    return core, roles


@pytest.fixture(scope="module")
def stepped():
    """Two humanoids at 2.0 s: the first step is under way (its swing lifted off at 1.8 s)."""
    core = CarryCore(EnvConfig(max_cycles=200))
    core.reset(np.random.default_rng(0))
    roles = agent_roles(core)
    reset_obs = observe(core, roles)
    for _ in range(400):
        core.control_step()
    return core, roles, reset_obs, observe(core, roles)


def _ego(core, i):
    walking = core.record.diagnostics.walking[i]
    sole = walking.feet_planned[int(walking.stance_foot)]
    c, s = np.cos(sole[2]), np.sin(sole[2])
    rotation_t = np.array([[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]])
    return sole, rotation_t


def test_values_match_the_sensors_and_the_controller(stepped):
    core, roles, _, obs = stepped
    s = observation_structure(2)
    reading, diagnostics = core.reading, core.record.diagnostics
    labels = core.team.basis.labels
    for i in range(2):
        sole, rotation_t = _ego(core, i)
        walking = diagnostics.walking[i]
        np.testing.assert_allclose(obs[i, s["joint_pos"]], reading.joint_pos[i], rtol=1e-6)
        np.testing.assert_allclose(obs[i, s["imu_quat"]], reading.imu_quat[i], rtol=1e-6)
        np.testing.assert_allclose(
            obs[i, s["hand_wrench"]], reading.hand_wrench[i].ravel(), rtol=1e-5, atol=1e-3
        )
        # the controller's own F^I error, own labels first, each wrench in the ego axes
        error = diagnostics.internal_error.reshape(-1, 2, 3)[label_order(labels, i)]
        np.testing.assert_allclose(
            obs[i, s["internal_error"]], (error @ rotation_t.T).ravel(), rtol=1e-5, atol=1e-3
        )
        com = walking.com_estimated
        expected = [*(rotation_t[:2, :2] @ (com[:2] - sole[:2])), com[2]]
        np.testing.assert_allclose(obs[i, s["com"]], expected, atol=1e-6)
        np.testing.assert_array_equal(obs[i, s["feet_contact"]], walking.feet_in_contact)
        assert obs[i, s["gait_phase"]].sum() == 1.0
        np.testing.assert_array_equal(obs[i, s["role"]], roles[i].astype(np.float32))
        timing = core.team.walkers[i].gait.timing()
        np.testing.assert_allclose(
            obs[i, s["touch_down"]], np.minimum(timing.touch_down, TIME_CAP), atol=1e-6
        )
        assert obs[i, s["phase_fraction"]][0] == pytest.approx(timing.phase_fraction, abs=1e-6)
        ahead = [round(t / 0.005) for t in PREVIEW_TIMES]
        com_ahead, _ = core.team.walkers[i].gait.planned_ahead(ahead)
        expected = (com_ahead - sole[:2]) @ rotation_t[:2, :2].T
        np.testing.assert_allclose(obs[i, s["com_preview"]], expected.ravel(), atol=1e-6)
    # walking: a swing is under way, so some foot touches down in less than a step
    assert obs[:, s["touch_down"]].min() < 0.8


def test_the_object_error_is_the_one_the_hands_see(stepped):
    core, _, _, obs = stepped
    s = observation_structure(2)
    diagnostics = core.record.diagnostics
    position, _ = core.team.law.object_pose(
        diagnostics.hand_positions_measured, diagnostics.hand_rotations_measured
    )
    for i in range(2):
        _, rotation_t = _ego(core, i)
        expected = rotation_t @ (position - core.team.object_reference(core.time))
        np.testing.assert_allclose(obs[i, s["object_position_error"]], expected, atol=1e-6)
    # and it is close to the truth (forward kinematics within millimetres)
    truth = core.data.xpos[core.object_body] - core.team.object_reference(core.time)
    assert np.linalg.norm(position - core.team.object_reference(core.time) - truth) < 0.01


def test_no_ground_truth_reaches_the_agents():
    """Scrambling what only the simulator knows (body poses and velocities; the sensors were
    read before) leaves every agent's observation as it was."""
    core, roles = _walking_core(120)
    before = observe(core, roles)
    data = core.data
    rng = np.random.default_rng(5)
    for name in ("xpos", "xquat", "site_xpos", "subtree_com", "qpos", "qvel", "cvel"):
        array = getattr(data, name)
        array[:] = rng.normal(size=array.shape)
    data.xmat[:] = np.tile(np.eye(3).ravel(), (data.xmat.shape[0], 1))[:, :9]
    data.site_xmat[:] = np.tile(np.eye(3).ravel(), (data.site_xmat.shape[0], 1))
    np.testing.assert_array_equal(observe(core, roles), before)


def test_roles_tell_the_two_sides_apart(stepped):
    _, roles, _, _ = stepped
    # robot A holds the object from behind (−x in {O}) facing +x, robot B from the front
    assert roles[0, 0] < -0.1 and roles[1, 0] > 0.1
    np.testing.assert_allclose(roles[:, 0], [-roles[1, 0], roles[1, 0]], atol=1e-6)
    np.testing.assert_allclose(roles[:, 2:], [[1.0, 0.0], [-1.0, 0.0]], atol=1e-6)


def test_reset_observation_is_the_initial_plan(stepped):
    _, _, reset_obs, _ = stepped
    s = observation_structure(2)
    for i in range(2):
        np.testing.assert_array_equal(reset_obs[i, s["gait_phase"]], [0.0, 0.0, 1.0])
        assert reset_obs[i, s["zmp_valid"]][0] == 0.0  # the controller has measured nothing yet
        np.testing.assert_array_equal(reset_obs[i, s["next_footstep"]], 0.0)
        # double support, stance on the right sole: the left one lies to its left
        swing = reset_obs[i, s["swing_sole"]]
        assert 0.15 < swing[1] < 0.25 and abs(swing[0]) < 0.01 and abs(swing[2]) < 0.01


def test_observations_lie_in_their_bounds(stepped):
    _, _, reset_obs, obs = stepped
    low, high = observation_bounds(2)
    for o in (reset_obs, obs):
        assert o.dtype == np.float32
        assert np.all((o >= low) & (o <= high))


def test_a_sequence_of_cores_is_observed_as_each_alone_bit_for_bit(stepped):
    """observe of k cores runs once on all their robots (ego frames, products and margins on
    (R, …) arrays, the vectorised support polygon from 8 robots on); each team's rows equal
    its own observation, whatever its state: just reset, standing, stepping."""
    walking_core, walking_roles, _, _ = stepped
    cores, roles = [walking_core], [walking_roles]
    for seed, periods in ((1, 0), (2, 60), (3, 200), (4, 380), (5, 430)):
        core = CarryCore(EnvConfig(max_cycles=200, initial_joint_noise=0.03))
        core.reset(np.random.default_rng(seed))
        roles.append(agent_roles(core))
        for _ in range(periods):
            core.control_step()
        cores.append(core)
    together = observe(cores, np.stack(roles))
    assert together.shape == (6, 2, observation_size(2)) and together.dtype == np.float32
    for q, core in enumerate(cores):
        np.testing.assert_array_equal(together[q], observe(core, roles[q]))


# ---------------------------------------------------------------- the leak tests (issue 30 §1)
_GROUND_TRUTH = (
    "qpos",
    "qvel",
    "qacc",
    "xpos",
    "xquat",
    "xipos",
    "site_xpos",
    "geom_xpos",
    "subtree_com",
    "cvel",
    "cacc",
    "cfrc_int",
    "cfrc_ext",
)
_ROTATIONS = ("xmat", "ximat", "site_xmat", "geom_xmat")


def _scramble_ground_truth(data, seed: int = 5) -> None:
    """Overwrite what only the simulator knows (poses, velocities, accelerations, CoMs,
    contact and constraint forces; rotations set to a fixed turn), leaving ``sensordata``."""
    rng = np.random.default_rng(seed)
    for name in _GROUND_TRUTH:
        array = getattr(data, name)
        array[:] = rng.normal(size=array.shape)
    turn = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]).ravel()
    for name in _ROTATIONS:
        getattr(data, name)[:] = turn


def _scrambled_at_reset(env, monkeypatch, scramble) -> None:
    """Make ``env``'s core call ``scramble(core)`` right after each reset: before the roles
    and the first observation are made (``settle_time=0``)."""
    core = env.core
    reset = core.reset

    def reset_then_scramble(rng):
        reset(rng)
        scramble(core)

    monkeypatch.setattr(core, "reset", reset_then_scramble)


def _reset_pair(version, monkeypatch, scramble, **kwargs):
    """The first observations of two equal environments reset with one seed, ``scramble``
    applied to the second's core after its reset."""
    settings = {"settle_time": 0.0, "max_cycles": 20, "version": version, **kwargs}
    plain, scrambled = CarryParallelEnv(**settings), CarryParallelEnv(**settings)
    _scrambled_at_reset(scrambled, monkeypatch, scramble)
    first = plain.reset(seed=2)[0]
    second = scrambled.reset(seed=2)[0]
    return plain, np.stack(list(first.values())), np.stack(list(second.values()))


def test_carry_v2_reset_observation_reads_no_ground_truth(monkeypatch):
    """The roles and the first observation (``settle_time=0``) of carry_v2 come from the
    sensors and the controller: scrambling the simulator's state after the reset, before they
    are made, changes nothing."""
    _, plain, scrambled = _reset_pair(
        2, monkeypatch, lambda core: _scramble_ground_truth(core.data)
    )
    np.testing.assert_array_equal(scrambled, plain)


def test_the_reset_leak_test_catches_carry_v1(monkeypatch):
    """The same scramble on carry_v1: its roles (simulator poses at the reset) and its first
    observation's CoM, soles and hands (simulator values) change, so the test above fails on
    carry_v1's observation."""
    env, plain, scrambled = _reset_pair(
        1, monkeypatch, lambda core: _scramble_ground_truth(core.data)
    )
    s = env.observation_structure
    changed = {name for name, rows in s.items() if np.any(scrambled[:, rows] != plain[:, rows])}
    assert {"role", "com", "swing_sole", "object_position_error"} <= changed
    assert "joint_pos" not in changed and "hand_wrench" not in changed  # the sensors


def _reread_scrambled_sensors(core) -> None:
    """Scramble ``sensordata`` and read the sensors again, as the core's reset does."""
    data = core.data
    data.sensordata[:] += np.random.default_rng(6).normal(scale=0.05, size=data.sensordata.shape)
    core.reading = core.readout.read(data)


@pytest.mark.parametrize("version", [1, 2])
def test_scrambled_sensordata_reaches_the_reset_observation(monkeypatch, version):
    """The other half: the sensors do feed the observation. Scrambled ``sensordata`` (read
    again as the reset reads it) moves the encoder, IMU and F/T entries, and in carry_v2 the
    CoM the controller estimates from the encoders and the IMU."""
    env, plain, scrambled = _reset_pair(version, monkeypatch, _reread_scrambled_sensors)
    s = env.observation_structure
    imu = "imu_quat" if version == 1 else "gravity"
    moved = ["joint_pos", "joint_vel", "imu_gyro", imu, "hand_wrench"]
    if version == 2:
        moved.append("com")
    for name in moved:
        assert np.any(scrambled[:, s[name]] != plain[:, s[name]]), name


def _step_pair(version, monkeypatch, last_step):
    """Two equal environments stepped 30 decisions of one control period with the same
    random actions; ``last_step(env)`` applied to the second before its last step. Returns
    the environment and the two last observations (robots stacked)."""
    settings = {"decision_period": 0.005, "max_cycles": 40, "version": version}
    envs = [CarryParallelEnv(**settings), CarryParallelEnv(**settings)]
    rng = np.random.default_rng(8)
    actions = [
        {f"humanoid_{i}": rng.uniform(-0.3, 0.3, 22).astype(np.float32) for i in range(2)}
        for _ in range(30)
    ]
    last = []
    for k, env in enumerate(envs):
        env.reset(seed=4)
        for j, action in enumerate(actions):
            if k == 1 and j == len(actions) - 1:
                last_step(env)
            observations = env.step(action)[0]
        last.append(np.stack(list(observations.values())))
    return envs[0], last[0], last[1]


@pytest.mark.parametrize("version", [1, 2])
def test_ground_truth_scrambled_before_the_observation_of_a_step_changes_nothing(
    monkeypatch, version
):
    """Scramble the simulator's state inside a step, after its physics and metrics and before
    the observation is made (a period hook): the observation is the unscrambled twin's."""

    def scramble_in_the_step(env):
        env.core.add_period_hook(lambda core, record: _scramble_ground_truth(core.data))

    _, plain, scrambled = _step_pair(version, monkeypatch, scramble_in_the_step)
    np.testing.assert_array_equal(scrambled, plain)


@pytest.mark.parametrize("version", [1, 2])
def test_scrambled_sensordata_reaches_the_observation_of_a_step(monkeypatch, version):
    """Scramble the ``sensordata`` the physics recorded in the step's last period before the
    read-out averages it: the encoder, IMU and F/T entries move (the sensors feed the
    observation after a step too)."""
    from coop_envs.sim.sensors import SensorReadout

    average = SensorReadout.average

    def scrambled_average(self, sensordata):
        noise = np.random.default_rng(7).normal(scale=0.05, size=np.shape(sensordata))
        return average(self, np.asarray(sensordata) + noise)

    def scramble_sensors(env):
        monkeypatch.setattr(SensorReadout, "average", scrambled_average)

    env, plain, scrambled = _step_pair(version, monkeypatch, scramble_sensors)
    s = env.observation_structure
    imu = "imu_quat" if version == 1 else "gravity"
    for name in ("joint_pos", "joint_vel", "imu_gyro", imu, "hand_wrench"):
        assert np.any(scrambled[:, s[name]] != plain[:, s[name]]), name
