"""One home per relation (issue 8): every path calls the same batched model function.

The power-train chain (nrotor.model.components.powertrain), the speed fixed point of table
propellers, the batched effectiveness matrix, hover trims and J^-1 B_f, and the one linear-model
type: each is checked against the special cases and the per-design paths that now call it.
"""

import math
from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import brentq

from nrotor.analysis.performance import PowerTrain
from nrotor.controllability.systems import (LinearSystem, coaxial_hexacopter_model, hexacopter_effectiveness,
                                            thrust_model_hexacopter)
from nrotor.model.allocation import effectiveness_from_geometry, effectiveness_matrix, wrench_matrix
from nrotor.model.components import (ESC, Atmosphere, Battery, BladeElementPropeller, Motor, Propulsor,
                                     TablePropeller, propulsor_speed_at_throttle, propulsor_steady_state)
from nrotor.model.components.powertrain import (hover_point, motor_point, motor_speed_at_throttle,
                                                rotors_point, speed_fixed_point, uniform_throttle_point)
from nrotor.model.linear import LinearModel, input_map, seed002_model, thrust_model
from nrotor.model.trim import hover_trim, hover_trim_batch
from nrotor.model.vehicle import Vehicle, coaxial_star_rotors, star_rotors, star_with_centre_pair_rotors

DATA = Path(__file__).resolve().parents[2] / "shared" / "data" / "propellers"
RPM = math.pi / 30
G = 9.80665


def test_motor_speed_at_throttle_solves_the_steady_motor_equation():
    # K_t (I - I_0) = c_M w^2 with I = (sigma U_s - K_e w) / R_s, residual relative to the torque
    rng = np.random.default_rng(4)
    s, u, r, cm, ke, i0 = (rng.uniform(0.2, 1.0, 50), rng.uniform(10, 25, 50), rng.uniform(0.05, 0.3, 50),
                           rng.uniform(1e-7, 1e-6, 50), rng.uniform(0.005, 0.03, 50), rng.uniform(0, 1.5, 50))
    w = motor_speed_at_throttle(s, u, r, cm, ke, ke, i0)
    torque = ke * ((s * u - ke * w) / r - i0)
    moving = w > 0
    assert np.all(np.abs(torque - cm * w ** 2)[moving] <= 1e-12 * (cm * w ** 2)[moving])
    # below the no-load current the rotor stands still
    assert float(motor_speed_at_throttle(0.001, 10.0, 0.1, 2e-7, 0.0107, 0.0107, 0.5)) == 0.0


def test_seed_propulsor_is_the_chain_without_losses():
    # seed 002 (A2) is the Shi et al. chain with I_0 = R_e = 0 (and no battery sag): same function,
    # same bits for the throttle; the speed at a throttle is motor_speed_at_throttle on R_m alone
    c_t, c_m, k_e, r, u_b = 1.2e-5, 2e-7, 0.0107, 0.101, 12.0
    thrust = np.array([0.5, 2.0, 3.675, 6.0])
    ss = propulsor_steady_state(c_t, c_m, k_e, k_e, r, 1e-4, u_b, thrust)
    w, _, _, _, u_out = motor_point(thrust, c_t, c_m, k_e, 0.0, r, 0.0)
    np.testing.assert_array_equal(ss.omega_rad_per_s, w)
    np.testing.assert_array_equal(ss.throttle, u_out / u_b)
    sigma = np.array([0.1, 0.5, 1.0])
    np.testing.assert_array_equal(propulsor_speed_at_throttle(sigma, c_m, k_e, k_e, r, u_b),
                                  motor_speed_at_throttle(sigma, u_b, r, c_m, k_e, k_e))
    p = uniform_throttle_point(sigma, 4, c_t, c_m, k_e, 0.0, r, 0.0, u_b, 0.0)
    np.testing.assert_allclose(p["omega"], propulsor_speed_at_throttle(sigma, c_m, k_e, k_e, r, u_b),
                               rtol=1e-15)


def test_rotors_point_with_equal_rotors_is_hover_point():
    args = (1.2273e-5, 2.151e-7, 0.010675, 0.5, 0.101, 0.008)
    h = hover_point(3.675, 4, *args, 12.0, 0.01, 1.0)
    p = rotors_point(np.full(4, 3.675), *args, 12.0, 0.01, 1.0)
    for k in ("i_b", "u_e"):
        assert float(p[k]) == pytest.approx(float(h[k]), rel=1e-15)
    np.testing.assert_allclose(p["sigma"], float(h["sigma"]), rtol=1e-15)
    # the battery current is the sum of the ESC input currents plus the other loads
    assert float(p["i_b"]) == pytest.approx(float(np.sum(p["i_esc"])) + 1.0, rel=1e-14)


def _table_parts():
    prop = TablePropeller.from_file(DATA / "uiuc_static" / "apce_10x5_static_pg0819.txt", mass_kg=0.015)
    mot = Motor(890 * RPM, 0.5, 10.0, 0.101, 0.055, 0.028, 19.0)
    return prop, mot


def test_one_fixed_point_for_propulsor_and_power_train():
    prop, mot = _table_parts()
    p = Propulsor(prop, mot, ESC(0.008, 19.0, 0.02), battery_voltage_v=12.0)
    t = np.array([1.0, 2.5, 3.675])
    w, ct, cm = p.coefficients_at_thrust(t, 1.2)
    # the routine's answer: the table's constants at the returned speed, and T = c_T(w) w^2
    ct_w, cm_w = prop.coefficients(w, 1.2)
    np.testing.assert_array_equal(ct, ct_w)
    np.testing.assert_allclose(ct * w ** 2, t, rtol=1e-13)
    # the performance power train is a thin layer over the same propulsor routine
    atm = Atmosphere(density_kg_m3_override=1.2)
    pt = PowerTrain(prop, mot, ESC(0.008, 19.0, 0.02), Battery(12.0, 18000.0, resistance_ohm=0.01), atm)
    for a, b in zip(pt.coefficients_at_thrust(t), (w, ct, cm)):
        np.testing.assert_array_equal(a, b)
    # at a throttle: the chain of uniform_throttle_point at its own fixed point w = w(c_M(w))
    q = pt.at_throttle(0.6, 4)
    ct_q, cm_q = prop.coefficients(q["omega"], 1.2)
    assert float(q["c_m"]) == pytest.approx(float(cm_q), rel=1e-12)
    assert float(q["thrust"]) == pytest.approx(float(ct_q * q["omega"] ** 2), rel=1e-12)


def test_speed_fixed_point_against_a_root_finder():
    prop, _ = _table_parts()
    w, _, _ = speed_fixed_point(prop, 1.2, lambda ct, cm: np.sqrt(3.0 / ct))
    ref = brentq(lambda x: float(prop.thrust(x, 1.2)) - 3.0, 100.0, 2000.0, xtol=1e-13, rtol=1e-15)
    assert float(w) == pytest.approx(ref, rel=1e-12)


@pytest.mark.parametrize("rotors", [star_rotors(4, 0.3), star_rotors(6, 0.4), coaxial_star_rotors(4, 0.4, 0.1),
                                    star_with_centre_pair_rotors(4, 0.6, spacing_m=0.1)])
def test_batched_effectiveness_is_the_per_vehicle_matrix(rotors):
    n = len(rotors)
    eff = np.linspace(0.6, 1.0, n)
    vs = [Vehicle.from_rotors(rotors, 2.0, [0.1, 0.1, 0.2]).with_failures(eff * s) for s in (1.0, 0.9)]
    kmu = np.array([np.full(n, 0.02), np.linspace(0.01, 0.03, n)])
    pos = np.stack([v.positions_m for v in vs])
    axes = np.array([r.axis for r in rotors])
    spins = np.array([r.spin for r in rotors], dtype=float)
    B = effectiveness_from_geometry(pos, axes, spins, kmu, np.stack([v.efficiencies for v in vs]))
    W = wrench_matrix(pos, axes, spins, kmu, np.stack([v.efficiencies for v in vs]))
    for d, v in enumerate(vs):
        np.testing.assert_array_equal(B[d], effectiveness_matrix(v, kmu[d]))     # same bits
        np.testing.assert_array_equal(B[d, 1:], W[d, 3:])
        np.testing.assert_array_equal(B[d, 0], -W[d, 2])


def test_batched_trims_equal_the_per_design_trims():
    v = Vehicle.from_rotors(star_with_centre_pair_rotors(4, 0.6, spacing_m=0.1), 12.0, [0.1, 0.1, 0.2])
    Bs = np.stack([effectiveness_matrix(v.with_failures(e), 0.025)
                   for e in ([1] * 6, [0.5, 1, 1, 1, 1, 1], [1, 1, 1, 1, 0.8, 0.8])])
    w = np.array([12.0, 12.0, 10.0]) * G
    t = hover_trim_batch(Bs, w)
    assert t.ok.all()
    for d in range(3):
        np.testing.assert_allclose(t.thrusts_n[d], hover_trim(Bs[d], w[d]).thrusts_n, rtol=1e-12)
    # equal thrust: exact closed form, flagged where it leaves a moment (rotor 1 degraded); the
    # equally degraded centre pair sits on the axis and its two reaction torques cancel: balanced
    e = hover_trim_batch(Bs, w, "equal_thrust")
    assert e.ok.tolist() == [True, False, True]
    np.testing.assert_array_equal(e.thrusts_n[0], hover_trim(Bs[0], w[0], "equal_thrust").thrusts_n)
    # equal throttle with bigger centre propulsors (60 s^2 and 120 s^2 N): 60 bisections vs brentq
    gains = np.array([60.0] * 4 + [120.0] * 2)
    q = hover_trim_batch(Bs[:1], w[:1], "equal_throttle", thrust_at_throttle=lambda s: gains * s[:, None] ** 2)
    ref = hover_trim(Bs[0], w[0], "equal_throttle", thrust_at_throttle=lambda s: gains * s * s)
    assert float(q.throttle[0]) == pytest.approx(ref.throttle, rel=1e-14)
    np.testing.assert_allclose(q.thrusts_n[0], ref.thrusts_n, rtol=1e-14)
    # a singular B_f (a quad with one failed rotor has rank 3 for pure lift) is not ok
    quad = effectiveness_matrix(Vehicle.star(4, 0.3, 1.0, [0.1, 0.1, 0.2]).with_failures([0, 1, 1, 1]), 0.02)
    assert not hover_trim_batch(quad[None], [G]).ok[0]


def test_input_map_is_the_linear_model_block():
    B = hexacopter_effectiveness(0.6, 0.015)
    m = seed002_model(B, 10.0, [0.6, 0.6, 1.1], -20.0, 50.0, 0.5)
    np.testing.assert_array_equal(m.A[4:8, 8:], input_map(B, 10.0, [0.6, 0.6, 1.1]))
    Bb = np.stack([B, 2 * B])
    np.testing.assert_array_equal(input_map(Bb, np.array([10.0, 5.0]), np.array([[0.6, 0.6, 1.1]] * 2))[1],
                                  input_map(2 * B, 5.0, [0.6, 0.6, 1.1]))


def test_one_linear_model_type():
    assert LinearSystem is LinearModel
    s = coaxial_hexacopter_model()
    a_f = np.array([-20.0] * 4 + [-15.0] * 2)
    t_ss = 10.0 * G / 6
    ref = seed002_model(hexacopter_effectiveness(), 10.0, (0.6, 0.6, 1.1), a_f, -a_f * 2 * t_ss / 0.5, 0.5)
    for a, b in zip(s, ref):
        np.testing.assert_array_equal(a, b)
    th = thrust_model_hexacopter()
    ref = thrust_model(hexacopter_effectiveness(), 10.0, (0.6, 0.6, 1.1), 4 * t_ss, np.full(6, t_ss))
    for a, b in zip(th, ref):
        np.testing.assert_array_equal(a, b)
    d = s.to_dict()
    assert d["parameters"]["T_ss_N"] == pytest.approx(t_ss) and d["state_names"][0] == "dp_z_m"
