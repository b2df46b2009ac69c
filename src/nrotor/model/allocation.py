"""Control effectiveness (geometry) and distributors (allocation).

Geometry is kept apart from allocation, as in PX4's control allocation: this
module builds the effectiveness matrix from rotor data; distributor functions
(seed 000 eq. (14) and a general pseudo-inverse distributor) map virtual
commands to per-rotor commands.

Effectiveness matrix, seed 002 eq. (17)
---------------------------------------
For rotor *i* at body position ``p_i`` (x fwd, y right, z down) pushing along
the unit axis ``a_i`` with thrust ``T_i >= 0`` and spinning ``w_i`` (+1
anticlockwise seen from above), the body wrench is

* force ``F = sum_i a_i T_i``
* moment ``M = sum_i (p_i x a_i - w_i k_mu,i a_i) T_i``: the thrust moment plus
  the reaction (drag) torque ``k_mu T`` opposite to the rotor's spin.

For a flat rotor (``a_i = (0, 0, -1)``) at azimuth ``phi_i``, arm ``r_i``, the
rows [lift ``-F_z``, ``M_x``, ``M_y``, ``M_z``] are exactly seed 002 eq. (17):
``[1, -r_i sin(phi_i), r_i cos(phi_i), w_i k_mu,i]``.  A rotor's efficiency
factor (0 failed .. 1 healthy; Du et al. 2015) scales its column.

Examples
--------
>>> from nrotor.model.vehicle import Vehicle
>>> v = Vehicle.star(4, 0.25, 1.0, [0.01, 0.01, 0.02])
>>> effectiveness_matrix(v, 0.02).round(3) + 0.0   # + 0.0 drops signed zeros
array([[ 1.  ,  1.  ,  1.  ,  1.  ],
       [ 0.  , -0.25,  0.  ,  0.25],
       [ 0.25,  0.  , -0.25,  0.  ],
       [-0.02,  0.02, -0.02,  0.02]])
"""

from __future__ import annotations

from typing import Sequence

import math

import numpy as np
from numba import njit

from ..io.errors import InputError

__all__ = ["wrench_matrix", "effectiveness_matrix", "effectiveness_from_geometry",
           "star_distributor", "general_distributor", "distribute", "distribute_core"]


def _per_rotor(value, n, name):
    """A scalar, or values whose last axis runs over the ``n`` rotors (leading axes: designs)."""
    v = np.asarray(value, dtype=float)
    if v.ndim == 0:
        return np.full(n, float(v))
    if v.shape[-1] != n:
        raise InputError(f"needs a scalar or one value per rotor ({n})", field=name,
                         value=np.asarray(value).tolist())
    return v


def _geometry(positions_m, axes):
    p = np.asarray(positions_m, dtype=float)
    if p.ndim < 2:
        p = p.reshape(-1, 3)
    n = p.shape[-2]
    a = np.asarray(axes, dtype=float)
    if a.ndim < 2:
        a = a.reshape(n, 3)
    if p.shape[-1] != 3 or a.shape[-2:] != (n, 3):
        raise InputError(f"positions and axes must be (..., n, 3) with the same n ({n})", field="axes",
                         value=list(a.shape))
    return p, a / np.linalg.norm(a, axis=-1, keepdims=True), n


@njit(cache=True)
def _wrench_kernel(p, a, wk, full):  # pragma: no cover - compiled; tested through the wrappers
    """Columns ``[a; p x a - w k_mu a]`` per design and rotor: ``(M, 6, n)`` (``full``) or the eq. (17)
    rows ``[-a_z; M_x; M_y; M_z]`` ``(M, 4, n)``.  p, a (1 or M, n, 3), wk (1 or M, n); a of unit length."""
    M = max(p.shape[0], a.shape[0], wk.shape[0])
    n = p.shape[1]
    out = np.empty((M, 6 if full else 4, n))
    k = 3 if full else 1
    for d in range(M):
        dp = d if p.shape[0] > 1 else 0
        da = d if a.shape[0] > 1 else 0
        dw = d if wk.shape[0] > 1 else 0
        for i in range(n):
            px, py, pz = p[dp, i, 0], p[dp, i, 1], p[dp, i, 2]
            ax, ay, az = a[da, i, 0], a[da, i, 1], a[da, i, 2]
            w = wk[dw, i]
            if full:
                out[d, 0, i] = ax
                out[d, 1, i] = ay
                out[d, 2, i] = az
            else:
                out[d, 0, i] = -az
            out[d, k, i] = py * az - pz * ay - w * ax
            out[d, k + 1, i] = pz * ax - px * az - w * ay
            out[d, k + 2, i] = px * ay - py * ax - w * az
    return out


def _wrench(positions_m, axes, spins, k_mu_m, efficiency, full):
    p, a, n = _geometry(positions_m, axes)
    wk = _per_rotor(spins, n, "spins") * _per_rotor(k_mu_m, n, "k_mu_m")
    lead = np.broadcast_shapes(p.shape[:-2], a.shape[:-2], wk.shape[:-1])

    def flat(x, tail):      # leading axes broadcast to ``lead`` and flattened, or kept at size 1
        if x.shape[:-len(tail)] != lead:
            if int(np.prod(x.shape[:-len(tail)], dtype=np.int64)) != 1:
                x = np.broadcast_to(x, lead + tail)
        return np.ascontiguousarray(x).reshape((-1,) + tail)

    out = _wrench_kernel(flat(p, (n, 3)), flat(a, (n, 3)), flat(wk, (n,)), full)
    out = out.reshape(lead + out.shape[1:])
    if efficiency is not None:
        out *= _per_rotor(efficiency, n, "efficiency")[..., None, :]
    return out


def wrench_matrix(positions_m: np.ndarray, axes: np.ndarray, spins: Sequence[float],
                  k_mu_m: float | Sequence[float], efficiency: Sequence[float] | None = None) -> np.ndarray:
    """Full 6 x n map from rotor thrusts (N) to body force (N) and moment (N m).

    Rows: ``F_x, F_y, F_z, M_x, M_y, M_z`` in the body frame (x fwd, y right, z down);
    ``F = sum_i a_i T_i``, ``M = sum_i (p_i x a_i - w_i k_mu,i a_i) T_i`` (module notes; seed 002
    eq. (17) for flat rotors).  ``k_mu_m`` is the torque-to-thrust ratio ``c_M / c_T`` (seed 002
    eq. (19)), m.  Batched: positions ``(..., n, 3)``, axes ``(..., n, 3)``, spins, ``k_mu_m`` and
    efficiency ``(..., n)`` broadcast over the leading (design) axes; the result is ``(..., 6, n)``.
    """
    return _wrench(positions_m, axes, spins, k_mu_m, efficiency, True)


def effectiveness_from_geometry(positions_m, axes, spins, k_mu_m, efficiency=None) -> np.ndarray:
    """4 x n matrix [lift; M_x; M_y; M_z] of seed 002 eq. (17) (lift = -F_z, upward), batched.

    The rows of :func:`wrench_matrix` that hover and control use; for a flat rotor at azimuth
    ``phi_i`` and arm ``r_i`` the column is ``[1, -r_i sin(phi_i), r_i cos(phi_i), w_i k_mu,i]``.
    Leading axes of the arguments (designs) broadcast: ``(..., n, 3)`` positions give ``(..., 4, n)``.

    Examples
    --------
    >>> p = np.array([[[0.25, 0, 0], [0, 0.25, 0]], [[0.5, 0, 0], [0, 0.5, 0]]])   # 2 designs, 2 rotors
    >>> effectiveness_from_geometry(p, [[0, 0, -1]] * 2, [1, -1], 0.02)[1] + 0.0
    array([[ 1.  ,  1.  ],
           [ 0.  , -0.5 ],
           [ 0.5 ,  0.  ],
           [ 0.02, -0.02]])
    """
    return _wrench(positions_m, axes, spins, k_mu_m, efficiency, False)


def effectiveness_matrix(vehicle, k_mu_m: float | Sequence[float]) -> np.ndarray:
    """Seed 002 eq. (17) ``B_f`` (4 x n) for a :class:`~nrotor.model.vehicle.Vehicle`.

    Columns follow the vehicle's rotor numbering and include each rotor's
    efficiency factor.
    """
    return effectiveness_from_geometry(vehicle.positions_m, np.array([r.axis for r in vehicle.rotors]),
                                       vehicle.spins, k_mu_m, vehicle.efficiencies)


# ----------------------------------------------------------------------------- distributors
def star_distributor(n: int) -> np.ndarray:
    """Seed 000 eq. (14) distributor ``D`` (n x 4) in our frame: ``u = D @ [U_T, U_phi, U_theta, U_psi]``.

    Row *i* (rotor *i*, azimuth ``phi_i = 2 pi (i-1)/n`` clockwise from above) is
    ``[1, -sin(phi_i), cos(phi_i), (-1)^i]``.

    Sign choice: the seed prints ``+U_phi sin(phi_i)``.  In our body frame (x fwd,
    y right, z down) the roll moment of thrust ``T_i`` is ``-l T_i sin(phi_i)``
    (seed 002 eq. (17)), so with the seed's sign a positive roll command would
    roll the vehicle left.  We use ``-sin`` so that ``+U_phi`` gives ``+M_x``
    (right wing down), ``+U_theta`` gives ``+M_y`` (nose up: more thrust on the
    front rotor 1) and ``+U_psi`` gives ``+M_z`` (yaw right: more speed on the
    even, anticlockwise rotors whose reaction torque turns the body clockwise).

    Examples
    --------
    >>> star_distributor(4).round(3) + 0.0
    array([[ 1.,  0.,  1., -1.],
           [ 1., -1.,  0.,  1.],
           [ 1.,  0., -1., -1.],
           [ 1.,  1.,  0.,  1.]])
    """
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 4 or n % 2:
        raise InputError("a star distributor needs an even number of rotors >= 4 (seed 000 eq. (14))",
                         field="n_rotors", value=n)
    i = np.arange(1, n + 1)
    phi = 2.0 * math.pi * (i - 1) / n
    return np.column_stack([np.ones(n), -np.sin(phi), np.cos(phi), (-1.0) ** i])


def general_distributor(B_f: np.ndarray, rtol: float = 1e-9) -> np.ndarray:
    """Pseudo-inverse distributor ``D = pinv(B_f)`` (n x 4) for any geometry.

    ``B_f`` is the 4 x n effectiveness matrix of seed 002 eq. (17) (rows lift, M_x,
    M_y, M_z); ``D @ [lift_N, M_x, M_y, M_z]`` gives the least-norm per-rotor thrusts
    (N) producing that wrench.  On a symmetric star ``B_f B_f^T`` is diagonal, so the
    columns of ``D`` are the rows of ``B_f`` scaled: ``1``, ``-l sin(phi_i)``,
    ``l cos(phi_i)``, ``w_i k_mu`` -- the columns of seed 000 eq. (14) up to a positive factor
    per column (``1/n``, ``2/(n l)``, ``2/(n l)``, ``1/(n k_mu)``).

    Raises
    ------
    InputError
        If ``B_f`` is not 4 x n with finite entries, or has rank < 4 (some wrench
        component cannot be commanded), naming the rank.

    Examples
    --------
    >>> from nrotor.model.vehicle import Vehicle
    >>> v = Vehicle.star(4, 0.25, 1.0, [0.01, 0.01, 0.02])
    >>> D = general_distributor(effectiveness_matrix(v, 0.02))
    >>> (D * [4, 2 * 0.25, 2 * 0.25, 4 * 0.02]).round(6) + 0.0   # undo the column factors
    array([[ 1.,  0.,  1., -1.],
           [ 1., -1.,  0.,  1.],
           [ 1.,  0., -1., -1.],
           [ 1.,  1.,  0.,  1.]])
    """
    B = np.asarray(B_f, dtype=float)
    if B.ndim != 2 or B.shape[0] != 4 or B.shape[1] < 1:
        raise InputError("the effectiveness matrix must be 4 x n (rows lift, M_x, M_y, M_z)",
                         field="B_f", value=list(np.shape(B_f)))
    if not np.all(np.isfinite(B)):
        raise InputError("the effectiveness matrix must be finite", field="B_f", value=B.tolist())
    s = np.linalg.svd(B, compute_uv=False)
    rank = int(np.sum(s > rtol * max(s[0], 1e-300)))
    if rank < 4:
        raise InputError(f"effectiveness matrix has rank {rank} < 4: lift, roll, pitch and yaw cannot all be "
                         f"commanded independently (singular values {np.round(s, 12).tolist()})",
                         field="B_f", value=rank)
    return np.linalg.pinv(B)


@njit(cache=True)
def distribute_core(U, D, u_min, u_max):  # pragma: no cover - compiled; tested through distribute()
    """Jitted :func:`distribute` (no input checks): returns the saturated rotor commands (n,)."""
    n = D.shape[0]
    width = u_max - u_min
    coll = np.empty(n)
    rp = np.empty(n)
    yaw = np.empty(n)
    d0 = np.empty(n)
    for i in range(n):
        d0[i] = D[i, 0]
        coll[i] = D[i, 0] * U[0]
        rp[i] = D[i, 1] * U[1] + D[i, 2] * U[2]
        yaw[i] = D[i, 3] * U[3]
    # 1. roll/pitch alone must fit in the range: scale it down if its spread is too wide
    span = rp.max() - rp.min()
    if span > width:
        rp *= width / span
    # 2. shift the collective along D[:, 0] by the smallest amount that makes collective + roll/pitch fit
    base = coll + rp
    lo = -np.inf
    hi = np.inf
    for i in range(n):
        if d0[i] > 1e-12:
            lo = max(lo, (u_min - base[i]) / d0[i])
            hi = min(hi, (u_max - base[i]) / d0[i])
        elif d0[i] < -1e-12:
            lo = max(lo, (u_max - base[i]) / d0[i])
            hi = min(hi, (u_min - base[i]) / d0[i])
    if lo <= hi:
        t = min(max(0.0, lo), hi)
    elif np.isfinite(lo) and np.isfinite(hi):
        t = 0.5 * (lo + hi)
    else:
        t = 0.0
    base = base + t * d0
    # 3. add as much of the yaw command as still fits (largest s in [0, 1])
    s = 1.0
    for i in range(n):
        if yaw[i] > 1e-15:
            s = min(s, (u_max - base[i]) / yaw[i])
        elif yaw[i] < -1e-15:
            s = min(s, (u_min - base[i]) / yaw[i])
    s = max(s, 0.0)
    out = np.empty(n)
    for i in range(n):
        out[i] = min(max(base[i] + s * yaw[i], u_min), u_max)
    return out


def distribute(U, D, u_min: float = -np.inf, u_max: float = np.inf) -> np.ndarray:
    """Per-rotor commands ``u = D @ U`` with a stated saturation rule.

    ``U = [U_T, U_phi, U_theta, U_psi]`` (collective, roll, pitch, yaw commands) and
    ``D`` an n x 4 distributor (:func:`star_distributor` or :func:`general_distributor`).
    When ``D @ U`` lies in ``[u_min, u_max]`` it is returned unchanged.  Otherwise the
    priorities are those of PX4's multirotor mixer without air-mode (attitude before
    thrust, yaw last):

    1. the roll/pitch part ``D[:, 1:3] @ U[1:3]`` is scaled down (direction kept) if its
       spread ``max - min`` exceeds ``u_max - u_min``;
    2. the collective is shifted along ``D[:, 0]`` by the smallest amount that brings
       collective + roll/pitch inside the bounds (thrust is given up, not attitude);
    3. the yaw part ``D[:, 3] U_psi`` is added scaled by the largest factor in [0, 1]
       that keeps every rotor inside the bounds;
    4. a final clip removes rounding (and handles a ``D[:, 0]`` with mixed signs).

    Either bound may be infinite (e.g. ``u_max = inf``: only the lower bound acts).

    Examples
    --------
    >>> D = star_distributor(4)
    >>> distribute([0.5, 0.1, 0.0, 0.0], D, 0.0, 1.0).round(3) + 0.0
    array([0.5, 0.4, 0.5, 0.6])
    >>> distribute([0.95, 0.1, 0.0, 0.2], D, 0.0, 1.0).round(3) + 0.0   # thrust and yaw give way
    array([0.9, 0.8, 0.9, 1. ])
    """
    U_a = np.asarray(U, dtype=float).reshape(-1)
    D_a = np.ascontiguousarray(np.asarray(D, dtype=float))
    if U_a.shape != (4,) or not np.all(np.isfinite(U_a)):
        raise InputError("U must be 4 finite numbers [U_T, U_phi, U_theta, U_psi]", field="U",
                         value=np.asarray(U).tolist())
    if D_a.ndim != 2 or D_a.shape[1] != 4 or not np.all(np.isfinite(D_a)):
        raise InputError("the distributor must be a finite n x 4 matrix", field="D", value=list(np.shape(D)))
    if not (u_max > u_min) or math.isnan(u_min) or math.isnan(u_max):
        raise InputError("need u_min < u_max", field="u_min", value=(u_min, u_max))
    return distribute_core(U_a, D_a, float(u_min), float(u_max))
