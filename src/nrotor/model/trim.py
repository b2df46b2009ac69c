"""Hover trim: the rotor thrusts that hold a multicopter still, for any layout.

Hover needs ``B_f f = m g e_1`` (seed 002 eq. (6)) with ``B_f`` the 4 x n
effectiveness matrix of seed 002 eq. (17) (rows: lift, M_x, M_y, M_z; body
frame x forward, y right, z down) and ``f >= 0`` the rotor thrusts in newton.
For n > 4 rotors (or for coaxial pairs) this has many solutions; the method
picks one:

``least_squares`` (the default)
    The minimum-norm solution ``f = B_f^+ m g e_1`` (what ``numpy.linalg.lstsq``
    returns).  It exists for every layout whose ``B_f`` has full row rank, needs
    no propulsor model, and minimises ``sum T_i^2`` -- which spreads the load and
    keeps the largest thrust low.  On a healthy flat layout whose first row of
    ``B_f`` is all ones and where equal thrusts balance the moments (star,
    coaxial star, the seed's quad around a coaxial centre pair), ``1`` lies in
    the row space of ``B_f``, so the minimum-norm solution *is* the equal-thrust
    one.  That is why it is the default: it agrees with the obvious answer where
    there is one and still gives a sensible answer with failed or degraded
    rotors.
``equal_thrust``
    ``f = t 1``; valid only where equal thrusts produce no moment, otherwise
    :class:`~nrotor.io.errors.InputError`.
``equal_throttle``
    Every rotor at the same throttle ``sigma``; needs each rotor's
    thrust-versus-throttle map (``thrust_at_throttle``).  With identical
    propulsors it equals ``equal_thrust``; with different ones (the seed's
    coaxial hexacopter can have different centre propulsors) it gives different
    thrusts.  Raises when the resulting thrusts leave a moment, or when no
    throttle in [0, 1] lifts the weight.

Any method raises :class:`~nrotor.io.errors.InputError` when no non-negative trim
exists at all (a linear-programming feasibility check,
``scipy.optimize.linprog``), and when its own answer has a negative thrust.

Examples
--------
>>> import numpy as np
>>> from nrotor.model.vehicle import Vehicle
>>> from nrotor.model.allocation import effectiveness_matrix
>>> v = Vehicle.star(4, 0.25, 1.0, [0.01, 0.01, 0.02])
>>> t = hover_trim(effectiveness_matrix(v, 0.02), 9.80665)
>>> t.method, t.thrusts_n.round(4).tolist()
('least_squares', [2.4517, 2.4517, 2.4517, 2.4517])
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, NamedTuple, Sequence

import numpy as np
from scipy.optimize import brentq, linprog

from ..io.errors import InputError

__all__ = ["HoverTrim", "hover_trim", "hover_trim_batch", "TrimBatch", "TRIM_METHODS",
           "nonnegative_trim_exists"]

TRIM_METHODS = ("least_squares", "equal_thrust", "equal_throttle")

#: relative tolerance on the moment balance for equal_thrust / equal_throttle (rounding of B_f entries)
_BALANCE_RTOL = 1e-9
#: bisection steps of the batched equal-throttle trim on [0, 1] (2^-60 ~ 1e-18 in sigma)
_BISECTIONS = 60


@dataclass(frozen=True)
class HoverTrim:
    """A hover trim.

    Attributes
    ----------
    thrusts_n : ndarray (n,)
        Rotor thrusts ``f_ss`` in the vehicle's rotor order, N.
    method : str
        The method used (one of :data:`TRIM_METHODS`).
    weight_n : float
        The weight balanced, N.
    residual : float
        ``||B_f f - m g e_1|| / (m g)`` (relative).
    throttle : float or None
        The common throttle for ``equal_throttle``; ``None`` otherwise.
    """

    thrusts_n: np.ndarray
    method: str
    weight_n: float
    residual: float
    throttle: float | None = None

    def to_dict(self) -> dict:
        return {"thrusts_n": [float(x) for x in self.thrusts_n], "method": self.method,
                "weight_n": float(self.weight_n), "residual": float(self.residual),
                "throttle": None if self.throttle is None else float(self.throttle)}


def _target(weight_n: float) -> np.ndarray:
    return np.array([float(weight_n), 0.0, 0.0, 0.0])


def nonnegative_trim_exists(B_f: np.ndarray, weight_n: float) -> bool:
    """Whether some ``f >= 0`` satisfies ``B_f f = weight e_1`` (LP feasibility, HiGHS).

    Examples
    --------
    >>> B = np.array([[1.0, 1.0], [1.0, -1.0], [0, 0], [0, 0]])
    >>> nonnegative_trim_exists(B, 2.0), nonnegative_trim_exists(-B, 2.0)
    (True, False)
    """
    B = np.asarray(B_f, dtype=float)
    n = B.shape[1]
    res = linprog(np.zeros(n), A_eq=B, b_eq=_target(weight_n), bounds=[(0, None)] * n, method="highs")
    return bool(res.status == 0)


def _check_inputs(B_f, weight_n):
    B = np.asarray(B_f, dtype=float)
    if B.ndim != 2 or B.shape[0] != 4 or B.shape[1] < 1:
        raise InputError("B_f must be a 4 x n matrix (seed 002 eq. (17))", field="B_f",
                         value=list(np.shape(B_f)))
    if not np.all(np.isfinite(B)):
        raise InputError("B_f must be finite", field="B_f")
    w = float(weight_n)
    if not (np.isfinite(w) and w > 0):
        raise InputError("must be > 0", field="weight_n", value=weight_n)
    return B, w


def _residual(B, f, w):
    return float(np.linalg.norm(B @ f - _target(w)) / w)


def _balance_error(B, f, w, what):
    r = _residual(B, f, w)
    if r > _BALANCE_RTOL:
        raise InputError(f"{what} thrusts do not balance this layout (moment residual {r:.3g} of the "
                         "weight); use method='least_squares'", field="method", value=what)
    return r


def _no_trim(B, w, method):
    if not nonnegative_trim_exists(B, w):
        raise InputError("no non-negative hover trim exists: B_f f = m g e_1 has no solution with all "
                         "thrusts >= 0 (failed rotors or a layout that cannot balance)",
                         field="method", value=method)


class TrimBatch(NamedTuple):
    """Result of :func:`hover_trim_batch` (one row per design)."""

    thrusts_n: np.ndarray     #: (N, n) hover thrusts, N; NaN where ``ok`` is False
    ok: np.ndarray            #: (N,) a non-negative trim of the method was found
    throttle: np.ndarray | None = None   #: (N,) common throttle (``equal_throttle`` only)


def equal_thrust_trim(B_f, weight_n):
    """``f = t 1`` with ``t = W / sum_i B_f[0, i]`` (seed 002 eq. (6), first row), batched ``(..., 4, n)``."""
    B = np.asarray(B_f, dtype=float)
    return (np.asarray(weight_n, dtype=float) / B[..., 0, :].sum(axis=-1))[..., None] * np.ones(B.shape[-1])


def hover_trim_batch(B_f, weight_n, method: str = "least_squares", *,
                     thrust_at_throttle: Callable[[np.ndarray], np.ndarray] | None = None) -> TrimBatch:
    """Hover thrusts ``B_f f = m g e_1`` (seed 002 eq. (6)) for many designs at once (vectorised).

    The same three methods as :func:`hover_trim` (module notes), without its error messages: a
    design without a non-negative trim of the method gets ``ok = False`` and NaN thrusts.

    * ``least_squares``: the minimum-norm solution ``f = B_f^T (B_f B_f^T)^{-1} m g e_1`` from the
      normal equations (one 4 x 4 solve per design); designs whose ``B_f B_f^T`` is singular
      (Hadamard ratio ``det / prod(diag) <= 1e-12``) get ``ok = False``.
    * ``equal_thrust``: :func:`equal_thrust_trim`; ``ok`` where its moments vanish to
      ``1e-9 m g max(1, max |B_f[1:]|)``.
    * ``equal_throttle``: the common throttle by 60 bisections on [0, 1] of the lift
      ``sum_i B_f[0, i] T_i(sigma) = m g``, then the thrusts rescaled exactly onto the lift row;
      ``ok`` as for ``equal_thrust`` (a throttle above 1 is not flagged here: the caller's propulsor
      check sees it).

    :func:`hover_trim` (one design, with messages) solves the least-squares and equal-throttle trims
    with ``numpy.linalg.lstsq`` and ``brentq`` instead: the answers agree to rounding (tested), and the
    per-design values are kept bit for bit because the DOC computed from them amplifies last-bit
    differences.

    Parameters
    ----------
    B_f : array (N, 4, n)
        Effectiveness matrices, seed 002 eq. (17)
        (:func:`nrotor.model.allocation.effectiveness_from_geometry`).
    weight_n : array (N,)
        ``m g`` per design, N.
    method : str
        One of :data:`TRIM_METHODS`.
    thrust_at_throttle : callable, optional
        For ``equal_throttle``: ``sigma (N,) -> thrusts (N, n)``, increasing in sigma.

    Returns
    -------
    TrimBatch

    Examples
    --------
    >>> from nrotor.model.allocation import effectiveness_from_geometry
    >>> from nrotor.model.vehicle import star_rotors
    >>> r = star_rotors(4, 0.25)
    >>> B = effectiveness_from_geometry([q.position_m for q in r], [q.axis for q in r],
    ...                                 [q.spin for q in r], 0.02)
    >>> t = hover_trim_batch(np.stack([B, B]), np.array([9.80665, 19.6133]))
    >>> t.thrusts_n.round(4).tolist(), t.ok.tolist()
    ([[2.4517, 2.4517, 2.4517, 2.4517], [4.9033, 4.9033, 4.9033, 4.9033]], [True, True])
    """
    if method not in TRIM_METHODS:
        raise InputError("must be one of " + ", ".join(repr(m) for m in TRIM_METHODS), field="method",
                         value=method)
    Bf = np.asarray(B_f, dtype=float)
    N, _, n = Bf.shape
    weight = np.broadcast_to(np.asarray(weight_n, dtype=float), (N,))
    sigma = None
    if method == "least_squares":
        BBt = Bf @ np.transpose(Bf, (0, 2, 1))
        det = np.linalg.det(BBt)
        ok = np.abs(det) > 1e-12 * np.prod(np.einsum("nii->ni", BBt), axis=1)
        rhs = np.zeros((N, 4))
        rhs[:, 0] = weight
        y = np.linalg.solve(np.where(ok[:, None, None], BBt, np.eye(4)), rhs[..., None])[..., 0]
        f = np.einsum("nji,nj->ni", Bf, y)
    else:
        if method == "equal_thrust":
            f = equal_thrust_trim(Bf, weight)
        else:
            if thrust_at_throttle is None:
                raise InputError("equal_throttle needs thrust_at_throttle (each rotor's thrust-vs-throttle "
                                 "map)", field="thrust_at_throttle")
            lift_row = Bf[:, 0, :]
            if np.all(lift_row == 1.0):     # healthy flat rotors: the lift is the plain sum (same bits)
                lift = lambda f: np.sum(f, axis=1)  # noqa: E731
            else:
                lift = lambda f: np.sum(lift_row * f, axis=1)  # noqa: E731
            lo, hi = np.zeros(N), np.ones(N)
            for _ in range(_BISECTIONS):
                mid = 0.5 * (lo + hi)
                up = lift(thrust_at_throttle(mid)) < weight
                lo, hi = np.where(up, mid, lo), np.where(up, hi, mid)
            sigma = 0.5 * (lo + hi)
            f = thrust_at_throttle(sigma)
            f = f * (weight / lift(f))[:, None]
        bal = np.abs(np.einsum("nri,ni->nr", Bf[:, 1:, :], f)).max(axis=1)
        ok = bal <= _BALANCE_RTOL * weight * np.maximum(1.0, np.abs(Bf[:, 1:, :]).max(axis=(1, 2)))
    ok &= np.all(np.isfinite(f), axis=1) & np.all(f >= -1e-12 * weight[:, None], axis=1)
    return TrimBatch(np.where(ok[:, None], np.maximum(f, 0.0), np.nan), ok, sigma)


def hover_trim(B_f: np.ndarray, weight_n: float, method: str = "least_squares", *,
               thrust_at_throttle: Callable[[float], Sequence[float]] | Sequence[Callable] | None = None
               ) -> HoverTrim:
    """Rotor thrusts for hover, ``B_f f = m g e_1`` (seed 002 eq. (6)).

    Parameters
    ----------
    B_f : array (4, n)
        Effectiveness matrix, seed 002 eq. (17) (rows lift, M_x, M_y, M_z).
    weight_n : float
        ``m g``, N.
    method : {'least_squares', 'equal_thrust', 'equal_throttle'}
        See the module docstring; ``least_squares`` is the default.
    thrust_at_throttle : callable or sequence of callables, optional
        For ``equal_throttle``: either one callable ``sigma -> (n,) thrusts`` or
        one callable per rotor ``sigma -> thrust``, each increasing in sigma on
        [0, 1].

    Returns
    -------
    HoverTrim

    Raises
    ------
    InputError
        On a bad method or matrix, an unbalanced equal trim, or when no
        non-negative trim exists.

    Examples
    --------
    Seed 002's coaxial hexacopter: a quad around a coaxial centre pair; the
    minimum-norm trim equals the equal-thrust one (one sixth of the weight each):

    >>> from nrotor.model.vehicle import Vehicle, star_with_centre_pair_rotors
    >>> from nrotor.model.allocation import effectiveness_matrix
    >>> v = Vehicle.from_rotors(star_with_centre_pair_rotors(4, 0.5), 10.0, [1, 1, 2])
    >>> B = effectiveness_matrix(v, 0.03)
    >>> hover_trim(B, 60.0).thrusts_n.round(9).tolist()
    [10.0, 10.0, 10.0, 10.0, 10.0, 10.0]
    """
    B, w = _check_inputs(B_f, weight_n)
    n = B.shape[1]
    if method not in TRIM_METHODS:
        raise InputError("must be one of " + ", ".join(repr(m) for m in TRIM_METHODS), field="method",
                         value=method)
    sigma = None
    if method == "least_squares":
        f, _, rank, _ = np.linalg.lstsq(B, _target(w), rcond=None)
        r = _residual(B, f, w)
        if r > 1e-9:
            _no_trim(B, w, method)
            raise InputError(f"B_f (rank {rank}) cannot produce pure lift: least-squares residual "
                             f"{r:.3g} of the weight", field="method", value=method)
    elif method == "equal_thrust":
        lift = float(B[0].sum())
        if not lift > 0:
            _no_trim(B, w, method)
            raise InputError("equal thrusts give no lift", field="method", value=method)
        f = equal_thrust_trim(B, w)
        r = _balance_error(B, f, w, "equal")
    else:
        if thrust_at_throttle is None:
            raise InputError("equal_throttle needs thrust_at_throttle (each rotor's thrust-vs-throttle map)",
                             field="thrust_at_throttle")
        if callable(thrust_at_throttle):
            fmap = lambda s: np.asarray(thrust_at_throttle(s), dtype=float).reshape(n)  # noqa: E731
        else:
            maps = list(thrust_at_throttle)
            if len(maps) != n or not all(callable(m) for m in maps):
                raise InputError(f"needs one callable per rotor ({n})", field="thrust_at_throttle",
                                 value=len(maps))
            fmap = lambda s: np.array([float(m(s)) for m in maps])  # noqa: E731
        lift_at = lambda s: float(B[0] @ fmap(s)) - w  # noqa: E731
        if lift_at(1.0) < 0:
            raise InputError(f"cannot hover: full throttle lifts {lift_at(1.0) + w:.4g} N < weight "
                             f"{w:.4g} N", field="weight_n", value=w)
        if lift_at(0.0) >= 0:
            sigma = 0.0
        else:
            sigma = float(brentq(lift_at, 0.0, 1.0, xtol=1e-15, rtol=8.9e-16, maxiter=200))
        f = fmap(sigma)
        # the root finder leaves ~1e-15 relative lift error; rescale exactly onto the lift row
        f = f * (w / float(B[0] @ f))
        r = _balance_error(B, f, w, "equal-throttle")
    if np.any(f < -1e-12 * w):
        _no_trim(B, w, method)
        k = int(np.argmin(f))
        raise InputError(f"{method} trim needs a negative thrust on rotor {k + 1} ({f[k]:.4g} N); a "
                         "non-negative trim exists but this method does not find it", field="method",
                         value=method)
    f = np.maximum(f, 0.0)
    return HoverTrim(f, method, w, r, sigma)
