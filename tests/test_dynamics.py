"""Rigid-body and rotor dynamics (seed 000 eqs. (15)-(22) and the full Newton-Euler model)."""

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from nrotor import InputError
from nrotor.model.allocation import wrench_matrix
from nrotor.model.dynamics import (PlantParams, body_wrench, euler_from_quat, full_from_seed, hover_state_full,
                             hover_state_seed, quat_from_euler, quat_to_rotation, rhs_full, rhs_seed,
                             seed_from_full, simulate_open_loop, step_full, step_seed)
from nrotor.model.rotor import RotorModel
from nrotor.model.vehicle import Vehicle

C_T, C_Q = 1.53e-5, 2.2e-7      # N/(rad/s)^2, N m/(rad/s)^2 (a 10-inch propeller, C_QT = 0.0144 m)
J_DIAG = [0.0125, 0.0135, 0.0231]


def plant(n=4, J_r=6e-5, tau=0.05, inertia=J_DIAG, mass=0.855, l=0.245):
    v = Vehicle.star(n, l, mass, inertia)
    return PlantParams.from_arrays(mass, 9.81, v.inertia_kg_m2, v.positions_m, np.array([r.axis for r in v.rotors]),
                                   v.spins, C_T, C_Q, tau, J_r)


def free_body(inertia, J_r=0.0, n=4):
    """No aerodynamic forces (c_t, c_q negligible) and no gravity effect on rotation."""
    v = Vehicle.star(n, 0.2, 1.0, inertia)
    return PlantParams.from_arrays(1.0, 9.81, v.inertia_kg_m2, v.positions_m, np.array([r.axis for r in v.rotors]),
                                   v.spins, 1e-300, 0.0, 0.03, J_r)


# ----------------------------------------------------------------------------- equilibrium, wrench
@pytest.mark.parametrize("n", [4, 6, 8])
def test_hover_is_an_equilibrium_for_both_models(n):
    pp = plant(n)
    P = pp.arrays()
    # hand: sum c_t Omega^2 = m g  =>  Omega = sqrt(0.855 * 9.81 / (n * 1.53e-5))
    assert pp.hover_omega() == pytest.approx(math.sqrt(0.855 * 9.81 / (n * C_T)))
    xf, xs = hover_state_full(pp), hover_state_seed(pp)
    for _ in range(487):                          # 1 s at the seed's 487 Hz
        xf = step_full(xf, xf[13:].copy(), 1 / 487, P)
        xs = step_seed(xs, xs[12:].copy(), 1 / 487, P)
    # rounding of m g - sum T (~1e-15 m/s^2) integrated over 1 s: far below 1e-9 m
    assert np.abs(xf[:13] - hover_state_full(pp)[:13]).max() < 1e-9
    assert np.abs(xs[:12]).max() < 1e-9


def test_wrench_matches_allocation_wrench_matrix_for_tilted_rotors():
    rng = np.random.default_rng(3)
    n = 6
    pos = rng.normal(0, 0.3, (n, 3))
    axes = rng.normal(0, 1, (n, 3)) + [0, 0, -2]
    spins = np.array([1, -1, 1, -1, 1, -1.0])
    eff = np.array([1, 0.8, 1, 0.5, 1, 1.0])
    pp = PlantParams.from_arrays(2.0, 9.81, [0.03, 0.04, 0.06], pos, axes, spins, C_T, C_Q, 0.05, 0.0, eff)
    om = rng.uniform(200, 600, n)
    F, M = body_wrench(om, pp.arrays())
    W = wrench_matrix(pos, axes, spins, C_Q / C_T, eff) @ (C_T * om ** 2)
    assert np.r_[F, M] == pytest.approx(W, rel=1e-12, abs=1e-14)
    # and the rigid-body derivative at rest uses exactly this wrench: m dv/dt = R F + m g e_z, J dw/dt = M
    x = np.zeros(13 + n)
    x[6:10] = quat_from_euler(0.3, -0.2, 1.0)
    x[13:] = om
    dx = rhs_full(x, om, pp.arrays())
    R = Rotation.from_euler("ZYX", [1.0, -0.2, 0.3]).as_matrix()
    assert dx[3:6] == pytest.approx(R @ F / 2.0 + [0, 0, 9.81], rel=1e-12)
    assert dx[10:13] == pytest.approx(np.linalg.solve(np.diag([0.03, 0.04, 0.06]), M), rel=1e-12)


def test_quaternion_helpers_against_scipy():
    for phi, th, psi in [(0.1, 0.2, 0.3), (-1.2, 0.7, 2.9), (2.5, -1.1, -0.4)]:
        q = quat_from_euler(phi, th, psi)
        R_ref = Rotation.from_euler("ZYX", [psi, th, phi]).as_matrix()   # R = Rz Ry Rx, body -> earth
        assert quat_to_rotation(q) == pytest.approx(R_ref, abs=1e-14)
        assert euler_from_quat(q) == pytest.approx([phi, th, psi], abs=1e-12)
    x = np.r_[1.0, 2.0, -3.0, 0.1, 0.2, 0.3, quat_from_euler(0.2, -0.1, 0.5), 0.3, -0.2, 0.1, 300, 310, 320, 330]
    assert full_from_seed(seed_from_full(x)) == pytest.approx(x, abs=1e-13)


# ----------------------------------------------------------------------------- rigid body checks
def top_state(w0, n=4):
    x = np.zeros(13 + n)
    x[6] = 1.0
    x[10:13] = w0
    return x


def invariants(x, J, J_r=0.0, spins=None, axes=None):
    R = quat_to_rotation(x[6:10])
    w = x[10:13]
    h = np.zeros(3) if spins is None else J_r * (spins * x[13:]) @ axes
    return 0.5 * w @ J @ w, R @ (J @ w + h)


def test_torque_free_asymmetric_top_conserves_energy_and_momentum_to_rk4_order():
    J = np.diag([0.01, 0.02, 0.03])
    w0 = [2.0, 0.1, 1.0]                       # near the intermediate axis would tumble; this precesses
    pp = free_body(np.diag(J))
    P = pp.arrays()
    E0, L0 = invariants(top_state(w0), J)
    errs = []
    for dt in (4e-3, 2e-3):
        x = top_state(w0)
        for _ in range(int(round(2.0 / dt))):
            x = step_full(x, np.zeros(4), dt, P)
        E, L = invariants(x, J)
        errs.append(max(abs(E - E0) / E0, np.linalg.norm(L - L0) / np.linalg.norm(L0)))
    # RK4: global error ~ C dt^4, so halving dt divides the drift by ~16 (8..32 allows for the
    # quaternion renormalisation and rounding); the absolute drift is tiny at these steps.
    assert errs[0] < 1e-6
    assert 8 < errs[0] / errs[1] < 32


def test_torque_free_body_with_products_of_inertia():
    # A full (non-diagonal) inertia tensor, J = R0 diag(0.01, 0.02, 0.03) R0^T: same invariants.
    R0 = Rotation.from_euler("ZYX", [0.4, -0.3, 0.7]).as_matrix()
    J = R0 @ np.diag([0.01, 0.02, 0.03]) @ R0.T
    v = Vehicle.star(4, 0.2, 1.0, J)
    pp = PlantParams.from_arrays(1.0, 9.81, J, v.positions_m, [0, 0, -1], v.spins, 1e-300, 0.0, 0.03)
    x = top_state([1.5, -0.8, 0.6])
    E0, L0 = invariants(x, J)
    for _ in range(2000):
        x = step_full(x, np.zeros(4), 1e-3, pp.arrays())
    E, L = invariants(x, J)
    # RK4 at 1 ms over 2 s: drift ~1e-13 relative for the diagonal case above; allow 1e-10
    assert abs(E - E0) < 1e-10 * E0
    assert np.linalg.norm(L - L0) < 1e-10 * np.linalg.norm(L0)


def test_gyroscopic_coupling_conserves_total_angular_momentum():
    # Spinning rotors (held at constant speed) plus a tumbling body: no external moment, so the total
    # angular momentum R (J w + h_r) is constant in the earth frame.  A wrong sign of the w x h_r term
    # breaks this at first order.
    J = np.diag([0.01, 0.012, 0.02])
    pp = free_body(np.diag(J), J_r=1e-4)
    P = pp.arrays()
    x = top_state([0.5, -0.3, 0.2])
    x[13:] = [400.0, 300.0, 420.0, 310.0]       # net rotor momentum J_r sum(w Omega) != 0
    _, L0 = invariants(x, J, 1e-4, pp.spins, pp.axes)
    for _ in range(1000):
        x = step_full(x, x[13:].copy(), 1e-3, P)
    _, L = invariants(x, J, 1e-4, pp.spins, pp.axes)
    assert np.linalg.norm(L - L0) < 1e-9 * np.linalg.norm(L0)   # RK4 at 1 ms, 1 s: ~1e-12 observed
    # the body rates did change (the gyroscopic terms act)
    assert np.linalg.norm(x[10:13] - [0.5, -0.3, 0.2]) > 1e-2


def test_rotor_spin_up_reaction_turns_the_body_the_other_way():
    # Rotors 2 and 4 (anticlockwise seen from above, w = +1) spin up from rest with no drag.  Their spin
    # vector points up (-z), h_z = J_r sum_i w_i Omega_i a_z = -J_r (Omega_2 + Omega_4); the total
    # J_z w_z + h_z stays 0, so the body turns the other way: clockwise seen from above, w_z > 0.
    J = np.diag([0.01, 0.01, 0.02])
    pp = free_body(np.diag(J), J_r=1e-4)
    x = top_state([0.0, 0.0, 0.0])
    cmd = np.array([0.0, 500.0, 0.0, 500.0])
    for _ in range(200):
        x = step_full(x, cmd, 1e-3, pp.arrays())
    h_z = -1e-4 * (x[14] + x[16])
    assert x[12] == pytest.approx(-h_z / 0.02, rel=1e-10)       # exact conservation, rounding only
    assert x[12] > 0      # clockwise seen from above is positive about z-down


def test_constant_moment_gives_linear_rate():
    # Quad, rotor 4 (left arm, -y) faster than rotor 2 (right arm): M_x = -l (T_2 - T_4) > 0 (hand).
    # Omega^2 moved by -+d on the two (same-spin) rotors so the yaw torque stays zero.
    # Rotation about a principal axis from rest: w x J w = 0, so w_x(t) = M_x t / I_x exactly.
    pp = plant(J_r=0.0)
    om = pp.hover_omega()
    d = 2e4
    om[1] = math.sqrt(om[1] ** 2 - d)
    om[3] = math.sqrt(om[3] ** 2 + d)
    m_x = -0.245 * C_T * (om[1] ** 2 - om[3] ** 2)
    F, M = body_wrench(om, pp.arrays())
    assert m_x == pytest.approx(2 * 0.245 * C_T * d)
    assert M == pytest.approx([m_x, 0.0, 0.0], abs=1e-15)
    x = hover_state_full(pp)
    x[13:] = om
    for _ in range(100):
        x = step_full(x, om, 1e-3, pp.arrays())
    assert x[10] == pytest.approx(m_x * 0.1 / J_DIAG[0], rel=1e-10)   # RK4 is exact on a linear ramp
    assert abs(x[11]) < 1e-12 and abs(x[12]) < 1e-12


@pytest.mark.parametrize("model", ["full", "seed"])
def test_rotor_lag_is_first_order(model):
    # eq. (15): tau dOmega/dt = Omega_cmd - Omega  =>  Omega(t) = Omega_cmd (1 - exp(-t / tau)).
    pp = plant(tau=0.04)
    cmd = np.full(4, 400.0)
    x0 = np.zeros(17 if model == "full" else 16)
    if model == "full":
        x0[6] = 1.0
    res = simulate_open_loop(model, x0, lambda t, x: cmd, 0.2, 1e-3, pp)
    om = res.x[:, -4:]
    exact = 400.0 * (1 - np.exp(-res.t / 0.04))
    # RK4 on a linear ODE: relative error ~ (dt/tau)^4 / 120 per step; 1e-6 of 400 rad/s is ample
    assert np.abs(om - exact[:, None]).max() < 400.0 * 1e-6


# ----------------------------------------------------------------------------- seed form
def test_seed_translation_eqs_20_22_match_the_full_model():
    # Level thrust m g at any yaw: eq. (22) with cos(theta) cos(phi) gives dZ/dt^2 = 0 (printed cos(psi)
    # would give -g at psi = 90 deg).  Tilted: hand closed form dv_N/dt = -g sin(theta) at phi = psi = 0.
    pp = plant()
    P = pp.arrays()
    om = pp.hover_omega()
    xs = hover_state_seed(pp)
    xs[8] = math.pi / 2
    assert rhs_seed(xs, om, P)[3:6] == pytest.approx([0, 0, 0], abs=1e-12)
    for phi, th, psi in [(0.0, 0.3, 0.0), (0.4, -0.2, 1.3), (-0.7, 0.5, -2.0)]:
        xs = hover_state_seed(pp)
        xs[6:9] = [phi, th, psi]
        xf = full_from_seed(xs)
        a_seed = rhs_seed(xs, om, P)[3:6]
        a_full = rhs_full(xf, om, P)[3:6]
        assert a_seed == pytest.approx(-a_full, abs=1e-12)      # (X, Y, Z) = -(N, E, D)
        if (phi, psi) == (0.0, 0.0):
            assert a_full[0] == pytest.approx(-9.81 * math.sin(th))


def test_seed_rotational_eqs_equal_body_rate_dynamics_when_level():
    # At zero angles the Euler rates are the body rates, so eqs. (17)-(19) must equal Newton-Euler
    # (diagonal inertia), including the gyroscopic J_r rate Omega_r terms and J_r dOmega_r/dt.
    pp = plant(n=6, J_r=1e-4)
    P = pp.arrays()
    xf = hover_state_full(pp)
    xf[10:13] = [0.3, -0.5, 0.8]
    xf[13:] += np.array([30, -10, 20, -40, 5, 15.0])
    cmd = pp.hover_omega() + np.array([50, 0, -20, 10, 0, 30.0])
    assert rhs_seed(seed_from_full(xf), cmd, P)[9:12] == pytest.approx(rhs_full(xf, cmd, P)[10:13], rel=1e-12)


def _roll_trajectories(amp, yaw_rate, t_end=0.5, n=4):
    pp = plant(n, J_r=6e-5)
    om = pp.hover_omega()
    cmd = om.copy()
    cmd[1] -= 0.5 * amp * 40       # a constant roll-moment differential, scaled with amp
    cmd[3] += 0.5 * amp * 40
    xs = hover_state_seed(pp)
    xs[6:9] = [amp, 0.5 * amp, 0.0]
    xs[9:12] = [0.0, 0.0, yaw_rate]
    xf = full_from_seed(xs)
    rs = simulate_open_loop("seed", xs, lambda t, x: cmd, t_end, 1e-3, pp)
    rf = simulate_open_loop("full", xf, lambda t, x: cmd, t_end, 1e-3, pp)
    diff = np.angle(np.exp(1j * (rs.euler() - rf.euler())))     # wrapped to (-pi, pi]
    return np.abs(diff).max()


def test_seed_form_agrees_near_hover_to_second_order_and_departs_at_large_angles():
    # The seed form treats Euler-angle rates as body rates; the kinematic error is ~ rate * angle, so for
    # angles and rates both scaled by a, the difference between the models scales like a^2.
    d1 = _roll_trajectories(0.01, 0.01)
    d2 = _roll_trajectories(0.02, 0.02)
    assert d1 < 1e-4
    assert 3.0 < d2 / d1 < 5.0          # ~4 for a second-order effect (higher orders shift it a little)
    # 60 deg roll with a 1 rad/s yaw rate: after 0.5 s the models disagree by ~0.23 rad (13 deg), about
    # 16000 times the small-angle difference -- far beyond any integration error (RK4 at 1 ms: < 1e-10)
    big = _roll_trajectories(math.radians(60), 1.0)
    assert big > 0.15


# ----------------------------------------------------------------------------- construction and errors
def test_from_vehicle_uses_rotor_model():
    v = Vehicle.star(6, 0.3, 1.5, [0.02, 0.02, 0.04])
    r = RotorModel(radius_m=0.12, thrust_coefficient=0.015, torque_coefficient=0.0015, time_constant_s=0.03,
                   inertia_kg_m2=2e-5)
    pp = PlantParams.from_vehicle(v, r)
    c_t, c_q = r.dimensional()
    assert np.all(pp.c_t == c_t) and np.all(pp.c_q == c_q) and np.all(pp.tau == 0.03)
    assert pp.J_r == 2e-5 and pp.arm == pytest.approx(0.3) and pp.n_rotors == 6
    assert len(pp.arrays()) == 15
    assert pp.inertia_inv @ pp.inertia == pytest.approx(np.eye(3))
    assert set(pp.to_dict()) >= {"mass", "c_t", "tau"}


def test_failed_rotor_gives_no_thrust():
    v = Vehicle.star(4, 0.25, 1.0, [0.01, 0.01, 0.02]).with_failures([1, 1, 0, 1])
    r = RotorModel(radius_m=0.1, thrust_coefficient=0.015, torque_coefficient=0.0015)
    pp = PlantParams.from_vehicle(v, r)
    F, M = body_wrench(np.full(4, 400.0), pp.arrays())
    c_t = r.dimensional()[0]
    assert F[2] == pytest.approx(-3 * c_t * 400.0 ** 2)
    assert M[1] == pytest.approx(0.25 * c_t * 400.0 ** 2)       # rotor 3 (rear) is gone: nose up


def test_bad_inputs_raise_input_error():
    pp = plant()
    with pytest.raises(InputError, match="initial state"):
        simulate_open_loop("full", np.zeros(5), lambda t, x: np.zeros(4), 1.0, 0.01, pp)
    with pytest.raises(InputError, match="'full' or 'seed'"):
        simulate_open_loop("euler", np.zeros(17), lambda t, x: np.zeros(4), 1.0, 0.01, pp)
    with pytest.raises(InputError, match="dt > 0"):
        simulate_open_loop("seed", np.zeros(16), lambda t, x: np.zeros(4), 1.0, 0.0, pp)
    with pytest.raises(InputError, match="inertia"):
        PlantParams.from_arrays(1.0, 9.81, [0.1, -0.1, 0.1], np.ones((4, 3)), [0, 0, -1], [1, -1, 1, -1],
                                C_T, C_Q, 0.05)
    with pytest.raises(InputError, match="spins"):
        PlantParams.from_arrays(1.0, 9.81, [0.1, 0.1, 0.1], np.ones((4, 3)), [0, 0, -1], [1, 2, 1, -1],
                                C_T, C_Q, 0.05)
    with pytest.raises(InputError, match="tau"):
        PlantParams.from_arrays(1.0, 9.81, [0.1, 0.1, 0.1], np.ones((4, 3)), [0, 0, -1], [1, -1, 1, -1],
                                C_T, C_Q, 0.0)
    with pytest.raises(InputError, match="mass"):
        PlantParams.from_arrays(-1.0, 9.81, [0.1, 0.1, 0.1], np.ones((4, 3)), [0, 0, -1], [1, -1, 1, -1],
                                C_T, C_Q, 0.05)


def test_omega_r_is_eq16():
    # eq. (16) by hand for a hexacopter: sum (-1)^i Omega^i = -1 + 2 - 3 + 4 - 5 + 6 = 3 (times 100)
    from nrotor.model.dynamics import omega_r
    om = 100.0 * np.arange(1, 7)
    spins = Vehicle.star(6, 0.3, 1.0, [0.01, 0.01, 0.02]).spins
    assert omega_r(om, spins) == pytest.approx(300.0)
    assert omega_r(om, spins) == pytest.approx(np.sum((-1.0) ** np.arange(1, 7) * om))
