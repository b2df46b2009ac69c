"""Property tests (hypothesis) of the parts-based rotor model on random, physically sized power trains.

Invariants, for any propeller / motor / ESC / battery that can hover the vehicle:
* the static thrust curve increases with throttle, and its inverse returns the hover throttle at hover thrust;
* at the hover throttle the dynamic model is at rest (dw/dt ~ 0) and gives the hover thrust;
* the propulsor time constant tau = -1/a_f is positive and below the mechanical bound J R_s / (K_t K_e)
  (seed 002 eq. (15): the aerodynamic term only makes the pole faster);
* the battery's terminal voltage lies between 0 and U_b while it delivers current.
"""
import math

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from nrotor.model.components import ESC, Atmosphere, Battery, ConstantPropeller, Motor
from nrotor.model.propulsion import PropulsorRotor, esc_input_voltage, propulsor_rates

G0 = 9.80665


@st.composite
def power_trains(draw):
    d_in = draw(st.floats(5.0, 18.0))                      # propeller diameter, in
    d = d_in * 0.0254
    # eq. (8)-like constants: c_T ~ C_T rho D^4 / (4 pi^2), C_T in 0.08-0.15, C_P/C_T in 0.3-0.6
    ct_u = draw(st.floats(0.08, 0.15))
    cp_ratio = draw(st.floats(0.3, 0.6))
    rho = 1.225
    c_t = ct_u * rho * d ** 4 / (4 * math.pi ** 2)
    c_m = cp_ratio * ct_u * rho * d ** 5 / (8 * math.pi ** 3)
    prop = ConstantPropeller(diameter_m=d, mass_kg=0.002 * d_in ** 1.5, c_t=c_t, c_m=c_m)
    cells = draw(st.integers(2, 6))
    kv_rpm = draw(st.floats(300.0, 2800.0))
    motor = Motor(kv_rpm * math.pi / 30, draw(st.floats(0.2, 1.5)), 10.0, draw(st.floats(0.02, 0.3)),
                  draw(st.floats(0.03, 0.2)), 0.028, 40.0)
    esc = ESC(resistance_ohm=draw(st.floats(0.0, 0.02)), max_current_a=60.0)
    batt = Battery(voltage_v=3.7 * cells, capacity_c=3.6 * 4000, resistance_ohm=draw(st.floats(0.0, 0.08)))
    n = draw(st.sampled_from([4, 6, 8]))
    hover_fraction = draw(st.floats(0.15, 0.6))           # hover thrust as a share of the static maximum
    return prop, motor, esc, batt, n, hover_fraction


def _build(pt):
    prop, motor, esc, batt, n, frac = pt
    probe = PropulsorRotor.build(prop, motor, esc, batt, Atmosphere(), n, 1.0 * G0, 0.01, 0.5)
    t_h = frac * probe.command_max
    return PropulsorRotor.build(prop, motor, esc, batt, Atmosphere(), n, n * t_h, t_h, 0.5)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(power_trains())
def test_parts_model_invariants(pt):
    r = _build(pt)
    n = r.n_rotors
    assert np.all(np.diff(r.curve_thrust_n) > 0)
    assert 0.0 < r.hover_throttle < 1.0
    assert r.throttle_for_thrust(r.hover_thrust_n) == r.hover_throttle
    w = np.full(n, r.hover_omega_rad_per_s)
    T, _, dw, cur = propulsor_rates(w, np.full(n, r.hover_throttle), r.arrays())
    # interpolation of the curve (401 throttle points) bounds the residual: 1e-3 of the speed per tau
    assert np.max(np.abs(dw)) * r.time_constant_s < 1e-3 * r.hover_omega_rad_per_s
    np.testing.assert_allclose(T, r.hover_thrust_n, rtol=1e-9)
    m = r.motor
    tau_mech = r.inertia_kg_m2 * r.series_resistance_ohm / (m.k_t * m.k_e)
    assert 0.0 < r.time_constant_s < tau_mech
    u_e = esc_input_voltage(w, np.full(n, r.hover_throttle), m.k_e, r.series_resistance_ohm,
                            r.battery.voltage_v, r.battery.resistance_ohm, r.other_current_a)
    assert 0.0 < u_e <= r.battery.voltage_v
    assert np.all(cur > 0)
