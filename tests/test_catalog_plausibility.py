"""Catalogue plausibility ranges: implausible values (mostly unit mix-ups) are rejected with the range in the
column's unit and the probable mix-up; every real data set passes."""

from __future__ import annotations

import io
import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from nrotor.design.catalog import (SCHEMAS, default_groups, from_file_table, load_catalog, plausibility_markdown,
                                   read_catalog, save_catalog, to_file_table)
from nrotor.design.importers import fastuav_table, import_fastuav, propellers_from_data_files
from nrotor.io.errors import InputError
from nrotor.io.units import FACTORS, FAMILIES

DATA = Path(__file__).resolve().parents[2] / "shared" / "data"
FASTUAV = DATA / "catalogs" / "fastuav"
needs_data = pytest.mark.skipif(not FASTUAV.is_dir(), reason="shared FAST-UAV data not present")


def _csv(tmp_path, table: pd.DataFrame, name="cat.csv") -> Path:
    p = tmp_path / name
    table.to_csv(p, index=False)
    return p


def _error(fn, *args, **kw) -> InputError:
    with pytest.raises(InputError) as exc:
        fn(*args, **kw)
    return exc.value


# ----------------------------------------------------------------------------- the issue's case
def test_renamed_mass_header_of_the_shipped_sheet_is_rejected_naming_grams(tmp_path):
    # issue 9: motor_mass_g renamed motor_mass_kg makes every motor weigh 16-1620 kg; it used to load
    table = to_file_table(default_groups(), "groups").rename(columns={"motor_mass_g": "motor_mass_kg"})
    p = _csv(tmp_path, table)
    err = _error(load_catalog, p, "groups")
    assert err.file == str(p)
    assert err.field == "row 1 (line 2), column motor_mass_kg"       # ID 1 holds the seed's 16 g motor
    assert err.value == "16.0"
    assert err.rule == ("16 kg is outside the plausible range 0.0005-5 kg of a motor mass; "
                        "the values look like grams: did you mean motor_mass_g?")
    assert str(p) in str(err)


def test_the_issue_message_for_a_mix_up_in_row_3(tmp_path):
    table = to_file_table(default_groups().iloc[:3], "groups").rename(columns={"motor_mass_g": "motor_mass_kg"})
    table["motor_mass_kg"] = [0.9, 0.5, 650.0]       # rows 1-2 plausible in kg (and in g); row 3 is not
    text = table.to_csv(index=False)
    err = _error(read_catalog, io.StringIO(text), "groups", file="cat.csv")
    assert str(err) == ("cat.csv: row 3 (line 4), column motor_mass_kg = '650.0': 650 kg is outside the plausible "
                        "range 0.0005-5 kg of a motor mass; the values look like grams: did you mean motor_mass_g?")


# ----------------------------------------------------------------------------- unit mix-ups
@needs_data
def test_ohm_resistances_under_a_mohm_header_are_rejected():
    table = fastuav_table(FASTUAV / "motors.csv", "motors").rename(columns={"resistance_ohm": "resistance_mohm"})
    err = _error(from_file_table, table, "motors", file="motors.csv")
    # AXI 2203/RACE: 0.22 ohm read as 0.22 mohm, below the 1 mohm of any real winding
    assert err.field == "row 1 (line 2), column resistance_mohm" and err.value == "0.22"
    assert err.rule == ("0.22 mohm is outside the plausible range 1-20000 mohm of a motor winding resistance; "
                        "the values look like ohms: did you mean resistance_ohm?")


def test_mohm_resistances_under_an_ohm_header_are_rejected(tmp_path):
    table = to_file_table(default_groups(), "groups").rename(columns={"resistance_mohm": "resistance_ohm"})
    err = _error(load_catalog, _csv(tmp_path, table), "groups")
    assert err.field == "row 1 (line 2), column resistance_ohm"       # ID 1: 230 mohm -> 230 ohm
    assert "230 ohm is outside the plausible range 0.001-20 ohm" in err.rule
    assert err.rule.endswith("did you mean resistance_mohm?")


def test_mohm_winding_in_ohm_that_the_range_admits_is_caught_by_the_current_limit_rule():
    # 15 mohm written as 15 ohm: plausible alone (coreless micro motors have ohms), but 20 A x 15 ohm = 300 V
    t = pd.DataFrame({"id": ["m"], "kv_rpm_per_v": ["920"], "no_load_current_a": ["0.5"], "resistance_ohm": ["15"],
                      "mass_g": ["56"], "max_current_a": ["20"], "nominal_voltage_v": ["14.8"]})
    err = _error(from_file_table, t, "motors", file="m.csv")
    assert err.field == "row 1 (line 2), column resistance_ohm" and err.value == 15.0
    assert err.rule.startswith("max_current x resistance / voltage = 20.3 (20 A x 15 ohm / 14.8 V) is outside the "
                               "plausible range 0-1 of a motor")
    assert err.rule.endswith("the resistance looks like milliohms: did you mean resistance_mohm?")
    t["resistance_ohm"] = ["0.015"]
    assert len(from_file_table(t, "motors")) == 1


def test_esc_resistance_zero_is_neglected_but_ohm_for_mohm_is_not():
    ok = from_file_table(pd.DataFrame({"id": ["e"], "max_current_a": ["19"], "resistance_mohm": ["0"]}), "escs")
    assert ok.resistance_ohm[0] == 0.0
    err = _error(from_file_table, pd.DataFrame({"id": ["e"], "max_current_a": ["19"], "resistance_ohm": ["8"]}),
                 "escs")
    assert err.rule == ("8 ohm is outside the plausible range 0.00005-1 ohm (or 0) of an ESC resistance; "
                        "the value looks like milliohms: did you mean resistance_mohm?")


@needs_data
def test_mah_capacities_under_an_ah_header_are_rejected():
    table = fastuav_table(FASTUAV / "batteries.csv", "batteries").rename(columns={"capacity_mah": "capacity_ah"})
    err = _error(from_file_table, table, "batteries", file="batteries.csv")
    assert err.field == "row 1 (line 2), column capacity_ah" and err.value == "3300"
    assert err.rule == ("3300 Ah is outside the plausible range 0.02-500 Ah of a battery capacity; "
                        "the values look like mAh: did you mean capacity_mah?")


def test_ah_capacities_under_a_mah_header_are_rejected():
    # 5 Ah written as 5 mAh: below any real pack
    t = pd.DataFrame({"id": ["b"], "voltage_v": ["11.1"], "capacity_mah": ["5"], "mass_g": ["400"]})
    err = _error(from_file_table, t, "batteries")
    assert err.field == "row 1 (line 2), column capacity_mah"
    assert err.rule.endswith("the value looks like Ah: did you mean capacity_ah?")
    # 50 Ah written as 50 mAh is a plausible micro pack alone, but 0.05 Ah x 11.1 V / 3 kg = 0.185 Wh/kg
    t = pd.DataFrame({"id": ["b"], "voltage_v": ["11.1"], "capacity_mah": ["50"], "mass_kg": ["3"]})
    err = _error(from_file_table, t, "batteries")
    assert err.field == "row 1 (line 2), column capacity_mah" and err.value == 50.0
    assert err.rule.startswith("specific energy = 0.185 Wh/kg (50 mAh x 11.1 V / 3 kg) is outside the plausible "
                               "range 20-500 Wh/kg of a battery")
    # both repairs give 185 Wh/kg: the capacity in Ah or a 3 g pack; the capacity (first term) is named first
    assert err.rule.endswith("did you mean capacity_ah or mass_g?")


def test_specific_energy_without_a_fix_lists_the_units_to_check():
    t = pd.DataFrame({"id": ["b"], "voltage_v": ["11.1"], "capacity_mah": ["5000"], "mass_kg": ["40"]})
    err = _error(from_file_table, t, "batteries")
    assert err.rule.endswith("check the units of capacity_mah, mass_kg, voltage_v")


@needs_data
def test_inch_diameters_under_a_mm_header_are_rejected():
    table = fastuav_table(FASTUAV / "apc_mr_propellers.csv", "propellers").rename(
        columns={"diameter_in": "diameter_mm"})
    err = _error(from_file_table, table, "propellers", file="apc.csv")
    assert err.field == "row 1 (line 2), column diameter_mm" and err.value == "4.1"
    # 4.1 in and 4.1 cm (1.6 in) are both plausible for every APC row; inches land nearer the middle
    assert err.rule == ("4.1 mm is outside the plausible range 25.4-2032 mm of a propeller diameter; "
                        "the values look like inches or centimetres: did you mean diameter_in or diameter_cm?")


def test_mm_diameter_under_an_inch_header_is_rejected():
    # UIUC names micro propellers in millimetres (vp_140x45 is 140 mm x 45 mm)
    t = pd.DataFrame({"id": ["vp"], "diameter_in": ["140"], "pitch_in": ["45"]})
    err = _error(from_file_table, t, "propellers")
    assert err.field == "row 1 (line 2), column diameter_in"
    assert err.rule.startswith("140 in is outside the plausible range 1-80 in of a propeller diameter")
    assert "did you mean diameter_mm or diameter_cm?" in err.rule        # 5.5 in is likelier than 55 in


def test_pitch_in_mm_under_an_inch_header_is_caught_by_pitch_over_diameter():
    # 45 in is a plausible pitch alone, but not on a 10 in propeller
    t = pd.DataFrame({"id": ["p"], "diameter_in": ["10"], "pitch_in": ["45"]})
    err = _error(from_file_table, t, "propellers")
    assert err.field == "row 1 (line 2), column pitch_in"
    assert err.rule.startswith("pitch/diameter = 4.5 (45 in / 10 in) is outside the plausible range 0.1-3")
    assert err.rule.endswith("the pitch looks like millimetres or centimetres: did you mean pitch_mm or pitch_cm?")


def test_kg_battery_and_propeller_masses_under_g_headers(tmp_path):
    g = to_file_table(default_groups(), "groups")
    err = _error(load_catalog, _csv(tmp_path, g.rename(columns={"battery_mass_g": "battery_mass_kg"})), "groups")
    assert err.field == "row 1 (line 2), column battery_mass_kg"       # ID 1: 141 g -> 141 kg
    assert err.rule.endswith("did you mean battery_mass_g?")
    err = _error(load_catalog, _csv(tmp_path, g.rename(columns={"prop_mass_g": "prop_mass_kg"})), "groups")
    assert err.rule.endswith("did you mean prop_mass_g?")


def test_save_refuses_an_implausible_si_table(tmp_path):
    df = read_catalog(io.StringIO("id,kv_rpm_per_v,no_load_current_a,resistance_mohm,mass_g\nm,920,0.5,101,56\n"),
                      "motors")
    df.loc[0, "mass_kg"] = 56.0            # grams stored in the SI (kg) column: written as 56000 g
    out = tmp_path / "m.csv"
    err = _error(save_catalog, df, out, "motors")
    assert err.field == "row 1 (line 2), column mass_g" and not out.exists()
    # no unit of the family makes 56000 plausible (it would take milligrams): no hint
    assert err.rule == "56000 g is outside the plausible range 0.5-5000 g of a motor mass"


def test_a_broken_rule_is_reported_before_a_range_and_rows_stay_in_order():
    head = "id,kv_rpm_per_v,no_load_current_a,resistance_mohm,mass_g\n"
    err = _error(read_catalog, io.StringIO(head + "m,920,0.5,101,-56\n"), "motors")
    assert err.rule == "must be > 0"
    # row 1 is implausible (mass), row 2 breaks a rule (kv): the earliest row is reported
    err = _error(read_catalog, io.StringIO(head + "a,920,0.5,101,56000\nb,-1,0.5,101,56\n"), "motors")
    assert err.field == "row 1 (line 2), column mass_g" and "plausible range" in err.rule


# ----------------------------------------------------------------------------- real data sets pass
def test_shipped_sheet_passes_and_round_trips(tmp_path):
    g = default_groups()
    assert len(g) == 312
    save_catalog(g, tmp_path / "g.csv", "groups")
    assert len(load_catalog(tmp_path / "g.csv", "groups")) == 312


@needs_data
@pytest.mark.parametrize("kind,name,rows", [("motors", "motors.csv", 204), ("batteries", "batteries.csv", 497),
                                            ("escs", "escs.csv", 74), ("propellers", "apc_mr_propellers.csv", 52)])
def test_fastuav_catalogues_pass_and_round_trip(tmp_path, kind, name, rows):
    df = import_fastuav(FASTUAV / name, kind)
    assert len(df) == rows
    save_catalog(df, tmp_path / name, kind)
    assert len(load_catalog(tmp_path / name, kind)) == rows


PARTS = Path(__file__).resolve().parents[1] / "src" / "nrotor" / "data" / "parts"
PART_KINDS = [k for k in ("motors", "propellers", "batteries", "escs") if (PARTS / f"{k}.csv").is_file()]


@pytest.mark.parametrize("kind", PART_KINDS)
def test_shipped_parts_catalogue_passes(kind):
    # the real products of nrotor/data/parts (issue 9 item 7)
    assert len(load_catalog(PARTS / f"{kind}.csv", kind)) > 0


@needs_data
def test_propeller_data_files_pass():
    df = propellers_from_data_files(DATA / "propellers")
    assert len(df) == 210


@needs_data
def test_real_data_stay_inside_every_range_with_the_documented_extremes():
    """Every value of the real data inside its column's range (restated, not through the loader), and the
    extremes the docs quote as evidence (the tightest: the maxon EC 4 of 4 mm and 1.2 g)."""
    sets = [("groups", default_groups()),
            ("motors", import_fastuav(FASTUAV / "motors.csv", "motors")),
            ("batteries", import_fastuav(FASTUAV / "batteries.csv", "batteries")),
            ("escs", import_fastuav(FASTUAV / "escs.csv", "escs")),
            ("propellers", import_fastuav(FASTUAV / "apc_mr_propellers.csv", "propellers")),
            ("propellers", propellers_from_data_files(DATA / "propellers"))]
    sets += [(kind, load_catalog(PARTS / f"{kind}.csv", kind)) for kind in PART_KINDS]
    for kind, df in sets:
        for c in SCHEMAS[kind].numeric:
            if c.plausible is None:
                continue
            v = df[c.si].to_numpy(dtype=float)
            v = v[np.isfinite(v)]
            assert c.plausible.contains(v).all(), (kind, c.file_name)
    motors = sets[1][1]
    assert motors.mass_kg.min() == pytest.approx(0.0012) and motors.diameter_m.min() == pytest.approx(0.004)
    b = sets[2][1]
    se = b.capacity_c * b.voltage_v / 3600 / b.mass_kg
    assert 100 < se.min() < se.max() < 193                                   # Wh/kg, docs: 100-192
    ratio = motors.max_current_a * motors.resistance_ohm / motors.nominal_voltage_v
    assert ratio.max() == pytest.approx(0.79, abs=0.005)                     # maxon EC 60 at 48 V


# ----------------------------------------------------------------------------- schema and docs
def test_every_numeric_column_has_a_documented_range():
    for kind, schema in SCHEMAS.items():
        for c in schema.numeric:
            if kind == "groups" and c.base == "id":
                assert c.plausible is None
                continue
            assert c.plausible is not None, (kind, c.base)
            assert c.plausible.what and c.plausible.basis, (kind, c.base)
            assert 0 <= c.plausible.lo < c.plausible.hi
            if c.default is not None:
                assert c.plausible.contains(c.default)


def test_docs_page_holds_the_ranges_table():
    page = (Path(__file__).resolve().parents[1] / "docs" / "catalogues.md").read_text(encoding="utf-8")
    assert plausibility_markdown() in page


# ----------------------------------------------------------------------------- property: in range <=> accepted
BASE = {
    "motors": {"id": "m", "kv_rpm_per_v": 920.0, "no_load_current_a": 0.1, "resistance_mohm": 101.0,
               "mass_g": 56.0},
    "propellers": {"id": "p", "diameter_in": 10.0, "pitch_in": 4.5},
    "batteries": {"id": "b", "voltage_v": 11.1, "capacity_mah": 5000.0, "mass_g": 400.0},
    "escs": {"id": "e", "max_current_a": 19.0},
    # 1 mohm: a 1000 A motor current limit still drops only 1 V of the 11.1 V
    "groups": {"id": 1, "kv_rpm_per_v": 920.0, "battery_voltage_v": 11.1, "motor_diameter_mm": 28.0,
               "motor_mass_g": 56.0, "no_load_current_a": 0.1, "resistance_mohm": 1.0, "prop_diameter_in": 10.0,
               "prop_pitch_in": 4.5},
}
CASES = [(kind, c) for kind, s in SCHEMAS.items() for c in s.numeric if c.plausible is not None]


def _partners(kind: str, base: str, si: float) -> dict:
    """File values of other columns that keep the row rules satisfied for the varied SI value."""
    if (kind, base) in (("propellers", "diameter"), ("groups", "prop_diameter")):
        return {base.replace("diameter", "pitch") + "_in": 0.5 * si / 0.0254}
    if base in ("pitch", "prop_pitch"):
        return {base.replace("pitch", "diameter") + "_in": min(max(2 * si / 0.0254, 1.0), 80.0)}
    if base in ("cells", "battery_cells"):
        extra = {base.replace("cells", "voltage") + "_v": 3.7 * si}
        if kind == "batteries":
            extra["mass_g"] = 5.0 * 3.7 * si / 150.0 * 1000.0          # 5 Ah at 150 Wh/kg
        return extra
    if kind == "batteries" and base == "voltage":
        return {"mass_g": 5.0 * si / 150.0 * 1000.0}
    if kind == "batteries" and base == "capacity":
        return {"mass_g": si / 3600.0 * 11.1 / 150.0 * 1000.0}
    if kind == "batteries" and base == "mass":
        for volts in (11.1, 3.7, 44.4, 99.9):
            cap_ah = 150.0 * si / volts
            if 0.02 <= cap_ah <= 500:
                return {"voltage_v": volts, "capacity_mah": cap_ah * 1000.0}
        raise AssertionError(f"no partner voltage for a {si} kg battery")
    return {}


def _base_of(kind: str, name: str) -> str:
    return SCHEMAS[kind].match(name)[0].base


def _build(kind, col, unit, si, n, k, partners: bool):
    """A file table of ``n`` base rows whose row ``k`` holds ``si`` in column ``base_unit`` (and, with
    ``partners``, the values of :func:`_partners` that keep the row rules)."""
    name = col.base if unit is None else f"{col.base}_{unit}"
    x = si / (1.0 if unit is None else FACTORS[unit])
    text = str(int(x)) if col.integer else repr(float(x))
    extra = _partners(kind, col.base, si) if partners else {}
    replaced = [c for c in BASE[kind] if c != "id" and _base_of(kind, c) == col.base]
    rows = []
    for i in range(n):
        r = {c: (str(i + 1) if kind == "groups" else f"{v}{i}") if c == "id" else repr(v)
             for c, v in BASE[kind].items() if c not in replaced}
        if i == k:
            r.update({c: repr(float(v)) for c, v in extra.items()})
            r[name] = text
        elif replaced:                       # a required column: the other rows keep the base value, converted
            (old,) = replaced
            old_unit = SCHEMAS[kind].match(old)[1]
            fill = BASE[kind][old] * (1.0 if old_unit is None else FACTORS[old_unit])
            r[name] = repr(fill / (1.0 if unit is None else FACTORS[unit]))
        else:
            r[name] = ""
        rows.append(r)
    return pd.DataFrame(rows, dtype=object).fillna(""), name


@st.composite
def _case(draw, inside: bool):
    kind, col = draw(st.sampled_from(CASES))
    rng = col.plausible
    unit = None if col.family is None else draw(st.sampled_from(FAMILIES[col.family]))
    if inside:
        if col.integer:
            si = float(draw(st.integers(int(math.ceil(rng.lo)), int(rng.hi))))
        elif rng.lo == 0:
            si = draw(st.floats(0.0, rng.hi))
        else:
            si = draw(st.one_of(st.sampled_from([rng.lo, rng.hi]),
                                st.floats(math.log(rng.lo), math.log(rng.hi)).map(math.exp)))
            si = min(max(si, rng.lo), rng.hi)
        if rng.zero:
            si = draw(st.sampled_from([si, 0.0]))
    else:
        factor = draw(st.floats(1 + 1e-6, 1e6))
        below = rng.lo > 0 and draw(st.booleans())
        si = rng.lo / factor if below else rng.hi * factor
        if col.integer:
            si = float(math.floor(si) if below else math.ceil(si))
            if rng.lo <= si <= rng.hi:
                si = rng.hi + 1
    n = draw(st.integers(1, 3))
    k = draw(st.integers(0, n - 1))
    return kind, col, unit, si, n, k


@settings(max_examples=500, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(_case(inside=True))
def test_any_value_inside_its_range_is_accepted(case):
    kind, col, unit, si, n, k = case
    table, name = _build(kind, col, unit, si, n, k, partners=True)
    df = from_file_table(table, kind, file="p.csv")
    assert df[col.si].iloc[k] == pytest.approx(si, rel=1e-12, abs=0.0)


def _units(col):
    return [None] if col.family is None else list(FAMILIES[col.family])


@pytest.mark.parametrize("kind,col,unit", [(kind, c, u) for kind, c in CASES for u in _units(c)],
                         ids=lambda v: getattr(v, "base", v))
def test_both_ends_of_every_range_in_every_unit(kind, col, unit):
    """Deterministic companion of the property tests: each bound is accepted, 1 % beyond it is rejected."""
    rng = col.plausible
    for si in (rng.lo, rng.hi):
        table, name = _build(kind, col, unit, si, 2, 1, partners=True)
        assert from_file_table(table, kind)[col.si].iloc[1] == pytest.approx(si, rel=1e-12, abs=0.0)
    beyond = [rng.hi * 1.01 if not col.integer else rng.hi + 1]
    if rng.lo > 0 and not col.integer:
        beyond.append(rng.lo / 1.01)
    for si in beyond:
        table, name = _build(kind, col, unit, si, 2, 1, partners=False)
        err = _error(from_file_table, table, kind, file="p.csv")
        assert err.field == f"row 2 (line 3), column {name}"
        if not (col.rule == "fraction" and si > 1):
            assert "is outside the plausible range " + rng.text(unit) in err.rule


@settings(max_examples=500, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(_case(inside=False))
def test_any_value_outside_its_range_is_rejected_naming_column_and_row(case):
    kind, col, unit, si, n, k = case
    table, name = _build(kind, col, unit, si, n, k, partners=False)
    err = _error(from_file_table, table, kind, file="p.csv")
    assert err.field == f"row {k + 1} (line {k + 2}), column {name}"
    msg = str(err)
    assert name in msg and f"row {k + 1} (line {k + 2})" in msg
    breaks_rule = (col.rule == "fraction" and si > 1) or (col.integer and si < col.plausible.lo)
    if not breaks_rule:
        assert "is outside the plausible range " + col.plausible.text(unit) in msg
