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
from typing import Callable, Sequence

import numpy as np
from scipy.optimize import brentq, linprog

from ..io.errors import InputError

__all__ = ["HoverTrim", "hover_trim", "TRIM_METHODS", "nonnegative_trim_exists"]

TRIM_METHODS = ("least_squares", "equal_thrust", "equal_throttle")

#: relative tolerance on the moment balance for equal_thrust / equal_throttle (rounding of B_f entries)
_BALANCE_RTOL = 1e-9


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
        f = np.full(n, w / lift)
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
