"""Tests of how CarryConfig composes the symmetry-type law's configuration: changes merged onto
the team default, nothing dropped, nothing the team sets overridden silently."""

import pickle

import pytest

from coop_envs.controllers.carry import FOUR_ROBOT_LABEL_GAIN_SCALE, CarryConfig
from coop_envs.controllers.symmetry import SymmetryConfig


def test_no_changes_is_the_team_default():
    for n in (2, 4):
        assert CarryConfig(symmetry={}).symmetry_for(n) == CarryConfig().symmetry_for(n)


def test_changes_merge_onto_the_team_default_without_dropping_it():
    config = CarryConfig(symmetry={"force_gain": 1e-6, "stick_tips": "measured"})
    two, four = config.symmetry_for(2), config.symmetry_for(4)
    for team in (two, four):
        assert team.force_gain == 1e-6 and team.stick_tips == "measured"
        assert team.object_feedback_gain == 0.02  # the team's, kept
    assert two.wrench_filter == 0.0 and not two.label_gain_scale
    assert four.wrench_filter == 0.01 and four.label_gain_scale == FOUR_ROBOT_LABEL_GAIN_SCALE


def test_a_changed_field_replaces_the_defaults_whole_value():
    # mapping fields are replaced, not merged label by label
    four = CarryConfig(symmetry={"label_gain_scale": {"AB": 2.0}}).symmetry_for(4)
    assert four.label_gain_scale == {"AB": 2.0}
    assert CarryConfig(symmetry={"object_feedback_gain": 0.0}).symmetry_for(2) == SymmetryConfig()


def test_the_changes_are_copied_and_survive_the_envs_rebuild_and_pickling():
    changes = {"force_gain": 1e-6}
    config = CarryConfig(symmetry=changes)
    changes["force_gain"] = 5.0
    assert config.symmetry == {"force_gain": 1e-6}
    rebuilt = CarryConfig(**config.__dict__)  # as coop_envs.envs.core does
    assert rebuilt.symmetry_for(4) == config.symmetry_for(4)
    assert pickle.loads(pickle.dumps(config)) == config


def test_a_whole_symmetry_config_is_refused():
    with pytest.raises(
        TypeError,
        match=r"CarryConfig.symmetry takes the SymmetryConfig fields to change, as a mapping "
        r"merged onto the team default \(CarryConfig.symmetry_for\), e.g. "
        r"symmetry=\{'force_gain': 1e-6\}; a whole SymmetryConfig would replace the team's "
        r"object_feedback_gain and four-humanoid gains",
    ):
        CarryConfig(symmetry=SymmetryConfig(force_gain=1e-6))
    with pytest.raises(TypeError, match=r"mapping of SymmetryConfig field changes or None"):
        CarryConfig(symmetry=[("force_gain", 1e-6)])


def test_bad_changes_fail_when_the_config_is_made():
    with pytest.raises(
        ValueError, match=r"CarryConfig.symmetry names no SymmetryConfig fields \['gain'\]"
    ):
        CarryConfig(symmetry={"gain": 1.0})
    with pytest.raises(
        ValueError,
        match=r"CarryConfig.symmetry cannot set 'force_control': controller \('position_only' is "
        r"S = 0\) sets it",
    ):
        CarryConfig(symmetry={"force_control": False})
    with pytest.raises(
        ValueError, match=r"CarryConfig.symmetry cannot set 'period': the control period"
    ):
        CarryConfig(symmetry={"period": 0.01})
    with pytest.raises(ValueError, match=r"SymmetryConfig.position_gain must lie in \(0, 1\]"):
        CarryConfig(symmetry={"position_gain": 2.0})
