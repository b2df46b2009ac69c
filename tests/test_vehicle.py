"""Vehicle geometry, parts-based inertia and file validation."""

import math

import numpy as np
import pytest

from nrotor import InputError, Vehicle
from nrotor.model.vehicle import Part, load_vehicle, mass_properties, star_rotors, \
    star_with_centre_pair_rotors


def test_star_positions_and_spins_follow_seed000_numbering():
    # seed 000 §3: rotor 1 on +x, numbered clockwise seen from above, odd rotors clockwise.
    # Body frame y is right, so "clockwise from above" puts rotor 2 at +y for n = 4.
    r = star_rotors(6, 1.0)
    az = [math.degrees(x.azimuth_rad) for x in r]
    assert np.allclose(az, [0, 60, 120, 180, -120, -60])
    assert [x.spin for x in r] == [-1, 1, -1, 1, -1, 1]


def test_parts_inertia_point_masses_and_rods_closed_form():
    # Quad, arm l = 0.5: four 0.1 kg point motors at the hubs and four 0.2 kg rods,
    # plus a 1 kg central point.  About x: motors on the y axis contribute 2 * 0.1 * l^2,
    # rods along y contribute 2 * (0.2 l^2 / 3) (rod about its end: m L^2 / 3).
    l = 0.5
    rotors = star_rotors(4, l)
    parts = [Part("motor", 0.1, placement="each_rotor"), Part("arm", 0.2, "rod", placement="each_arm"),
             Part("core", 1.0)]
    mp = mass_properties(parts, rotors)
    assert mp.mass_kg == pytest.approx(1.0 + 4 * 0.3)
    ixx = 2 * 0.1 * l**2 + 2 * 0.2 * l**2 / 3
    assert mp.inertia_kg_m2[0, 0] == pytest.approx(ixx, rel=1e-12)
    assert mp.inertia_kg_m2[2, 2] == pytest.approx(2 * ixx, rel=1e-12)  # perpendicular-axis theorem
    assert np.allclose(mp.com_m, 0)


def test_box_and_cylinder_inertia():
    mp = mass_properties([Part("b", 2.0, "box", (0.3, 0.2, 0.1))], [])
    assert mp.diagonal == pytest.approx((2 * (0.04 + 0.01) / 12, 2 * (0.09 + 0.01) / 12,
                                         2 * (0.09 + 0.04) / 12))
    mp = mass_properties([Part("c", 1.0, "cylinder", (0.1, 0.4))], [])
    assert mp.diagonal == pytest.approx(((3 * 0.01 + 0.16) / 12, (3 * 0.01 + 0.16) / 12, 0.005))


def test_centre_pair_layout_has_coaxial_rotors_of_opposite_spin():
    r = star_with_centre_pair_rotors(4, 0.6, spacing_m=0.1)
    assert len(r) == 6
    assert r[4].arm_length_m == 0 and r[5].arm_length_m == 0
    assert r[4].spin == -r[5].spin


@pytest.mark.parametrize("n", [3, 5, 2])
def test_star_rejects_odd_or_small_n(n):
    with pytest.raises(InputError, match="even number of rotors >= 4"):
        Vehicle.star(n, 0.3, 1.0, [0.01, 0.01, 0.02])


def _write(tmp_path, text):
    p = tmp_path / "v.toml"
    p.write_text(text)
    return p


def test_file_errors_name_file_field_value_rule(tmp_path):
    p = _write(tmp_path, """
[frame]
layout = "star"
n_rotors = 4
arm_length_m = 0.1
[rotor]
radius_m = 0.126
[mass]
total_kg = 1.0
[inertia]
ixx_kg_m2 = 0.01
iyy_kg_m2 = 0.01
izz_kg_m2 = 0.02
""")
    with pytest.raises(InputError) as e:
        load_vehicle(p)
    msg = str(e.value)
    # 0.126 / sin(pi/4) = 0.1782 m
    assert str(p) in msg and "frame.arm_length_m = 0.1" in msg and "0.1782" in msg


def test_missing_unit_and_negative_mass(tmp_path):
    p = _write(tmp_path, '[frame]\nlayout = "star"\nn_rotors = 4\narm_length = 0.3\n')
    with pytest.raises(InputError, match="frame.arm_length = 0.3: missing unit"):
        load_vehicle(p)
    p = _write(tmp_path, '[frame]\nlayout = "star"\nn_rotors = 4\narm_length_m = 0.3\n'
                         '[[parts]]\nname = "x"\nmass_kg = -1\n')
    with pytest.raises(InputError, match=r"parts\[0\].mass_kg = -1: must be >= 0"):
        load_vehicle(p)


def test_custom_layout_overlap_detected(tmp_path):
    p = _write(tmp_path, """
[frame]
layout = "custom"
[[frame.rotors]]
position_m = [0.1, 0, 0]
spin = "cw"
[[frame.rotors]]
position_m = [-0.1, 0, 0]
spin = "ccw"
[propeller]
diameter_in = 10
[mass]
total_kg = 1
[inertia]
ixx_kg_m2 = 0.01
iyy_kg_m2 = 0.01
izz_kg_m2 = 0.02
""")
    with pytest.raises(InputError, match="rotors 1 and 2 overlap"):
        load_vehicle(p)


def test_grams_and_mm_are_converted_once(tmp_path):
    p = _write(tmp_path, """
[frame]
layout = "star"
n_rotors = 6
arm_length_mm = 400
[[parts]]
name = "core"
mass_g = 1500
shape = "sphere"
size_m = [0.1]
""")
    v = load_vehicle(p)
    assert v.arm_length_m == pytest.approx(0.4)
    assert v.mass_kg == pytest.approx(1.5)
    assert v.inertia_kg_m2[0, 0] == pytest.approx(0.4 * 1.5 * 0.01)


def test_bad_toml_is_reported(tmp_path):
    p = _write(tmp_path, "[frame\n")
    with pytest.raises(InputError, match="not valid TOML"):
        load_vehicle(p)
