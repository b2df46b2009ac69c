"""Linearised loops (seed 000 eqs. (23)-(28)) against closed forms and the nonlinear simulation."""

import math
from pathlib import Path

import control
import numpy as np
import pytest

from nrotor.control.cascade import CascadeConfig
from nrotor.control.metrics import step_metrics
from nrotor.control.plant import LinearPlant, linear_plant, loop_tfs
from nrotor.model.rotor import RotorModel
from nrotor.analysis.simulation import simulate
from nrotor.model.vehicle import Vehicle, load_vehicle

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


@pytest.mark.parametrize("n", [4, 6, 8])
def test_moment_gains_match_star_closed_forms(n):
    # Star + eq. (14): b_phi = (n/2) l 2 c_T W g (sum sin^2 = n/2), b_psi = n 2 c_Q W g, j = n J_r g.
    l, g = 0.3, 40.0
    v = Vehicle.star(n, l, 1.5, [0.02, 0.02, 0.04])
    rm = RotorModel(radius_m=0.1, thrust_coefficient=0.012, torque_coefficient=0.001, inertia_kg_m2=3e-5,
                    pwm_gain_rad_per_s=g)
    c_t, c_q = rm.dimensional()
    w = math.sqrt(1.5 * rm.gravity_m_per_s2 / (n * c_t))
    lp = linear_plant(v, rm)
    assert lp.omega_hover == pytest.approx(w, rel=1e-12)
    assert lp.b[0] == pytest.approx(n / 2 * l * 2 * c_t * w * g, rel=1e-12)
    assert lp.b[1] == pytest.approx(n / 2 * l * 2 * c_t * w * g, rel=1e-12)
    assert lp.b[2] == pytest.approx(n * 2 * c_q * w * g, rel=1e-12)
    assert lp.j_yaw == pytest.approx(n * 3e-5 * g, rel=1e-12)


def test_rate_plant_is_integrator_with_lag():
    # Continuous roll plant b / (I s (tau s + 1)): its step response is b/I (t - tau (1 - e^{-t/tau})),
    # so the slope at t = 2 s is b/I (1 - e^{-40}) = 200 rad/s^2; 0.1 % covers the finite-difference slope.
    lp = LinearPlant((2.0, 2.0, 1.0), 0.0, (0.01, 0.01, 0.02), 0.05, 1 / 487, 300.0)
    t = np.linspace(0, 2, 2001)
    y = control.step_response(lp.rate_tf("roll", discrete=False), t).outputs
    assert np.gradient(y, t)[-1] == pytest.approx(200.0, rel=1e-3)  # e^{-40} lag residue, grid slope
    # the ZOH model agrees with the continuous one at the samples (exact discretisation)
    td = np.arange(0, 1, 1 / 487)
    yd = control.step_response(lp.rate_tf("roll"), td).outputs
    yc = control.step_response(lp.rate_tf("roll", discrete=False), td).outputs
    assert np.squeeze(yd) == pytest.approx(np.squeeze(yc), abs=1e-6 * float(np.abs(yc).max()))


@pytest.fixture(scope="module")
def quad():
    v = load_vehicle(EXAMPLES / "mikrokopter_quad.toml")
    return v, RotorModel.from_vehicle(v), CascadeConfig.from_vehicle(v)


def test_linear_loops_reproduce_nonlinear_simulation_near_hover(quad):
    # The seed's 0.4 rad / 0.4 rad/s steps on the full nonlinear model vs the unit step of the discrete
    # linear loops (same ZOH timing, same filters): rise times within one sample (2 ms) and overshoot
    # within 0.3 points (the only differences are the nonlinear terms: Euler kinematics, Omega^2 thrust).
    v, rm, cfg = quad
    tfs = loop_tfs(v, rm, cfg)
    for loop, dur in [("roll_angle", 4.0), ("roll_rate", 2.5), ("yaw_rate", 2.5)]:
        t = np.arange(int(round(dur / cfg.dt))) * cfg.dt
        y_lin = np.squeeze(control.step_response(tfs[loop].closed_loop, t[t < dur - 0.5]).outputs)
        m_lin = step_metrics(t[t < dur - 0.5], y_lin, amplitude=1.0)
        r = simulate(v, "seed-steps", loops=(loop,))
        m_sim = r.metrics[loop]
        assert abs(m_lin.rise_time_s - m_sim.rise_time_s) <= cfg.dt + 1e-9
        assert m_lin.overshoot_pct == pytest.approx(m_sim.overshoot_pct, abs=0.3)


def test_loops_are_stable_and_margins_reported(quad):
    v, rm, cfg = quad
    tfs = loop_tfs(v, rm, cfg)
    for name, lt in tfs.items():
        assert lt.is_stable(), name
        m = lt.margins()
        assert m["phase_margin_deg"] > 45, name     # Table 2 was designed for > 60 deg (seed 000 §5)
        assert lt.bandwidth_rad_per_s() > 1.0, name


def test_loop_tf_views_and_dict(quad):
    # the transfer-function view has the same frequency response as the state space
    v, rm, cfg = quad
    lt = loop_tfs(v, rm, cfg)["yaw_rate"]
    z = np.exp(1j * 20.0 * cfg.dt)
    assert complex(lt.closed_loop_tf(z)) == pytest.approx(complex(lt.closed_loop(z)), rel=1e-8)
    d = lt.to_dict()
    assert d["stable"] is True and d["phase_margin_deg"] > 60 and d["bandwidth_rad_per_s"] > 10
