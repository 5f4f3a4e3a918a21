"""The §6.5 scene: friction only, torque motors only, and a Pinocchio model that matches it."""

import mujoco
import numpy as np
import pinocchio as pin
import pytest

from coop_envs.dualarm.scene import OBJECT_INERTIA, ShakeScene, ShakeSceneConfig, ShakeSceneError
from coop_envs.robot.model import HumanoidModel


@pytest.fixture(scope="module")
def scene():
    return ShakeScene(ShakeSceneConfig(mass_scale=1.05, friction_scale=0.9))


def test_no_weld_and_only_torque_motors(scene):
    assert scene.model.neq == 0
    assert scene.model.nu == 28
    assert np.all(scene.model.actuator_biastype == mujoco.mjtBias.mjBIAS_NONE)


def test_object_is_randomised_with_its_com_at_the_box_centre(scene):
    m = scene.model
    assert m.body_mass[scene.object_body] == pytest.approx(0.5 * 1.05)
    assert np.allclose(m.body_inertia[scene.object_body], 1.05 * np.array(OBJECT_INERTIA))
    assert np.allclose(m.body_ipos[scene.object_body], 0.0)
    assert np.allclose(m.geom_friction[scene.palm_geoms, 0], 0.5 * 0.9)


def test_palms_touch_the_box_faces_in_the_keyframe(scene):
    data = scene.make_data()
    position, _ = scene.object_pose(data)
    palms, rotations = scene.palm_poses(data)
    assert np.allclose(palms[:, 1] - position[1], [-0.095, 0.095], atol=1e-4)
    assert np.allclose(rotations[:, :, 2], [[0, 1, 0], [0, -1, 0]], atol=1e-3)  # normals inward


def test_mass_matrix_and_bias_match_the_controller_model(scene):
    data = scene.make_data()
    model = HumanoidModel("hoap2_like")
    q = HumanoidModel.q_from_mujoco(data.qpos[scene.robot.qpos])
    mass = pin.crba(model.model, model.data, q)
    mass = np.triu(mass) + np.triu(mass, 1).T
    full = np.zeros((scene.model.nv, scene.model.nv))
    mujoco.mj_fullM(scene.model, data, full)
    assert np.allclose(mass, full[scene.robot.qvel, scene.robot.qvel], atol=1e-12)
    bias = pin.nonLinearEffects(model.model, model.data, q, np.zeros(34))
    assert np.allclose(bias, data.qfrc_bias[scene.robot.qvel], atol=1e-10)


def test_bad_config_is_refused():
    with pytest.raises(ShakeSceneError, match="palm_friction must be a positive finite number"):
        ShakeSceneConfig(palm_friction=0.0)


def test_palm_contacts_use_the_palm_contact_parameters():
    """MuJoCo mixes the solref/solimp of two geoms of equal priority (solmix): the palm–box
    contacts once ran at solref (0.012, 1), the mean of the palm's and the box's default, not the
    documented palm values: contact damping b ≈ 172 /s, and the box crept J̇q̇/b ≈ 8 mm/s under
    the x shake (11.6 mm over the run)."""
    from coop_envs.dualarm.episode import EpisodeConfig, ShakeEpisode

    episode = ShakeEpisode(EpisodeConfig(seed=None, squeeze=10.0))
    for _ in range(25):  # 50 ms of squeezing: the plates press on the faces
        episode.period()
    config, scene, data = episode.config.scene, episode.scene, episode.data
    palm_contacts = [
        data.contact[i]
        for i in range(data.ncon)
        if scene.object_geom in (data.contact[i].geom1, data.contact[i].geom2)
        and set(scene.palm_geoms) & {data.contact[i].geom1, data.contact[i].geom2}
    ]
    assert len(palm_contacts) >= 8  # the plate's corners on each side
    for contact in palm_contacts:
        # the contact's damping b sets the creep J̇q̇/b (docs/dualarm.md "Slip"): at 1/timestep
        assert data.efc_KBIP[contact.efc_address, 1] >= 0.95 / config.timestep
        assert np.allclose(contact.solref, config.palm_solref)
        assert np.allclose(contact.solimp, config.palm_solimp)
        assert contact.dim == 3
        assert contact.friction[0] == pytest.approx(config.palm_friction)
