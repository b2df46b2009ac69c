"""Claims of docs/seed002_doc_magnitudes.md, checked on the seed's Table 4 quadcopters (and Table 3 No. 1
with the cheap N-step DOC).  The script docs/scripts/seed002_doc_magnitudes.py is imported as a module."""

from __future__ import annotations

import importlib.util
import math
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from scipy.linalg import expm

from nrotor.controllability import doc, zoh
from nrotor.controllability.discrete import discrete_doc

SCRIPT = Path(__file__).resolve().parents[1] / "docs" / "scripts" / "seed002_doc_magnitudes.py"


@pytest.fixture(scope="module")
def mag():
    spec = importlib.util.spec_from_file_location("seed002_doc_magnitudes", SCRIPT)
    mod = importlib.util.module_from_spec(spec)
    sys.modules["seed002_doc_magnitudes"] = mod
    spec.loader.exec_module(mod)
    return mod


def test_rebuilt_model_is_nrotors(mag):
    """The script's eqs. (11), (15), (16), (22) rebuild nrotor's design_model exactly (nrotor set)."""
    for key in ("T3-1", "T4-1", "T4-5"):
        d = mag.load_design(key)
        A, B, lo, hi = mag.system(d, mag.BY_NAME["nrotor"])
        assert np.allclose(A, d.nrotor["A"], rtol=1e-12, atol=1e-12)
        assert np.allclose(B, d.nrotor["B"], rtol=1e-12, atol=1e-9)
        assert np.allclose(lo, d.nrotor["u_min"], atol=1e-12) and np.allclose(hi, d.nrotor["u_max"], atol=1e-12)


def test_misprinted_H_only_maps_the_region_by_exp_minus_A_dT(mag):
    """H' = int_0^dT e^{-As} B ds = e^{-A dT} H, so R'_N = e^{-A dT} R_N: its DOC is the exact N-step DOC
    measured in |e^{-A dT} x|, and on the seed's designs it differs from the exact one by < 0.1 %."""
    a = mag.BY_NAME["nrotor"]
    d = mag.load_design("T4-1")
    A, B, lo, hi = mag.system(d, a)
    N, t_r = 4, mag.T_R
    dt = t_r / N
    _, H = zoh(A, B, dt)
    n, m = B.shape
    aug = np.zeros((n + m, n + m))
    aug[:n, :n] = -A
    aug[:n, n:] = B
    H_printed = expm(aug * dt)[:n, n:]
    assert np.allclose(H_printed, expm(-A * dt) @ H, rtol=1e-10, atol=1e-12)
    mis = mag.doc_value("T4-1", replace(a, method="misprint", steps=N))
    via_weights = discrete_doc(A, B, lo, hi, t_r, N, weights=expm(-A * dt)).value
    exact = mag.doc_value("T4-1", replace(a, method="steps", steps=N))
    assert mis == pytest.approx(via_weights, rel=1e-9)
    assert abs(mis / exact - 1) < 1e-3


def test_units_scaling_laws(mag):
    """W = k I scales the DOC by k exactly; degrees + cm multiply the yaw-dominated DOC by 57.3 (to 1.5 %),
    degrees alone much less (the nearest boundary point moves to p_z in metres)."""
    a = mag.BY_NAME["nrotor"]
    for key in ("T4-1", "T4-2", "T4-5"):
        d = mag.load_design(key)
        A, B, lo, hi = mag.system(d, a)
        si = doc(A, B, lo, hi, mag.T_R).value
        assert doc(A, B, lo, hi, mag.T_R, weights=np.full(A.shape[0], 7.0)).value == pytest.approx(7 * si, rel=1e-6)
        deg_cm = mag.doc_value(key, mag.BY_NAME["deg_cm"])
        assert 1.0 <= deg_cm / (si * 180 / math.pi) < 1.015
        deg = mag.doc_value(key, mag.BY_NAME["deg"])
        assert 4 < deg / si < 12
        # the propulsor states' unit does not matter (the nearest point has no dT component), nor does
        # restricting the initial states to v = omega = dT = 0 (the nearest point is already there)
        assert mag.doc_value(key, mag.BY_NAME["rpm"]) == pytest.approx(si, rel=1e-6)
        assert mag.doc_value(key, mag.BY_NAME["xi1_section"]) == pytest.approx(si, rel=2e-3)


def test_growth_fingerprint_needs_fast_propulsors(mag):
    """Table 3 No. 1, DOC(0.1 s) / DOC(0.05 s): seed 5.16.  With nrotor's J_i (propeller included) the
    ratio is 6.6-7.3 whatever the units or N; with the motor alone (the seed's J_i from m_m, d_m) 4.7-5.2."""
    for name, lo_, hi_ in (("nrotor", 6.3, 7.5), ("Ji_motor", 4.4, 5.3)):
        a = replace(mag.BY_NAME[name], method="steps", steps=4)
        g = mag.doc_value("T3-1", a, 0.1) / mag.doc_value("T3-1", a, 0.05)
        assert lo_ < g < hi_, (name, g)
    # the 8-state thrust model is a pure double integrator: DOC ~ t_r^2 for a position-dominated point
    a = mag.BY_NAME["thrust8+deg_cm"]
    assert mag.doc_value("T4-1", a, 0.1) / mag.doc_value("T4-1", a, 0.05) == pytest.approx(4.0, rel=0.01)


def test_table4_rankings(mag):
    """Spearman's rho against the seed's Table 4 order: nrotor +0.2, degrees +0.7, J_i motor -0.8,
    8-state thrust model -0.9; no set gives the seed's order."""
    expected = {"nrotor": 0.2, "deg": 0.7, "Ji_motor": -0.8, "thrust8": -0.9}
    seed = [mag.SEED[k] for k in mag.TABLE4]
    for name, rho in expected.items():
        vals = [mag.doc_value(k, mag.BY_NAME[name]) for k in mag.TABLE4]
        assert mag.spearman(vals, seed) == pytest.approx(rho, abs=1e-9)
        assert not mag.same_order(vals, seed)


def test_literal_ke_gives_implausible_hover_throttle(mag):
    """Eq. (10)'s K_e in V/rpm used with omega in rad/s: back-EMF 9.55 times too small, hover throttle
    0.07-0.09 (nrotor: 0.54-0.62), the DOC 4 times smaller, not larger."""
    for key in mag.TABLE4:
        d = mag.load_design(key)
        _, _, s = mag.propulsor_terms(d, mag.BY_NAME["Ke_literal"])
        assert np.all((s > 0.06) & (s < 0.1))
        assert np.all((d.nrotor["sigma_ss"] > 0.5) & (d.nrotor["sigma_ss"] < 0.65))
