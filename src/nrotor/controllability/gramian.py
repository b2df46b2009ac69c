"""Gramian-based degree of controllability (for comparison; seed 002 SI, ref. [15]).

The finite-horizon controllability Gramian

    W(t) = int_0^t e^{A s} B B^T e^{A^T s} ds

is computed with Van Loan's block exponential (C. Van Loan, IEEE TAC 1978):
``expm([[-A, B B^T], [0, A^T]] t) = [[F11, F12], [0, F22]]`` and
``W = F22^T F12``, evaluated at ``t / 2^k`` (so that ``|A| t / 2^k <= 1`` and
``e^{-A t}`` cannot overflow for stiff poles) and doubled ``k`` times with
``W(2 t) = W(t) + e^{A t} W(t) e^{A^T t}``.  The usual scalar measures are the
smallest eigenvalue (the energy of the hardest direction: reaching a unit
state needs input energy ``>= 1 / lambda_min``), the trace and ``log det``.
Unlike the recovery-region DOC these ignore the input bounds; ``input_scale``
(e.g. the half-range of each input) rescales ``B``'s columns.

Examples
--------
Double integrator, ``t = 1``: ``W = [[t^3/3, t^2/2], [t^2/2, t]]``.

>>> g = gramian([[0, 1], [0, 0]], [[0], [1]], 1.0)
>>> np.round(g, 12).tolist()
[[0.333333333333, 0.5], [0.5, 1.0]]
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.linalg import expm

from ..io.errors import InputError
from .result import json_safe

__all__ = ["gramian", "gramian_doc", "GramianResult"]


def _check(A, B, t):
    A = np.asarray(A, dtype=float)
    B = np.asarray(B, dtype=float)
    if A.ndim != 2 or A.shape[0] != A.shape[1] or not np.all(np.isfinite(A)):
        raise InputError("must be a finite square matrix", field="A", value=list(A.shape))
    if B.ndim == 1:
        B = B.reshape(-1, 1)
    if B.ndim != 2 or B.shape[0] != A.shape[0] or not np.all(np.isfinite(B)):
        raise InputError(f"must be a finite matrix with {A.shape[0]} rows", field="B",
                         value=list(B.shape))
    try:
        t = float(t)
    except (TypeError, ValueError):
        raise InputError("must be a number of seconds", field="t_r", value=t) from None
    if not (math.isfinite(t) and t > 0):
        raise InputError("must be a finite time > 0 s", field="t_r", value=t)
    return A, B, t


def gramian(A, B, t_r: float) -> np.ndarray:
    """Controllability Gramian ``W(t_r)`` (n x n, symmetric), stiff-safe Van Loan doubling."""
    A, B, t = _check(A, B, t_r)
    n = A.shape[0]
    norm = float(np.linalg.norm(A, 1))
    k = max(0, int(math.ceil(math.log2(norm * t))) if norm * t > 1.0 else 0)
    h = t / 2 ** k
    blk = np.zeros((2 * n, 2 * n))
    blk[:n, :n] = -A
    blk[:n, n:] = B @ B.T
    blk[n:, n:] = A.T
    e = expm(blk * h)
    W = e[n:, n:].T @ e[:n, n:]
    phi = e[n:, n:].T          # e^{A h}
    for _ in range(k):
        W = W + phi @ W @ phi.T
        phi = phi @ phi
    return 0.5 * (W + W.T)


@dataclass
class GramianResult:
    """Gramian measures over ``[0, t_r]``.

    Attributes
    ----------
    gramian : ndarray (n, n)
    min_eigenvalue, trace, log_det : float
        ``log_det = -inf`` when ``W`` is singular (uncontrollable pair).
    rank : int
        Numerical rank of ``W``.
    t_r : float
    """

    gramian: np.ndarray
    min_eigenvalue: float
    trace: float
    log_det: float
    rank: int
    t_r: float

    def to_dict(self) -> dict:
        """JSON-safe dict."""
        return json_safe(self.__dict__)


def gramian_doc(A, B, t_r: float, input_scale=None) -> GramianResult:
    """Scalar Gramian measures (min eigenvalue, trace, log det) of ``W(t_r)``.

    Parameters
    ----------
    A, B : arrays
    t_r : float
        Horizon, s.
    input_scale : float or array (m,), optional
        Multiplies the columns of ``B`` (e.g. each input's half-range).

    Examples
    --------
    ``x' = a x + b u``: ``W = b^2 (e^{2 a t} - 1) / (2 a)``.

    >>> r = gramian_doc([[-1.0]], [[2.0]], 0.5)
    >>> bool(np.isclose(r.trace, 4 * (1 - np.exp(-1.0)) / 2))
    True
    """
    A, B, t = _check(A, B, t_r)
    if input_scale is not None:
        s = np.asarray(input_scale, dtype=float)
        s = np.full(B.shape[1], float(s)) if s.ndim == 0 else s
        if s.shape != (B.shape[1],) or not np.all(np.isfinite(s)):
            raise InputError(f"needs one finite value per input ({B.shape[1]})", field="input_scale",
                             value=s.tolist())
        B = B * s
    W = gramian(A, B, t)
    ev = np.linalg.eigvalsh(W)
    top = max(float(ev[-1]), 0.0)
    rank = int(np.sum(ev > 1e-12 * top)) if top > 0 else 0
    sign, logdet = np.linalg.slogdet(W)
    log_det = float(logdet) if (sign > 0 and rank == W.shape[0]) else -math.inf
    return GramianResult(W, float(ev[0]), float(np.trace(W)), log_det, rank, t)
