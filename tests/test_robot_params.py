"""Tests of coop_envs.robot.params: figures of docs/design.md, validation, mirrored postures."""

import math
from dataclasses import replace

import numpy as np
import pytest

from coop_envs.robot import constants as C
from coop_envs.robot.params import HOAP2_PARAMS, HRP2_PARAMS, InvalidParamsError, box_inertia


def test_hrp2_mass_matches_the_figures():
    # docs/design.md: waist 15.0, chest 12.3, head 1.4, per leg 8.1 (sum of the parts 8.15),
    # per arm 5.6 (sum of the parts 5.5)
    p = HRP2_PARAMS
    assert p.mass_waist == 15.0
    assert p.mass_chest_yaw + p.mass_chest == pytest.approx(12.3)
    assert 55.0 <= p.total_mass <= 60.0


def test_hoap2_mass_matches_the_figures():
    assert HOAP2_PARAMS.total_mass == pytest.approx(7.17)
    assert HOAP2_PARAMS.thigh_length == 0.100
    assert HOAP2_PARAMS.sole_length == 0.094


def test_box_inertia_of_a_cube():
    np.testing.assert_allclose(box_inertia(6.0, (1.0, 1.0, 1.0)), [1.0, 1.0, 1.0])
    np.testing.assert_allclose(box_inertia(12.0, (1.0, 2.0, 3.0)), [13.0, 10.0, 5.0])


def test_half_sitting_is_mirrored_and_keeps_the_soles_flat():
    q = HRP2_PARAMS.half_sitting()
    assert q.shape == (C.NUM_ACTUATED,)
    right = dict(zip(C.ACTUATED_JOINTS, q, strict=True))
    np.testing.assert_allclose(q[:6], np.radians([0, 0, -26, 50, -24, 0]))
    # hip pitch + knee + ankle pitch = 0: the sole stays parallel to the floor
    assert right["right_hip_pitch"] + right["right_knee"] + right[
        "right_ankle_pitch"
    ] == pytest.approx(0)
    assert right["left_shoulder_roll"] == -right["right_shoulder_roll"]
    assert right["left_shoulder_pitch"] == right["right_shoulder_pitch"]


def test_non_positive_mass_is_rejected():
    with pytest.raises(InvalidParamsError, match=r"^mass_thigh must be > 0 \[kg\], got 0.0$"):
        replace(HRP2_PARAMS, mass_thigh=0.0)


def test_posture_outside_the_range_is_rejected():
    bad = (*HRP2_PARAMS.half_sitting_leg[:3], math.radians(160), *HRP2_PARAMS.half_sitting_leg[4:])
    with pytest.raises(
        InvalidParamsError,
        match=r"^half_sitting_leg\[3\] = 2.7925 rad is outside leg_range\[3\] = "
        r"\(-0.0349, 2.6180\)$",
    ):
        replace(HRP2_PARAMS, half_sitting_leg=bad)


def test_wrong_length_of_ranges_is_rejected():
    with pytest.raises(
        InvalidParamsError,
        match=r"^chest_range and half_sitting_chest must have 2 entries, got 1 and 2$",
    ):
        replace(HRP2_PARAMS, chest_range=HRP2_PARAMS.chest_range[:1])


def test_ft_height_must_lie_in_the_foot():
    with pytest.raises(InvalidParamsError, match=r"^ft_height must lie between the sole top"):
        replace(HRP2_PARAMS, ft_height=0.2)
