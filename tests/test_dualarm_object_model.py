"""The contact map and the object dynamics (6.91)–(6.92), checked against MuJoCo."""

import mujoco
import numpy as np
import pytest

from coop_envs.dualarm.object_model import ObjectModel, contact_map
from coop_envs.dualarm.scene import OBJECT_INERTIA, OBJECT_MASS, OBJECT_SIZE
from coop_envs.spatial import so3_exp


def _palms(rotation=None):
    rotation = np.eye(3) if rotation is None else rotation
    z = rotation @ np.array([0.0, 1.0, 0.0])
    x = rotation @ np.array([0.0, 0.0, 1.0])
    right = np.column_stack([x, np.cross(z, x), z])
    left = np.column_stack([-x, np.cross(-z, -x), -z])
    positions = np.array([-0.095 * z, 0.095 * z])
    return positions, np.stack([right, left])


def test_the_squeeze_is_an_internal_wrench():
    positions, rotations = _palms(so3_exp([0.1, -0.2, 0.3]))
    squeeze = np.zeros(12)
    squeeze[[2, 8]] = 10.0
    assert np.allclose(contact_map(np.zeros(3), positions, rotations) @ squeeze, 0.0, atol=1e-12)


def test_contact_map_moves_a_force_to_the_com():
    positions, rotations = _palms()
    wrench = np.zeros(12)
    wrench[0] = 2.0  # right palm x = world z: lifts at the palm, offset −0.095 m along y
    net = contact_map(np.zeros(3), positions, rotations) @ wrench
    assert np.allclose(net, [0, 0, 2.0, -0.095 * 2.0, 0, 0])


def test_object_dynamics_match_mujoco_free_flight():
    """Apply F_O = wrench(acc, ω, R) in MuJoCo to a free box: its acceleration must be acc."""
    spec = mujoco.MjSpec()
    body = spec.worldbody.add_body(name="box")
    body.add_freejoint()
    body.explicitinertial = True
    body.ipos = [0, 0, 0]
    body.iquat = [1, 0, 0, 0]
    body.mass = OBJECT_MASS
    body.inertia = list(OBJECT_INERTIA)
    body.add_geom(type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.5 * s for s in OBJECT_SIZE])
    model = spec.compile()
    data = mujoco.MjData(model)
    rotation = so3_exp([0.3, -0.5, 0.2])
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, rotation.ravel())
    data.qpos[3:7] = quat
    omega_world = np.array([1.0, -2.0, 3.0])
    data.qvel[3:] = rotation.T @ omega_world
    acc = np.array([1.0, -0.5, 2.0, 5.0, -3.0, 4.0])
    full = ObjectModel(OBJECT_MASS, OBJECT_INERTIA)
    data.xfrc_applied[1] = full.wrench(acc, omega_world, rotation)
    mujoco.mj_forward(model, data)
    angular = rotation @ data.qacc[3:]
    assert np.allclose(data.qacc[:3], acc[:3], atol=1e-9)
    assert np.allclose(angular, acc[3:], atol=1e-9)


def test_reduced_dynamics_keep_only_the_estimated_mass():
    reduced = ObjectModel(OBJECT_MASS, OBJECT_INERTIA, reduced=True)
    wrench = reduced.wrench(np.array([0, 0, 1.0, 7, 7, 7]), np.ones(3), np.eye(3), mass=0.6)
    assert np.allclose(wrench, [0, 0, 0.6 * (1.0 + 9.81), 0, 0, 0])


def test_bad_object_model_is_refused():
    with pytest.raises(ValueError, match="mass must be a positive number of kg, got 0"):
        ObjectModel(0, OBJECT_INERTIA)
