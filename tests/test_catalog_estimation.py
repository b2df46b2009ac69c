"""Estimation rules fitted on the shared FAST-UAV catalogues."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import brentq

from nrotor.model.components import back_emf_constant, dimensional_from_uiuc
from nrotor.design.estimation import (BATTERY_MASS_FRACTION, CELL_RESISTANCE_OHM_AH, ESC_VOLTAGE_DROP_V,
                                      EstimationRules, fit_linear, fit_loglog,
                                      outrunner_stator_diameter_mm)
from nrotor.design.importers import import_fastuav_dir
from nrotor.io.errors import InputError

DATA = Path(__file__).resolve().parents[2] / "shared" / "data"
RPM = 2 * math.pi / 60
G0 = 9.80665


@pytest.fixture(scope="module")
def tables():
    return import_fastuav_dir(DATA / "catalogs" / "fastuav")


@pytest.fixture(scope="module")
def rules(tables):
    t = tables
    return EstimationRules.from_tables(t["motors"], t["propellers"], t["batteries"], t["escs"])


def test_loglog_fit_recovers_an_exact_power_law():
    # y = 3 x1^2 x2^-0.5 exactly: coefficients (ln 3, 2, -0.5), R^2 = 1, residual 0
    rng = np.random.default_rng(7)
    x1, x2 = rng.uniform(1, 10, 20), rng.uniform(1, 10, 20)
    f = fit_loglog({"x1": x1, "x2": x2}, 3 * x1 ** 2 / np.sqrt(x2))
    assert f.coefficients == pytest.approx((math.log(3), 2.0, -0.5), abs=1e-12)   # rounding only
    assert f.r2 == pytest.approx(1.0, abs=1e-12) and f.residual_sd < 1e-12
    assert f.predict(x1=2.0, x2=4.0) == pytest.approx(6.0, rel=1e-12)
    with pytest.raises(InputError, match="finite values > 0"):
        fit_loglog({"x": [1.0, -1.0, 2.0]}, [1.0, 2.0, 3.0])
    with pytest.raises(InputError, match="more than 2 rows"):
        fit_loglog({"x": [1.0, 2.0]}, [1.0, 2.0])


def test_linear_fit_matches_numpy_polyfit():
    x = np.array([0.3, 0.45, 0.5, 0.6, 0.9])
    y = np.array([0.1, 0.12, 0.11, 0.13, 0.15])
    f = fit_linear({"x": x}, y)
    b, a = np.polyfit(x, y, 1)          # independent least-squares implementation
    assert f.coefficients == pytest.approx((a, b), rel=1e-10)


def test_motor_fits_on_the_outrunners(tables, rules):
    m = tables["motors"]
    out = m[m.manufacturer.str.upper().isin(["AXI", "SCORPION", "KDEDIRECT"])]
    assert len(out) == 117 and rules.motor_mass.n == 117 and rules.extra["motors_total"] == 204
    # independent refit of the mass rule with numpy.polyfit on ln m vs ln T_max
    b, a = np.polyfit(np.log(out.max_torque_n_m), np.log(out.mass_kg * 1e3), 1)
    assert rules.motor_mass.coefficients == pytest.approx((a, b), rel=1e-9)
    # fit quality reported in docs/catalogues.md (3 decimals there)
    assert rules.motor_mass.r2 == pytest.approx(0.954, abs=5e-4)
    assert rules.motor_resistance.r2 == pytest.approx(0.791, abs=5e-4)
    assert rules.motor_no_load_current.r2 == pytest.approx(0.888, abs=5e-4)
    assert rules.motor_stator_diameter.r2 == pytest.approx(0.842, abs=5e-4)
    # physics signs: R falls with K_V and size, I_0 grows with both, mass grows with torque
    assert rules.motor_resistance.coefficients[1] < 0 and rules.motor_resistance.coefficients[2] < 0
    assert rules.motor_no_load_current.coefficients[1] > 0
    assert 0 < rules.motor_mass.coefficients[1] < 1


def test_rules_against_seed_table_1_row_1(rules):
    # seed 002 Table 1 row 1 (independent data): 2400 rpm/V, 7.4 V, d_m 23 mm, m_m 16 g, R_m 230 mohm,
    # used with 5x3 and 6x2 in props.  Each rule must land within one residual sd (log scale).
    r = rules.motor_resistance.predict(kv_rpm_per_v=2400, mass_g=16)
    assert abs(math.log(r / 0.230)) < rules.motor_resistance.residual_sd
    d = rules.motor_from_mass(2400 * RPM, 0.016)["diameter_m"]
    assert abs(math.log(d / 0.023)) < rules.motor_stator_diameter.residual_sd
    e = rules.size_motor(2400 * RPM, 7.4, 6 * 0.0254, 2 * 0.0254)
    assert abs(math.log(e.mass_kg / 0.016)) < rules.motor_mass.residual_sd


def test_stator_size_codes():
    assert outrunner_stator_diameter_mm("Scorpion SII-3020-780KV (V2)") == 30.0
    assert outrunner_stator_diameter_mm("AXI 5345/18HD GOLD LINE") == 53.0
    assert math.isnan(outrunner_stator_diameter_mm("EC 4 Ø4 mm, brushless,0.5 Watt"))


def test_propeller_coefficients_match_the_component_conversion(rules):
    d, h = 0.4318, 0.14732            # 17 x 5.8 in
    ct_uiuc = rules.prop_ct.predict(pitch_ratio=h / d)
    cp_uiuc = rules.prop_cp.predict(pitch_ratio=h / d)
    c_t, c_m = rules.prop_coefficients(d, h, rho=1.225)
    ref_t, ref_m = dimensional_from_uiuc(ct_uiuc, cp_uiuc, 1.225, d)   # nrotor.model.components' conversion
    assert c_t == pytest.approx(float(ref_t), rel=1e-14) and c_m == pytest.approx(float(ref_m), rel=1e-14)
    # propeller mass rule equals the components' own estimate (fitted on the same APC data)
    from nrotor.model.components import estimated_mass_kg
    assert float(rules.prop_mass_kg(d)) == pytest.approx(float(estimated_mass_kg(d)), rel=5e-3)


def test_sized_motor_is_the_fixed_point_and_satisfies_a2(rules):
    kv, u, d, h = 400 * RPM, 22.2, 17 * 0.0254, 5.8 * 0.0254
    e = rules.size_motor(kv, u, d, h)
    # the rated torque of the returned mass is the full-throttle torque
    assert rules.motor_mass.predict(max_torque_n_m=e.max_torque_n_m) / 1e3 == pytest.approx(e.mass_kg, rel=1e-9)
    # independent root of (A2) at sigma = 1 by bisection: K_t/R (U - K_e w) - c_M w^2 = 0
    ke = float(back_emf_constant(kv, e.no_load_current_a, 10.0, e.resistance_ohm))
    c_t, c_m = rules.prop_coefficients(d, h)
    w = brentq(lambda w: ke / e.resistance_ohm * (u - ke * w) - c_m * w * w, 1.0, u / ke, xtol=1e-12)
    assert e.full_throttle_speed_rad_per_s == pytest.approx(w, rel=1e-9)
    assert e.max_current_a == pytest.approx(c_m * w * w / ke, rel=1e-9)
    assert e.full_throttle_thrust_n == pytest.approx(c_t * w * w, rel=1e-9)
    # a loaded motor runs below its no-load speed, but not stalled
    assert 0.7 < w / (kv * u) < 0.99
    with pytest.raises(InputError):
        rules.size_motor(-1.0, u, d, h)


def test_bigger_propeller_needs_a_heavier_motor(rules):
    a = rules.size_motor(400 * RPM, 22.2, 17 * 0.0254, 5.8 * 0.0254)
    b = rules.size_motor(400 * RPM, 22.2, 18 * 0.0254, 6.0 * 0.0254)
    assert b.mass_kg > a.mass_kg and b.max_torque_n_m > a.max_torque_n_m


def test_battery_rules(tables, rules):
    b = tables["batteries"]
    e_wh = b.voltage_v * b.capacity_c / 3600
    # independent refit of ln m vs ln E
    slope, icpt = np.polyfit(np.log(e_wh), np.log(b.mass_kg), 1)
    assert rules.battery_mass.coefficients == pytest.approx((icpt, slope), rel=1e-9)
    assert rules.battery_mass.r2 > 0.99     # packs are cells x a near-constant specific energy
    assert rules.battery_max_discharge_c == 25.0   # median of the packs rated >= 10 C (ProLiteX 25 C)
    # sizing: 4 rotors x 50 N at T/W 2 -> take-off mass 4*50/(2 g) = 10.197 kg, battery 30 % = 3.059 kg
    s = rules.size_battery(22.2, 50.0, 30.0)
    m_b = BATTERY_MASS_FRACTION * 4 * 50.0 / (2 * G0)
    e = rules.battery_energy_wh(m_b)
    assert s["capacity_mah"] == pytest.approx(e / 22.2 * 1e3, rel=5e-3)   # rounded to 3 digits
    assert s["mass_kg"] == pytest.approx(m_b, rel=5e-3)
    assert s["cells"] == 6
    assert s["resistance_ohm"] == pytest.approx(6 * CELL_RESISTANCE_OHM_AH / (s["capacity_mah"] / 1e3))
    # 4 x 30 A from ~18 Ah is below 25 C: catalogue C rate kept; 4 x 300 A needs more, in 5 C steps
    assert s["max_discharge_c"] == 25.0
    big = rules.size_battery(22.2, 50.0, 300.0)
    need = 4 * 300.0 / (big["capacity_mah"] / 1e3)
    assert big["max_discharge_c"] >= need and big["max_discharge_c"] - need < 5
    assert big["max_discharge_c"] % 5 == 0


def test_esc_rules(rules):
    # 19 A motor: 1.2 x 19 = 22.8 A -> 25 A ESC; drop 0.15 V at 25 A -> 6 mohm
    s = rules.size_esc(19.0)
    assert s["max_current_a"] == 25.0
    assert s["resistance_ohm"] == pytest.approx(ESC_VOLTAGE_DROP_V / 25.0)
    assert s["mass_kg"] == pytest.approx(rules.esc_mass.predict(max_current_a=25.0) / 1e3)


def test_from_data_reports_a_missing_folder(tmp_path):
    with pytest.raises(InputError, match="FAST-UAV catalogue folder not found"):
        EstimationRules.from_data(tmp_path)


def test_to_dict_is_json_safe(rules):
    import json
    d = json.loads(json.dumps(rules.to_dict()))
    assert d["motor_mass"]["n"] == 117 and len(d["motor_resistance"]["coefficients"]) == 3
