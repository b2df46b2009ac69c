"""Study files: schema, SI conversion, and one clear InputError per broken rule (file, field, value, rule)."""

from pathlib import Path

import pytest

from nrotor.design.study import load_study, study_from_dict
from nrotor.io.errors import InputError

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"

BASE = """
[layout]
kind = "star_with_centre_pair"
n_outer = 4
groups = [1, 1, 1, 1, 2, 2]
[mass]
targets_kg = [10, 12]
[doc]
recovery_times_s = [0.05, 0.1]
"""


def _write(tmp_path, text, name="s.toml"):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_base_study_defaults_and_si(tmp_path):
    s = load_study(_write(tmp_path, BASE + "[size]\nmax_diameter_mm = 1200\n[constraints]\n"
                                           "min_hover_endurance_s = 1200\n"))
    assert s.n_rotors == 6 and s.n_groups == 2 and s.rotor_groups == (0, 0, 0, 0, 1, 1)
    assert s.masses_kg == (10.0, 12.0) and s.recovery_times_s == (0.05, 0.1)
    assert s.max_diameter_m == pytest.approx(1.2, rel=1e-15)      # mm -> m, exact to rounding
    assert s.min_hover_endurance_min == pytest.approx(20.0, rel=1e-15)   # 1200 s = 20 min
    assert s.steps is None and s.trim == "least_squares" and s.diameter_of == "hubs"
    assert s.air_density_kg_per_m3 == 1.293          # seed 002 §III.B.1 default
    assert s.arm_length_m is None                # "max"


def test_examples_load():
    hexa = load_study(EXAMPLES / "coaxial_hexacopter_study.toml")
    assert hexa.masses_kg == (10.0, 12.0, 15.0, 17.0, 20.0) and hexa.recovery_times_s == (0.05, 0.1, 0.5)
    assert hexa.sensitivity_designs == ((118, 244), (126, 206), (307, 223))
    quad = load_study(EXAMPLES / "quadcopter_table4_study.toml")
    assert quad.mode == "list" and quad.designs == ((296,), (293,), (280,), (274,), (298,))
    assert quad.min_hover_endurance_min == 20.0


def test_fingerprint_ignores_reporting_fields_only():
    a = study_from_dict({"layout": {"kind": "star", "n_outer": 4}, "mass": {"targets_kg": [2.0]},
                         "doc": {"recovery_times_s": [0.1]}})
    b = study_from_dict({"layout": {"kind": "star", "n_outer": 4}, "mass": {"targets_kg": [2.0]},
                         "doc": {"recovery_times_s": [0.1]}, "objectives": {"top_k": 3},
                         "study": {"name": "other"}})
    c = study_from_dict({"layout": {"kind": "star", "n_outer": 4}, "mass": {"targets_kg": [2.5]},
                         "doc": {"recovery_times_s": [0.1]}})
    assert a.fingerprint() == b.fingerprint() != c.fingerprint()


@pytest.mark.parametrize("patch, field, rule", [
    ("[layout]\nkind = \"hexa\"\nn_outer = 4\n", "layout.kind", "must be one of"),
    ("[layout]\nkind = \"star\"\nn_outer = 2\n", "layout.n_outer", "must be >= 3"),
    ("[layout]\nkind = \"star\"\nn_outer = 4\ngroups = [1, 1, 1]\n", "layout.groups", "list of 4"),
    ("[layout]\nkind = \"star\"\nn_outer = 4\ngroups = [1, 3, 1, 3]\n", "layout.groups", "without gaps"),
    ("[layout]\nkind = \"coaxial_star\"\nn_outer = 4\n", "layout.n_outer", "write n_arms"),
    ("[layout]\nkind = \"star\"\nn_outer = 4\ncolour = 1\n", "layout.colour", "unknown field"),
])
def test_layout_errors(tmp_path, patch, field, rule):
    text = patch + "[mass]\ntargets_kg = [1.0]\n[doc]\nrecovery_times_s = [0.1]\n"
    with pytest.raises(InputError) as e:
        load_study(_write(tmp_path, text))
    assert e.value.file.endswith("s.toml") and e.value.field == field and rule in e.value.rule


@pytest.mark.parametrize("extra, field, rule", [
    ("[size]\nmax_diameter = 1.5\n", "size.max_diameter", "missing unit"),
    ("[size]\nmax_diameter_m = -1\n", "size.max_diameter_m", "must be > 0"),
    ("[size]\ndiameter_of = \"rims\"\n", "size.diameter_of", "must be one of"),
    ("[size]\narm_length_m = 0.9\n", "size.arm_length_m", "exceeds max_diameter"),
    ("[size]\narm_length = \"long\"\n", "size.arm_length", "must be \"max\""),
    ("[inertia]\nmodel = \"given\"\n", "inertia.inertia_kg_m2", "required"),
    ("[inertia]\nmodel = \"given\"\ninertia_kg_m2 = [1, 1, -2]\n", "inertia.inertia_kg_m2", "> 0"),
    ("[catalogue]\ngroups = \"nothere.csv\"\n", "catalogue.groups", "not found"),
    ("[catalogue]\nids = [1, 2.5]\n", "catalogue.ids", "whole"),
    ("[catalogue]\nids_3 = [1]\n", "catalogue.ids_3", "only 2 propulsor group"),
    ("[search]\nmode = \"list\"\ndesigns = [[1]]\n", "search.designs", "2 positive group ID"),
    ("[search]\ndesigns = [[1, 2]]\n", "search.designs", "only used with mode"),
    ("[doc]\nsteps = 80\n", "doc.steps", "<= 50"),
    ("[constraints]\nmax_hover_throttle = 1.2\n", "constraints.max_hover_throttle", "<= 1.0"),
    ("[objectives]\nprimary = \"speed\"\n", "objectives.primary", "must be one of"),
    ("[constraints]\nmotor_current = \"peak\"\n", "constraints.motor_current", "full_throttle"),
    ("[constraints]\nmin_thrust_to_weight = -1\n", "constraints.min_thrust_to_weight", "> 0"),
    ("[constraints]\nmin_doc = 0.1\nmin_doc_scaled = 1.0\n", "constraints.min_doc_scaled", "not both"),
    ("[inertia]\nmodel = \"given\"\ninertia_kg_m2 = [1, 1, 3]\n", "inertia.inertia_kg_m2", "triangle"),
    ("[catalogue]\nmotors = \"bundled\"\n", "catalogue.propellers", "all four"),
    ("[catalogue]\npropeller_model = \"table\"\n", "catalogue.propeller_model", "needs part catalogues"),
    ("[objectives]\npareto = [\"doc\", \"speed\"]\n", "objectives.pareto", "two or more distinct"),
    ("[sensitivity]\ntrims = [\"level\"]\n", "sensitivity.trims", "must be a list of"),
])
def test_field_errors(tmp_path, extra, field, rule):
    text = BASE
    if extra.startswith("[doc]"):
        text = text.replace("[doc]\nrecovery_times_s = [0.05, 0.1]\n", extra + "recovery_times_s = [0.05]\n")
        extra = ""
    with pytest.raises(InputError) as e:
        load_study(_write(tmp_path, text + extra))
    assert e.value.field == field and rule in e.value.rule, str(e.value)
    assert "s.toml" in str(e.value)       # the message names the file


def test_mass_and_time_errors(tmp_path):
    with pytest.raises(InputError, match=r"mass.targets_kg = -3: every target mass must be finite and > 0"):
        load_study(_write(tmp_path, BASE.replace("[10, 12]", "[10, -3]")))
    with pytest.raises(InputError, match="not both"):
        load_study(_write(tmp_path, BASE.replace("targets_kg = [10, 12]",
                                                 "targets_kg = [10]\nfrom_parts = true\nframe_kg = 2")))
    with pytest.raises(InputError, match="distinct"):
        load_study(_write(tmp_path, BASE.replace("[0.05, 0.1]", "[0.05, 0.05]")))
    with pytest.raises(InputError, match=r"doc: required table is missing"):
        load_study(_write(tmp_path, BASE.split("[doc]")[0]))


def test_file_errors(tmp_path):
    with pytest.raises(InputError, match="study file not found"):
        load_study(tmp_path / "missing.toml")
    with pytest.raises(InputError, match="not valid TOML"):
        load_study(_write(tmp_path, "[layout\nkind = 1"))
