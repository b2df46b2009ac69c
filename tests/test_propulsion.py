"""Parts-based rotor dynamics (nrotor.model.propulsion) against closed forms and the performance chain."""
import math
from pathlib import Path

import numpy as np
import pytest

from nrotor import load_vehicle
from nrotor.analysis.performance_vec import uniform_throttle_point
from nrotor.io.errors import InputError
from nrotor.model.components.propulsor import propulsor_f_omega
from nrotor.model.dynamics import PlantParams, hover_state_full, rhs_full, step_full
from nrotor.model.propulsion import PropulsorRotor, esc_input_voltage, propulsor_rates, rotor_model_for
from nrotor.model.vehicle import Vehicle

EX = Path(__file__).resolve().parents[1] / "examples"


@pytest.fixture(scope="module")
def quad():
    v = load_vehicle(EX / "reference_quad.toml")
    return v, PropulsorRotor.from_vehicle(v)


def _with(R, **kw):
    from nrotor.model import propulsion as pr
    index = {"k_e": pr.R_K_E, "k_t": pr.R_K_T, "r_s": pr.R_R_S, "i0": pr.R_I0, "j": pr.R_J, "u_b": pr.R_U_B,
             "r_b": pr.R_R_B, "i_other": pr.R_I_OTHER}
    R = R.copy()
    for k, v in kw.items():
        R[index[k]] = v
    R[pr.R_INV_R_S], R[pr.R_INV_J] = 1.0 / R[pr.R_R_S], 1.0 / R[pr.R_J]     # the stored reciprocals
    return R


def test_reduces_to_seed002_A1(quad):
    # with R_e = R_b = I_0 = 0 the rotor equation is seed 002 (A1) exactly:
    # dw/dt = (K_t/R_m (sigma U_b - K_e w) - c_M w^2)/J  (c_M read at w from the same grid)
    _, r = quad
    R = _with(r.arrays(), r_s=float(r.motor.resistance_ohm), i0=0.0, r_b=0.0, i_other=0.0)
    w = np.array([100.0, 400.0, 550.0, 800.0])
    s = np.array([0.1, 0.4, 0.55, 0.9])
    _, M, dw, _ = propulsor_rates(w, s, R)
    c_m = M / w ** 2
    m = r.motor
    ref = propulsor_f_omega(w, s, c_m, m.k_e, m.k_t, m.resistance_ohm, r.inertia_kg_m2, r.battery.voltage_v)
    np.testing.assert_allclose(dw, ref, rtol=1e-12)


def test_battery_sag_closed_form_satisfies_its_equation():
    # U_e = U_b - R_b (sum sigma_i i_i + I_o), i_i = (sigma_i U_e - K_e w_i)/R_s: plug the solution back in
    w = np.array([300.0, 420.0, 515.0, 610.0])
    s = np.array([0.3, 0.5, 0.6, 0.8])
    k_e, r_s, u_b, r_b, i_o = 0.0107, 0.11, 16.8, 0.02, 1.5
    u_e = esc_input_voltage(w, s, k_e, r_s, u_b, r_b, i_o)
    i = (s * u_e - k_e * w) / r_s
    assert u_e == pytest.approx(u_b - r_b * (np.sum(s * i) + i_o), rel=1e-14)


def test_hover_is_the_performance_hover(quad):
    # all rotors at the hover throttle: the steady state of the dynamic model is the current chain of
    # the performance evaluation (uniform_throttle_point, the same equations at dw/dt = 0)
    v, r = quad
    n = v.n_rotors
    ct, cm = r.dimensional()
    m, b = r.motor, r.battery
    p = uniform_throttle_point(r.hover_throttle, n, ct, cm, m.k_e, m.no_load_current_a, m.resistance_ohm,
                               r.esc_resistance_ohm, b.voltage_v, b.resistance_ohm, r.other_current_a)
    w = np.full(n, float(p["omega"]))
    T, _, dw, cur = propulsor_rates(w, np.full(n, r.hover_throttle), r.arrays())
    # interpolation of the inverse thrust curve (401 throttle points) is the only approximation: 1e-4
    assert np.max(np.abs(dw)) < 1e-4 * float(p["omega"]) / r.time_constant_s
    np.testing.assert_allclose(cur, float(p["i_m"]), rtol=1e-6)
    np.testing.assert_allclose(T, r.hover_thrust_n, rtol=2e-4)
    # and the full plant at that state is an equilibrium (forces balance the weight)
    pp = PlantParams.from_vehicle(v, r)
    x = hover_state_full(pp)
    dx = rhs_full(x, np.full(n, r.hover_throttle), pp.arrays())
    assert abs(dx[5]) < 1e-3 * 9.81
    assert np.max(np.abs(dx[10:13])) < 1e-9


def test_time_constant_is_the_63_percent_time(quad):
    # seed 002 eq. (15): tau = -1/a_f with R_s = R_m + R_e.  A small *differential* throttle step at hover
    # (+2 % on rotors 1, 3, -2 % on 2, 4: an attitude command; the battery current, hence the sag, changes
    # only to second order), integrated with RK4 at 1e-4 s: rotor 1's thrust reaches 63.2 % of its change
    # after tau.  The plant is nonlinear (c_M w^2, table coefficients), so a 2 % step deviates from the
    # linear time by ~1 %; allow 3 %.
    v, r = quad
    n = v.n_rotors
    pp = PlantParams.from_vehicle(v, r)
    P = pp.arrays()
    x = hover_state_full(pp)
    s0 = np.full(n, r.hover_throttle)
    # settle exactly at the hover throttle first (removes the interpolation offset)
    for _ in range(20000):
        x = step_full(x, s0, 1e-4, P)
        x[:6] = 0.0
        x[6:13] = [1, 0, 0, 0, 0, 0, 0]
    T0 = propulsor_rates(x[13:], s0, P[14])[0][0]
    s1 = s0 * np.array([1.02, 0.98, 1.02, 0.98])
    ts, Ts = [], []
    for k in range(8000):
        x = step_full(x, s1, 1e-4, P)
        x[:6] = 0.0
        x[6:13] = [1, 0, 0, 0, 0, 0, 0]
        ts.append((k + 1) * 1e-4)
        Ts.append(propulsor_rates(x[13:], s1, P[14])[0][0])
    Ts = np.array(Ts)
    frac = (Ts - T0) / (Ts[-1] - T0)
    t63 = float(np.interp(1 - math.exp(-1), frac, ts))
    assert t63 == pytest.approx(r.time_constant_s, rel=0.03)


def test_thrust_curve_is_monotone_and_inverts(quad):
    _, r = quad
    assert np.all(np.diff(r.curve_thrust_n) > 0)
    t = np.linspace(0.5, 0.95 * r.command_max, 7)
    s = r.throttle_for_thrust(t)
    np.testing.assert_allclose(np.interp(s, r.curve_throttle, r.curve_thrust_n), t, rtol=1e-12)
    assert r.throttle_for_thrust(r.hover_thrust_n) == pytest.approx(r.hover_throttle, rel=1e-12)
    # the simulation's uniform-thrust table of the same inverse: within 1e-4 in throttle everywhere (largest
    # at the start-up knee of the curve, where the rotor first overcomes I_0; 2049 points, linear pieces)
    from nrotor.model.propulsion import throttle_from_table
    tab = r.inverse_table
    t = np.linspace(0.0, r.command_max, 1001)
    err = [abs(throttle_from_table(x, tab) - r.throttle_for_thrust(x)) for x in t]
    assert max(err) < 1e-4


def test_plausible_reference_quad(quad):
    # a 1.5 kg, 10-inch class quad: hover 4000-7000 rpm, throttle 0.3-0.7, rotor time constant 20-150 ms
    # (measured ESC+motor+prop step responses of this size: ~30-100 ms)
    _, r = quad
    assert 4000 < r.hover_omega_rad_per_s * 30 / math.pi < 7000
    assert 0.3 < r.hover_throttle < 0.7
    assert 0.02 < r.time_constant_s < 0.15
    assert r.command_max > 1.5 * r.hover_thrust_n


def test_missing_parts_name_the_table(tmp_path):
    v = Vehicle.star(4, 0.2, 1.0, [0.01, 0.01, 0.02])
    with pytest.raises(InputError, match="no rotor description"):
        rotor_model_for(v)
    with pytest.raises(InputError, match=r"\[propeller\], \[motor\]"):
        PropulsorRotor.from_vehicle(v)


def test_parts_that_cannot_hover_are_refused(tmp_path):
    text = (EX / "reference_quad.toml").read_text().replace("total_kg = 1.4989828330775545", "total_kg = 15.0")
    assert "total_kg = 15.0" in text
    f = tmp_path / "heavy.toml"
    f.write_text(text)
    with pytest.raises(InputError, match="cannot hover"):
        PropulsorRotor.from_vehicle(load_vehicle(f))


def test_grid_model_hover_agrees_with_the_exact_table():
    # the simulation's propeller is the measured table sampled on a 512-point speed grid; its hover speed
    # (solved on that grid, so the simulated hover is an exact equilibrium) and the exact-table hover of
    # the performance path (Propulsor.steady_state) differ only by the resampling: < 1e-4 relative
    from nrotor.model.components.propulsor import Propulsor
    v = load_vehicle(EX / "mikrokopter_quad_parts.toml")
    r = PropulsorRotor.from_vehicle(v)
    exact = Propulsor(r.propeller, r.motor, r.esc, battery_voltage_v=r.battery.voltage_v).steady_state(
        r.hover_thrust_n, r.air_density_kg_per_m3)
    assert r.hover_omega_rad_per_s == pytest.approx(float(exact.omega_rad_per_s), rel=1e-4)
    # and the grid hover is at rest in the integrated model to rounding (the inverse-curve interpolation
    # sets the throttle to 1e-6)
    n = v.n_rotors
    _, _, dw, _ = propulsor_rates(np.full(n, r.hover_omega_rad_per_s), np.full(n, r.hover_throttle), r.arrays())
    assert np.max(np.abs(dw)) * r.time_constant_s < 1e-5 * r.hover_omega_rad_per_s
