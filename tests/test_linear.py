"""Linear hover models: seed 002 eqs. (5), (13)-(15), (20)-(22) and the 8-state thrust model."""

import json
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.linalg import expm

from nrotor import InputError
from nrotor.model.allocation import effectiveness_matrix
from nrotor.model.linear import LinearModel, seed002_model, thrust_model
from nrotor.model.vehicle import Vehicle

G = 9.80665

# A typical 10-inch quad propulsor (values of the reference quad's order of magnitude)
C_T, C_M = 1.2e-5, 2.0e-7        # N/(rad/s)^2, N m/(rad/s)^2
K_E = 60 / (2 * math.pi * 890)   # V s/rad for Kv = 890 rpm/V (K_t = K_e in SI)
R_M, U_B, J_M = 0.101, 12.0, 6e-5
ARM, INERTIA = 0.25, np.array([0.0125, 0.0125, 0.023])


def _omega_ss(sigma):
    # (A2): c_M w^2 + (K_t K_e / R) w - K_t sigma U_b / R = 0, positive root
    a, b, c = C_M, K_E * K_E / R_M, -K_E * sigma * U_B / R_M
    return (-b + math.sqrt(b * b - 4 * a * c)) / (2 * a)


def _eq15(w_ss):
    a_f = -K_E * K_E / (J_M * R_M) - 2 * C_M * w_ss / J_M
    b_s = 2 * C_T * w_ss * K_E * U_B / (J_M * R_M)
    return a_f, b_s


def _quad(mass):
    return Vehicle.star(4, ARM, mass, INERTIA)


def test_structure_matches_eq22_block_by_block():
    v = _quad(1.5)
    B_f = effectiveness_matrix(v, C_M / C_T)
    a_f = np.array([-10.0, -11.0, -12.0, -13.0])
    b_s = np.array([40.0, 41.0, 42.0, 43.0])
    s_ss = np.array([0.4, 0.5, 0.6, 0.7])
    m = seed002_model(B_f, 1.5, INERTIA, a_f, b_s, s_ss)
    A, B, lo, hi = m
    n = 4
    assert A.shape == (8 + n, 8 + n) and B.shape == (8 + n, n)
    J = np.diag([-1.5, *INERTIA])
    assert np.array_equal(A[0:4, 0:4], np.zeros((4, 4)))
    assert np.array_equal(A[0:4, 4:8], np.eye(4))
    assert np.array_equal(A[0:4, 8:], np.zeros((4, n)))
    assert np.array_equal(A[4:8, 0:8], np.zeros((4, 8)))
    assert np.allclose(A[4:8, 8:], np.linalg.solve(J, B_f), rtol=1e-15, atol=0)
    assert np.array_equal(A[8:, 0:8], np.zeros((n, 8)))
    assert np.array_equal(A[8:, 8:], np.diag(a_f))
    assert np.array_equal(B[0:8], np.zeros((8, n)))
    assert np.array_equal(B[8:], np.diag(b_s))
    assert np.array_equal(lo, -s_ss) and np.allclose(hi, 1 - s_ss)      # eq. (21)
    assert m.state_names == ("dp_z", "phi", "theta", "psi", "v_z", "w_x", "w_y", "w_z",
                             "dT_1", "dT_2", "dT_3", "dT_4")
    assert m.input_names == ("dsigma_1", "dsigma_2", "dsigma_3", "dsigma_4")


def test_hand_computed_quad_entries():
    # m = 1.5 kg, J = (0.0125, 0.0125, 0.023), arm 0.25 m, k_mu = 0.02 m, rotors at azimuth
    # 0, 90, 180, 270 deg (rotor 2 on the right arm, +y), spins -1, +1, -1, +1.
    # J^-1 B_f by hand:
    #   v_z row:  1 / (-1.5)               = -0.666667 for each rotor
    #   w_x row: -r sin(phi) / Jxx          = [0, -0.25, 0, 0.25] / 0.0125 = [0, -20, 0, 20]
    #   w_y row:  r cos(phi) / Jyy          = [0.25, 0, -0.25, 0] / 0.0125 = [20, 0, -20, 0]
    #   w_z row:  w k_mu / Jzz              = [-1, 1, -1, 1] * 0.02 / 0.023 = -+0.869565
    v = _quad(1.5)
    m = seed002_model(effectiveness_matrix(v, 0.02), 1.5, INERTIA, -15.0, 30.0, 0.45)
    hand = np.array([[-1 / 1.5] * 4, [0, -20, 0, 20], [20, 0, -20, 0],
                     [-0.02 / 0.023, 0.02 / 0.023, -0.02 / 0.023, 0.02 / 0.023]])
    # 1e-12: only rounding of sin/cos of multiples of pi/2 (cos(pi/2) = 6e-17) separates them
    assert np.allclose(m.A[4:8, 8:], hand, rtol=1e-12, atol=1e-12)
    assert np.allclose(m.A[8:, 8:], -15.0 * np.eye(4))
    assert np.allclose(m.B[8:], 30.0 * np.eye(4))
    assert np.allclose(m.u_min, -0.45) and np.allclose(m.u_max, 0.55)


def _nonlinear_rhs(sigma, rotors, mass, inertia):
    """Independent nonlinear model: rigid body (z down) + propulsor (A1), thrusts from w^2."""
    P = np.array([r.position_m for r in rotors])
    w_spin = np.array([r.spin for r in rotors], dtype=float)
    Jb = np.diag(inertia)

    def rhs(t, X):
        phi, th, psi = X[1:4]
        vz = X[4]
        rate = X[5:8]
        om = X[8:]
        T = C_T * om * om
        # moments: r x F with F = (0, 0, -T) (up), plus reaction torque w c_M om^2 about +z
        M = np.zeros(3)
        for i in range(len(rotors)):
            M += np.cross(P[i], [0.0, 0.0, -T[i]])
        M[2] += np.sum(w_spin * C_M * om * om)
        # Euler kinematics (ZYX), exact
        p, q, r = rate
        eul = np.array([p + math.sin(phi) * math.tan(th) * q + math.cos(phi) * math.tan(th) * r,
                        math.cos(phi) * q - math.sin(phi) * r,
                        (math.sin(phi) * q + math.cos(phi) * r) / math.cos(th)])
        vz_dot = G - math.cos(phi) * math.cos(th) * T.sum() / mass
        rate_dot = np.linalg.solve(Jb, M - np.cross(rate, Jb @ rate))
        s = sigma(t) if callable(sigma) else sigma
        om_dot = (K_E / R_M * (s * U_B - K_E * om) - C_M * om * om) / J_M   # seed 002 (A1)
        return np.concatenate([[vz], eul, [vz_dot], rate_dot, om_dot])
    return rhs


def _trimmed_quad():
    # choose the hover throttle, then the mass that this throttle holds (4 T_ss = m g)
    s_ss = 0.55
    w_ss = _omega_ss(s_ss)
    mass = 4 * C_T * w_ss ** 2 / G
    return s_ss, w_ss, mass, _quad(mass)


def test_model_equals_finite_difference_jacobian_of_the_nonlinear_system():
    s_ss, w_ss, mass, v = _trimmed_quad()
    n = 4
    X0 = np.concatenate([np.zeros(8), np.full(n, w_ss)])
    # central differences of the nonlinear rhs, independent of eqs. (15), (17), (22)
    Jx = np.zeros((8 + n, 8 + n))
    Ju = np.zeros((8 + n, n))
    for k in range(8 + n):
        h = 1e-6 * max(1.0, abs(X0[k]))
        e = np.zeros(8 + n)
        e[k] = h
        Jx[:, k] = (_nonlinear_rhs(s_ss, v.rotors, mass, INERTIA)(0, X0 + e)
                    - _nonlinear_rhs(s_ss, v.rotors, mass, INERTIA)(0, X0 - e)) / (2 * h)
    for k in range(n):
        h = 1e-7
        up, dn = np.full(n, s_ss), np.full(n, s_ss)
        up[k] += h
        dn[k] -= h
        Ju[:, k] = (_nonlinear_rhs(up, v.rotors, mass, INERTIA)(0, X0)
                    - _nonlinear_rhs(dn, v.rotors, mass, INERTIA)(0, X0)) / (2 * h)
    # the linear model uses dT = 2 c_T w_ss dw (eq. (A5)): similarity transform x = S X
    S = np.diag(np.concatenate([np.ones(8), np.full(n, 2 * C_T * w_ss)]))
    a_f, b_s = _eq15(w_ss)
    m = seed002_model(effectiveness_matrix(v, C_M / C_T), mass, INERTIA, a_f, b_s, s_ss)
    A_fd = S @ Jx @ np.linalg.inv(S)
    B_fd = S @ Ju
    # central differences with h ~ 1e-6 relative: truncation ~h^2 and rounding ~1e-16/h,
    # so 1e-6 relative to the largest entry is a safe bound
    assert np.allclose(m.A, A_fd, rtol=1e-6, atol=1e-6 * np.abs(m.A).max())
    assert np.allclose(m.B, B_fd, rtol=1e-6, atol=1e-6 * np.abs(m.B).max())


def test_step_response_matches_nonlinear_simulation_for_a_small_throttle_step():
    s_ss, w_ss, mass, v = _trimmed_quad()
    n = 4
    a_f, b_s = _eq15(w_ss)
    m = seed002_model(effectiveness_matrix(v, C_M / C_T), mass, INERTIA, a_f, b_s, s_ss)
    du = np.array([2e-3, 0.0, -1e-3, 0.0])       # small steps on rotors 1 and 3 (pitch + heave)
    t_end = 0.1
    X0 = np.concatenate([np.zeros(8), np.full(n, w_ss)])
    sol = solve_ivp(_nonlinear_rhs(s_ss + du, v.rotors, mass, INERTIA), (0, t_end), X0,
                    rtol=1e-11, atol=1e-13, method="DOP853")
    Xn = sol.y[:, -1]
    x_nl = np.concatenate([Xn[:8], C_T * Xn[8:] ** 2 - C_T * w_ss ** 2])   # true thrust deviation
    # linear: x(t) = [I 0] expm([[A, B], [0, 0]] t) [0; du]  (exact for a constant input)
    nx = m.n_states
    M = np.zeros((nx + n, nx + n))
    M[:nx, :nx], M[:nx, nx:] = m.A, m.B
    x_lin = (expm(M * t_end) @ np.concatenate([np.zeros(nx), du]))[:nx]
    # the difference is second order in the step (du ~ 2e-3 of full throttle): relative
    # error O(du / sigma_ss) ~ 4e-3 (0.3 % seen); 1 % of each state's response bounds it.
    # States the linear model leaves at zero (roll, roll rate, untouched thrusts) move in the
    # nonlinear model only through second-order gyroscopic coupling: below 1e-6.
    for k, name in enumerate(m.state_names):
        if abs(x_lin[k]) > 1e-9:
            assert x_nl[k] == pytest.approx(x_lin[k], rel=1e-2), name
        else:
            assert abs(x_nl[k]) < 1e-6, name
    # a check that cannot pass trivially: pitch, heave and two thrusts responded
    assert abs(x_lin[2]) > 1e-4 and abs(x_lin[0]) > 1e-5 and abs(x_lin[8]) > 1e-2


def test_thrust_model_structure_and_box_shift():
    v = _quad(1.2)
    B_f = effectiveness_matrix(v, 0.015)
    m = thrust_model(B_f, 1.2, INERTIA, t_max=8.0)
    A, B, lo, hi = m
    assert A.shape == (8, 8) and B.shape == (8, 4)
    assert np.array_equal(A[0:4, 4:8], np.eye(4)) and np.count_nonzero(A) == 4
    # same rigid-body block as the seed-002 model: B equals A_seed[0:8, 8:]
    s = seed002_model(B_f, 1.2, INERTIA, -10.0, 10.0, 0.5)
    assert np.array_equal(B, s.A[0:8, 8:])
    # gravity by shifting the box: f_ss = m g / 4 each, u in [-f_ss, T_max - f_ss]
    f_ss = 1.2 * G / 4
    assert np.allclose(lo, -f_ss, rtol=1e-12) and np.allclose(hi, 8.0 - f_ss, rtol=1e-12)
    # the box contains 0 (hover): B_f (u + f_ss) = m g e_1 at u = 0
    assert np.allclose(B_f @ (-lo), [1.2 * G, 0, 0, 0], atol=1e-12)
    with pytest.raises(InputError, match="cannot hover"):
        thrust_model(B_f, 1.2, INERTIA, t_max=2.0)


def test_to_dict_is_the_doc_json_format():
    m = seed002_model(effectiveness_matrix(_quad(1.0), 0.02), 1.0, INERTIA, -12.0, 25.0, 0.4)
    d = json.loads(json.dumps(m.to_dict()))
    for k in ("A", "B", "u_min", "u_max", "state_names", "input_names"):
        assert k in d
    assert np.array_equal(np.array(d["A"]), m.A) and len(d["u_min"]) == 4
    assert isinstance(m, LinearModel) and m.to_statespace().nstates == 12


@pytest.mark.parametrize("kw", [dict(mass_kg=-1.0), dict(inertia_diag=[0.01, 0.0, 0.02]),
                                dict(a_f=5.0), dict(b_sigma=-1.0), dict(sigma_ss=1.5),
                                dict(a_f=[-1.0, -2.0]), dict(B_f=np.ones((3, 4)))])
def test_bad_input_raises_input_error(kw):
    args = dict(B_f=effectiveness_matrix(_quad(1.0), 0.02), mass_kg=1.0, inertia_diag=INERTIA,
                a_f=-12.0, b_sigma=25.0, sigma_ss=0.4)
    args.update(kw)
    with pytest.raises(InputError):
        seed002_model(**args)


# ----------------------------------------------------------------------------- from a vehicle file
REF = __import__("pathlib").Path(__file__).resolve().parents[1] / "examples" / "reference_quad.toml"


def test_reference_quad_seed002_model_by_hand():
    # Reference quad (examples/reference_quad.toml), values of tests/test_performance.py:
    #   rho = 1.18249, c_T = 1.22732e-5, c_M = 2.15099e-7, w_ss = 547.205 rad/s (T_ss = 3.675 N),
    #   K_e = K_t = 0.0106754 V s/rad, R_m = 0.101 ohm, U_b = 12 V.
    # Inertia J = propeller m D^2/12 + motor bell 0.4 m_m (d/2)^2
    #   = 0.013 * 0.254^2 / 12 + 0.4 * 0.055 * 0.014^2 = 6.98923e-5 + 4.312e-6 = 7.42043e-5 kg m^2
    # eq. (15): a_f = -K_t K_e / (J R_m) - 2 c_M w / J = -15.2060 - 3.1724 = -18.3785 1/s
    #           b_s = 2 c_T w K_t U_b / (J R_m) = 229.590 N/s
    # (A2):     sigma_ss = (K_e w + R_m c_M w^2 / K_t) / U_b = (5.84161 + 0.609364) / 12 = 0.537583
    # (no no-load current and no ESC resistance in (A1), as the seed writes it)
    from nrotor.model.linear import seed002_model_from_vehicle
    from nrotor.model.vehicle import load_vehicle
    m = seed002_model_from_vehicle(load_vehicle(REF))
    # hand values with 6 significant digits: 2e-5 relative covers their rounding
    assert np.allclose(np.diag(m.A[8:, 8:]), -18.3785, rtol=2e-5)
    assert np.allclose(np.diag(m.B[8:]), 229.590, rtol=2e-5)
    assert np.allclose(m.u_min, -0.537583, rtol=2e-5) and np.allclose(m.u_max, 1 - 0.537583, rtol=2e-5)
    # rigid-body block: 1/(-m) with m = 14.7 / g, arm 0.225 m over J_xx = 0.015
    assert np.allclose(m.A[4, 8:], -G / 14.7, rtol=1e-12)
    assert m.A[6, 8] == pytest.approx(0.225 / 0.015, rel=1e-12)


def test_units_in_the_file_do_not_change_the_model(tmp_path):
    # same vehicle with grams/mm/mohm/g cm^2 instead of SI fields -> identical model
    text = REF.read_text()
    alt = (text.replace("arm_length_m = 0.225", "arm_length_mm = 225.0")
               .replace("ixx_kg_m2 = 0.0150", "ixx_g_cm2 = 150000.0")
               .replace("resistance_ohm = 0.101", "resistance_mohm = 101.0")
               .replace("diameter_in = 10.0", "diameter_m = 0.254")
               .replace("mass_g = 55.0", "mass_kg = 0.055")
               .replace("diameter_mm = 28.0", "diameter_m = 0.028"))
    assert alt.count("_mm = 225.0") == 1 and "resistance_mohm" in alt
    p = tmp_path / "alt.toml"
    p.write_text(alt)
    from nrotor.model.linear import seed002_model_from_vehicle, thrust_model_from_vehicle
    from nrotor.model.vehicle import load_vehicle
    a, b = seed002_model_from_vehicle(load_vehicle(REF)), seed002_model_from_vehicle(load_vehicle(p))
    # unit factors are exact decimal scalings: equal to rounding
    assert np.allclose(a.A, b.A, rtol=1e-12, atol=0) and np.allclose(a.B, b.B, rtol=1e-12, atol=0)
    ta = thrust_model_from_vehicle(load_vehicle(REF))
    # T_max: the (A1) steady thrust at full throttle, c_T w^2 with w the root of
    # c_M w^2 + (K_t K_e / R) w - K_t U_b / R = 0 (closed form computed here)
    # c_T, c_M, K_e at full precision from the hand computation of tests/test_performance.py
    cT, cM, ke, r = 1.2273199791276521e-5, 2.150992327588701e-7, 0.01067536251433357, 0.101
    bq = ke * ke / r
    w = (-bq + math.sqrt(bq * bq + 4 * cM * ke * 12.0 / r)) / (2 * cM)
    assert np.allclose(ta.u_max - ta.u_min, cT * w * w, rtol=1e-9)   # rounding of the quoted c_T, c_M
    assert np.allclose(ta.u_min, -14.7 / 4, rtol=1e-12)


def test_from_vehicle_errors(tmp_path):
    from nrotor.model.linear import seed002_model_from_vehicle
    from nrotor.model.vehicle import load_vehicle
    p = tmp_path / "heavy.toml"
    p.write_text(REF.read_text().replace("total_kg = 1.4989828330775545", "total_kg = 5.0"))
    with pytest.raises(InputError, match="cannot hover"):
        seed002_model_from_vehicle(load_vehicle(p))
    q = tmp_path / "nomotor.toml"
    import re
    q.write_text(re.sub(r"\[motor\][^\[]*", "", REF.read_text()))      # the [motor] table removed
    with pytest.raises(InputError, match="motor: required table"):
        seed002_model_from_vehicle(load_vehicle(q))
    # a misspelt table is not silently ignored (the loader names the nearest known table)
    q.write_text(REF.read_text().replace("[motor]", "[moter]"))
    with pytest.raises(InputError, match="moter.*unknown table.*did you mean motor"):
        load_vehicle(q)


def test_coaxial_hexacopter_from_vehicle_uses_the_trim():
    import tomllib
    from nrotor.model.linear import seed002_model_from_vehicle
    data = tomllib.loads(REF.read_text())
    data["frame"] = {"layout": "star_with_centre_pair", "n_outer": 4, "arm_length_m": 0.3,
                     "coaxial_spacing_m": 0.08}
    m = seed002_model_from_vehicle(Vehicle.from_dict(data, source="hexa.toml"))
    assert m.A.shape == (14, 14) and m.B.shape == (14, 6)
    # equal shares W/6 -> one operating point for all six propulsors
    assert np.allclose(m.u_min, m.u_min[0], rtol=1e-12)
    # a degraded outer rotor: the minimum-norm trim loads the rotors unevenly -> different
    # sigma_ss; the (A2) throttle increases with thrust, so sigma_ss must be ordered like f_ss
    data["frame"]["efficiency"] = [0.6, 1, 1, 1, 1, 1]
    m2 = seed002_model_from_vehicle(Vehicle.from_dict(data, source="hexa.toml"))
    s = -m2.u_min
    assert s.std() > 1e-3
    from nrotor.model.allocation import effectiveness_matrix
    from nrotor.model.trim import hover_trim
    v2 = Vehicle.from_dict(data, source="hexa.toml")
    f = hover_trim(effectiveness_matrix(v2, 2.150992327588701e-7 / 1.2273199791276521e-5),
                   v2.mass_kg * G).thrusts_n
    assert np.all(np.diff(s[np.argsort(f)]) >= -1e-12)


def test_nrotor_doc_reads_the_model_json(tmp_path, capsys):
    # the to_dict() format is the contract of `nrotor doc SYSTEM.json`
    from nrotor.cli import main
    from nrotor.controllability import doc
    from nrotor.model.linear import seed002_model_from_vehicle
    from nrotor.model.vehicle import load_vehicle
    m = seed002_model_from_vehicle(load_vehicle(REF))
    p = tmp_path / "quad_system.json"
    p.write_text(json.dumps(m.to_dict()))
    assert main(["doc", str(p), "--tr", "0.1", "--steps", "10", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    # same engine, same inputs after a JSON round trip of doubles (repr is exact): rounding only
    assert out["value"] == pytest.approx(doc(*m, 0.1, steps=10).value, rel=1e-12)
