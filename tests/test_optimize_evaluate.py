"""Screening and DOC bounds of nrotor.design.evaluate_design against independent computations."""

import itertools
import math

import numpy as np
import pytest

from nrotor.controllability import doc
from nrotor.controllability.continuous import ContinuousProblem
from nrotor.design.evaluate_design import (GroupTable, design_model, phi_functions, phi_integral,
                                           reach_bound, screen, xi1_bound)
from nrotor.design.study import study_from_dict
from nrotor.io.units import G0

HEX = {"layout": {"kind": "star_with_centre_pair", "n_outer": 4, "groups": [1, 1, 1, 1, 2, 2]},
       "mass": {"targets_kg": [10.0]}, "inertia": {"model": "disk"}, "doc": {"recovery_times_s": [0.05]}}


@pytest.fixture(scope="module")
def hexa():
    st = study_from_dict(HEX)
    return st, GroupTable.for_study(st)


def test_phi_functions_against_direct_formulas():
    # away from 0 the direct formulas have no cancellation (|x| >= 0.5: relative error ~1e-15)
    for x in (-40.0, -3.0, -0.6, 0.7, 2.0):
        e = math.exp(x)
        want = ((e - 1) / x, (e - 1 - x) / x ** 2, (e - 1 - x - x * x / 2) / x ** 3)
        assert np.allclose(phi_functions(x), want, rtol=1e-13, atol=0)
    # at the series/formula switch both branches agree (series truncation ~0.5^14/14! ~ 1e-15)
    lo, hi = phi_functions(np.nextafter(-0.5, 0.0)), phi_functions(-0.5)
    assert np.allclose(lo, hi, rtol=1e-12)
    # x -> 0: 1/k!
    assert np.allclose(phi_functions(1e-12), (1.0, 0.5, 1 / 6), rtol=1e-11)
    assert phi_integral(1e-12, 2.0) == pytest.approx(8 / 6, rel=1e-11)


def test_screening_equals_the_per_design_model(hexa):
    # the vectorised arrays (A2)/(15)/(17) must equal the objects of components/, allocation, trim, linear
    st, g = hexa
    ids = [(118, 244), (298, 301), (126, 206)]
    rows = np.array([g.index(list(d)) for d in ids])
    for trim in ("least_squares", "equal_throttle"):
        sc = screen(st, g, rows, 10.0, trim=trim)
        for j, d in enumerate(ids):
            model, veh, f, B_f, _ = design_model(st, g, d, 10.0, trim=trim)
            n = 6
            # rounding only (1e-12); equal_throttle: brentq (xtol 1e-15) vs 60 bisections (2^-60)
            tol = 1e-12 if trim == "least_squares" else 1e-9
            assert np.allclose(sc.thrust_n[j], f, rtol=tol, atol=0)
            assert np.allclose(sc.sigma_ss[j], -model.u_min, rtol=tol)
            assert np.allclose(sc.a_f[j], np.diag(model.A)[8:], rtol=tol)
            assert np.allclose(sc.b_sigma[j], np.diag(model.B[8:, :]), rtol=tol)
            assert np.allclose(sc.k[j].T, model.A[4:8, 8:8 + n], rtol=1e-12)
            assert f.sum() == pytest.approx(10.0 * G0, rel=1e-12)           # eq. (6): lift = weight
            assert np.allclose(B_f[1:] @ f, 0.0, atol=1e-9 * 10 * G0)       # and no moment


def test_geometry_mass_inertia_by_hand(hexa):
    st, g = hexa
    row = g.index([118, 244])
    sc = screen(st, g, row[None, :], 10.0)
    # hubs: l = D_max / 2 = 0.75 m, vehicle diameter 1.5 m; disk: J_xx = m d^2/16 = 10 * 2.25 / 16
    assert sc.arm_length_m[0] == 0.75 and sc.diameter_m[0] == 1.5
    assert np.allclose(sc.inertia_kg_m2[0], [1.40625, 1.40625, 2.8125], rtol=1e-15)
    # least-squares trim of this layout = equal thrusts m g / 6
    assert np.allclose(sc.thrust_n[0], 10 * G0 / 6, rtol=1e-12)
    # tips: l = 0.75 - R_outer (14 in: R = 0.1778 m), diameter 2 (l + R) = 1.5
    st2 = study_from_dict({**HEX, "size": {"diameter_of": "tips"}})
    sc2 = screen(st2, g, row[None, :], 10.0)
    assert sc2.arm_length_m[0] == pytest.approx(0.75 - 7 * 0.0254, rel=1e-14)
    assert sc2.diameter_m[0] == pytest.approx(1.5, rel=1e-14)
    # 29 in outer props (ID 312) overlap their neighbours on a 1.5 m tip-to-tip disk:
    # l = 0.75 - 0.3683 = 0.3817 m, neighbour distance l sqrt(2) = 0.540 m < 2 R = 0.737 m
    big = g.index([312, 118])
    assert screen(st2, g, big[None, :], 10.0).reason[0] == "overlap"
    assert screen(st, g, big[None, :], 10.0).reason[0] not in ("size", "overlap")   # hubs: 1.06 m > 0.737 m


def test_hover_chain_endurance_by_hand(hexa):
    # Shi et al. chain written out here independently of performance_vec, with the closed mass
    # budget: w = sqrt(T/c_T), I_m = c_M w^2 / K_t + I_0, U_o = K_e w + I_m (R_m + R_e); both groups of
    # 118 + 244 are 6S, so they share one pack (group 1's catalogue entry) scaled to the battery mass
    # the budget leaves: m_b = 10 kg - 4 (m_motor + m_prop + m_esc)_118 - 2 (...)_244 (no frame here);
    # Q = Q_entry m_b / m_entry, R_b = R_entry m_entry / m_b; (I_b)(U_b - R_b I_b) = sum U_o I_m, t = Q_u / I_b
    st, g = hexa
    d = (118, 244)
    row = g.index(list(d))
    sc = screen(st, g, row[None, :], 10.0)
    T = 10 * G0 / 6
    assert g.u_b[row[0]] == g.u_b[row[1]]
    P = 0.0
    for gi, nrot in ((0, 4), (1, 2)):
        i = row[gi]
        w = math.sqrt(T / g.c_t[i])
        im = g.c_m[i] * w * w / g.k_e[i] + g.i0[i]
        uo = g.k_e[i] * w + im * (g.r_m[i] + g.esc_r[i])
        P += nrot * uo * im
    m_b = 10.0 - 4 * g.propulsor_mass_kg[row[0]] - 2 * g.propulsor_mass_kg[row[1]]
    assert sc.mass_breakdown["battery"][0] == pytest.approx(m_b, rel=1e-12)
    scale = m_b / g.battery_mass_kg[row[0]]
    ub, rb = g.u_b[row[0]], g.battery_r[row[0]] / scale
    ib = (ub - math.sqrt(ub * ub - 4 * rb * P)) / (2 * rb)      # smaller root
    assert sc.hover_endurance_min[0] == pytest.approx(g.battery_charge_c[row[0]] * scale / ib / 60, rel=1e-10)
    # plausible by construction: hover time <= usable energy / power drawn from the ESCs
    assert sc.hover_endurance_min[0] * 60 <= g.battery_charge_c[row[0]] * scale * ub / P * (1 + 1e-12)


def test_bounds_are_upper_bounds_and_reach_bound_is_exact(hexa):
    st, g = hexa
    rng = np.random.default_rng(7)
    n = len(g.ids)
    combos = np.array(list(itertools.product(range(0, n, 23), range(5, n, 29))))
    sc = screen(st, g, combos, 10.0)
    feas = np.flatnonzero(sc.feasible)[:4]
    assert len(feas) == 4
    for t_r in (0.05, 0.5):
        xb = xi1_bound(sc.k[feas], sc.a_f[feas], sc.b_sigma[feas], sc.sigma_ss[feas], t_r)
        for j, i in enumerate(feas):
            model, *_ = design_model(st, g, sc.ids[i].tolist(), 10.0)
            r = doc(model.A, model.B, model.u_min, model.u_max, t_r, certify=False)
            assert xb[j] >= r.value * (1 - 1e-9)
            prob = ContinuousProblem(model.A, model.B, model.u_min, model.u_max, t_r)
            D = rng.standard_normal((3, 14))
            want = prob.ratio(D)            # the DOC engine's own support evaluation
            got = [reach_bound(sc.k[i:i + 1], sc.a_f[i:i + 1], sc.b_sigma[i:i + 1], sc.sigma_ss[i:i + 1],
                               t_r, D[l:l + 1])[0] for l in range(3)]
            # closed forms vs the engine: agree to 1e-10 after removing the 1 + 1e-9 safety factor
            assert np.allclose(np.array(got) / (1 + 1e-9), want, rtol=1e-10)
            # and at the engine's own nearest-boundary direction the bound is the DOC value
            d = np.array(r.diagnostics["reach_direction"])
            b = reach_bound(sc.k[i:i + 1], sc.a_f[i:i + 1], sc.b_sigma[i:i + 1], sc.sigma_ss[i:i + 1], t_r,
                            d[None, :])[0]
            assert b == pytest.approx(r.value, rel=1e-8)
