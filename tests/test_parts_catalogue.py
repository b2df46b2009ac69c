"""The bundled parts catalogue (src/nrotor/data/parts/*.csv; docs/parts_catalogue.md).

Checks: every file loads with the catalogue schema; every row names its product, maker and source; the
four tables give >= 1e5 combinations; per-kind plausibility ranges (each tolerance justified where it is
set); the estimated fields are marked and filled; the static C_T, C_P of the APC rows agree with the APC
PER3 files of the shared data; the counts printed in the doc page agree with the files.
"""

from __future__ import annotations

import math
import os
import re
from importlib import resources
from pathlib import Path

import numpy as np
import pytest

from nrotor.design.catalog import (SCHEMAS, battery_from_row, esc_from_row, load_catalog, motor_from_row,
                                   propeller_from_row)
from nrotor.model.components import read_apc_per3

KINDS = ("motors", "propellers", "batteries", "escs")
PARTS = Path(__file__).resolve().parents[1] / "src" / "nrotor" / "data" / "parts"
DOC = Path(__file__).resolve().parents[1] / "docs" / "parts_catalogue.md"
# Same place as the other tests (../shared/data beside the checkout); NROTOR_SHARED_DATA overrides it.
DATA = Path(os.environ.get("NROTOR_SHARED_DATA") or Path(__file__).resolve().parents[2] / "shared" / "data")
PER3 = DATA / "propellers" / "apc_per3"

RHO = 1.225                       # ISA sea level, kg/m^3 (the rule the doc states for the APC rows)
HOVER_THRUST_N = 2.0 * 9.80665 / 4  # hover of a 2.0 kg quadcopter, per rotor
SPEED_OF_SOUND = 340.3            # m/s, ISA sea level
RPM = 2 * math.pi / 60


@pytest.fixture(scope="module")
def cat():
    return {k: load_catalog(PARTS / f"{k}.csv", k) for k in KINDS}


def _estimated(row) -> set[str]:
    return {s for s in str(row.estimated).split("|") if s}


# ----------------------------------------------------------------------------- files, rows, size
def test_every_file_loads_as_its_kind_and_is_package_data(cat):
    assert {k: len(v) for k, v in cat.items()} == {"motors": 20, "propellers": 20, "batteries": 16, "escs": 16}
    for kind in KINDS:
        # shipped with the package (pyproject: "data/parts/*.csv"), reachable as a resource
        assert resources.files("nrotor").joinpath(f"data/parts/{kind}.csv").is_file()
    assert '"data/parts/*.csv"' in (PARTS.parents[3] / "pyproject.toml").read_text(encoding="utf-8")


def test_every_row_names_product_maker_and_source(cat):
    for kind, df in cat.items():
        assert df.id.is_unique
        for _, row in df.iterrows():
            assert re.fullmatch(r"[a-z0-9]+(-[a-z0-9]+)*", row.id), (kind, row.id)   # short slug
            for col in ("name", "manufacturer", "source"):
                assert str(row[col]).strip(), (kind, row.id, col)


def test_combinations_reach_one_hundred_thousand(cat):
    n = math.prod(len(df) for df in cat.values())
    assert n >= 100_000, n


def test_estimated_fields_are_filled_and_every_row_builds_its_model(cat):
    # an estimate is still a value: a field listed in `estimated` must not be empty
    for kind, df in cat.items():
        schema = SCHEMAS[kind]
        for _, row in df.iterrows():
            for base in _estimated(row):
                assert math.isfinite(float(row[schema.column(base).si])), (kind, row.id, base)
    for _, r in cat["motors"].iterrows():
        motor_from_row(r)               # needs Kv, I0, R, mass, diameter and current limit
    for _, r in cat["propellers"].iterrows():
        propeller_from_row(r)            # blade-element model (mass given)
        propeller_from_row(r, model="static")   # needs ct_static and cp_static
    for _, r in cat["batteries"].iterrows():
        assert math.isfinite(r.resistance_ohm)   # given or estimated on every pack
        battery_from_row(r)
    for _, r in cat["escs"].iterrows():
        assert math.isfinite(r.resistance_ohm) and math.isfinite(r.mass_kg)
        esc_from_row(r)


# ----------------------------------------------------------------------------- motors
def test_motor_figures_are_in_this_class(cat):
    m = cat["motors"]
    kv = m.kv_rad_per_s_per_v / RPM
    # the brief's class for a 1.5-2.5 kg camera quad on 4S-6S and 9-15 in props
    assert kv.between(200, 1500).all() and (m.mass_kg * 1e3).between(20, 400).all()
    # 22xx-40xx outrunners: cans of 20-70 mm; R from tens to a few hundred milliohm (the shared FAST-UAV
    # outrunners of this mass span 16-350 mohm); no-load currents 0.1-3 A at 10 V; limits 5-80 A
    assert (m.diameter_m * 1e3).between(20, 70).all()
    assert (m.resistance_ohm * 1e3).between(10, 500).all()
    assert m.no_load_current_a.between(0.1, 3.0).all()
    assert (m.no_load_voltage_v == 10.0).all()
    assert m.max_current_a.between(5, 80).all()
    # the no-load drop I0 R is a small share of the 10 V test voltage (<= 5 %: seed 002 eq. 10's K_e > 0
    # with a wide margin)
    assert (m.no_load_current_a * m.resistance_ohm <= 0.05 * m.no_load_voltage_v).all()
    # peak torque K_t I_max per kg: FAST-UAV's outrunner rule (m = 252.7 g (T/N m)^0.769, docs/catalogues.md)
    # gives 2.6-3.4 N m/kg at 60-200 g; allow 1-8 for its x1.3 spread and for pancake motors (the
    # SunnySky V4006 row, whose current limit is an estimate from its published power, is at 6.5)
    torque_density = m.max_current_a / m.kv_rad_per_s_per_v / m.mass_kg
    assert torque_density.between(1.0, 8.0).all(), torque_density.round(2).tolist()


def test_no_load_speed_leaves_some_propellers_below_tip_mach_0_7(cat):
    m, p, b = cat["motors"], cat["propellers"], cat["batteries"]
    kv = m.kv_rad_per_s_per_v.to_numpy()[:, None]
    radius = p.diameter_m.to_numpy()[None, :] / 2

    def mach(volts):
        return kv * volts * radius / SPEED_OF_SOUND   # no-load speed Kv U_b: an upper bound on the tip speed

    low, high = b.voltage_v.min(), b.voltage_v.max()
    assert (low, high) == (14.8, 22.2)
    # On the lowest pack (4S) every motor has propellers it can swing below tip Mach 0.7 (compressibility
    # losses and noise rise beyond), and every propeller has a motor that keeps it below.
    assert (mach(low) < 0.7).any(axis=1).all()
    assert (mach(low) < 0.7).any(axis=0).all()
    # On 6S the 3-4S motors (AT2814 KV1050 ...) are poor matches for every propeller: the catalogue is not
    # pre-filtered; but most motors still have some propeller below the limit.
    ok6 = (mach(high) < 0.7).any(axis=1)
    assert ok6.sum() >= 15 and not ok6.all()


# ----------------------------------------------------------------------------- propellers
def test_propeller_figures_are_in_this_class(cat):
    p = cat["propellers"]
    d_in = p.diameter_m / 0.0254
    assert d_in.between(9, 16).all() and (p.blades == 2).all()
    assert (p.pitch_m / p.diameter_m).between(0.3, 0.7).all()       # multirotor props: H/D about 1/3-1/2
    # static coefficients: the 17 shared APC MR files span C_T 0.08-0.15, C_P 0.027-0.07 at J = 0
    assert p.ct_static.between(0.07, 0.15).all() and p.cp_static.between(0.02, 0.07).all()
    # figure of merit C_T^1.5/(sqrt(2) C_P) of a static rotor: 0.4-0.8 for real propellers
    fom = p.ct_static ** 1.5 / (math.sqrt(2) * p.cp_static)
    assert fom.between(0.4, 0.8).all(), fom.round(3).tolist()
    # mass within x2.5 of the APC fit m = exp(-1.598) D^1.90 g (docs/catalogues.md, spread x1.48 = 1 sd;
    # x2.5 is about 2.3 sd)
    rule = np.exp(-1.598) * d_in ** 1.90 * 1e-3
    assert (p.mass_kg / rule).between(1 / 2.5, 2.5).all()
    # every row without a data file has its C_T, C_P marked as estimated
    for _, r in p.iterrows():
        if not r.data_file:
            assert {"ct_static", "cp_static"} <= _estimated(r), r.id
        else:
            assert not ({"ct_static", "cp_static"} & _estimated(r)), r.id


def _hover_like_block(table, diameter_m):
    """The J = 0 row of the rpm block nearest the rpm at which static thrust = HOVER_THRUST_N."""
    rpm = np.array([b[0] for b in table.blocks])
    ct = np.array([b[1][0, 1] for b in table.blocks])
    cp = np.array([b[1][0, 2] for b in table.blocks])
    assert all(b[1][0, 0] == 0.0 for b in table.blocks)
    thrust = ct * RHO * (rpm / 60) ** 2 * diameter_m ** 4
    assert np.all(np.diff(thrust) > 0)
    k = int(np.argmin(abs(rpm - np.interp(HOVER_THRUST_N, thrust, rpm))))
    return ct[k], cp[k], rpm[k]


def test_apc_static_coefficients_agree_with_the_per3_files(cat):
    # the shared data is part of the test set-up (as for every other test that reads it): missing, it fails
    assert PER3.is_dir(), f"shared APC PER3 files not found at {PER3} (set NROTOR_SHARED_DATA)"
    p = cat["propellers"]
    rows = p[p.data_file != ""]
    assert len(rows) == 15
    assert rows.data_file.is_unique
    for _, r in rows.iterrows():
        assert Path(r.data_file).name == r.data_file        # relative file name only
        t = read_apc_per3(PER3 / r.data_file)
        # the file is this product: same size (APC title line, e.g. 10x4.5MR) and model name
        assert (t.diameter_in, t.pitch_in) == pytest.approx((r.diameter_m / 0.0254, r.pitch_m / 0.0254))
        assert t.name == r["name"]
        ct, cp, rpm = _hover_like_block(t, r.diameter_m)
        # equal to the file's four printed digits
        assert r.ct_static == pytest.approx(ct, abs=5e-5) and r.cp_static == pytest.approx(cp, abs=5e-5)
        assert f"{rpm:.0f} rpm block" in r.notes
        # the block choice matters little: APC's static C_T rises with rpm (Reynolds number) by at most
        # ~23 % over a whole file (13x4.5MR, 16x5.5MR: 1000-20000 rpm), so any block is within 25 %
        all_ct = np.array([b[1][0, 1] for b in t.blocks])
        assert np.all(abs(all_ct / r.ct_static - 1) < 0.25)


# ----------------------------------------------------------------------------- batteries
def test_battery_figures_are_in_this_class(cat):
    b = cat["batteries"]
    assert set(b.cells) == {4, 6}                                  # 4S-6S only
    assert np.allclose(b.voltage_v, 3.7 * b.cells)                 # LiPo nominal 3.7 V per cell
    cap_ah = b.capacity_c / 3600
    assert cap_ah.between(2.0, 16.0).all()
    # specific energy of hobby LiPo packs with case and leads: 100-260 Wh/kg (the brief's range; the
    # Graphene high-rate packs sit at the low end, 110-121)
    wh_per_kg = cap_ah * b.voltage_v / b.mass_kg
    assert wh_per_kg.between(100, 260).all(), wh_per_kg.round(1).tolist()
    # continuous rates 5-100 C; a burst rate, where given, is not below the continuous rate
    assert b.max_discharge_c.between(5, 100).all()
    burst = b.burst_discharge_c.dropna()
    assert (burst >= b.max_discharge_c[burst.index]).all()
    # resistance x capacity per cell: published Graphene packs give 0.007-0.014 ohm Ah, the estimate rule
    # 0.015; allow 0.005-0.05 (older or cheaper cells are worse, none better than ~5 mohm Ah)
    r_cell_ah = b.resistance_ohm / b.cells * cap_ah
    assert r_cell_ah.between(0.005, 0.05).all()


# ----------------------------------------------------------------------------- ESCs
def test_esc_figures_are_in_this_class(cat):
    e, m = cat["escs"], cat["motors"]
    assert e.max_current_a.between(15, 120).all()
    assert (e.mass_kg * 1e3).between(3, 120).all()
    # current per gram: bare-board BLHeli ESCs reach ~5 A/g (XRotor Micro 30A: 30 A, 6 g); cased ones 0.5-2
    assert (e.max_current_a / (e.mass_kg * 1e3)).between(0.3, 6).all()
    # every ESC runs at least a 4S pack at its nominal voltage
    assert (e.max_voltage_v >= 14.8).all()
    # on-resistance 1-20 mohm (0.15 V at the rated current: 2-8 mohm for 20-70 A)
    assert (e.resistance_ohm * 1e3).between(1, 20).all()
    # every motor has an ESC rated for its current limit
    assert all((e.max_current_a >= i).any() for i in m.max_current_a)


# ----------------------------------------------------------------------------- the doc page
def test_doc_page_counts_agree_with_the_files(cat):
    text = DOC.read_text(encoding="utf-8")
    for kind, df in cat.items():
        # a row of the summary table: | `motors.csv` | 20 | ... | fields estimated: N |
        m = re.search(rf"\| `{kind}\.csv` \| (\d+) \| (\d+) \|", text)
        assert m, f"{kind}.csv row missing from the summary table of {DOC.name}"
        n_est = sum(len(_estimated(r)) for _, r in df.iterrows())
        assert (int(m.group(1)), int(m.group(2))) == (len(df), n_est), kind
    assert "102,400" in text   # the combination count
