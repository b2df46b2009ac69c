"""Distributors: seed 000 eq. (14) in our frame, the pseudo-inverse distributor and the saturation rule."""

import math

import numpy as np
import pytest

from nrotor import InputError
from nrotor.model.allocation import (distribute, effectiveness_matrix, general_distributor, star_distributor,
                               wrench_matrix)
from nrotor.model.vehicle import Rotor, Vehicle, star_with_centre_pair_rotors

K_MU = 0.015   # torque-to-thrust ratio, m


def star(n, l=0.3):
    return Vehicle.star(n, l, 1.5, [0.02, 0.02, 0.04])


@pytest.mark.parametrize("n", [4, 6, 8, 12])
def test_star_distributor_decouples_and_has_our_sign_convention(n):
    # B_f @ D for a star, by hand: sum_i 1 = n; sum_i -l sin(phi_i) * -sin(phi_i) = l n / 2;
    # sum_i l cos^2(phi_i) = l n / 2; sum_i w_i k (-1)^i = n k (w_i = (-1)^i); all cross sums vanish
    # (sum sin = sum cos = sum sin cos = 0 over evenly spaced azimuths; sum (-1)^i sin = 0 for even n).
    l = 0.3
    D = star_distributor(n)
    BD = effectiveness_matrix(star(n, l), K_MU) @ D
    assert BD == pytest.approx(np.diag([n, n * l / 2, n * l / 2, n * K_MU]), abs=1e-12)
    # +U_phi -> +M_x (right wing down), +U_theta -> +M_y (nose up), +U_psi -> +M_z (yaw right)
    assert np.all(np.diag(BD) > 0)


def test_seed_printed_roll_sign_would_roll_the_wrong_way():
    # Seed 000 eq. (14) as printed: +U_phi sin(phi_i).  Rotor 2 of a quad is on the right arm (+y): more
    # thrust there gives M_x = -l T_2 < 0 (left wing down) in our frame.
    n = 4
    phi = 2 * np.pi * np.arange(n) / n
    printed_roll_column = np.sin(phi)
    m_x = effectiveness_matrix(star(n), K_MU)[1] @ printed_roll_column
    assert m_x == pytest.approx(-n * 0.3 / 2)
    assert star_distributor(n)[:, 1] == pytest.approx(-printed_roll_column)


@pytest.mark.parametrize("n", [4, 6, 8])
def test_general_distributor_reduces_to_eq14_on_a_star(n):
    l = 0.3
    D = general_distributor(effectiveness_matrix(star(n, l), K_MU))
    # columns of pinv(B_f) = columns of eq. (14) times 1/n, 2/(n l), 2/(n l), 1/(n k) (B_f B_f^T diagonal)
    scale = np.array([1 / n, 2 / (n * l), 2 / (n * l), 1 / (n * K_MU)])
    assert D == pytest.approx(star_distributor(n) * scale, abs=1e-12)


def test_general_distributor_is_a_right_inverse_for_an_asymmetric_layout():
    rotors = star_with_centre_pair_rotors(4, 0.4, spacing_m=0.1)
    rotors[0] = Rotor(np.array([0.45, 0.05, 0.0]), -1)           # a bent arm
    v = Vehicle.from_rotors(rotors, 2.0, [0.05, 0.05, 0.09])
    B = effectiveness_matrix(v, K_MU)
    D = general_distributor(B)
    assert B @ D == pytest.approx(np.eye(4), abs=1e-12)
    # least-norm: D U is orthogonal to the null space of B (brute force with the SVD null space)
    _, _, vt = np.linalg.svd(B)
    null = vt[4:]
    U = np.array([20.0, 0.3, -0.2, 0.05])
    assert null @ (D @ U) == pytest.approx(np.zeros(null.shape[0]), abs=1e-12)


def test_rank_deficient_effectiveness_is_rejected_with_its_rank():
    v = star(4).with_failures([1, 0, 1, 1])                       # rotor 2 failed: 3 usable columns
    with pytest.raises(InputError, match="rank 3 < 4"):
        general_distributor(effectiveness_matrix(v, K_MU))
    same_spin = Vehicle.from_rotors([Rotor(r.position_m, 1) for r in star(6).rotors], 1.5, [0.02, 0.02, 0.04])
    with pytest.raises(InputError, match="rank 3"):                 # yaw row parallel to the lift row
        general_distributor(effectiveness_matrix(same_spin, K_MU))
    with pytest.raises(InputError, match="4 x n"):
        general_distributor(np.ones((3, 4)))


@pytest.mark.parametrize("n", [3, 5, 2, 0])
def test_star_distributor_needs_even_n(n):
    with pytest.raises(InputError, match="even number"):
        star_distributor(n)


def test_distribute_unsaturated_is_the_plain_product():
    D = star_distributor(6)
    U = np.array([0.5, 0.05, -0.03, 0.02])
    assert distribute(U, D, 0.0, 1.0) == pytest.approx(D @ U, abs=1e-15)
    assert distribute(U, D) == pytest.approx(D @ U, abs=1e-15)


def test_distribute_keeps_attitude_and_gives_up_thrust_then_yaw():
    D = star_distributor(4)
    # Collective 0.95 with roll 0.1: rotor 4 would need 1.05.  Roll is kept, the collective drops by 0.05.
    u = distribute([0.95, 0.1, 0.0, 0.0], D, 0.0, 1.0)
    assert u == pytest.approx([0.9, 0.8, 0.9, 1.0], abs=1e-14)
    assert (u[3] - u[1]) / 2 == pytest.approx(0.1)               # roll command intact
    # Yaw is last: with roll needing the full spread, the yaw part is scaled to what fits
    u = distribute([0.5, 0.4, 0.0, 0.2], D, 0.0, 1.0)
    assert u.min() >= 0 and u.max() <= 1
    assert (u[3] - u[1]) / 2 == pytest.approx(0.4)
    # roll/pitch wider than the range (roll 0.8, pitch 0.4: spread 1.6 > 1) is scaled down, direction kept
    u = distribute([0.5, 0.8, 0.4, 0.0], D, 0.0, 1.0)
    roll, pitch = (u[3] - u[1]) / 2, (u[0] - u[2]) / 2
    assert roll / pitch == pytest.approx(2.0)
    assert u.max() - u.min() == pytest.approx(1.0)


def test_distribute_bruteforce_properties():
    # Random commands on a hexacopter: (a) output always inside the bounds; (b) whenever some collective
    # shift makes collective + roll/pitch fit (checked by brute force over a fine grid of shifts), the roll
    # and pitch moments produced equal the commanded ones.
    rng = np.random.default_rng(1)
    v = star(6)
    D = star_distributor(6)
    B = effectiveness_matrix(v, K_MU)
    shifts = np.linspace(-2, 2, 4001)
    for _ in range(300):
        U = np.array([rng.uniform(-0.2, 1.2), *rng.normal(0, 0.3, 3)])
        u = distribute(U, D, 0.0, 1.0)
        assert u.min() >= -1e-12 and u.max() <= 1 + 1e-12
        rp = D[:, 1:3] @ U[1:3]
        base = D[:, 0] * U[0] + rp
        feasible = np.any([(base + s).min() >= 0 and (base + s).max() <= 1 for s in shifts])
        if feasible:
            assert B[1:3] @ u == pytest.approx(B[1:3] @ (D @ U), abs=1e-9)


def test_distribute_input_errors():
    D = star_distributor(4)
    with pytest.raises(InputError, match="U must be 4"):
        distribute([1.0, 2.0], D)
    with pytest.raises(InputError, match="u_min < u_max"):
        distribute([0.5, 0, 0, 0], D, 1.0, 0.0)
    with pytest.raises(InputError, match="n x 4"):
        distribute([0.5, 0, 0, 0], np.ones((4, 3)))
    with pytest.raises(InputError, match="finite"):
        distribute([math.nan, 0, 0, 0], D)


def test_effectiveness_is_the_wrench_restriction():
    # eq. (17) column for a flat rotor at azimuth phi, arm r: [1, -r sin phi, r cos phi, w k]
    v = star(6, 0.3)
    B = effectiveness_matrix(v, K_MU)
    phi = 2 * np.pi * np.arange(6) / 6
    assert B[1] == pytest.approx(-0.3 * np.sin(phi), abs=1e-15)
    assert B[2] == pytest.approx(0.3 * np.cos(phi), abs=1e-15)
    assert B[3] == pytest.approx(K_MU * (-1.0) ** np.arange(1, 7))
    W = wrench_matrix(v.positions_m, np.array([r.axis for r in v.rotors]), v.spins, K_MU)
    assert B[0] == pytest.approx(-W[2])


def test_distribute_with_only_a_lower_bound_keeps_roll_by_raising_the_collective():
    # u_max = inf: low collective 0.05 with roll 0.1 would need rotor 2 at -0.05; the rule lifts the collective
    # by 0.05 instead of clipping (hand: [0.1, 0.0, 0.1, 0.2]), the same result as the jitted core gives.
    D = star_distributor(4)
    u = distribute([0.05, 0.1, 0.0, 0.0], D, 0.0, math.inf)
    assert u == pytest.approx([0.1, 0.0, 0.1, 0.2], abs=1e-15)
    assert distribute([0.05, 0.1, 0.0, 0.0], D, -math.inf, math.inf) == pytest.approx(D @ [0.05, 0.1, 0, 0])
