"""Batched ACAI (:func:`acai_batch`) and single-rotor failures (:func:`acai_failures`).

Checked against the scalar :func:`acai` (random and standard layouts, inside / outside / on the
boundary / flat), against independent brute force (convex hull of all 2^n box vertices, linprog
membership, a duality sandwich on the outside distance) and against facts derived by hand.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from scipy.optimize import linprog, lsq_linear
from scipy.spatial import ConvexHull

from nrotor.controllability import acai, acai_batch, acai_failures
from nrotor.io.errors import InputError
from nrotor.model.allocation import effectiveness_from_geometry
from nrotor.model.vehicle import coaxial_star_rotors, star_rotors, star_with_centre_pair_rotors

G0 = 9.80665


def _bf(rotors, k_mu, efficiency=None, spins=None):
    spins = [r.spin for r in rotors] if spins is None else spins
    return effectiveness_from_geometry([r.position_m for r in rotors], [r.axis for r in rotors],
                                       spins, k_mu, efficiency)


def _close(batch, scalar, G):
    """1e-9 relative, with an absolute floor of 1e-12 |G| for values that are 0 up to rounding."""
    G = np.atleast_2d(G)
    floor = 1e-12 * np.maximum(1.0, np.linalg.norm(G, axis=-1))
    return np.abs(np.asarray(batch) - np.asarray(scalar)) <= 1e-9 * np.abs(scalar) + floor


def _hull_margin(Bf, lo, hi, G):
    """Inside distance from the facets of the convex hull of all 2^n box vertices."""
    n = Bf.shape[1]
    verts = np.array(list(itertools.product(*zip(np.broadcast_to(lo, n), np.broadcast_to(hi, n)))))
    hull = ConvexHull(verts @ Bf.T)
    margins = -(hull.equations[:, :-1] @ G + hull.equations[:, -1])
    k = int(np.argmin(margins))
    return float(margins[k]), hull.equations[k, :-1]


def _in_pi(Bf, lo, hi, x):
    """linprog feasibility of ``Bf f = x``, ``lo <= f <= hi``."""
    n = Bf.shape[1]
    res = linprog(np.zeros(n), A_eq=Bf, b_eq=x, bounds=list(zip(np.broadcast_to(lo, n),
                                                                 np.broadcast_to(hi, n))),
                  method="highs")
    return res.status == 0


# ----------------------------------------------------------------------------- vs the scalar acai
@pytest.mark.parametrize("n", [3, 4, 5, 6, 8])
def test_random_designs_match_scalar_acai(n):
    rng = np.random.default_rng(100 + n)
    N = 30
    B = rng.normal(size=(N, 4, n)) * np.array([1.0, 0.3, 0.3, 0.05])[:, None]
    lo = rng.uniform(-1.0, 0.5, (N, n))
    hi = lo + rng.uniform(0.0, 2.0, (N, n))
    hi[::7, 0] = lo[::7, 0]                                    # some zero-width boxes
    f_in = lo + rng.uniform(0.05, 0.95, (N, n)) * (hi - lo)
    vertex = np.where(rng.random((N, n)) < 0.5, lo, hi)
    kinds = {
        "inside": np.einsum("nij,nj->ni", B, f_in),
        "vertex": np.einsum("nij,nj->ni", B, vertex),         # on the boundary: ACAI 0
        "outside": np.einsum("nij,nj->ni", B, f_in) + rng.normal(size=(N, 4)) * 3.0,
        "near": np.einsum("nij,nj->ni", B, vertex) + rng.normal(size=(N, 4)) * 1e-3,
    }
    for kind, G in kinds.items():
        ours = acai_batch(B, lo, hi, G)
        ref = np.array([acai(B[i], lo[i], hi[i], G[i]) for i in range(N)])
        assert ours.shape == (N,)
        bad = ~_close(ours, ref, G)
        assert not bad.any(), (kind, ours[bad], ref[bad])
    inside = acai_batch(B, lo, hi, kinds["inside"])
    solid = np.all(hi > lo, axis=1)
    if n == 3:
        assert np.all(inside == 0.0)        # 3 columns: Pi is flat, G in it -> exactly 0
    else:
        # a zero-width box makes Pi flat (for n = 4) or thin: 0 up to rounding there
        assert np.all(inside[solid] > 0) and np.all(np.abs(inside[~solid]) < 1e-12 if n == 4 else True)
    assert np.any(acai_batch(B, lo, hi, kinds["outside"]) < 0)


LAYOUTS = {
    "quad-X": star_rotors(4, 0.25, math.pi / 4),
    "quad-plus": star_rotors(4, 0.28),
    "hexa": star_rotors(6, 0.3),
    "coaxial-hex": coaxial_star_rotors(3, 0.3, 0.08),
    "star-with-centre-pair": star_with_centre_pair_rotors(4, 0.6, 0.1),
    "octo": star_rotors(8, 0.4),
    "coaxial-X8": coaxial_star_rotors(4, 0.35, 0.08, math.pi / 4),
}


@pytest.mark.parametrize("name", sorted(LAYOUTS))
def test_standard_layouts_match_scalar_acai(name):
    rotors = LAYOUTS[name]
    n = len(rotors)
    rng = np.random.default_rng(len(name))
    # a batch of designs: k_mu, a degraded rotor, thrust limits and weights vary (some too heavy)
    designs = []
    for k_mu in (0.015, 0.05, 0.1):
        for eff in (None, np.where(np.arange(n) == 1, 0.6, 1.0)):
            designs.append(_bf(rotors, k_mu, eff))
    B = np.array(designs)
    N = B.shape[0]
    t_max = rng.uniform(4.0, 9.0, (N, 1))
    G = np.zeros((N, 4))
    G[:, 0] = rng.uniform(0.3, 1.05, N) * n * t_max[:, 0]
    G[-1, 1:] = [0.4, -0.3, 0.05]
    ours = acai_batch(B, 0.0, t_max, G)
    ref = np.array([acai(B[i], 0.0, t_max[i, 0], G[i]) for i in range(N)])
    assert np.all(_close(ours, ref, G)), (ours, ref)
    # single failures: both forms of "rotor j failed" of the scalar acai
    fail = acai_failures(B, 0.0, t_max, G)
    assert fail.per_rotor.shape == (N, n) and fail.worst.shape == (N,)
    for i in range(N):
        for j in range(n):
            box = np.where(np.arange(n) == j, 0.0, t_max[i, 0])
            zero_col = B[i].copy()
            zero_col[:, j] = 0.0
            for ref_j in (acai(B[i], 0.0, box, G[i]), acai(zero_col, 0.0, t_max[i, 0], G[i])):
                assert _close(fail.per_rotor[i, j], ref_j, G[i]), (i, j, fail.per_rotor[i, j], ref_j)
    assert np.array_equal(fail.worst, fail.per_rotor.min(axis=1))
    assert np.array_equal(fail.worst_rotor, fail.per_rotor.argmin(axis=1))


def test_flat_and_degenerate_sets_match_scalar_acai():
    # rank 3 (two identical yaw-free rotors), rank 2, a single rotor, all boxes zero-width
    flat = np.array([[1.0, 1.0, 1.0], [0.0, 1.0, -1.0], [1.0, 0.0, 0.0], [0.0, 0.0, 0.0]])
    cases = [
        (flat, 0.0, 1.0, [1.0, 0.0, 0.5, 0.0]),           # in Pi: 0
        (flat, 0.0, 1.0, [1.0, 0.0, 0.5, 0.25]),          # off the plane by 0.25
        (flat, 0.0, 1.0, [5.0, 3.0, 0.5, 0.25]),          # off the plane and beyond Pi in it
        (flat[:, :2], 0.0, 1.0, [1.0, 0.5, 0.5, 0.0]),
        (flat[:, :1], 0.0, 1.0, [0.5, 0.0, 0.5, 0.0]),
        (flat[:, :1], 0.0, 1.0, [2.0, 0.0, 2.0, 1.0]),
        (np.zeros((4, 3)), 0.0, 1.0, [1.0, 0.0, 0.0, 0.0]),
        (np.eye(4), 0.5, 0.5, [0.5, 0.5, 0.5, 0.5]),      # Pi a single point, G on it
        (np.eye(4), 0.5, 0.5, [1.5, 0.5, 0.5, 0.5]),
    ]
    for Bf, lo, hi, G in cases:
        ours = acai_batch(Bf, lo, hi, G)
        ref = acai(Bf, lo, hi, G)
        assert ours.shape == () and _close(ours, ref, G), (Bf.shape, G, float(ours), ref)
    assert float(acai_batch(flat, 0.0, 1.0, [1.0, 0.0, 0.5, 0.0])) == 0.0
    assert abs(float(acai_batch(flat, 0.0, 1.0, [1.0, 0.0, 0.5, 0.25])) + 0.25) < 1e-12


# ----------------------------------------------------------------------------- brute force
def test_inside_equals_convex_hull_and_linprog_membership():
    rng = np.random.default_rng(7)
    Bs = [_bf(LAYOUTS["hexa"], 0.05), _bf(LAYOUTS["star-with-centre-pair"], 0.02),
          _bf(LAYOUTS["quad-X"], 0.03), rng.normal(size=(4, 7))]
    for Bf in Bs:
        n = Bf.shape[1]
        lo, hi = 0.0, 6.0
        G = Bf @ rng.uniform(1.5, 4.5, n)
        v = float(acai_batch(Bf, lo, hi, G))
        hull, normal = _hull_margin(Bf, lo, hi, G)
        assert v > 0 and abs(v - hull) < 1e-9 * max(1.0, np.abs(G).max())
        # the ball of radius v about G is in Pi (random directions), and a step of 1.001 v
        # along the nearest facet normal leaves it
        for e in rng.normal(size=(8, 4)):
            assert _in_pi(Bf, lo, hi, G + 0.999 * v * e / np.linalg.norm(e))
        assert not _in_pi(Bf, lo, hi, G + 1.001 * v * normal)


def test_outside_distance_is_sandwiched_by_a_feasible_point_and_a_dual_bound():
    # any feasible f gives |B f - G| >= dist; any unit u gives u . G - h(u) <= dist (a separating
    # hyperplane); with f from an independent solver (trust-region lsq) both bounds meet
    rng = np.random.default_rng(11)
    for Bf in (_bf(LAYOUTS["hexa"], 0.05, np.where(np.arange(6) == 2, 0.0, 1.0)),
               _bf(LAYOUTS["octo"], 0.02), rng.normal(size=(4, 5))):
        n = Bf.shape[1]
        for _ in range(4):
            G = Bf @ rng.uniform(0, 6, n) + rng.normal(size=4) * 4.0
            v = float(acai_batch(Bf, 0.0, 6.0, G))
            sol = lsq_linear(Bf, G, bounds=(0.0, 6.0), method="trf", tol=1e-15, max_iter=10_000)
            f = np.clip(sol.x, 0.0, 6.0)
            upper = float(np.linalg.norm(Bf @ f - G))
            if upper < 1e-6:
                continue
            u = (G - Bf @ f) / upper
            p = u @ Bf
            lower = float(u @ G - np.maximum(p * 0.0, p * 6.0).sum())
            assert lower - 1e-12 <= -v <= upper + 1e-12
            assert upper - lower < 1e-6 * upper


# ----------------------------------------------------------------------------- known facts
def test_plus_quad_with_a_failed_rotor_closed_form():
    # Plus quad, rotor 1 (on +x) failed; columns b_i = [1, -r sin phi_i, r cos phi_i, w_i k] with
    # w = [-1, 1, -1, 1]: b_2 = [1, -r, 0, k], b_3 = [1, 0, -r, -k], b_4 = [1, r, 0, k].  A normal
    # u = (a, b, c, d) to all three: b_2 and b_4 give b = 0, a = -k d; b_3 gives c = -2 k d / r, so
    # u ~ (-k, 0, -2k/r, 1).  Pi lies in the 3-D subspace u^perp and G = [m g, 0, 0, 0] is off it
    # by |u . G| = k m g / sqrt(1 + k^2 + 4 k^2 / r^2) (the yaw moment of the two same-spin
    # rotors 2, 4 cannot be balanced by rotor 3 alone without also rolling/pitching).  When the
    # in-plane part of G is attainable, that is the whole distance: ACAI = -|u . G| < 0.
    # (With 6 N rotors the in-plane part needs more than 6 N from one rotor: the distance then
    # also has an in-plane part and the ACAI is below -|u . G|.)
    r, k, mg = 0.28, 0.1, 15.0
    Bf = _bf(star_rotors(4, r), k)
    expected = -k * mg / math.sqrt(1 + k * k + 4 * k * k / (r * r))
    roomy = acai_failures(Bf, 0.0, 10.0, [mg, 0, 0, 0]).per_rotor
    assert abs(roomy[0] - expected) < 1e-12
    # by symmetry every rotor gives the same value
    assert np.allclose(roomy, expected, rtol=0, atol=1e-12)
    tight = acai_failures(Bf, 0.0, 6.0, [mg, 0, 0, 0]).per_rotor
    assert np.all(tight < expected - 1e-3)
    for rotors in (star_rotors(4, 0.25, math.pi / 4), star_rotors(4, 0.2)):
        for k_mu in (0.01, 0.05):
            for w in (5.0, 12.0, 22.0):
                per = acai_failures(_bf(rotors, k_mu), 0.0, 6.0, [w, 0, 0, 0]).per_rotor
                assert np.all(per < 0)


def test_hexacopter_pnpnpn_zero_ppnnpn_positive_after_one_failure():
    # Du, Quan, Yang & Cai 2015: the standard (PNPNPN) hexacopter is not controllable after any
    # single rotor failure although hover is still possible (ACAI = 0), while the PPNNPN
    # arrangement keeps a positive ACAI for some failures.  Hand reasoning (lower bound 0 on the
    # thrusts, u = [0, u_x, u_y, u_z] a moment-only direction, m_i = u . b_i):
    #
    # PNPNPN: opposite rotors i, i+3 have opposite spins, so b_i + b_(i+3) = [2, 0, 0, 0] and
    #   m_i = -m_(i+3).  With rotor 1 failed pick u with m_2 = m_3 = 0 (2 equations, 3 unknowns)
    #   and m_4 < 0; then m_5 = m_6 = 0, so u . x <= 0 on Pi, = 0 = u . G: G is on a supporting
    #   hyperplane.  G is in Pi (f_2 = f_3 = f_5 = f_6 = m g / 4, f_4 = 0 balances every
    #   moment), hence ACAI = 0 exactly, for every failed rotor by symmetry.
    # PPNNPN (spins + + - - + -): pairs (1, 4) are +-, (2, 5) ++, (3, 6) --.  Rotor 5 failed:
    #   m_1 = m_4 = 0 needs u_y = -k u_z / r; with u_z = 1 and r sin60 u_x = k,
    #   m_2 = -k/2, m_3 = -3k/2, m_6 = -k/2 (all < 0): again u . x <= 0 on Pi and u . G = 0.
    #   The face u . x = 0 has f_2 = f_3 = f_6 = 0, so hover needs f_1 = f_4 = m g / 2: ACAI = 0
    #   when m g / 2 <= f_max, < 0 when it is not.  Rotor 6 is the same with u_z = -1.
    #   Failures of rotors 1-4 leave no such direction: ACAI > 0 (checked on the convex hull).
    rotors = star_rotors(6, 0.3)
    pos, axes = [r.position_m for r in rotors], [r.axis for r in rotors]
    pnpnpn = effectiveness_from_geometry(pos, axes, [1, -1, 1, -1, 1, -1], 0.1)
    ppnnpn = effectiveness_from_geometry(pos, axes, [1, 1, -1, -1, 1, -1], 0.1)
    for mg in (10.0, 1.5 * G0, 20.0):
        assert float(acai_batch(pnpnpn, 0.0, 6.0, [mg, 0, 0, 0])) > 0
        per = acai_failures(pnpnpn, 0.0, 6.0, [mg, 0, 0, 0]).per_rotor
        assert np.all(np.abs(per) < 1e-12), per
    G = np.array([10.0, 0, 0, 0])
    per = acai_failures(ppnnpn, 0.0, 6.0, G).per_rotor
    assert np.all(per[:4] > 0.1) and np.all(np.abs(per[4:]) < 1e-12), per
    for j in range(4):
        box = np.where(np.arange(6) == j, 0.0, 6.0)
        assert abs(per[j] - _hull_margin(ppnnpn, 0.0, box, G)[0]) < 1e-9
    heavy = acai_failures(ppnnpn, 0.0, 6.0, [1.5 * G0, 0, 0, 0]).per_rotor
    assert np.all(heavy[:4] > 0) and np.all(heavy[4:] < -0.1), heavy      # m g / 2 = 7.35 > 6


def test_failures_of_the_seed002_coaxial_hexacopter():
    # Plus quad around a coaxial centre pair (seed 002 Fig. 4).  Outer rotor 1 (on +x) failed:
    # only rotor 3 (on -x) still makes a pitch moment (M_y = -r f_3; rotors 2, 4 sit on the
    # y axis, the centre pair at the origin), so with u = -e_My every live column has
    # u . b_i <= 0, h(u) = 0 = u . G: G is on the boundary; hover with f_3 = 0 exists (rotors 2,
    # 4 and the pair, yaw balanced by the pair), so the ACAI is 0.  A centre rotor failed: the
    # outer quad's yaw authority (two spins each way) trims its partner's torque and every
    # moment direction keeps both signs: ACAI > 0.
    Bf = _bf(star_with_centre_pair_rotors(4, 0.6), 0.05)
    per = acai_failures(Bf, 0.0, 6.0, [1.2 * G0, 0, 0, 0]).per_rotor
    assert np.all(np.abs(per[:4]) < 1e-12) and np.all(per[4:] > 0.1), per


# ----------------------------------------------------------------------------- shapes and errors
def test_shapes_and_broadcasting():
    Bq = _bf(LAYOUTS["quad-X"], 0.03)
    B = np.broadcast_to(Bq, (2, 3, 4, 4))
    t_max = np.array([5.0, 6.0, 7.0])[:, None]                 # (3, 1): per design, all rotors
    out = acai_batch(B, 0.0, t_max, [12.0, 0, 0, 0])
    assert out.shape == (2, 3) and np.all(np.diff(out[0]) >= 0) and np.array_equal(out[0], out[1])
    for j, t in enumerate((5.0, 6.0, 7.0)):
        assert _close(out[1, j], acai(Bq, 0.0, t, [12.0, 0, 0, 0]), [12.0, 0, 0, 0])
    G = np.array([[10.0, 0, 0, 0], [30.0, 0, 0, 0]])           # (2, 4) against one B_f
    assert acai_batch(Bq, 0.0, 6.0, G).shape == (2,)
    assert acai_batch(Bq, 0.0, 6.0, G[0]).shape == ()
    fail = acai_failures(B, 0.0, t_max, [12.0, 0, 0, 0])
    assert fail.per_rotor.shape == (2, 3, 4) and fail.worst.shape == (2, 3)
    assert fail.worst_rotor.shape == (2, 3)
    per_rotor, worst = fail                                    # a named pair
    assert np.array_equal(worst, per_rotor.min(axis=-1))


@pytest.mark.parametrize("args, field", [
    (dict(B_f=np.ones((3, 4))), "B_f"),
    (dict(G=[15.0, 0.0]), "G"),
    (dict(f_min=np.zeros(3)), "f_min"),
    (dict(G=np.zeros((3, 4))), "B_f/f_min/f_max/G"),
    (dict(f_min=7.0), "f_min[design 0, rotor 0]"),
    (dict(B_f=np.ones((2, 4))), "B_f"),
])
def test_bad_input(args, field):
    kw = dict(B_f=np.broadcast_to(_bf(LAYOUTS["quad-X"], 0.03), (2, 4, 4)), f_min=0.0, f_max=6.0,
              G=[15.0, 0, 0, 0])
    kw.update(args)
    for fn in (acai_batch, acai_failures):
        with pytest.raises(InputError) as e:
            fn(**kw)
        assert e.value.field == field


def test_non_finite_designs_give_nan_and_leave_the_others():
    B = np.array([_bf(LAYOUTS["quad-X"], 0.03)] * 4)
    t_max = np.full((4, 4), 6.0)
    t_max[1, 2] = np.nan
    G = np.tile([12.0, 0, 0, 0], (4, 1))
    G[2, 0] = np.inf
    B[3, 0, 0] = np.nan
    ok = float(acai(B[0], 0.0, 6.0, G[0]))
    v = acai_batch(B, 0.0, t_max, G)
    assert _close(v[0], ok, G[0]) and np.all(np.isnan(v[1:]))
    fail = acai_failures(B, 0.0, t_max, G)
    assert np.all(np.isfinite(fail.per_rotor[0])) and np.all(np.isnan(fail.per_rotor[1:]))
    assert np.isfinite(fail.worst[0]) and np.all(np.isnan(fail.worst[1:]))
    with pytest.raises(InputError):
        acai(B[0], 0.0, t_max[1], G[0])          # the scalar function refuses instead
