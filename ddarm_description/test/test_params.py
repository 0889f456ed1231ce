"""Parameter-set loading and validation: every bad input is one error naming file and field."""
import copy
from pathlib import Path

import pytest
import yaml

from ddarm_description import ParameterError, list_arms, load_arm, load_arm_parameters
from ddarm_description.paths import config_dir


def test_shipped_sets():
    assert set(list_arms()) == {"mit_3dof", "mit_3dof_unbalanced", "kd_type1", "kd_type2", "kd_type3",
                                "prototype1_fivebar", "kd_lab_arm", "kd_lab_arm_2_32", "mit_3dof_unbalanced_friction",
                                "mit_3dof_identified"}


def test_mit_design_targets():
    p = load_arm_parameters("mit_3dof")
    assert p.linkage_mass_kg == pytest.approx(15.0, abs=0.5)     # thesis ch. 8: "≈15 kg"
    l2, l4, l5, l6 = (p.links[f"link{i}"] for i in (2, 4, 5, 6))
    assert (l4.mass_kg, l4.com_m, l4.inertia_kg_m2) == (l5.mass_kg, l5.com_m, l5.inertia_kg_m2)
    assert l2.com_m == 0.0 and l6.com_m == 0.0
    assert [j.motor for j in p.joints] == ["bl35", "bl25", "bl25"]


def test_mit_reach_at_least_0_75_m():
    from ddarm_description.report import max_reach_m, sample_configurations
    arm = load_arm("mit_3dof")
    assert max_reach_m(arm, sample_configurations(arm, 3000)) >= 0.75


def _write(tmp_path: Path, data, name="arm.yaml") -> Path:
    path = tmp_path / name
    path.write_text(yaml.safe_dump(data) if not isinstance(data, str) else data)
    return path


@pytest.fixture
def mit_data():
    return yaml.safe_load((config_dir() / "mit_3dof.yaml").read_text())


def _expect(tmp_path, data, field, match):
    path = _write(tmp_path, data)
    with pytest.raises(ParameterError) as err:
        load_arm(path)
    assert err.value.field == field
    assert str(path) in str(err.value) and match in str(err.value)


def test_unknown_arm_name():
    with pytest.raises(ParameterError, match="unknown arm .mit_4dof.*known:.*kd_type1"):
        load_arm("mit_4dof")


def test_missing_field(tmp_path, mit_data):
    del mit_data["links"]["link2"]["mass_kg"]
    _expect(tmp_path, mit_data, "links.link2.mass_kg", "missing")


def test_negative_mass(tmp_path, mit_data):
    mit_data["links"]["link6"]["mass_kg"] = -1.0
    _expect(tmp_path, mit_data, "links.link6.mass_kg", "must be > 0")


def test_negative_inertia(tmp_path, mit_data):
    mit_data["links"]["link3"]["inertia_kg_m2"] = [0.004, -0.03, 0.028]
    _expect(tmp_path, mit_data, "links.link3.inertia_kg_m2", "must be > 0")


def test_unphysical_inertia(tmp_path, mit_data):
    mit_data["links"]["link3"]["inertia_kg_m2"] = [0.001, 0.5, 0.001]
    _expect(tmp_path, mit_data, "links.link3.inertia_kg_m2", "triangle inequality")


def test_non_numeric_value(tmp_path, mit_data):
    mit_data["links"]["link2"]["length_m"] = "long"
    _expect(tmp_path, mit_data, "links.link2.length_m", "must be a number")


def test_nan_value(tmp_path, mit_data):
    text = yaml.safe_dump(mit_data).replace("com_m: 0.225", "com_m: .nan", 1)
    path = _write(tmp_path, text)
    with pytest.raises(ParameterError, match="must be finite"):
        load_arm(path)


def test_impossible_geometry(tmp_path, mit_data):
    mit_data["links"]["link5"]["length_m"] = 0.40      # coupler != lower arm: no parallelogram
    _expect(tmp_path, mit_data, "links.link5.length_m", "parallelogram")


def test_inverted_joint_limits(tmp_path, mit_data):
    mit_data["joints"]["joint2"]["upper_deg"] = 10.0
    _expect(tmp_path, mit_data, "joints.joint2.upper_deg", "must exceed lower_deg")


def test_unknown_field_and_role(tmp_path, mit_data):
    bad = copy.deepcopy(mit_data)
    bad["links"]["link2"]["colour"] = "red"
    _expect(tmp_path, bad, "links.link2.colour", "unknown field")
    bad = copy.deepcopy(mit_data)
    bad["links"]["link2"]["role"] = "wing"
    _expect(tmp_path, bad, "links.link2.role", "must be one of")


def test_missing_role(tmp_path, mit_data):
    del mit_data["links"]["link6"]
    _expect(tmp_path, mit_data, "links", "role forearm")


def test_wrong_joint_count_and_names(tmp_path, mit_data):
    bad = copy.deepcopy(mit_data)
    del bad["joints"]["joint3"]
    _expect(tmp_path, bad, "joints", "3 joints")
    bad = copy.deepcopy(mit_data)
    bad["joints"] = {"base": bad["joints"]["joint1"], "joint2": bad["joints"]["joint2"],
                     "joint3": bad["joints"]["joint3"]}
    _expect(tmp_path, bad, "joints", "named joint1")


def test_unknown_motor(tmp_path, mit_data):
    mit_data["joints"]["joint2"]["motor"] = "bl99"
    path = _write(tmp_path, mit_data)
    with pytest.raises(ParameterError, match="unknown motor"):
        load_arm(path)


def test_malformed_yaml(tmp_path):
    path = _write(tmp_path, "name: [unclosed\n")
    with pytest.raises(ParameterError, match="malformed YAML") as err:
        load_arm(path)
    assert err.value.field == "<file>"


def test_missing_file(tmp_path):
    with pytest.raises(ParameterError, match="cannot read"):
        load_arm(tmp_path / "nope.yaml")


def test_top_level_not_mapping(tmp_path):
    with pytest.raises(ParameterError, match="top level must be a mapping"):
        load_arm(_write(tmp_path, "- a\n- b\n"))


def test_base_yaw_needs_vertical_plane(tmp_path, mit_data):
    mit_data["plane"] = "horizontal"
    _expect(tmp_path, mit_data, "base_yaw", "vertical plane")


def test_joint_friction_is_zero_in_the_ideal_sets_and_read_when_given(tmp_path, mit_data):
    assert all(j.coulomb_friction_nm == 0.0 and j.viscous_friction_nm_s_per_rad == 0.0
               for j in load_arm_parameters("mit_3dof").joints)
    mit_data["joints"]["joint2"].update(coulomb_friction_nm=1.5, viscous_friction_nm_s_per_rad=0.4)
    path = tmp_path / "friction.yaml"
    path.write_text(yaml.safe_dump(mit_data))
    joint2 = load_arm_parameters(path).joints[1]
    assert (joint2.coulomb_friction_nm, joint2.viscous_friction_nm_s_per_rad) == (1.5, 0.4)


@pytest.mark.parametrize("key, value, message", [
    ("coulomb_friction_nm", -0.1, "must be >= 0"),
    ("viscous_friction_nm_s_per_rad", float("nan"), "must be finite"),
    ("coulomb_friction_nm", float("inf"), "must be finite"),
    ("viscous_friction_nm_s_per_rad", "high", "must be a number"),
])
def test_bad_joint_friction(tmp_path, mit_data, key, value, message):
    mit_data["joints"]["joint1"][key] = value
    _expect(tmp_path, mit_data, f"joints.joint1.{key}", message)


# ---------------------------------------------------------------- fitted sets (issue 14 item 4)
def test_catalogue_overrides_reach_the_arms_drives_and_sensors(tmp_path, mit_data):
    base = load_arm("mit_3dof").catalogue
    mit_data["catalogue_overrides"] = {"sensors": {"isolation_gain_v_per_v": 90.0},
                                       "motors": {"bl25": {"torque_ripple": [
                                           {"per_revolution": 30, "amplitude": 0.07, "phase_rad": 0.4}]}}}
    arm = load_arm(_write(tmp_path, mit_data))
    assert arm.catalogue.sensors.isolation_gain_v_per_v == 90.0
    assert arm.catalogue.sensors.current_sense_v_per_a == pytest.approx(3 * base.sensors.current_sense_v_per_a)
    assert [h.amplitude for h in arm.catalogue.motor("bl25").torque_ripple] == [0.07]
    # everything not overridden is the catalogue's
    assert arm.catalogue.motor("bl35") == base.motor("bl35")
    assert arm.catalogue.sensors.adc_counts_per_v == base.sensors.adc_counts_per_v


@pytest.mark.parametrize("overrides, field, match", [
    ({"sensors": {"isolation_gain": 90.0}}, "catalogue_overrides.sensors.isolation_gain", "no such field"),
    ({"motors": {"bl99": {"poles": 2}}}, "catalogue_overrides.motors.bl99", "no such field"),
    ({"sensors": {"isolation_gain_v_per_v": float("nan")}}, "sensors.isolation_gain_v_per_v", "must be finite"),
    ({"sensors": {"isolation_gain_v_per_v": -1.0}}, "sensors.isolation_gain_v_per_v", "must be > 0"),
    ({"sensors": 3}, "catalogue_overrides.sensors", "must be a mapping"),
])
def test_a_bad_catalogue_override_is_refused_at_load(tmp_path, mit_data, overrides, field, match):
    mit_data["catalogue_overrides"] = overrides
    path = _write(tmp_path, mit_data)
    with pytest.raises(ParameterError) as err:
        load_arm(path)
    assert err.value.field == field and match in str(err.value) and str(path) in str(err.value)


def test_servo_design_factors_load_and_default_to_the_rule(tmp_path, mit_data):
    mit_data["servo_design"] = {"joint2": {"pv_speed_factor": 0.4, "torque_loop_gain_factor": 0.2}}
    p = load_arm_parameters(_write(tmp_path, mit_data))
    assert p.servo_design_of("joint2").pv_speed_factor == 0.4
    assert p.servo_design_of("joint2").pva_pole_ratio_factor == 1.0
    assert p.servo_design_of("joint1") == type(p.servo_design_of("joint2"))()


@pytest.mark.parametrize("design, field, match", [
    ({"joint7": {"pv_speed_factor": 0.4}}, "servo_design.joint7", "unknown joint"),
    ({"joint2": {"pv_speed": 0.4}}, "servo_design.joint2.pv_speed", "unknown field"),
    ({"joint2": {"pv_speed_factor": float("inf")}}, "servo_design.joint2.pv_speed_factor", "must be finite"),
    ({"joint2": {"pv_speed_factor": 0.0}}, "servo_design.joint2.pv_speed_factor", "must be >= 0.01"),
    ({"joint2": {"torque_loop_gain_factor": "low"}}, "servo_design.joint2.torque_loop_gain_factor",
     "must be a number"),
    ({"joint2": {"torque_feedforward": "no"}}, "servo_design.joint2.torque_feedforward", "must be true or false"),
    ({"joint2": {"pv_velocity_feedforward": 0}}, "servo_design.joint2.pv_velocity_feedforward",
     "must be true or false"),
])
def test_a_bad_servo_design_factor_is_refused_at_load(tmp_path, mit_data, design, field, match):
    mit_data["servo_design"] = design
    _expect(tmp_path, mit_data, field, match)


def test_the_identified_set_is_the_ideal_arm_with_only_fitted_values_changed():
    """mit_3dof_identified differs from mit_3dof only where `identify` writes (servo_design,
    catalogue_overrides, provenance, name, description, the two balance errors it fits, the
    forearm's mass centre across and along its axis and the upper arm's along it, and joint 2's dry friction);
    the rest of its mechanism is the ideal one, and each fitted field is the value its provenance
    records."""
    import copy
    ideal = yaml.safe_load((config_dir() / "mit_3dof.yaml").read_text())
    identified = yaml.safe_load((config_dir() / "mit_3dof_identified.yaml").read_text())
    fitted = {"servo_design", "catalogue_overrides", "provenance", "name", "description"}
    record = identified["provenance"]["unknowns"]
    fitted_fields = {("links", "link6", "com_normal_m"): "forearm_balance",
                     ("links", "link6", "com_m"): "forearm_balance_along",
                     ("links", "link2", "com_m"): "upper_arm_balance",
                     ("joints", "joint2", "coulomb_friction_nm"): "joint2_friction"}
    mechanism = copy.deepcopy(identified)
    for (section, name, key), unknown in fitted_fields.items():
        assert mechanism[section][name][key] == record[unknown]["value"]
        mechanism[section][name][key] = ideal[section][name].get(key, 0.0)
        if key not in ideal[section][name]:
            del mechanism[section][name][key]
    assert {k: v for k, v in mechanism.items() if k not in fitted} == {k: v for k, v in ideal.items()
                                                                      if k not in fitted}
    assert set(record) <= {"pv_speed", "pva_base", "pva_arm", "torque_gain", "torque_integral", "ripple", "adc_gain",
                           *fitted_fields.values()}
    assert all({"row", "thesis", "measured", "value", "residual_pct", "converged", "runs"} <= set(r)
               for r in record.values())
