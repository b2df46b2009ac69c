"""States in reference units (scale_system, reference_deviations) and directions in words."""

from __future__ import annotations

import itertools
import json
import math

import numpy as np
import pytest
from scipy.linalg import expm
from scipy.spatial import ConvexHull

from nrotor.controllability import (describe_direction, doc, reference_deviations, scale_system,
                                    state_labels, zoh)
from nrotor.controllability.scaling import BASE_LABELS, SHARE_WORDS
from nrotor.controllability.systems import coaxial_hexacopter_model
from nrotor.io.errors import InputError
from nrotor.model.linear import BASE_STATES, seed002_model
from nrotor.model.allocation import effectiveness_matrix
from nrotor.model.vehicle import Vehicle


# ----------------------------------------------------------------------------- scale_system
def test_scaled_trajectories_are_the_raw_ones_in_reference_units():
    rng = np.random.default_rng(3)
    A = rng.normal(size=(4, 4))
    B = rng.normal(size=(4, 2))
    ref = np.array([0.5, 2.0, 0.1, 7.0])
    A2, B2 = scale_system(A, B, ref)
    T = np.diag(1.0 / ref)
    assert np.allclose(A2, T @ A @ np.linalg.inv(T), rtol=1e-14, atol=0)
    assert np.allclose(B2, T @ B, rtol=1e-14, atol=0)
    # x(t) with a constant input, from the augmented exponential, in both coordinates
    x0, u = rng.normal(size=4), rng.normal(size=2)

    def flow(A_, B_, x_):
        aug = np.zeros((6, 6))
        aug[:4, :4], aug[:4, 4:] = A_, B_
        E = expm(aug * 0.7)
        return E[:4, :4] @ x_ + E[:4, 4:] @ u

    assert np.allclose(flow(A2, B2, x0 / ref), flow(A, B, x0) / ref, rtol=1e-12, atol=1e-12)


def test_two_state_closed_form():
    # x_i' = lam_i x_i + b_i u_i, u_i in [lo_i, hi_i]: x_0 = -int_0^t_r e^(-lam s) b u ds, so the
    # recovery region (any t_r, continuous or N-step: constant inputs are extreme) is the box
    # -b_i c_i hi_i <= x_i <= -b_i c_i lo_i with c_i = (1 - e^(-lam_i t_r)) / lam_i.  Its DOC is
    # min_i b_i c_i min(-lo_i, hi_i); in reference units the box edges divide by ref_i.
    lam, b = np.array([-2.0, -0.5]), np.array([1.5, 0.7])
    lo, hi, t_r = np.array([-1.0, -0.3]), np.array([0.5, 2.0]), 0.8
    A, B = np.diag(lam), np.diag(b)
    c = (1.0 - np.exp(-lam * t_r)) / lam
    half = b * c * np.minimum(-lo, hi)
    for ref in ([0.2, 3.0], [1.0, 1.0], [5.0, 0.01]):
        ref = np.asarray(ref)
        A2, B2 = scale_system(A, B, ref)
        expected = float(np.min(half / ref))
        for steps in (None, 3):
            r = doc(A2, B2, lo, hi, t_r, steps=steps)
            assert abs(r.value - expected) < 1e-12 * expected
            k = int(np.argmin(half / ref))
            assert abs(abs(r.direction[k]) - 1.0) < 1e-9       # the limiting state, in words:
        labels = ["altitude", "yaw angle"]
        assert describe_direction(r.direction, labels).phrase == f"almost entirely {labels[k]}"


def test_coupled_system_against_the_hull_of_the_region_vertices():
    # double integrator p'' = u, |u| <= 1, t_r = 1 s, N = 8 steps: R_N = -G^-N sum G^(N-1-k) H u_k
    # (seed 002 eq. (26)); its 256 vertices (u_k = +-1), scaled to reference units, give the
    # inradius directly as the smallest facet offset of their convex hull
    A, B = np.array([[0.0, 1.0], [0.0, 0.0]]), np.array([[0.0], [1.0]])
    N, t_r = 8, 1.0
    G, H = zoh(A, B, t_r / N)
    Ginv = np.linalg.matrix_power(np.linalg.inv(G), N)
    gens = np.hstack([np.linalg.matrix_power(G, N - 1 - k) @ H for k in range(N)])
    verts = np.array([-Ginv @ gens @ np.array(s) for s in itertools.product((-1.0, 1.0), repeat=N)])
    for ref in (np.array([0.05, 0.5]), np.array([1.0, 0.1]), np.array([0.3, 0.3])):
        hull = ConvexHull(verts / ref)
        direct = float(np.min(-hull.equations[:, -1]))
        A2, B2 = scale_system(A, B, ref)
        r = doc(A2, B2, [-1.0], [1.0], t_r, steps=N)
        assert abs(r.value - direct) < 1e-9 * direct
        assert abs(r.value - doc(A, B, [-1.0], [1.0], t_r, steps=N, weights=1.0 / ref).value) \
            < 1e-12 * r.value


def test_uniform_reference_divides_the_doc_of_the_seed002_model():
    m = coaxial_hexacopter_model()
    raw = doc(m.A, m.B, m.u_min, m.u_max, 0.1, steps=4).value
    for r in (0.01, 2.5):
        A2, B2 = scale_system(m.A, m.B, r)
        assert abs(doc(A2, B2, m.u_min, m.u_max, 0.1, steps=4).value - raw / r) < 1e-9 * raw / r


def test_seed002_model_in_reference_units_end_to_end():
    m = coaxial_hexacopter_model()
    t_ss = m.parameters["T_ss_N"]
    ref = reference_deviations(6, t_ss)
    A2, B2 = scale_system(m.A, m.B, ref)
    r = doc(A2, B2, m.u_min, m.u_max, 0.1, steps=4)
    weighted = doc(m.A, m.B, m.u_min, m.u_max, 0.1, steps=4, weights=1.0 / ref)
    assert abs(r.value - weighted.value) < 1e-9 * r.value
    desc = describe_direction(r.direction, state_labels(6))
    assert desc.phrase and abs(sum(desc.shares.values()) - 1.0) < 1e-12
    assert list(desc.shares) == sorted(desc.shares, key=desc.shares.get, reverse=True)
    json.dumps(desc.shares)
    # the raw-unit direction described with ref gives the same shares: the nearest point of the
    # scaled region, mapped back to SI units (x = ref * x'), divided by ref again
    again = describe_direction(r.direction * ref, state_labels(6), ref=ref)
    assert again.phrase == desc.phrase
    assert all(abs(again.shares[k] - v) < 1e-12 for k, v in desc.shares.items())


# ----------------------------------------------------------------------------- reference_deviations
def test_reference_deviations_follow_the_seed002_state_order():
    v = Vehicle.star(4, 0.25, 1.0, [0.01, 0.01, 0.02])
    model = seed002_model(effectiveness_matrix(v, 0.02), 1.0, [0.01, 0.01, 0.02], a_f=-20.0,
                          b_sigma=50.0, sigma_ss=0.5)
    thrusts = [2.0, 2.5, 3.0, 2.5]
    ref = reference_deviations(4, thrusts, position_m=0.5, angle_rad=0.1, velocity_m_per_s=2.0,
                               rate_rad_per_s=0.3)
    assert ref.shape == (model.n_states,)
    expected = {"dp_z": 0.5, "phi": 0.1, "theta": 0.1, "psi": 0.1, "v_z": 2.0, "w_x": 0.3,
                "w_y": 0.3, "w_z": 0.3, "dT_1": 2.0, "dT_2": 2.5, "dT_3": 3.0, "dT_4": 2.5}
    assert [expected[s] for s in model.state_names] == ref.tolist()
    default = reference_deviations(2, 1.0)
    a, w = math.radians(10), math.radians(30)
    assert default.tolist() == [1.0, a, a, a, 1.0, w, w, w, 1.0, 1.0]


def test_state_labels_match_the_model_states():
    assert len(BASE_LABELS) == len(BASE_STATES) == 8
    names = dict(zip(BASE_STATES, BASE_LABELS))
    assert names["dp_z"] == "altitude" and names["psi"] == "yaw angle"
    assert names["v_z"] == "climb rate" and names["w_x"] == "roll rate"
    labels = state_labels(6)
    assert len(labels) == 14 and labels[8] == "thrust of rotor 1" and labels[-1] == "thrust of rotor 6"
    assert len(set(labels)) == 14


@pytest.mark.parametrize("call, field", [
    (lambda: reference_deviations(0, 1.0), "n_rotors"),
    (lambda: reference_deviations(2.5, 1.0), "n_rotors"),
    (lambda: reference_deviations(3, [1.0, 2.0]), "hover_thrusts_n"),
    (lambda: reference_deviations(3, [1.0, 0.0, 2.0]), "hover_thrusts_n"),
    (lambda: reference_deviations(3, 1.0, angle_rad=-0.1), "angle_rad"),
    (lambda: scale_system(np.eye(2), np.ones((2, 1)), [1.0, 0.0]), "ref"),
    (lambda: scale_system(np.eye(2), np.ones((3, 1)), 1.0), "B"),
    (lambda: scale_system(np.ones((2, 3)), np.ones((2, 1)), 1.0), "A"),
    (lambda: describe_direction([0.0, 0.0], ["a", "b"]), "direction"),
    (lambda: describe_direction([1.0, float("nan")], ["a", "b"]), "direction"),
    (lambda: describe_direction([1.0, 0.0], ["a"]), "labels"),
    (lambda: describe_direction([1.0, 0.0], ["a", "a"]), "labels"),
    (lambda: describe_direction([1.0, 0.0], ["a", "b"], ref=[1.0, -1.0]), "ref"),
])
def test_bad_input(call, field):
    with pytest.raises(InputError) as e:
        call()
    assert e.value.field == field


# ----------------------------------------------------------------------------- describe_direction
def _direction(shares):
    return np.sqrt(np.asarray(shares, dtype=float))


def test_share_thresholds():
    labels = ["altitude", "yaw angle", "roll rate", "pitch rate"]
    cases = [
        ([0.0, 1.0, 0.0, 0.0], "almost entirely yaw angle"),
        ([0.03, 0.96, 0.01, 0.0], "almost entirely yaw angle"),
        ([0.3, 0.65, 0.05, 0.0], "mostly yaw angle, some altitude, a little roll rate"),
        ([0.2, 0.6, 0.149, 0.051], "mostly yaw angle, some altitude, a little roll rate, "
                                    "a little pitch rate"),
        ([0.45, 0.4, 0.1, 0.05], "some altitude, some yaw angle, a little roll rate, "
                                 "a little pitch rate"),
        ([0.3, 0.6, 0.0501, 0.0499], "mostly yaw angle, some altitude, a little roll rate"),
    ]
    for shares, phrase in cases:
        out = describe_direction(_direction(shares), labels)
        assert out.phrase == phrase, (shares, out.phrase)
        assert str(out) == phrase
        assert all(abs(out.shares[k] - s) < 1e-12 for k, s in zip(labels, shares))
    assert [t for t, _ in SHARE_WORDS] == [0.95, 0.60, 0.20, 0.05]


def test_sign_and_length_do_not_matter_and_ref_converts_units():
    labels = state_labels(0)
    d = np.array([0.3, 0, 0, -0.9, 0.1, 0, 0, 0.2])
    a = describe_direction(d, labels)
    b = describe_direction(-7.0 * d, labels)
    assert a.phrase == b.phrase and all(abs(a.shares[k] - b.shares[k]) < 1e-12 for k in a.shares)
    # 5 cm of height and 1 deg of yaw: in SI units mostly height, in reference units
    # (1 m, 10 deg) mostly yaw
    raw = np.zeros(8)
    raw[0], raw[3] = 0.05, math.radians(1.0)
    assert describe_direction(raw, labels).phrase.startswith("mostly altitude")
    ref = reference_deviations(1, 1.0)[:8]
    assert describe_direction(raw, labels, ref=ref).phrase == "mostly yaw angle, some altitude"


def test_spread_direction():
    labels = [f"s{i}" for i in range(40)]
    out = describe_direction(np.ones(40), labels)
    assert out.phrase == "spread over many states (largest: s0, 2 %)"
    assert len(out.shares) == 40
