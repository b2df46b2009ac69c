"""nrotor's catalogue CSV schema: validation, SI conversion, save/load, converters to component models."""

from __future__ import annotations

import io
import math

import numpy as np
import pandas as pd
import pytest

from nrotor.design.catalog import (SCHEMAS, battery_from_row, default_groups, esc_from_row,
                                   from_file_table, group_components, load_catalog, motor_from_row,
                                   propeller_from_row, read_catalog, save_catalog, to_file_table)
from nrotor.io.errors import InputError

RPM = 2 * math.pi / 60

MOTORS = """id,name,kv_rpm_per_v,no_load_current_a,no_load_voltage_v,resistance_mohm,mass_g,diameter_mm,max_current_a
m1,ref quad motor,890,0.5,10,101,56,28,19
m2,big,100,1.4,10,95,400,86.8,40
"""


def _write(tmp_path, text, name="cat.csv"):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_motor_file_is_converted_to_si_once(tmp_path):
    df = load_catalog(_write(tmp_path, MOTORS), "motors")
    # hand conversions: 890 rpm/V * 2 pi / 60 = 93.200 (rad/s)/V; 101 mohm = 0.101 ohm; 56 g; 28 mm
    assert df.kv_rad_per_s_per_v.tolist() == pytest.approx([890 * RPM, 100 * RPM], rel=1e-15)
    assert df.resistance_ohm.tolist() == pytest.approx([0.101, 0.095], rel=1e-15)
    assert df.mass_kg.tolist() == pytest.approx([0.056, 0.4], rel=1e-15)
    assert df.diameter_m.tolist() == pytest.approx([0.028, 0.0868], rel=1e-15)
    assert df.id.tolist() == ["m1", "m2"]
    assert df.attrs["kind"] == "motors" and df.attrs["file"].endswith("cat.csv")
    # absent optional columns are present, NaN ("not given"), defaults where the schema has one
    assert df.max_torque_n_m.isna().all()
    assert (df.no_load_voltage_v == 10.0).all()


def test_any_unit_of_the_family_gives_the_same_si_values(tmp_path):
    a = load_catalog(_write(tmp_path, "id,voltage_v,capacity_mah,mass_g\nb,11.1,5000,400\n", "a.csv"),
                     "batteries")
    b = load_catalog(_write(tmp_path, "id,voltage_v,capacity_ah,mass_kg\nb,11.1,5,0.4\n", "b.csv"),
                     "batteries")
    # 5000 mAh = 5 Ah = 5 * 3600 C = 18000 C
    assert a.capacity_c[0] == pytest.approx(18000.0, rel=1e-15)
    assert b.capacity_c[0] == pytest.approx(18000.0, rel=1e-15)
    assert a.mass_kg[0] == pytest.approx(b.mass_kg[0], rel=1e-15)


@pytest.mark.parametrize("kind,text", [
    ("propellers", "id,diameter_in,pitch_in\np,10,4.5\n"),
    ("escs", "id,max_current_a,resistance_mohm\ne,19,8\n"),
    ("batteries", "id,voltage_v,cells,capacity_mah,mass_g,usable_fraction\nb,12,3,5000,400,0.8\n"),
    ("groups", "id,kv_rpm_per_v,battery_voltage_v,motor_diameter_mm,motor_mass_g,no_load_current_a,"
               "resistance_mohm,prop_diameter_in,prop_pitch_in,prop_blades\n1,2400,7.4,23,16,0.7,230,5,3,2\n"),
])
def test_minimal_file_of_each_kind_loads(tmp_path, kind, text):
    df = load_catalog(_write(tmp_path, text), kind)
    assert len(df) == 1
    assert set(c.si for c in SCHEMAS[kind].columns) == set(df.columns)


def test_prop_blades_default_and_integer_columns(tmp_path):
    df = load_catalog(_write(tmp_path, "id,diameter_in,pitch_in\np,10,4.5\n"), "propellers")
    assert df.blades.tolist() == [2] and df.blades.dtype == np.int64
    assert df.diameter_m[0] == pytest.approx(0.254, rel=1e-15)   # 10 in = 0.254 m


HEAD = "id,kv_rpm_per_v,no_load_current_a,resistance_mohm,mass_g"


@pytest.mark.parametrize("text,field,rule,value", [
    # header problems
    ("id,kv_rpm_per_v,no_load_current_a,mass_g\nm,1,1,1\n", "header, column resistance_mohm",
     "required column is missing", None),
    (HEAD + ",colour\nm,1,0.1,1,1,red\n", "header, column colour", "unknown column", None),
    (HEAD + ",diameter_furlong\nm,1,0.1,1,1,3\n", "header, column diameter_furlong",
     "unit 'furlong' not known for diameter", None),
    ("id,kv,no_load_current_a,resistance_mohm,mass_g\nm,1,0.1,1,1\n", "header, column kv",
     "missing unit: write kv_rpm_per_v", None),
    (HEAD + ",mass_kg\nm,1,0.1,1,1,0.001\n", "header, column mass_kg", "given twice in different units", None),
    (HEAD + ",mass_g\nm,1,0.1,1,1,1\n", "header, column mass_g", "column given twice", None),
    # cell problems: data row 2 is file line 3
    (HEAD + "\nm,1,0.1,1,1\nn,abc,0.1,1,1\n", "row 2 (line 3), column kv_rpm_per_v", "must be a finite number", "abc"),
    (HEAD + "\nm,1,0.1,1,1\nn,inf,0.1,1,1\n", "row 2 (line 3), column kv_rpm_per_v", "must be a finite number", "inf"),
    (HEAD + "\nm,1,0.1,1,1\nn,nan,0.1,1,1\n", "row 2 (line 3), column kv_rpm_per_v", "must be a finite number", "nan"),
    (HEAD + "\nm,1,0.1,0,1\n", "row 1 (line 2), column resistance_mohm", "must be > 0", "0"),
    (HEAD + "\nm,1,-0.1,1,1\n", "row 1 (line 2), column no_load_current_a", "must be >= 0", "-0.1"),
    (HEAD + "\nm,1,0.1,,1\n", "row 1 (line 2), column resistance_mohm", "required value is missing", None),
    (HEAD + "\nm,1,0.1,1,1\nm,2,0.1,1,1\n", "row 2 (line 3), column id", "duplicate id: also in row 1", "m"),
    (HEAD + "\nm,1,0.1,1\n", "row 1 (line 2)", "has 4 cells, the header has 5", None),
    (HEAD + ",poles\nm,1,0.1,1,1,7.5\n", "row 1 (line 2), column poles", "must be a whole number >= 2", "7.5"),
    (HEAD + ",estimated\nm,1,0.1,1,1,mass|colour\n", "row 1 (line 2), column estimated",
     "estimated must list numeric fields", "mass|colour"),
    # 2 A x 6 ohm = 12 V >= 10 V: K_e of eq. (10) would be negative
    (HEAD + "\nm,100,2,6000,1\n", "row 1 (line 2), column no_load_current_a", "K_e of seed 002 eq. (10)", 2.0),
])
def test_motor_file_errors_name_file_row_column_value_and_rule(tmp_path, text, field, rule, value):
    p = _write(tmp_path, text, "motors.csv")
    with pytest.raises(InputError) as exc:
        load_catalog(p, "motors")
    err = exc.value
    assert err.file == str(p)
    assert err.field == field
    assert rule in err.rule
    if value is not None:
        assert err.value == value
    assert str(p) in str(err) and field in str(err)


@pytest.mark.parametrize("kind,text,field,rule", [
    ("batteries", "id,voltage_v,capacity_mah,mass_g,usable_fraction\nb,12,5000,400,1.5\n",
     "row 1 (line 2), column usable_fraction", "must be a fraction in (0, 1]"),
    ("batteries", "id,voltage_v,capacity_mah,mass_g,usable_fraction\nb,12,5000,400,0\n",
     "row 1 (line 2), column usable_fraction", "must be a fraction in (0, 1]"),
    # 22.2 V over 3 cells = 7.4 V per cell: not a LiPo cell count
    ("batteries", "id,voltage_v,cells,capacity_mah,mass_g\nb,22.2,3,5000,400\n",
     "row 1 (line 2), column cells", "voltage per cell"),
    ("propellers", "id,diameter_in,pitch_in,blades\np,10,4.5,1\n", "row 1 (line 2), column blades",
     "must be a whole number >= 2"),
    ("propellers", "id,diameter_in,pitch_in,blades\np,10,4.5,2.5\n", "row 1 (line 2), column blades",
     "must be a whole number >= 2"),
    ("groups", "id,kv_rpm_per_v,battery_voltage_v,motor_diameter_mm,motor_mass_g,no_load_current_a,"
               "resistance_mohm,prop_diameter_in,prop_pitch_in\n0,2400,7.4,23,16,0.7,230,5,3\n",
     "row 1 (line 2), column id", "must be a whole number >= 1"),
])
def test_rules_of_other_kinds(tmp_path, kind, text, field, rule):
    with pytest.raises(InputError) as exc:
        load_catalog(_write(tmp_path, text), kind)
    assert exc.value.field == field and rule in exc.value.rule


def test_earliest_bad_row_is_reported_first(tmp_path):
    # row 2 has a bad mass, row 3 a bad kv: the error names row 2 although kv is checked first
    text = HEAD + "\na,1,0.1,1,1\nb,1,0.1,1,-5\nc,-1,0.1,1,1\n"
    with pytest.raises(InputError) as exc:
        load_catalog(_write(tmp_path, text), "motors")
    assert exc.value.field == "row 2 (line 3), column mass_g"


def test_file_level_errors(tmp_path):
    with pytest.raises(InputError, match="file not found"):
        load_catalog(tmp_path / "nope.csv", "motors")
    with pytest.raises(InputError, match="empty file"):
        load_catalog(_write(tmp_path, "\n\n"), "motors")
    with pytest.raises(InputError, match="semicolon"):
        load_catalog(_write(tmp_path, "id;kv_rpm_per_v\nm;1\n"), "motors")
    with pytest.raises(InputError, match="kind must be one of"):
        load_catalog(_write(tmp_path, MOTORS), "wheels")


def test_estimated_names_are_normalised_to_base_names():
    t = pd.DataFrame({"id": ["m"], "kv_rpm_per_v": ["1"], "no_load_current_a": ["0"],
                      "resistance_mohm": ["1"], "mass_g": ["1"],
                      "estimated": ["mass_g| resistance |mass"]})
    df = from_file_table(t, "motors")
    assert df.estimated[0] == "mass|resistance"


def test_save_then_load_round_trips_with_unit_change(tmp_path):
    df = load_catalog(_write(tmp_path, "id,voltage_v,capacity_ah,mass_kg,resistance_ohm\n"
                                       "b,11.1,5.2,0.41,0.0123\n"), "batteries")
    out = tmp_path / "saved.csv"
    save_catalog(df, out, "batteries")
    header = out.read_text().splitlines()[0].split(",")
    # written in the schema's preferred units
    assert "capacity_mah" in header and "mass_g" in header and "resistance_mohm" in header
    back = load_catalog(out, "batteries")
    for col in ("voltage_v", "capacity_c", "mass_kg", "resistance_ohm"):
        # 12 significant digits are written: relative round-trip error below 1e-11
        assert back[col][0] == pytest.approx(df[col][0], rel=1e-11)


def test_default_groups_round_trip_exactly(tmp_path):
    g = default_groups()
    out = tmp_path / "g.csv"
    save_catalog(g, out, "groups")
    back = load_catalog(out, "groups")
    pd.testing.assert_frame_equal(back.reset_index(drop=True), g.reset_index(drop=True),
                                  check_exact=False, rtol=1e-11)   # 12 significant digits written


def test_save_refuses_an_invalid_table_and_writes_nothing(tmp_path):
    df = load_catalog(_write(tmp_path, MOTORS), "motors")
    df.loc[1, "mass_kg"] = -1.0
    out = tmp_path / "bad.csv"
    with pytest.raises(InputError) as exc:
        save_catalog(df, out, "motors")
    assert exc.value.field == "row 2 (line 3), column mass_g" and not out.exists()
    with pytest.raises(InputError, match="not a column"):
        to_file_table(df.assign(colour="red"), "motors")


def test_read_from_stream_names_the_given_file():
    with pytest.raises(InputError) as exc:
        read_catalog(io.StringIO(HEAD + "\nm,0,0,1,1\n"), "motors", file="sheet.csv")
    assert str(exc.value) == "sheet.csv: row 1 (line 2), column kv_rpm_per_v = '0': must be > 0"


# ----------------------------------------------------------------------------- converters
def test_converters_build_component_models(tmp_path):
    m = load_catalog(_write(tmp_path, MOTORS), "motors")
    motor = motor_from_row(m.iloc[0])
    # seed 002 eq. (10) by hand: K_e = (10 - 0.5*0.101)/(93.2006 * 10) = 9.9495/932.006 = 0.0106753 V s/rad
    assert motor.k_e == pytest.approx((10 - 0.5 * 0.101) / (890 * RPM * 10), rel=1e-12)
    assert motor.max_current_a == 19.0 and motor.diameter_m == pytest.approx(0.028)

    p = load_catalog(_write(tmp_path, "id,diameter_in,pitch_in,mass_g,ct_static,cp_static\n"
                                      "p,10,4.5,15,0.1,0.05\n", "p.csv"), "propellers")
    const = propeller_from_row(p.iloc[0], model="static", rho=1.225)
    # c_T = C_T rho D^4 / (4 pi^2) = 0.1 * 1.225 * 0.254^4 / 39.478 = 1.2917e-5 N/(rad/s)^2
    ct, cm = const.coefficients(500.0, 1.225)
    assert float(ct) == pytest.approx(0.1 * 1.225 * 0.254 ** 4 / (4 * math.pi ** 2), rel=1e-12)
    assert float(cm) == pytest.approx(0.05 * 1.225 * 0.254 ** 5 / (8 * math.pi ** 3), rel=1e-12)
    assert propeller_from_row(p.iloc[0]).kind == "eq8"
    with pytest.raises(InputError, match="must be 'eq8' or 'static'"):
        propeller_from_row(p.iloc[0], model="magic")

    b = load_catalog(_write(tmp_path, "id,voltage_v,capacity_mah,mass_g\nb,12,5000,400\n", "b.csv"),
                     "batteries")
    bat = battery_from_row(b.iloc[0])
    assert bat.capacity_c == pytest.approx(18000.0) and bat.resistance_ohm == 0.0
    assert math.isinf(bat.max_discharge_c)

    e = load_catalog(_write(tmp_path, "id,max_current_a,resistance_mohm\ne,19,8\n", "e.csv"), "escs")
    esc = esc_from_row(e.iloc[0])
    assert esc.resistance_ohm == pytest.approx(0.008) and esc.mass_kg == 0.0


def test_converter_reports_a_missing_value(tmp_path):
    m = load_catalog(_write(tmp_path, HEAD + "\nm,900,0.5,100,50\n"), "motors")
    with pytest.raises(InputError) as exc:
        motor_from_row(m.iloc[0])
    assert exc.value.field == "id m, column diameter_m" and "Motor" in exc.value.rule


def test_every_default_group_builds_its_models():
    g = default_groups()
    for _, row in g.iterrows():
        c = group_components(row)
        assert c["motor"].kv_rad_per_s_per_v == row.kv_rad_per_s_per_v
        assert c["battery"].voltage_v == row.battery_voltage_v
        assert c["propeller"].blades == 2


# ----------------------------------------------------------------------------- command lines and docs
def test_validate_command_line(tmp_path, capsys):
    from nrotor.design.catalog import main
    import json
    p = _write(tmp_path, MOTORS)
    assert main([str(p), "--kind", "motors", "--json"]) == 0
    s = json.loads(capsys.readouterr().out)
    assert s["rows"] == 2 and s["kind"] == "motors" and "diameter_m" in s["columns"]
    bad = _write(tmp_path, HEAD + "\nm,1,0.1,1,-1\n", "bad.csv")
    assert main([str(bad), "--kind", "motors"]) == 2
    err = capsys.readouterr().err.strip()
    assert err == f"error: {bad}: row 1 (line 2), column mass_g = '-1': must be > 0"


def test_fastuav_conversion_command_line(tmp_path, capsys):
    from pathlib import Path
    from nrotor.design.importers import main
    src = Path(__file__).resolve().parents[2] / "shared" / "data" / "catalogs" / "fastuav"
    assert main([str(src), str(tmp_path)]) == 0
    assert len(load_catalog(tmp_path / "escs.csv", "escs")) == 74
    assert main([str(tmp_path / "missing"), str(tmp_path)]) == 2


def test_docs_page_lists_the_schema_tables():
    from pathlib import Path
    from nrotor.design.catalog import KINDS, schema_markdown
    page = (Path(__file__).resolve().parents[1] / "docs" / "catalogues.md").read_text(encoding="utf-8")
    for kind in KINDS:
        assert schema_markdown(kind) in page, kind


def test_group_usable_fraction_reaches_the_battery_model():
    g = default_groups()
    row = g.iloc[0].copy()
    assert math.isnan(row.battery_usable_fraction)          # not given in the shipped sheet
    assert group_components(row)["battery"].fraction == 1.0  # the Battery model's default
    row["battery_usable_fraction"] = 0.8
    bat = group_components(row)["battery"]
    # 3350 mAh * 3.6 C/mAh * 0.8 = 9648 C usable
    assert bat.usable_charge_c == pytest.approx(3350 * 3.6 * 0.8, rel=1e-12)


def test_combine_groups_maps_every_component_field(tmp_path):
    from nrotor.design.catalog import combine_groups
    m = load_catalog(_write(tmp_path, MOTORS + "", "m.csv"), "motors")
    p = load_catalog(_write(tmp_path, "id,diameter_in,pitch_in,mass_g,estimated\np10,10,4.5,15,mass\n"
                                      "p12,12,4,20,\n", "p.csv"), "propellers")
    b = load_catalog(_write(tmp_path, "id,voltage_v,cells,capacity_mah,mass_g,resistance_mohm,max_discharge_c\n"
                                      "b3,11.1,3,5000,400,10,45\n", "b.csv"), "batteries")
    e = load_catalog(_write(tmp_path, "id,max_current_a,resistance_mohm,mass_g\ne19,19,8,20\n", "e.csv"), "escs")
    g = combine_groups(m, p, b, e)
    # 2 motors x 2 propellers x 1 battery x 1 ESC, motor-major
    assert g.id.tolist() == [1, 2, 3, 4]
    assert g.source.tolist()[1] == "motor m1 + propeller p12 + battery b3 + esc e19"
    r = g.iloc[2]    # motor m2 with propeller p10
    assert r.kv_rad_per_s_per_v == pytest.approx(100 * RPM) and r.motor_mass_kg == pytest.approx(0.4)
    assert r.motor_diameter_m == pytest.approx(0.0868) and r.motor_max_current_a == 40
    assert r.prop_diameter_m == pytest.approx(0.254) and r.prop_mass_kg == pytest.approx(0.015)
    assert r.battery_capacity_c == pytest.approx(18000) and r.battery_resistance_ohm == pytest.approx(0.01)
    assert r.battery_max_discharge_c == 45 and r.esc_resistance_ohm == pytest.approx(0.008)
    assert r.estimated == "prop_mass"           # the propeller's estimated mass, under its group name
    assert g.iloc[3].estimated == ""
    c = group_components(r)
    assert c["esc"].max_current_a == 19 and c["battery"].voltage_v == 11.1


def test_combine_groups_needs_the_group_fields(tmp_path):
    from nrotor.design.catalog import combine_groups
    m = load_catalog(_write(tmp_path, HEAD + "\nm,900,0.5,100,50\n", "m.csv"), "motors")   # no diameter
    p = load_catalog(_write(tmp_path, "id,diameter_in,pitch_in\np,10,4.5\n", "p.csv"), "propellers")
    b = load_catalog(_write(tmp_path, "id,voltage_v,capacity_mah,mass_g\nb,11.1,5000,400\n", "b.csv"), "batteries")
    with pytest.raises(InputError) as exc:
        combine_groups(m, p, b)
    assert exc.value.field == "row 1 (line 2), column motor_diameter_mm"
    assert exc.value.rule == "required value is missing"
    with pytest.raises(InputError, match="needs at least one row"):
        combine_groups(m.iloc[:0], p, b)
