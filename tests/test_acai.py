"""ACAI (Du, Quan, Yang & Cai 2015): lab example, convex-hull and QP cross-checks, failures."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from scipy.optimize import minimize
from scipy.spatial import ConvexHull

from nrotor.model.allocation import effectiveness_from_geometry
from nrotor.controllability import acai, acai_details
from nrotor.controllability.acai import attainable_facets
from nrotor.controllability.systems import hexacopter_effectiveness
from nrotor.io.errors import InputError
from nrotor.model.vehicle import star_rotors


def _bf(rotors, k_mu, efficiency=None):
    return effectiveness_from_geometry([r.position_m for r in rotors], [r.axis for r in rotors],
                                       [r.spin for r in rotors], k_mu, efficiency)


def _hull_margin(Bf, lo, hi, G):
    """Independent inside distance: facets of the convex hull of all 2^n box vertices."""
    n = Bf.shape[1]
    verts = np.array(list(itertools.product(*zip(np.broadcast_to(lo, n), np.broadcast_to(hi, n)))))
    hull = ConvexHull(verts @ Bf.T)
    # equations: a . x + b <= 0 inside, |a| = 1
    return float(np.min(-(hull.equations[:, :-1] @ G + hull.equations[:, -1])))


def _qp_distance(Bf, lo, hi, G):
    """Independent outside distance: SLSQP on |Bf f - G|^2 over the box."""
    n = Bf.shape[1]
    x0 = np.full(n, 0.5 * (lo + hi))
    res = minimize(lambda f: np.sum((Bf @ f - G) ** 2), x0, jac=lambda f: 2 * Bf.T @ (Bf @ f - G),
                   bounds=[(lo, hi)] * n, method="SLSQP", options={"ftol": 1e-16, "maxiter": 500})
    return math.sqrt(res.fun)


def test_lab_example_plus_quad():
    # "plus" quad (rotors on the body axes, rotor 1 on +x, clockwise numbering, seed 002
    # eq. (17) rows [lift, M_x, M_y, M_z]), arm 0.28 m, k_mu = 0.1, thrust in [0, 6] N, G = [15,0,0,0]
    Bf = _bf(star_rotors(4, 0.28), 0.1)
    # last digit: the lab's printed value and ours differ by one unit in the 16th digit
    assert abs(acai(Bf, 0.0, 6.0, [15.0, 0, 0, 0]) - 0.7299473938200366) < 1e-15


def test_inside_values_equal_convex_hull_margin():
    rng = np.random.default_rng(4)
    Bf = hexacopter_effectiveness(0.5, 0.02)
    for _ in range(5):
        G = np.array([rng.uniform(20, 40), *rng.uniform(-2, 2, 3)])
        ours = acai(Bf, 0.0, 12.0, G)
        hull = _hull_margin(Bf, 0.0, 12.0, G)
        if hull >= 0:
            # qhull's facet planes carry ~1e-12 relative error for coordinates ~100
            assert abs(ours - hull) < 1e-9


def test_outside_is_minus_true_euclidean_distance():
    Bf = _bf(star_rotors(4, 0.28), 0.1)
    for G in ([30.0, 0, 0, 0], [15.0, 3.0, 0.0, 0.0], [25.0, 1.0, -2.0, 0.5]):
        d = acai_details(Bf, 0.0, 6.0, G)
        assert not d.inside and d.value < 0
        # SLSQP reaches the QP optimum to ~1e-8 in distance on this well-scaled problem
        assert abs(-d.value - _qp_distance(Bf, 0.0, 6.0, np.array(G))) < 1e-6
        assert np.allclose(Bf @ d.thrusts, d.nearest) and np.all(d.thrusts >= 0) and np.all(d.thrusts <= 6)
    # [30, 0, 0, 0]: Pi's top vertex is all rotors at 6 N = [24, 0, 0, 0]; distance 6 exactly
    assert abs(acai(Bf, 0.0, 6.0, [30.0, 0, 0, 0]) + 6.0) < 1e-12


def test_quad_with_failed_rotor_cannot_hover():
    Bf = _bf(star_rotors(4, 0.28), 0.1, efficiency=[1, 1, 0, 1])
    assert acai(Bf, 0.0, 6.0, [15.0, 0, 0, 0]) <= 1e-12


def test_hexacopter_failures_pnpnpn_vs_ppnnpn():
    # Du et al. 2015: the standard PNPNPN hexacopter loses controllability (ACAI = 0, hover
    # thrust on the boundary) when any rotor fails; PPNNPN keeps ACAI > 0 for some failures.
    rotors = star_rotors(6, 0.3)
    G = [1.5 * 9.80665, 0, 0, 0]
    healthy = acai(_bf(rotors, 0.1), 0.0, 6.0, G)
    assert healthy > 0
    for i in range(6):
        eff = np.ones(6)
        eff[i] = 0
        v = acai(_bf(rotors, 0.1, eff), 0.0, 6.0, G)
        assert abs(v) < 1e-9            # on the boundary: exactly 0 up to rounding
    spins = [1, 1, -1, -1, 1, -1]
    pos = [r.position_m for r in rotors]
    ppnnpn = [effectiveness_from_geometry(pos, [r.axis for r in rotors], spins, 0.1,
                                          np.where(np.arange(6) == i, 0.0, 1.0)) for i in range(6)]
    values = [acai(B, 0.0, 6.0, G) for B in ppnnpn]
    assert max(values) > 0.1
    hull = [_hull_margin(B, 0.0, 6.0, np.array(G)) for B in ppnnpn]
    for v, h in zip(values, hull):
        if h > 1e-9:
            assert abs(v - h) < 1e-9


def test_twelve_rotor_layout_matches_hull():
    rotors = star_rotors(12, 0.6)
    Bf = _bf(rotors, 0.05)
    G = np.array([80.0, 1.0, -0.5, 0.2])
    C, h = attainable_facets(Bf, 0.0, 12.0)
    assert C.shape[0] % 2 == 0 and C.shape[0] > 0
    assert abs(acai(Bf, 0.0, 12.0, G) - _hull_margin(Bf, 0.0, 12.0, G)) < 1e-9


def test_flat_attainable_set():
    # Bf of rank 3 (two identical yaw-free rotors): Pi is flat; a point in it has ACAI 0
    Bf = np.array([[1.0, 1.0, 1.0], [0.0, 1.0, -1.0], [1.0, 0.0, 0.0], [0.0, 0.0, 0.0]])
    assert acai(Bf, 0.0, 1.0, [1.0, 0.0, 0.5, 0.0]) == 0.0
    assert abs(acai(Bf, 0.0, 1.0, [1.0, 0.0, 0.5, 0.25]) + 0.25) < 1e-12


@pytest.mark.parametrize("args, field", [
    (dict(f_min=[0, 0, 0], f_max=6.0), "f_min"),
    (dict(f_min=7.0, f_max=6.0), "f_min[0]"),
    (dict(G=[15.0, 0.0]), "G"),
    (dict(G=[float("nan"), 0, 0, 0]), "G"),
])
def test_bad_input(args, field):
    kw = dict(Bf=_bf(star_rotors(4, 0.28), 0.1), f_min=0.0, f_max=6.0, G=[15.0, 0, 0, 0])
    kw.update(args)
    with pytest.raises(InputError) as e:
        acai(**kw)
    assert e.value.field == field
