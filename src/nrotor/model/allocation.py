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
    v = np.broadcast_to(np.asarray(value, dtype=float), (n,)).copy() if np.ndim(value) == 0 \
        else np.asarray(value, dtype=float)
    if v.shape != (n,):
        raise InputError(f"needs a scalar or one value per rotor ({n})", field=name,
                         value=np.asarray(value).tolist())
    return v


def wrench_matrix(positions_m: np.ndarray, axes: np.ndarray, spins: Sequence[float],
                  k_mu_m: float | Sequence[float], efficiency: Sequence[float] | None = None) -> np.ndarray:
    """Full 6 x n map from rotor thrusts (N) to body force (N) and moment (N m).

    Rows: ``F_x, F_y, F_z, M_x, M_y, M_z`` in the body frame (x fwd, y right, z down).
    ``k_mu_m`` is the torque-to-thrust ratio ``c_M / c_T`` (seed 002 eq. (19)), m.
    """
    p = np.asarray(positions_m, dtype=float).reshape(-1, 3)
    n = p.shape[0]
    a = np.asarray(axes, dtype=float).reshape(n, 3)
    a = a / np.linalg.norm(a, axis=1, keepdims=True)
    w = _per_rotor(spins, n, "spins")
    k = _per_rotor(k_mu_m, n, "k_mu_m")
    e = np.ones(n) if efficiency is None else _per_rotor(efficiency, n, "efficiency")
    force = a.T
    moment = np.cross(p, a).T - (w * k) * a.T
    return np.vstack([force, moment]) * e


def effectiveness_from_geometry(positions_m, axes, spins, k_mu_m, efficiency=None) -> np.ndarray:
    """4 x n matrix [lift; M_x; M_y; M_z] of seed 002 eq. (17) (lift = -F_z, upward)."""
    W = wrench_matrix(positions_m, axes, spins, k_mu_m, efficiency)
    return np.vstack([-W[2], W[3], W[4], W[5]])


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
    ``l cos(phi_i)``, ``w_i k_mu`` -- the columns of eq. (14) up to a positive factor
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
