"""Controllability Gramian against closed forms."""

from __future__ import annotations

import math

import numpy as np
import pytest

from nrotor.controllability import gramian, gramian_doc
from nrotor.io.errors import InputError


@pytest.mark.parametrize("a", [-3.0, -0.2, 0.5])
def test_scalar_closed_form(a):
    # W = int_0^t b^2 e^{2 a s} ds = b^2 (e^{2 a t} - 1) / (2 a)
    b, t = 1.7, 0.8
    expect = b * b * (math.exp(2 * a * t) - 1) / (2 * a)
    assert abs(gramian([[a]], [[b]], t)[0, 0] / expect - 1) < 1e-13   # expm of a 2x2 block


def test_stiff_scalar_stays_finite_and_exact():
    # a = -2000, t = 1: e^{-A t} = e^{2000} would overflow in the plain Van Loan block; the
    # doubling keeps it exact: W = b^2 (1 - e^{-4000}) / 4000 = b^2 / 4000
    W = gramian([[-2000.0]], [[3.0]], 1.0)
    assert abs(W[0, 0] / (9.0 / 4000.0) - 1) < 1e-12   # 11 doublings, each ~1e-16


def test_double_integrator_closed_form():
    # W = [[t^3/3, t^2/2], [t^2/2, t]] for p'' = u
    t = 2.5
    W = gramian([[0.0, 1.0], [0.0, 0.0]], [[0.0], [1.0]], t)
    expect = np.array([[t ** 3 / 3, t ** 2 / 2], [t ** 2 / 2, t]])
    assert np.allclose(W, expect, rtol=1e-13, atol=0)
    r = gramian_doc([[0.0, 1.0], [0.0, 0.0]], [[0.0], [1.0]], t)
    assert abs(r.log_det - math.log(t ** 4 / 12)) < 1e-12      # det = t^4/3 - t^4/4
    assert abs(r.trace - (t ** 3 / 3 + t)) < 1e-12
    ev = np.linalg.eigvalsh(expect)
    assert abs(r.min_eigenvalue - ev[0]) < 1e-12 * ev[-1]


def test_gramian_satisfies_lyapunov_identity():
    # A W + W A^T + B B^T = e^{A t} B B^T e^{A^T t} (differentiate the integral)
    rng = np.random.default_rng(1)
    A, B, t = rng.normal(size=(4, 4)), rng.normal(size=(4, 2)), 0.7
    from scipy.linalg import expm
    W = gramian(A, B, t)
    E = expm(A * t)
    lhs = A @ W + W @ A.T + B @ B.T
    assert np.allclose(lhs, E @ B @ B.T @ E.T, rtol=1e-10, atol=1e-10)


def test_uncontrollable_pair_and_input_scale():
    r = gramian_doc(np.diag([-1.0, -2.0]), [[1.0], [0.0]], 1.0)
    assert r.rank == 1 and r.log_det == -math.inf and r.min_eigenvalue == pytest.approx(0, abs=1e-15)
    s = gramian_doc([[-1.0]], [[1.0]], 1.0, input_scale=3.0)
    assert abs(s.trace - 9 * (1 - math.exp(-2)) / 2) < 1e-13
    assert s.to_dict()["rank"] == 1


def test_bad_input():
    with pytest.raises(InputError):
        gramian([[0.0]], [[1.0]], -1.0)
    with pytest.raises(InputError):
        gramian([[0.0, 1.0]], [[1.0]], 1.0)
