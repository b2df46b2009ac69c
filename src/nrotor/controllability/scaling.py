"""States in reference units, and the limiting direction of a DOC in words.

The state-norm DOC of seed 002 (Definition 2, eq. (3)) is a Euclidean distance in the state space,
and the seed-002 state of eq. (21) mixes m, rad, m/s, rad/s and N: a raw DOC of 0.002 may mean
"2 mm of altitude" or "0.1 degree of yaw".  Scaling every state by a *reference deviation*
(how large a deviation of that state is worth recovering from) makes the DOC unit-free.

Scaling
-------
With ``ref`` a positive vector (one reference deviation per state) and ``T = diag(1 / ref)``,
the scaled state ``x' = T x`` ("x in reference units") obeys

    x'' = A' x' + B' u,    A' = T A T^-1,    B' = T B,

with the same input box.  Its recovery region (seed 002 eq. (2)) is ``T R``, so its DOC is

    DOC' = inf { |T x| : x not in R } = the largest rho such that every x with
           sum_i (x_i / ref_i)^2 <= rho^2 is recoverable within t_r,

the radius of the largest ball in reference units inside the recovery region.  DOC' = 1 means
that any deviation of up to one reference deviation (in the norm above: one state at its full
reference value, or several sharing it) can be brought back to hover within ``t_r``.  The same
number is ``doc(A, B, ..., weights=1 / ref)``; for a uniform ``ref = r`` it is ``DOC / r``.

Reference deviations
--------------------
:func:`reference_deviations` builds ``ref`` for the ``8 + n`` states of
:func:`nrotor.model.linear.seed002_model` (seed 002 eq. (21)),
``[dp_z, phi, theta, psi, v_z, w_x, w_y, w_z, dT_1 .. dT_n]``: one value for the height, the
three angles, the climb rate and the three body rates, and each thrust perturbation referenced
to its hover thrust ``T_ss,i`` (eq. (6)), so that a thrust state of 1 is a 100 % change.

Directions in words
-------------------
:func:`describe_direction` turns a direction (e.g. ``DocResult.direction``, the direction of the
nearest unrecoverable state) into a phrase from each state's share of the squared norm
(thresholds :data:`SHARE_WORDS`) and returns the shares too.  :func:`state_labels` names the
seed-002 states.

Examples
--------
A 2-state system ``x_1' = u_1``, ``x_2' = u_2``, ``|u_i| <= 1``, ``t_r = 0.5`` s: the recovery
region is the square ``|x_i| <= 0.5``.  With reference deviations 0.25 and 1.0 the scaled region
is ``|x'_1| <= 2``, ``|x'_2| <= 0.5``: the nearest unrecoverable state is half a reference
deviation of ``x_2``.

>>> from nrotor.controllability import doc
>>> A2, B2 = scale_system([[0.0, 0.0], [0.0, 0.0]], [[1.0, 0.0], [0.0, 1.0]], [0.25, 1.0])
>>> r = doc(A2, B2, [-1.0, -1.0], [1.0, 1.0], 0.5, steps=1)
>>> round(r.value, 12)
0.5
>>> describe_direction(r.direction, ["roll angle", "yaw angle"]).phrase
'almost entirely yaw angle'
"""

from __future__ import annotations

import math
from typing import NamedTuple, Sequence

import numpy as np

from ..io.errors import InputError
from ..model.linear import BASE_STATES

__all__ = ["scale_system", "reference_deviations", "state_labels", "describe_direction",
           "DirectionDescription", "SHARE_WORDS", "BASE_LABELS"]

#: human names of the 8 rigid-body states of seed 002 eq. (21) (``nrotor.model.linear.BASE_STATES``);
#: ``dp_z`` and ``v_z`` are positive *down* in nrotor, but a share of the squared norm has no sign
BASE_LABELS = ("altitude", "roll angle", "pitch angle", "yaw angle",
               "climb rate", "roll rate", "pitch rate", "yaw rate")

#: share of the squared norm -> word, checked from the top: a state with at least the share (to
#: 1e-12, so that 0.05 written as a direction is still 5 %) gets the word; states below the last
#: threshold (5 %) are left out of the phrase
SHARE_WORDS = ((0.95, "almost entirely"), (0.60, "mostly"), (0.20, "some"), (0.05, "a little"))


class DirectionDescription(NamedTuple):
    """A direction in words (:func:`describe_direction`).

    Attributes
    ----------
    phrase : str
        E.g. ``"mostly yaw angle, some altitude"``.
    shares : dict
        ``label -> share`` of the squared norm (floats summing to 1), largest first, every state
        included; JSON-ready.
    """

    phrase: str
    shares: dict

    def __str__(self) -> str:
        return self.phrase


def _positive_vector(value, n, name):
    v = np.asarray(value, dtype=float)
    if v.ndim == 0:
        v = np.full(n, float(v))
    if v.shape != (n,):
        raise InputError(f"needs a scalar or one value per state ({n})", field=name,
                         value=np.asarray(value).tolist())
    if not np.all(np.isfinite(v)) or np.any(v <= 0):
        raise InputError("must be finite and > 0", field=name, value=v.tolist())
    return v


def scale_system(A, B, ref) -> tuple[np.ndarray, np.ndarray]:
    """The system in reference units: ``x' = x / ref``, ``A' = T A T^-1``, ``B' = T B``, ``T = diag(1/ref)``.

    The DOC of ``(A', B')`` with the same input box (seed 002 Definition 2) is the radius of the
    largest ball in reference units, ``{x : sum_i (x_i / ref_i)^2 <= rho^2}``, inside the
    recovery region of ``(A, B)`` (module notes); it equals
    ``doc(A, B, ..., weights=1 / ref)``.

    Parameters
    ----------
    A : array (n, n)
    B : array (n, m)
    ref : float or array (n,)
        Reference deviation of each state, in the state's units (> 0), e.g.
        :func:`reference_deviations`.

    Returns
    -------
    A_scaled : ndarray (n, n)
        ``A_ij ref_j / ref_i``.
    B_scaled : ndarray (n, m)
        ``B_ij / ref_i``.

    Examples
    --------
    A double integrator ``p'' = u`` with ``p`` in units of 2 m and ``v`` in units of 0.5 m/s:

    >>> A2, B2 = scale_system([[0.0, 1.0], [0.0, 0.0]], [[0.0], [1.0]], [2.0, 0.5])
    >>> A2.tolist(), B2.tolist()
    ([[0.0, 0.25], [0.0, 0.0]], [[0.0], [2.0]])
    """
    A = np.asarray(A, dtype=float)
    B = np.asarray(B, dtype=float)
    if A.ndim != 2 or A.shape[0] != A.shape[1] or not np.all(np.isfinite(A)):
        raise InputError("must be a finite square matrix", field="A", value=list(A.shape))
    n = A.shape[0]
    if B.ndim == 1 and B.shape == (n,):
        B = B[:, None]
    if B.ndim != 2 or B.shape[0] != n or not np.all(np.isfinite(B)):
        raise InputError(f"must be a finite matrix with n = {n} rows", field="B", value=list(B.shape))
    r = _positive_vector(ref, n, "ref")
    return A * (r[None, :] / r[:, None]), B / r[:, None]


def reference_deviations(n_rotors: int, hover_thrusts_n, position_m: float = 1.0,
                         angle_rad: float = math.radians(10.0), velocity_m_per_s: float = 1.0,
                         rate_rad_per_s: float = math.radians(30.0)) -> np.ndarray:
    """Reference deviations for the ``8 + n`` states of seed 002 eq. (21).

    State order of :func:`nrotor.model.linear.seed002_model`:
    ``[dp_z, phi, theta, psi, v_z, w_x, w_y, w_z, dT_1 .. dT_n]``.

    Parameters
    ----------
    n_rotors : int
        ``n`` (the seed's ``n_P``).
    hover_thrusts_n : float or array (n,)
        Hover thrust ``T_ss,i`` of each rotor (seed 002 eqs. (6), (11)), N: the reference of
        ``dT_i`` (a thrust state of 1 in reference units is a 100 % change of that rotor's thrust).
    position_m : float
        Reference for ``dp_z`` (height), m.
    angle_rad : float
        Reference for ``phi, theta, psi``, rad (default 10 deg).
    velocity_m_per_s : float
        Reference for ``v_z``, m/s.
    rate_rad_per_s : float
        Reference for ``w_x, w_y, w_z``, rad/s (default 30 deg/s).

    Returns
    -------
    ndarray (8 + n,)

    Examples
    --------
    >>> reference_deviations(4, 2.45).round(4).tolist()
    [1.0, 0.1745, 0.1745, 0.1745, 1.0, 0.5236, 0.5236, 0.5236, 2.45, 2.45, 2.45, 2.45]
    """
    if isinstance(n_rotors, bool) or not isinstance(n_rotors, (int, np.integer)) or n_rotors < 1:
        raise InputError("must be a whole number >= 1", field="n_rotors", value=n_rotors)
    n = int(n_rotors)
    thrust = _positive_vector(hover_thrusts_n, n, "hover_thrusts_n")
    base = []
    for name, v in (("position_m", position_m), ("angle_rad", angle_rad),
                    ("velocity_m_per_s", velocity_m_per_s), ("rate_rad_per_s", rate_rad_per_s)):
        base.append(float(_positive_vector(v, 1, name)[0]))
    p, a, v, w = base
    return np.concatenate([[p, a, a, a, v, w, w, w], thrust])


def state_labels(n_rotors: int) -> tuple[str, ...]:
    """Human names of the ``8 + n`` seed-002 states (the order of :func:`reference_deviations`).

    ``dp_z`` is "altitude" and ``v_z`` "climb rate", as the seed's nomenclature calls them
    (nrotor measures both positive down; the words carry no sign).

    Examples
    --------
    >>> state_labels(2)
    ('altitude', 'roll angle', 'pitch angle', 'yaw angle', 'climb rate', 'roll rate',
     'pitch rate', 'yaw rate', 'thrust of rotor 1', 'thrust of rotor 2')
    """
    if isinstance(n_rotors, bool) or not isinstance(n_rotors, (int, np.integer)) or n_rotors < 0:
        raise InputError("must be a whole number >= 0", field="n_rotors", value=n_rotors)
    assert len(BASE_LABELS) == len(BASE_STATES)
    return BASE_LABELS + tuple(f"thrust of rotor {i + 1}" for i in range(int(n_rotors)))


def describe_direction(direction, labels: Sequence[str], ref=None) -> DirectionDescription:
    """A direction in the state space in words, with each state's share of the squared norm.

    Parameters
    ----------
    direction : array (n,)
        A state-space direction, e.g. ``DocResult.direction`` (the direction of the nearest
        unrecoverable state: for the DOC, the boundary's outward normal at the nearest point is
        that point's direction).  Need not be unit length; must not be zero.
    labels : sequence of n str
        State names, e.g. :func:`state_labels`; must be distinct.
    ref : float or array (n,), optional
        Give it when ``direction`` is in raw (SI) state units: the direction is converted to
        reference units, ``d / ref``, before the shares are taken.  Leave it out for a direction
        that already is in reference units (the DOC of a :func:`scale_system` system, or one
        computed with ``weights = 1 / ref``).

    Returns
    -------
    DirectionDescription
        ``phrase`` and ``shares``.  The share of state ``i`` is ``d_i^2 / |d|^2``; each state with
        a share of at least 95 % is "almost entirely", 60 % "mostly", 20 % "some", 5 % "a little"
        (:data:`SHARE_WORDS`), states below 5 % are left out, largest first, joined by commas.
        When no state reaches 5 % the phrase is ``"spread over many states (largest: <label>,
        <share> %)"``.

    Examples
    --------
    >>> labels = state_labels(0)
    >>> d = np.zeros(8)
    >>> d[3], d[0], d[5] = 0.8, 0.55, 0.25
    >>> out = describe_direction(d, labels)
    >>> out.phrase
    'mostly yaw angle, some altitude, a little roll rate'
    >>> {k: round(v, 3) for k, v in list(out.shares.items())[:3]}
    {'yaw angle': 0.637, 'altitude': 0.301, 'roll rate': 0.062}

    A raw direction of 1 cm of height and 1 degree of yaw, in reference units of 1 m and 10 deg:

    >>> d = np.zeros(8)
    >>> d[0], d[3] = 0.01, math.radians(1.0)
    >>> describe_direction(d, labels, ref=reference_deviations(1, 1.0)[:8]).phrase
    'almost entirely yaw angle'
    """
    d = np.asarray(direction, dtype=float).reshape(-1)
    n = d.size
    names = [str(s) for s in labels]
    if len(names) != n:
        raise InputError(f"needs one label per state ({n})", field="labels", value=len(names))
    if len(set(names)) != n:
        dup = sorted({s for s in names if names.count(s) > 1})
        raise InputError("labels must be distinct", field="labels", value=dup)
    if not np.all(np.isfinite(d)):
        raise InputError("must be finite", field="direction", value=d.tolist())
    if ref is not None:
        d = d / _positive_vector(ref, n, "ref")
    sq = d * d
    total = float(sq.sum())
    if not total > 0:
        raise InputError("must not be zero", field="direction", value=d.tolist())
    share = sq / total
    order = np.argsort(-share, kind="stable")
    shares = {names[i]: float(share[i]) for i in order}
    parts = []
    for i in order:
        word = next((w for t, w in SHARE_WORDS if share[i] >= t - 1e-12), None)
        if word is None:
            break
        parts.append(f"{word} {names[i]}")
    if not parts:
        i = int(order[0])
        phrase = f"spread over many states (largest: {names[i]}, {100 * share[i]:.0f} %)"
    else:
        phrase = ", ".join(parts)
    return DirectionDescription(phrase, shares)
