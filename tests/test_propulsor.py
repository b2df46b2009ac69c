"""Propulsor steady state and linearisation (seed 002 eqs. 11, 13-16, A1-A6)."""

import math
from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import brentq

from nrotor.model.components import (ESC, BladeElementPropeller, Motor, Propulsor, TablePropeller,
                               air_density, eq8_coefficients, propulsor_f_omega,
                               propulsor_linearisation, propulsor_speed_at_throttle,
                               propulsor_steady_state)
from nrotor.io.errors import InputError

DATA = Path(__file__).resolve().parents[2] / "shared" / "data" / "propellers"
RPM = math.pi / 30


def _quad():
    # the reference quad's propulsor (issue 3): 10 x 4.5 in 2 blades, Kv 890, 0.5 A at 10 V, 0.101 ohm
    prop = BladeElementPropeller(diameter_m=0.254, pitch_m=0.1143, mass_kg=0.012)
    mot = Motor(890 * RPM, 0.5, 10.0, 0.101, 0.055, 0.028, 19.0)
    return Propulsor(prop, mot, ESC(0.008, 19.0, 0.02), battery_voltage_v=12.0)


def test_steady_state_satisfies_a2_and_eq11():
    p = _quad()
    rho = float(air_density(10.0, 25.0))
    op = p.steady_state(14.7 / 4, rho)
    # eq. (11): T = c_T w^2 -- rounding only
    assert float(op.c_t) * float(op.omega_rad_per_s) ** 2 == pytest.approx(3.675, rel=1e-14)
    # (A2): f(w_ss, sigma_ss) = 0 to machine precision, relative to the size of its largest term
    k_e, k_t, r, j, ub = p.motor.k_e, p.motor.k_t, p.motor.resistance_ohm, p.inertia_kg_m2, 12.0
    f = float(p.f_omega(op.omega_rad_per_s, op.throttle, rho))
    scale = k_t / r * float(op.throttle) * ub / j
    assert abs(f) <= 1e-14 * scale
    # hand computation: c_T = 1.34202e-5 * rho/1.293 (test_components_propeller), rho = 1.18249,
    # w = sqrt(3.675/1.22733e-5) = 547.20 rad/s = 5225.4 rpm
    assert float(op.rpm) == pytest.approx(5225.4, rel=1e-4)  # hand value to 5 digits
    assert bool(op.reachable) and not bool(op.over_motor_current)


def test_speed_at_throttle_is_the_inverse_and_matches_a_root_finder():
    c_t, c_m, k_e, k_t, r, u_b = 1.2e-5, 2e-7, 0.0107, 0.0107, 0.101, 12.0
    sigma = np.array([0.05, 0.3, 0.7, 1.0])
    w = propulsor_speed_at_throttle(sigma, c_m, k_e, k_t, r, u_b)
    for s, wi in zip(sigma, w):
        ref = brentq(lambda x: propulsor_f_omega(x, s, c_m, k_e, k_t, r, 1.0, u_b), 0.0, 1e5,
                     xtol=1e-14, rtol=1e-15)
        assert wi == pytest.approx(ref, rel=1e-12)  # brentq converged to 1e-15; margin for rounding
    ss = propulsor_steady_state(c_t, c_m, k_e, k_t, r, 1e-4, u_b, c_t * w ** 2)
    np.testing.assert_allclose(ss.throttle, sigma, rtol=1e-13)  # round trip, rounding only
    # tiny c_M (a near-linear motor): the stable root formula still gives w -> sigma U_b / K_e
    w0 = propulsor_speed_at_throttle(1.0, 1e-30, k_e, k_t, r, u_b)
    assert w0 == pytest.approx(u_b / k_e, rel=1e-12)


def test_linearisation_against_central_differences():
    p = _quad()
    rho = 1.2
    thrust = 3.675
    lin = p.linearise(thrust, rho)
    w, s = float(lin.omega_rad_per_s), float(lin.throttle)
    c_t = float(p.propeller.coefficients(w, rho)[0])
    # central differences of (A1); steps ~ 1e-4 of the operating values, truncation error O(h^2)
    # is exactly zero for the quadratic-in-w and linear-in-sigma (A1), leaving rounding ~1e-9
    hw, hs = 1e-4 * w, 1e-4
    a_num = (float(p.f_omega(w + hw, s, rho)) - float(p.f_omega(w - hw, s, rho))) / (2 * hw)
    b_num = (float(p.f_omega(w, s + hs, rho)) - float(p.f_omega(w, s - hs, rho))) / (2 * hs)
    dT_dw = (c_t * (w + hw) ** 2 - c_t * (w - hw) ** 2) / (2 * hw)  # of T = c_T w^2
    assert float(lin.a_f) == pytest.approx(a_num, rel=1e-7)
    assert float(lin.b_sigma) == pytest.approx(dT_dw * b_num, rel=1e-7)
    # a_f in thrust coordinates: d/dT of dT/dt = 2 c_T w f(w(T), sigma) at fixed sigma
    def tdot(t):
        ww = math.sqrt(t / c_t)
        return 2 * c_t * ww * float(p.f_omega(ww, s, rho))
    h = 1e-4 * thrust
    assert float(lin.a_f) == pytest.approx((tdot(thrust + h) - tdot(thrust - h)) / (2 * h), rel=1e-6)
    assert float(lin.time_constant_s) == pytest.approx(-1 / float(lin.a_f))


def test_vectorised_matches_scalar_designs():
    rng = np.random.default_rng(7)
    n = 2000
    d = rng.uniform(0.2, 0.6, n)
    c_t, c_m = eq8_coefficients(d, 0.4 * d, 2, 1.2)
    kv = rng.uniform(100, 1000, n) * RPM
    k_e = (10 - 0.5 * 0.1) / (kv * 10)
    r = rng.uniform(0.05, 0.3, n)
    j = rng.uniform(1e-5, 1e-3, n)
    u_b = rng.choice([11.1, 22.2, 44.4], n)
    thrust = rng.uniform(2, 40, n)
    ss = propulsor_steady_state(c_t, c_m, k_e, k_e, r, j, u_b, thrust)
    lin = propulsor_linearisation(c_t, c_m, k_e, k_e, r, j, u_b, thrust)
    assert ss.omega_rad_per_s.shape == lin.a_f.shape == (n,)
    for i in (0, 999, 1999):  # element i equals the scalar call with the i-th design
        si = propulsor_steady_state(c_t[i], c_m[i], k_e[i], k_e[i], r[i], j[i], u_b[i], thrust[i])
        li = propulsor_linearisation(c_t[i], c_m[i], k_e[i], k_e[i], r[i], j[i], u_b[i], thrust[i])
        assert float(si.throttle) == pytest.approx(ss.throttle[i], rel=1e-15)
        assert float(li.b_sigma) == pytest.approx(lin.b_sigma[i], rel=1e-15)
    # (A2) residual over all designs: rounding only
    res = propulsor_f_omega(ss.omega_rad_per_s, ss.throttle, c_m, k_e, k_e, r, j, u_b)
    scale = k_e / r * ss.throttle * u_b / j
    assert np.all(np.abs(res) <= 1e-13 * scale)
    assert ss.reachable.dtype == bool and ss.reachable.any() and not ss.reachable.all()
    assert lin.to_dict()["a_f"][5] == lin.a_f[5] and len(ss.to_dict()["throttle"]) == n
    np.testing.assert_array_equal(ss.reachable, ss.throttle <= 1)


def test_chain_fields_and_flags():
    p = _quad()
    op = p.steady_state(np.array([3.675, 40.0]), 1.2)
    m = p.motor
    i = op.torque_n_m / m.k_t + 0.5
    u = m.k_e * op.omega_rad_per_s + i * 0.101
    np.testing.assert_allclose(op.chain_motor_current_a, i, rtol=1e-15)
    np.testing.assert_allclose(op.chain_throttle, (u + i * 0.008) / 12.0, rtol=1e-15)
    # 40 N on a 10-in propeller is far beyond a 12 V, 19 A system
    assert op.reachable.tolist() == [True, False]
    assert op.over_motor_current.tolist() == [False, True]
    assert op.over_esc_current.tolist() == [False, True]
    # the seed model (A1) has no no-load current and no ESC drop: its throttle is lower
    assert np.all(op.throttle < op.chain_throttle)
    d = op.to_dict()
    assert d["reachable"] == [True, False] and len(d["rpm"]) == 2
    assert p.to_dict()["inertia_kg_m2"] == pytest.approx(
        0.4 * 0.055 * 0.014 ** 2 + 0.012 * 0.254 ** 2 / 12, rel=1e-14)  # motor bell + rod prop


def test_full_throttle_thrust():
    p = _quad()
    t_max = float(p.thrust_at_throttle(1.0, 1.2))
    # inverse check: the steady state at t_max needs exactly full throttle
    assert float(p.steady_state(t_max, 1.2).throttle) == pytest.approx(1.0, rel=1e-13)


def test_table_propeller_fixed_point():
    prop = TablePropeller.from_file(DATA / "uiuc_static" / "apce_10x5_static_pg0819.txt",
                                    mass_kg=0.015)
    mot = Motor(890 * RPM, 0.5, 10.0, 0.101, 0.055, 0.028, 19.0)
    p = Propulsor(prop, mot, battery_voltage_v=12.0)
    op = p.steady_state(np.array([2.0, 3.675]), 1.2)
    # the coefficients used are the table's at the solved speed, and T = c_T(w) w^2 holds
    ct_w, cm_w = prop.coefficients(op.omega_rad_per_s, 1.2)
    np.testing.assert_allclose(op.c_t, ct_w, rtol=1e-12)  # fixed-point tolerance 1e-13
    np.testing.assert_allclose(ct_w * op.omega_rad_per_s ** 2, [2.0, 3.675], rtol=1e-12)
    w1 = float(p.speed_at_throttle(0.6, 1.2))
    t1 = float(p.thrust_at_throttle(0.6, 1.2))
    assert float(p.steady_state(t1, 1.2).throttle) == pytest.approx(0.6, rel=1e-10)
    assert float(p.steady_state(t1, 1.2).omega_rad_per_s) == pytest.approx(w1, rel=1e-10)


def test_bad_input():
    p = _quad()
    with pytest.raises(InputError, match="thrust"):
        p.steady_state(-1.0, 1.2)
    with pytest.raises(InputError, match="c_t"):
        propulsor_steady_state(0.0, 2e-7, 0.01, 0.01, 0.1, 1e-4, 12.0, 3.0)
    with pytest.raises(InputError, match="battery_voltage_v"):
        Propulsor(p.propeller, p.motor, battery_voltage_v=0.0)
    with pytest.raises(InputError, match="propeller"):
        Propulsor("prop", p.motor, battery_voltage_v=12.0)


def test_table_propeller_with_error_policy_inside_and_outside_range():
    # apce_10x5 was measured 2508 .. 6708 rpm; with extrapolation = "error" a hover inside that range
    # solves, and a thrust needing more than 6708 rpm is reported as an InputError naming the file
    prop = TablePropeller.from_file(DATA / "uiuc_static" / "apce_10x5_static_pg0819.txt",
                                    extrapolation="error", mass_kg=0.015)
    mot = Motor(890 * RPM, 0.5, 10.0, 0.101, 0.055, 0.028, 19.0)
    p = Propulsor(prop, mot, battery_voltage_v=12.0)
    op = p.steady_state(3.0, 1.2)
    assert 2508 <= float(op.rpm) <= 6708
    with pytest.raises(InputError, match="apce_10x5.*outside the table's rpm range"):
        p.steady_state(20.0, 1.2)


def test_linear_model_matches_a_nonlinear_simulation_of_a1():
    # small throttle step d_sigma on the nonlinear (A1), integrated by scipy, against the first-order
    # response of eq. (13): dT(t) = (-b_sigma/a_f) d_sigma (1 - exp(a_f t)).  The linearisation error is
    # O(d_sigma): with d_sigma = 1e-3 (0.2 % of sigma_ss) the responses agree to 7e-4 of the final
    # value (measured); the tolerance 2e-3 allows that plus the integrator's 1e-10 tolerances, and a
    # 1 % error in a_f or b_sigma would exceed it.
    from scipy.integrate import solve_ivp
    p = _quad()
    rho = 1.2
    lin = p.linearise(3.675, rho)
    w0, s0 = float(lin.omega_rad_per_s), float(lin.throttle)
    ds = 1e-3
    t = np.linspace(0.0, 5 * float(lin.time_constant_s), 50)
    sol = solve_ivp(lambda _t, w: [float(p.f_omega(w[0], s0 + ds, rho))], (0.0, t[-1]), [w0],
                    t_eval=t, rtol=1e-10, atol=1e-10)
    c_t = float(p.propeller.coefficients(w0, rho)[0])
    d_thrust = c_t * sol.y[0] ** 2 - 3.675
    a, b = float(lin.a_f), float(lin.b_sigma)
    d_lin = -b / a * ds * (1 - np.exp(a * t))
    assert np.max(np.abs(d_thrust - d_lin)) <= 2e-3 * abs(b / a * ds)
