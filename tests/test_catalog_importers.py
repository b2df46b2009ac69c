"""FAST-UAV catalogue importers and propeller data-file names, against the shared files."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from nrotor.model.components import read_apc_per3
from nrotor.design.catalog import save_catalog, load_catalog
from nrotor.design.importers import (fastuav_table, import_fastuav, import_fastuav_dir,
                                     parse_propeller_file_name, propellers_from_data_files)
from nrotor.io.errors import InputError

DATA = Path(__file__).resolve().parents[2] / "shared" / "data"
FASTUAV = DATA / "catalogs" / "fastuav"
RPM = 2 * math.pi / 60


@pytest.fixture(scope="module")
def tables():
    return import_fastuav_dir(FASTUAV)


def test_row_counts_match_the_data_readme(tables):
    # shared/data/README.md: 204 motors, 497 batteries, 74 ESCs, 52 APC multirotor propellers
    assert {k: len(v) for k, v in tables.items()} == {"motors": 204, "batteries": 497, "escs": 74,
                                                      "propellers": 52}
    for df in tables.values():
        assert df.id.is_unique


def test_motor_values_read_by_hand(tables):
    m = tables["motors"].set_index("id")
    # motors.csv line 2: AXI;AXI 2203/RACE GOLD LINE;2300;...;14;0.55;0.22;18.5;9;3;11.1;...
    r = m.loc["M1"]
    assert r["name"] == "AXI 2203/RACE GOLD LINE" and r.manufacturer == "AXI"
    assert r.kv_rad_per_s_per_v == pytest.approx(2300 * RPM, rel=1e-15)
    assert (r.no_load_current_a, r.resistance_ohm, r.max_current_a, r.poles) == (0.55, 0.22, 9.0, 14)
    assert r.mass_kg == pytest.approx(0.0185, rel=1e-15) and r.nominal_voltage_v == 11.1
    assert r.no_load_voltage_v == 10.0 and r.estimated == "no_load_voltage"
    # line 81 (data row 80): ?Scorpion SII-4020-420KV;420;...;0.91;0.032;288;70 -- leading '?' dropped
    s = m.loc["M80"]
    assert s["name"] == "Scorpion SII-4020-420KV"
    assert (s.no_load_current_a, s.resistance_ohm, s.mass_kg, s.max_current_a) == pytest.approx(
        (0.91, 0.032, 0.288, 70.0))
    # line 188 (data row 187): maxon EC 45 (diameter 45 mm in the name), 827 rpm/V, 1.53 A, 0.0266 ohm, 850 g
    e = m.loc["M187"]
    assert e.diameter_m == pytest.approx(0.045) and e["name"].startswith("EC 45 Ø45 mm")
    assert (e.no_load_current_a, e.resistance_ohm, e.mass_kg) == pytest.approx((1.53, 0.0266, 0.85))
    # only names stating a diameter give one
    assert m.diameter_m.notna().sum() == m["name"].str.contains("Ø").sum()


def test_motor_torque_limit_is_kt_times_current(tables):
    # independent consistency check of the mapping: FAST-UAV's Tmax = Kt Imax with Kt = 1/Kv (SI)
    m = tables["motors"]
    kt = 1.0 / m.kv_rad_per_s_per_v
    # the file prints Kt rounded to 3 significant digits: 0.5 % covers that rounding
    np.testing.assert_allclose(m.max_torque_n_m, kt * m.max_current_a, rtol=5e-3)


def test_battery_values_read_by_hand(tables):
    b = tables["batteries"].set_index("id")
    # line 4: 25;ProLiteX;TP500-2SPX25J;7.4;500;25;50;...;0.03;...  (n_series column says 1)
    r = b.loc["B3"]
    assert (r["name"], r.voltage_v, r.max_discharge_c, r.burst_discharge_c) == ("TP500-2SPX25J", 7.4, 25.0, 50.0)
    assert r.capacity_c == pytest.approx(500 * 3.6) and r.mass_kg == pytest.approx(0.03)
    assert r.cells == 2 and r.notes == "FAST-UAV index 25"
    # line 101: TP4000-2SPX25 14.8 V 36000 mAh 2.808 kg: 4 cells (the file's n_series = 2 counts 2S modules)
    r = b.loc["B100"]
    assert (r.voltage_v, r.cells, r.mass_kg) == (14.8, 4, 2.808)
    # every pack is a whole number of 3.7 V cells
    np.testing.assert_allclose(b.voltage_v / b.cells, 3.7, rtol=1e-12)


def test_esc_and_propeller_values_read_by_hand(tables):
    e = tables["escs"].set_index("id")
    # line 2: JIVE;Jive 80+ LV ;80;84;22.2;1776 ; line 75: TURNIGY;Turnigy Trust 45 ;45;69;22.2;999
    assert tuple(e.loc["E1", ["max_current_a", "mass_kg", "max_voltage_v", "max_power_w"]]) == pytest.approx(
        (80, 0.084, 22.2, 1776))
    assert e.loc["E74", "name"] == "Turnigy Trust 45" and e.loc["E74", "max_current_a"] == 45
    p = tables["propellers"].set_index("id")
    # line 29: 10x4.5MR;LP10045MR;...;10;4.5;...;15;...;0.1102;0.0428
    r = p.loc["LP10045MR"]
    assert r.diameter_m == pytest.approx(0.254) and r.pitch_m == pytest.approx(4.5 * 0.0254)
    assert (r.mass_kg, r.ct_static, r.cp_static, r.blades) == pytest.approx((0.015, 0.1102, 0.0428, 2))
    assert r.manufacturer == "APC" and r.estimated == "blades"


def test_fastuav_static_coefficients_agree_with_apc_per3_files(tables):
    # independent data: the APC PER3 file of the same propeller, J = 0 row of its 2000 rpm block
    p = tables["propellers"].set_index("name")
    for stem, name in [("PER3_10x45MR.dat", "10x4.5MR"), ("PER3_12x45MR.dat", "12x4.5MR")]:
        t = read_apc_per3(DATA / "propellers" / "apc_per3" / stem)
        ct, cp = t.ct_cp(2000.0, 0.0)
        # both come from APC's tables printed to 4 digits: agreement to rounding (5e-4 absolute)
        assert float(ct) == pytest.approx(p.loc[name, "ct_static"], abs=5e-4)
        assert float(cp) == pytest.approx(p.loc[name, "cp_static"], abs=5e-4)


def test_imported_catalogue_saves_as_nrotor_csv_and_loads_back(tables, tmp_path):
    out = tmp_path / "motors.csv"
    save_catalog(tables["motors"], out, "motors")
    back = load_catalog(out, "motors")
    assert len(back) == 204
    np.testing.assert_allclose(back.resistance_ohm, tables["motors"].resistance_ohm, rtol=1e-11)


def test_bad_fastuav_rows_name_the_fastuav_column(tmp_path):
    p = tmp_path / "escs.csv"
    p.write_text("TYPE;Model;I_max_A;Mass_g;V_max_V;Power_max_W\nA;a;80;84;22.2;1776\nB;b;70;-3;22.2;999\n")
    with pytest.raises(InputError) as exc:
        import_fastuav(p, "escs")
    assert exc.value.file == str(p)
    assert exc.value.field == "row 2 (line 3), column mass_g (FAST-UAV column Mass_g)"
    assert exc.value.rule == "must be > 0" and exc.value.value == "-3"


def test_wrong_file_for_kind_and_bad_kind(tmp_path):
    with pytest.raises(InputError) as exc:
        fastuav_table(FASTUAV / "escs.csv", "motors")
    assert exc.value.field == "header, column Kv_rpm_v"
    with pytest.raises(InputError, match="FAST-UAV kind"):
        fastuav_table(FASTUAV / "escs.csv", "groups")
    with pytest.raises(InputError, match="file not found"):
        import_fastuav(tmp_path / "none.csv", "escs")


# ----------------------------------------------------------------------------- propeller data files
@pytest.mark.parametrize("name,title,expected", [
    ("apce_11x5.5_static_kt0467.txt", None, ("apce", 11.0, 5.5, 2)),
    ("da4022_9x6.75_3b_static_0749md.txt", None, ("da4022", 9.0, 6.75, 3)),
    ("da4052_5x3.75_4b_static_1214rd.txt", None, ("da4052", 5.0, 3.75, 4)),
    ("gwsdd_5x4.3_spec2_static_0420rd.txt", None, ("gwsdd", 5.0, 4.3, 2)),
    # millimetre names: 140 mm / 25.4 = 5.5118 in, 45 mm = 1.7717 in
    ("vp_140x45_static_0590rd.txt", None, ("vp", 5.5118, 1.7717, 2)),
    ("PER3_95x5MR.dat", "9.5x5MR", ("apcmr", 9.5, 5.0, 2)),
])
def test_propeller_file_names(name, title, expected):
    p = parse_propeller_file_name(name, title)
    assert (p.family, p.diameter_in, p.pitch_in, p.blades) == expected


def test_names_without_inch_pitch_are_not_parsed():
    assert parse_propeller_file_name("nr640_5_15deg_static_0650rb.txt") is None
    assert parse_propeller_file_name("pl_triturbo_static_0566rd.txt") is None


def test_propeller_table_from_the_shared_data_files():
    df = propellers_from_data_files(DATA / "propellers")
    n_uiuc = len(list((DATA / "propellers" / "uiuc_static").glob("*.txt")))
    n_apc = len(list((DATA / "propellers" / "apc_per3").glob("*.dat")))
    assert (n_uiuc, n_apc) == (207, 17)     # shared/data/README.md
    # 14 UIUC files give no D x P in inches (cfnq_45*, nr640_*deg*, pl_triturbo, union_u80)
    assert len(df.attrs["skipped"]) == 14 and len(df) == n_uiuc + n_apc - 14
    r = df.set_index("id").loc["PER3_10x45MR"]
    assert r.diameter_m == pytest.approx(0.254) and r.pitch_m == pytest.approx(0.1143)
    assert Path(r.data_file).name == "PER3_10x45MR.dat"
