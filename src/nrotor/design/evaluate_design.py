"""One design -> objectives, and the vectorised screening of many designs at once.

A *design* of a study (:mod:`nrotor.design.study`) is one catalogue group ID per
propulsor group (seed 002 eq. (4): ``gamma = [eta_1 .. eta_n_d]``) at one
vehicle mass.  Two evaluation paths share the same model:

:func:`screen` (vectorised, numpy over all designs, no Python loop per design)
    geometry (arm length, vehicle diameter, propeller overlap), mass and
    inertia, hover trim (seed 002 eq. (6)), the propulsor steady state and
    linearisation (eqs. (11), (15), (16)), the hover current chain and
    endurance, the payload, the constraints -- and a cheap **upper bound of the
    DOC**, :func:`xi1_bound`.  Algorithm 1 steps 3-5 for every design at once,
    through the batched model functions that the per-design objects call too:
    :func:`~nrotor.model.allocation.effectiveness_from_geometry` (eq. (17)),
    :func:`~nrotor.model.trim.hover_trim_batch` (eq. (6)),
    :func:`~nrotor.model.components.propulsor.propulsor_linearisation` (eqs. (11), (15), (16)),
    :func:`~nrotor.model.linear.input_map` (eq. (22)) and the power-train chain of
    :mod:`nrotor.model.components.powertrain`.
:func:`evaluate_design` (one design, the engine's task function)
    builds the :class:`~nrotor.model.vehicle.Vehicle`, ``B_f``
    (:func:`~nrotor.model.allocation.effectiveness_matrix`), the hover trim
    (:func:`~nrotor.model.trim.hover_trim`), each rotor's
    :class:`~nrotor.model.components.Propulsor` linearisation, the 14-state model
    (:func:`~nrotor.model.linear.seed002_model`) and its DOC
    (:func:`~nrotor.controllability.doc`, continuous time by default), i.e.
    Algorithm 1 step 6.  The screening arrays equal this path to rounding
    (tested).

The DOC upper bound
-------------------
For directions ``c`` that only weigh the first four states ``xi_1 = [dp_z,
phi, theta, psi]``, the support function of the recovery region (seed 002
Definition 1; ``h_R(c) = int_0^t_r h_U(-B^T e^{-A^T s} c) ds``) has a closed
form: the ``xi_1`` part of ``e^{-A s} b_i`` is ``b_sigma,i k_i phi_i(s)`` with
``k_i = J^{-1} B_f[:, i]`` (eq. (22)) and ``phi_i(s) = ((e^{alpha_i s} - 1)/alpha_i
- s)/alpha_i >= 0`` (``alpha_i = -a_f,i``), so

    h_R(c) = sum_i b_sigma,i Phi_i |c . k_i| (sigma_ss,i if c . k_i > 0 else 1 - sigma_ss,i),
    Phi_i = int_0^t_r phi_i = (e^x - 1 - x - x^2/2) / alpha_i^3,  x = alpha_i t_r.

That is the support function of a zonotope in R^4 (segments ``[-(1 - sigma) b Phi
k, sigma b Phi k]``), whose minimum over unit ``c`` is its inradius, attained at
a facet normal: a normal to three of the ``k_i``.  Because the DOC is the
minimum of ``h_R(c)/|c|`` over *all* directions, this inradius is an upper bound
of the DOC (``ub``); on seed 002's vehicles the nearest boundary point is almost
pure yaw (``psi``), so the bound is tight (a few per cent; ``docs/optimization.md``).

Examples
--------
>>> round(float(phi_integral(2.0, 0.1)), 14)      # (e^0.2 - 1 - 0.2 - 0.02) / 8
0.00017534477002
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np
from numba import njit

from ..io.errors import InputError
from ..io.units import G0
from ..model.allocation import effectiveness_from_geometry
from ..model.components import Propulsor
from ..model.components.battery import endurance_s
from ..model.components.powertrain import motor_point_at_speed, supply_point, uniform_throttle_point
from ..model.components.propulsor import propulsor_linearisation, propulsor_thrust_at_throttle
from ..model.linear import input_map
from ..model.trim import hover_trim_batch
from ..model.vehicle import coaxial_star_rotors, star_rotors, star_with_centre_pair_rotors
from .catalog import default_groups, group_components, load_catalog
from .study import Study

__all__ = ["GroupTable", "layout_rotors", "screen", "Screening", "xi1_bound", "phi_integral",
           "design_model", "evaluate_design", "reach_bound", "phi_functions", "DesignEvaluation", "SCREEN_REASONS"]

#: why a design fails the screening (first failing check, in this order)
SCREEN_REASONS = ("size", "trim", "hover_throttle", "hover_chain", "motor_current", "battery_current",
                  "endurance")


# ----------------------------------------------------------------------------- catalogue arrays
@dataclass
class GroupTable:
    """Per-group model constants of a ``groups`` catalogue (one array element per row).

    Built once from the component objects of :func:`nrotor.design.catalog.group_components`
    (eq. (8) propeller at the study's air density, eq. (10) motor, ESC, battery), so
    that the vectorised screening and the per-design path use the same numbers.
    """

    ids: np.ndarray
    c_t: np.ndarray
    c_m: np.ndarray
    k_e: np.ndarray
    r_m: np.ndarray
    i0: np.ndarray
    inertia: np.ndarray           #: J_i = motor rotor + propeller, kg m^2
    u_b: np.ndarray
    radius_m: np.ndarray
    motor_max_current_a: np.ndarray
    esc_r: np.ndarray
    propulsor_mass_kg: np.ndarray  #: motor + propeller + ESC, kg
    battery_charge_c: np.ndarray   #: usable charge, C
    battery_r: np.ndarray
    battery_mass_kg: np.ndarray
    battery_max_current_a: np.ndarray
    kv_rpm_per_v: np.ndarray
    diameter_in: np.ndarray
    pitch_in: np.ndarray
    rho: float
    table: Any = None             #: the SI DataFrame

    @classmethod
    def from_frame(cls, df, rho: float) -> "GroupTable":
        cols: dict[str, list] = {k: [] for k in (
            "c_t", "c_m", "k_e", "r_m", "i0", "inertia", "u_b", "radius_m", "motor_max_current_a",
            "esc_r", "propulsor_mass_kg", "battery_charge_c", "battery_r", "battery_mass_kg",
            "battery_max_current_a")}
        for _, row in df.iterrows():
            c = group_components(row)
            prop, mot, esc, bat = c["propeller"], c["motor"], c["esc"], c["battery"]
            ct, cm = prop.coefficients(0.0, rho)
            p = Propulsor(prop, mot, esc, battery_voltage_v=c["battery_voltage_v"])
            cols["c_t"].append(float(ct))
            cols["c_m"].append(float(cm))
            cols["k_e"].append(mot.k_e)
            cols["r_m"].append(mot.resistance_ohm)
            cols["i0"].append(mot.no_load_current_a)
            cols["inertia"].append(p.inertia_kg_m2)
            cols["u_b"].append(c["battery_voltage_v"])
            cols["radius_m"].append(prop.diameter_m / 2.0)
            cols["motor_max_current_a"].append(mot.max_current_a)
            cols["esc_r"].append(esc.resistance_ohm)
            cols["propulsor_mass_kg"].append(mot.mass_kg + prop.mass_kg + esc.mass_kg)
            cols["battery_charge_c"].append(bat.usable_charge_c)
            cols["battery_r"].append(bat.resistance_ohm)
            cols["battery_mass_kg"].append(bat.mass_kg)
            cols["battery_max_current_a"].append(bat.max_current_a)
        arr = {k: np.array(v, dtype=float) for k, v in cols.items()}
        return cls(ids=df["id"].to_numpy(dtype=np.int64), rho=float(rho),
                   kv_rpm_per_v=df["kv_rad_per_s_per_v"].to_numpy(dtype=float) * 30.0 / math.pi,
                   diameter_in=df["prop_diameter_m"].to_numpy(dtype=float) / 0.0254,
                   pitch_in=df["prop_pitch_m"].to_numpy(dtype=float) / 0.0254, table=df, **arr)

    @classmethod
    def for_study(cls, study: Study) -> "GroupTable":
        path = study.catalogue_path()
        df = default_groups() if path == "default" else load_catalog(path, "groups")
        return cls.from_frame(df, study.air_density_kg_per_m3)

    def index(self, ids, field: str = "catalogue.ids", file: str | None = None) -> np.ndarray:
        """Row indices of catalogue IDs (InputError for an unknown ID)."""
        pos = {int(v): i for i, v in enumerate(self.ids)}
        out = []
        for v in np.atleast_1d(ids):
            if int(v) not in pos:
                raise InputError(f"no group with this ID in the catalogue ({len(self.ids)} rows, IDs "
                                 f"{int(self.ids.min())}..{int(self.ids.max())})", file=file, field=field,
                                 value=int(v))
            out.append(pos[int(v)])
        return np.array(out, dtype=np.int64)

    def row(self, gid: int):
        return self.table.iloc[int(self.index([gid])[0])]


# ----------------------------------------------------------------------------- geometry
def layout_rotors(study: Study, arm_length_m: float):
    """The study's rotors at arm length ``arm_length_m`` (nrotor numbering and spins)."""
    if study.layout == "star":
        return star_rotors(study.n_outer, arm_length_m)
    if study.layout == "coaxial_star":
        return coaxial_star_rotors(study.n_outer, arm_length_m)
    return star_with_centre_pair_rotors(study.n_outer, arm_length_m)


def _unit_geometry(study: Study):
    rot = layout_rotors(study, 1.0)
    p = np.array([r.position_m for r in rot])
    spins = np.array([r.spin for r in rot], dtype=float)
    r = np.hypot(p[:, 0], p[:, 1])
    return p, spins, r


def _unit_axes(study: Study) -> np.ndarray:
    return np.array([r.axis for r in layout_rotors(study, 1.0)], dtype=float)


def phi_integral(alpha, t_r):
    """``Phi = int_0^t_r ((e^{alpha s} - 1)/alpha - s)/alpha ds = (e^x - 1 - x - x^2/2)/alpha^3``.

    ``x = alpha t_r``; a series below ``x = 0.1`` (no cancellation); ``inf`` past
    double range.

    Examples
    --------
    >>> round(float(phi_integral(1e-12, 2.0)), 9)   # alpha -> 0: t^3 / 6
    1.333333333
    >>> a, t = 3.0, 0.7; x = a * t
    >>> bool(abs(float(phi_integral(a, t)) - (math.exp(x) - 1 - x - x * x / 2) / a**3) < 1e-12)
    True
    """
    alpha = np.asarray(alpha, dtype=float)
    x = alpha * t_r
    small = x < 0.1
    xs = np.where(small, x, 0.0)
    series = (1 / 6 + xs / 24 + xs ** 2 / 120 + xs ** 3 / 720 + xs ** 4 / 5040 + xs ** 5 / 40320
              + xs ** 6 / 362880) * t_r ** 3
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        xl = np.where(small, 1.0, x)
        big = (np.expm1(xl) - xl - xl * xl / 2) / np.where(small, 1.0, alpha) ** 3
    return np.where(small, series, big)


_TRIPLES_CACHE: dict[int, np.ndarray] = {}


def xi1_bound(k, a_f, b_sigma, sigma_ss, t_r) -> np.ndarray:
    """Upper bound of the DOC: inradius of the ``xi_1`` projection (module notes), vectorised.

    Parameters
    ----------
    k : array (N, n, 4)
        ``J^{-1} B_f[:, i]`` of each rotor (rows of eq. (22)'s ``J^{-1} B_f`` block, transposed).
    a_f, b_sigma, sigma_ss : array (N, n)
        Propulsor poles, gains (eq. (15)) and hover throttles (eq. (21) box).
    t_r : float
        Recovery time, s.

    Returns
    -------
    ndarray (N,)
        ``min_c h_R(c)/|c|`` over ``c`` in the span of ``xi_1``; ``inf`` where it overflows
        or the ``k_i`` do not span R^4 (no finite bound).
    """
    k = np.asarray(k, dtype=float)
    N, n, _ = k.shape
    alpha = -np.asarray(a_f, dtype=float)
    scale = np.asarray(b_sigma, dtype=float) * phi_integral(np.maximum(alpha, 1e-300), t_r)
    s = np.asarray(sigma_ss, dtype=float)
    if n not in _TRIPLES_CACHE:
        _TRIPLES_CACHE[n] = np.array(list(itertools.combinations(range(n), 3)), dtype=np.int64)
    tri = _TRIPLES_CACHE[n]
    M = k[:, tri, :]                                        # (N, T, 3, 4)
    normals = np.empty(M.shape[:2] + (4,))
    for j in range(4):
        cols = [c for c in range(4) if c != j]
        normals[..., j] = (-1) ** j * np.linalg.det(M[..., cols])
    nn = np.linalg.norm(normals, axis=-1)                   # (N, T)
    ref = np.max(np.linalg.norm(k, axis=-1), axis=1) ** 3   # scale of a 3x3 minor
    good = nn > 1e-12 * ref[:, None]
    u = np.where(good[..., None], normals / np.where(good, nn, 1.0)[..., None], 0.0)
    dots = np.einsum("ntj,nij->nti", u, k)                  # (N, T, n): c . k_i
    with np.errstate(invalid="ignore", over="ignore"):
        w_pos = (s * scale)[:, None, :]
        w_neg = ((1.0 - s) * scale)[:, None, :]
        h_plus = np.sum(np.where(dots > 0, w_pos * dots, -w_neg * dots), axis=-1)      # c = +u
        h_minus = np.sum(np.where(dots < 0, -w_pos * dots, w_neg * dots), axis=-1)     # c = -u
        h = np.minimum(h_plus, h_minus)
        h = np.where(good, h, np.inf)
        out = np.min(h, axis=1)
    out = np.where(np.isfinite(out), out, np.inf)
    return out


def phi_functions(x):
    """``phi_1, phi_2, phi_3`` of exponential integrators at ``x`` (any sign), cancellation-free.

    ``phi_1 = (e^x - 1)/x``, ``phi_2 = (e^x - 1 - x)/x^2``, ``phi_3 = (e^x - 1 - x - x^2/2)/x^3``
    (Taylor series for ``|x| < 0.5``).

    Examples
    --------
    >>> [round(float(v), 12) for v in phi_functions(-2.0)]
    [0.432332358382, 0.283833820809, 0.108083089595]
    """
    x = np.asarray(x, dtype=float)
    small = np.abs(x) < 0.5
    xs = np.where(small, x, 0.0)
    xl = np.where(small, 1.0, x)
    with np.errstate(over="ignore", invalid="ignore"):
        e = np.expm1(xl)
        p1 = np.where(small, _series(xs, 1), e / xl)
        p2 = np.where(small, _series(xs, 2), (e - xl) / xl ** 2)
        p3 = np.where(small, _series(xs, 3), (e - xl - xl * xl / 2) / xl ** 3)
    return p1, p2, p3


def _series(x, k, terms=14):
    """``sum_j x^j / (j + k)!`` (the Taylor series of phi_k)."""
    out = np.zeros_like(x)
    for j in range(terms - 1, -1, -1):
        out = out * x + 1.0 / math.factorial(j + k)
    return out


def reach_bound(k, a_f, b_sigma, sigma_ss, t_r, directions) -> np.ndarray:
    """Upper bound of the continuous-time DOC from given reach-space directions (vectorised).

    For any ``d``, ``rho <= h_Reach(d) / |e^{A^T t_r} d|`` (the formulation of
    :mod:`nrotor.controllability.continuous`).  For seed 002's model (eq. (22))
    everything is in closed form: with ``E = e^{a s}``, ``p_i = d_1 . k_i``,
    ``q_i = d_2 . k_i``, ``r_i = d_{T,i}``, the support integrand of input *i* is
    ``g_i(s) = b_i (p_i s^2 phi_2(a_i s) + q_i s phi_1(a_i s) + r_i e^{a_i s})``,
    whose primitive is ``b_i (p_i s^3 phi_3 + q_i s^2 phi_2 + r_i s phi_1)``;
    ``g_i`` has at most one extremum (``E = p/(p + a q + a^2 r)``), so at most two
    roots, found by safeguarded Newton steps on the two monotone pieces, and
    ``h_i = (1/2 - sigma_i) int g_i + (1/2) int |g_i|`` for the box
    ``[-sigma_i, 1 - sigma_i]``.  ``e^{A^T t_r} d = [d_1; t d_1 + d_2; u_3 K^T d_1 +
    u_2 K^T d_2 + E d_T]``.  The result is multiplied by ``1 + 1e-9`` so that root
    and rounding errors (which can only lower ``int |g|``) never make it fall below
    the true ratio.  A numba kernel over designs x directions x inputs.

    Parameters
    ----------
    k : (N, n, 4) ``J^{-1} B_f`` columns; a_f, b_sigma, sigma_ss : (N, n)
    t_r : float
    directions : (L, 8 + n) reach-space directions (rows; any norm)

    Returns
    -------
    ndarray (N,)
        ``min`` over the directions of the ratio (``inf`` where none is finite).
    """
    D = np.ascontiguousarray(np.atleast_2d(np.asarray(directions, dtype=float)))
    k = np.ascontiguousarray(k, dtype=float)
    N, n, _ = k.shape
    if D.shape[1] != 8 + n:
        raise InputError(f"directions need 8 + n = {8 + n} columns", field="directions", value=list(D.shape))
    return _reach_kernel(k, np.ascontiguousarray(a_f, dtype=float), np.ascontiguousarray(b_sigma, dtype=float),
                         np.ascontiguousarray(sigma_ss, dtype=float), float(t_r), D)


_FACT = np.array([float(math.factorial(j)) for j in range(20)])


@njit(cache=True)
def _phis(x):
    if abs(x) < 0.5:
        # Horner on sum_j x^j/(j+k)!, 14 terms
        c1 = 0.0
        c2 = 0.0
        c3 = 0.0
        for j in range(13, -1, -1):
            c1 = c1 * x + 1.0 / _FACT[j + 1]
            c2 = c2 * x + 1.0 / _FACT[j + 2]
            c3 = c3 * x + 1.0 / _FACT[j + 3]
        return c1, c2, c3
    e = math.expm1(x)
    return e / x, (e - x) / (x * x), (e - x - 0.5 * x * x) / (x * x * x)


@njit(cache=True)
def _g(p, q, r, a, s):
    p1, p2, _ = _phis(a * s)
    return p * s * s * p2 + q * s * p1 + r * math.exp(a * s)


@njit(cache=True)
def _dg(p, q, r, a, s):
    p1, _, _ = _phis(a * s)
    return p * s * p1 + (q + r * a) * math.exp(a * s)


@njit(cache=True)
def _prim(p, q, r, a, s):
    p1, p2, p3 = _phis(a * s)
    return p * s * s * s * p3 + q * s * s * p2 + r * s * p1


@njit(cache=True)
def _root(p, q, r, a, lo, hi, glo):
    # safeguarded Newton on a monotone piece with a sign change: the loop of
    # nrotor.controllability.support_ct._root_closed, not shared because a compiled function passed
    # into one numba kernel broke the cache of this kernel and slowed it by 25 % (measured, issue 8)
    x = 0.5 * (lo + hi)
    for _ in range(100):
        gx = _g(p, q, r, a, x)
        if gx == 0.0:
            return x
        if (gx > 0) == (glo > 0):
            lo = x
        else:
            hi = x
        d = _dg(p, q, r, a, x)
        xn = x - gx / d if d != 0.0 else 0.5 * (lo + hi)
        if not (lo < xn < hi):
            xn = 0.5 * (lo + hi)
        if abs(xn - x) <= 1e-15 * max(abs(x), 1e-300) or hi - lo <= 1e-15 * hi:
            return xn
        x = xn
    return x


@njit(cache=True)
def _reach_kernel(k, a_f, b_sigma, sigma_ss, t, D):
    N, n, _ = k.shape
    L = D.shape[0]
    out = np.full(N, np.inf)
    pts = np.empty(5)
    for i in range(N):
        best = np.inf
        for l in range(L):
            H = 0.0
            nrm = 0.0
            for j in range(4):
                nrm += D[l, j] ** 2 + (t * D[l, j] + D[l, 4 + j]) ** 2
            for m in range(n):
                p = 0.0
                q = 0.0
                for j in range(4):
                    p += k[i, m, j] * D[l, j]
                    q += k[i, m, j] * D[l, 4 + j]
                r = D[l, 8 + m]
                a = a_f[i, m]
                # |e^{A^T t} d|, rotor part
                p1t, p2t, _ = _phis(a * t)
                y = t * t * p2t * p + t * p1t * q + math.exp(a * t) * r
                nrm += y * y
                # extremum of g
                se = t
                den = p + a * q + a * a * r
                if den != 0.0:
                    e = p / den
                    if e < 1.0 and e > math.exp(a * t):
                        se = math.log(e) / a
                npts = 0
                pts[npts] = 0.0
                npts += 1
                g0 = _g(p, q, r, a, 0.0)
                ge = _g(p, q, r, a, se)
                if g0 * ge < 0:
                    pts[npts] = _root(p, q, r, a, 0.0, se, g0)
                    npts += 1
                if se < t:
                    pts[npts] = se
                    npts += 1
                    gt = _g(p, q, r, a, t)
                    if ge * gt < 0:
                        pts[npts] = _root(p, q, r, a, se, t, ge)
                        npts += 1
                pts[npts] = t
                npts += 1
                total = 0.0
                absint = 0.0
                prev = _prim(p, q, r, a, 0.0)
                first = prev
                for j in range(1, npts):
                    cur = _prim(p, q, r, a, pts[j])
                    absint += abs(cur - prev)
                    prev = cur
                total = prev - first
                H += b_sigma[i, m] * ((0.5 - sigma_ss[i, m]) * total + 0.5 * absint)
            if nrm > 0:
                ratio = H / math.sqrt(nrm) * (1.0 + 1e-9)
                if ratio > 0 and ratio < best:
                    best = ratio
        out[i] = best
    return out


# ----------------------------------------------------------------------------- screening
@dataclass
class Screening:
    """Arrays (one element per design; ``(N, n)`` per rotor) from :func:`screen`."""

    combos: np.ndarray            #: (N, n_d) catalogue row indices
    ids: np.ndarray               #: (N, n_d) catalogue IDs
    mass_kg: np.ndarray
    arm_length_m: np.ndarray
    diameter_m: np.ndarray
    inertia_kg_m2: np.ndarray     #: (N, 3)
    thrust_n: np.ndarray          #: (N, n) hover thrusts
    sigma_ss: np.ndarray          #: (N, n) seed-model hover throttles (A2)
    a_f: np.ndarray
    b_sigma: np.ndarray
    k: np.ndarray                 #: (N, n, 4) J^-1 B_f columns
    hover_throttle: np.ndarray    #: max_i sigma_ss,i
    chain_throttle: np.ndarray    #: max over rotors of the practical chain throttle
    hover_current_a: np.ndarray   #: max motor current at hover
    hover_endurance_min: np.ndarray
    payload_kg: np.ndarray
    feasible: np.ndarray
    reason: np.ndarray            #: '' or the first failing check of SCREEN_REASONS

    def __len__(self) -> int:
        return len(self.mass_kg)

    def bound(self, t_r: float) -> np.ndarray:
        """:func:`xi1_bound` of every design at ``t_r`` (``nan`` for infeasible designs)."""
        out = np.full(len(self), np.nan)
        f = self.feasible
        if np.any(f):
            out[f] = xi1_bound(self.k[f], self.a_f[f], self.b_sigma[f], self.sigma_ss[f], t_r)
        return out


def _arm_and_size(study: Study, radius_rot: np.ndarray):
    """Arm length, vehicle diameter and the size check for (N, n) rotor radii."""
    p1, _, r1 = _unit_geometry(study)
    outer = r1 > 0
    r_out = np.max(np.where(outer, radius_rot, 0.0), axis=1)
    if study.arm_length_m is not None:
        arm = np.full(radius_rot.shape[0], study.arm_length_m)
    elif study.diameter_of == "hubs":
        arm = np.full(radius_rot.shape[0], study.max_diameter_m / 2.0)
    else:
        arm = study.max_diameter_m / 2.0 - r_out
    if study.diameter_of == "hubs":
        diam = 2.0 * arm * np.max(r1)
    else:
        diam = 2.0 * np.max(arm[:, None] * r1[None, :] + radius_rot, axis=1)
    ok = (arm > 0) & (diam <= study.max_diameter_m * (1 + 1e-12))
    # propellers of rotors at different horizontal positions must not overlap
    n = len(r1)
    for i in range(n):
        for j in range(i + 1, n):
            dij = float(np.hypot(*(p1[i, :2] - p1[j, :2])))
            if dij < 1e-12:
                continue            # a coaxial pair
            ok &= arm * dij >= radius_rot[:, i] + radius_rot[:, j] + study.clearance_m
    return arm, diam, ok


def screen(study: Study, groups: GroupTable, combos: np.ndarray, mass_kg=None,
           trim: str | None = None) -> Screening:
    """Algorithm 1 steps 3-5 and the feasibility checks for many designs (vectorised).

    Parameters
    ----------
    study : Study
    groups : GroupTable
    combos : int array (N, n_d)
        Catalogue row indices (not IDs) of each design's propulsor groups.
    mass_kg : float or array (N,), optional
        Target mass; required unless the study computes the mass from parts.
    trim : str, optional
        Hover trim (default: the study's).

    Returns
    -------
    Screening
    """
    trim = trim or study.trim
    combos = np.atleast_2d(np.asarray(combos, dtype=np.int64))
    N = combos.shape[0]
    rg = np.array(study.rotor_groups)
    idx = combos[:, rg]                                     # (N, n) catalogue row per rotor
    g = groups
    c_t, c_m, k_e, r_m = g.c_t[idx], g.c_m[idx], g.k_e[idx], g.r_m[idx]
    jrot, u_b, radius = g.inertia[idx], g.u_b[idx], g.radius_m[idx]
    if study.from_parts:
        mass = (study.frame_kg + study.payload_kg + g.propulsor_mass_kg[idx].sum(axis=1)
                + g.battery_mass_kg[combos].sum(axis=1))
    else:
        if mass_kg is None:
            raise InputError("a target mass is needed (the study has no from_parts)", field="mass_kg")
        mass = np.broadcast_to(np.asarray(mass_kg, dtype=float), (N,)).copy()
    weight = mass * G0
    arm, diam, size_ok = _arm_and_size(study, radius)
    if study.inertia_model == "disk":
        jxx = mass * diam ** 2 / 16.0
        inertia = np.stack([jxx, jxx, 2.0 * jxx], axis=1)
    else:
        inertia = np.broadcast_to(np.array(study.inertia_kg_m2), (N, 3)).copy()

    # B_f (seed 002 eq. (17)) for every design: the rotors of the unit layout with the arms scaled
    p1, spins, _ = _unit_geometry(study)
    n = len(rg)
    pos = np.empty((N, n, 3))        # the unit layout's x, y scaled by the arm; z (coaxial spacing) not
    pos[..., 0] = arm[:, None] * p1[None, :, 0]
    pos[..., 1] = arm[:, None] * p1[None, :, 1]
    pos[..., 2] = p1[None, :, 2]
    Bf = effectiveness_from_geometry(pos, _unit_axes(study), spins, c_m / c_t)
    # hover trim (eq. (6)); equal throttle uses each rotor's (A1) steady thrust
    tr = hover_trim_batch(Bf, weight, trim, thrust_at_throttle=lambda sig: propulsor_thrust_at_throttle(
        sig[:, None], c_t, c_m, k_e, k_e, r_m, u_b, check=False))
    f, trim_ok = tr.thrusts_n, tr.ok
    f0 = np.where(trim_ok[:, None], f, 0.0)

    # propulsor steady state (eqs. (11), (16)) and linearisation (eq. (15))
    with np.errstate(invalid="ignore", divide="ignore"):
        lin = propulsor_linearisation(c_t, c_m, k_e, k_e, r_m, jrot, u_b, f0, check=False)
    sigma, a_f, b_s = lin.throttle, lin.a_f, lin.b_sigma
    kmat = np.transpose(input_map(Bf, mass, inertia), (0, 2, 1))   # (N, n, 4)

    # hover chain per group (each group has its own battery pack, ``docs/optimization.md``)
    _, i_m, _, u_out = motor_point_at_speed(lin.omega_rad_per_s, c_m, k_e, g.i0[idx], r_m, g.esc_r[idx])
    nd = study.n_groups
    endurance = np.full(N, np.inf)
    chain = np.zeros(N)
    chain_ok = np.ones(N, dtype=bool)
    batt_ok = np.ones(N, dtype=bool)
    lift_lim = np.zeros(N)
    for gi in range(nd):
        sel = rg == gi
        gidx = combos[:, gi]
        with np.errstate(invalid="ignore", divide="ignore"):
            sig_g, _, i_b, u_e, ok = supply_point(u_out[:, sel], i_m[:, sel], g.u_b[gidx], g.battery_r[gidx],
                                                  0.0, True)
            thr = np.max(sig_g, axis=1)
            endurance = np.minimum(endurance, np.where(ok, endurance_s(g.battery_charge_c[gidx], i_b) / 60.0,
                                                       np.nan))
        chain = np.maximum(chain, np.where(ok, thr, np.inf))
        chain_ok &= ok & (thr <= 1.0)
        batt_ok &= ok & (i_b <= g.battery_max_current_a[gidx])
        lim = uniform_throttle_point(study.throttle_limit, int(sel.sum()), g.c_t[gidx], g.c_m[gidx],
                                     g.k_e[gidx], g.i0[gidx], g.r_m[gidx], g.esc_r[gidx], g.u_b[gidx],
                                     g.battery_r[gidx])
        lift_lim += sel.sum() * lim["thrust"]
    payload = (lift_lim - weight) / G0
    hover_throttle = np.where(trim_ok, np.max(sigma, axis=1), np.nan)
    current = np.where(trim_ok, np.max(i_m, axis=1), np.nan)

    checks = [
        ("size", size_ok),
        ("trim", trim_ok),
        ("hover_throttle", trim_ok & (np.nan_to_num(hover_throttle, nan=np.inf) <= study.max_hover_throttle)),
        ("hover_chain", chain_ok),
        ("motor_current", ~np.full(N, study.motor_current) |
         np.all(i_m <= g.motor_max_current_a[idx], axis=1)),
        ("battery_current", ~np.full(N, study.battery_current) | batt_ok),
        ("endurance", np.full(N, True) if study.min_hover_endurance_min is None else
         np.nan_to_num(endurance, nan=-1.0) >= study.min_hover_endurance_min),
    ]
    feasible = np.ones(N, dtype=bool)
    reason = np.full(N, "", dtype=object)
    for name, ok in checks:
        newly = feasible & ~ok
        reason[newly] = name
        feasible &= ok
    return Screening(combos=combos, ids=g.ids[combos], mass_kg=mass, arm_length_m=arm, diameter_m=diam,
                     inertia_kg_m2=inertia, thrust_n=f, sigma_ss=sigma, a_f=a_f, b_sigma=b_s, k=kmat,
                     hover_throttle=hover_throttle, chain_throttle=chain, hover_current_a=current,
                     hover_endurance_min=endurance, payload_kg=payload, feasible=feasible,
                     reason=reason)


# ----------------------------------------------------------------------------- one design
@dataclass
class DesignEvaluation:
    """Algorithm 1 steps 3-6 for one design: the model and its DOC."""

    ids: tuple
    mass_kg: float
    t_r: float
    doc: float
    doc_lower: float
    doc_method: str
    thrust_n: list
    sigma_ss: list
    a_f: list
    b_sigma: list
    acai: float | None
    direction: list

    def to_dict(self) -> dict:
        from ..controllability.result import json_safe
        return json_safe(self.__dict__)


def design_model(study: Study, groups: GroupTable, ids: Sequence[int], mass_kg: float | None = None,
                 arm_length_m: float | None = None, inertia_kg_m2=None, trim: str | None = None):
    """Seed 002 eqs. (20)-(22) of one design through the per-design objects.

    Returns ``(model, vehicle, f_ss, B_f, propulsors)``; raises ``InputError`` when the
    design cannot hover (no trim, throttle above 1).
    """
    from ..model.allocation import effectiveness_matrix
    from ..model.linear import seed002_model
    from ..model.trim import hover_trim
    from ..model.vehicle import Vehicle
    trim = trim or study.trim
    rows = groups.index(list(ids), field="design")
    sc = screen(study, groups, rows[None, :], mass_kg)
    arm = float(sc.arm_length_m[0]) if arm_length_m is None else float(arm_length_m)
    mass = float(sc.mass_kg[0])
    inertia = sc.inertia_kg_m2[0] if inertia_kg_m2 is None else np.asarray(inertia_kg_m2, dtype=float)
    rho = groups.rho
    props = []
    for gi in study.rotor_groups:
        c = group_components(groups.table.iloc[int(rows[gi])])
        props.append(Propulsor(c["propeller"], c["motor"], c["esc"], battery_voltage_v=c["battery_voltage_v"]))
    veh = Vehicle.from_rotors(layout_rotors(study, arm), mass, inertia, layout=study.layout)
    k_mu = [float(np.asarray(p.propeller.coefficients(0.0, rho)[1]) /
                  np.asarray(p.propeller.coefficients(0.0, rho)[0])) for p in props]
    B_f = effectiveness_matrix(veh, k_mu)
    maps = [lambda s, p=p: float(p.thrust_at_throttle(s, rho)) for p in props]
    tr = hover_trim(B_f, mass * G0, trim, thrust_at_throttle=maps if trim == "equal_throttle" else None)
    f = tr.thrusts_n
    lins = [p.linearise(float(fi), rho) for p, fi in zip(props, f)]
    sigma = np.array([float(l.throttle) for l in lins])
    if np.any(sigma > 1.0):
        raise InputError(f"cannot hover: the seed 002 propulsor (A2) needs throttle {sigma.max():.4f} > 1",
                         field="design", value=list(map(int, ids)))
    model = seed002_model(B_f, mass, inertia, [float(l.a_f) for l in lins], [float(l.b_sigma) for l in lins],
                          sigma)
    return model, veh, f, B_f, props


#: deterministic certification settings (no wall-clock budget: results must not depend on load)
CERTIFY_OPTIONS = {"time_budget": math.inf, "max_tuples": 1_500_000}


def evaluate_design(context: dict, payload: dict) -> dict:
    """The engine's task: DOC (and optionally its certified lower bound) of one design.

    ``context = {"study": Study, "groups": GroupTable}``; ``payload = {"ids", "mass_kg",
    "t_r", "certify", "bound", "trim" (optional), "acai" (optional)}``.  The reported DOC is
    ``min(value, bound)``: both are upper bounds of the true DOC (``bound`` is the
    :func:`xi1_bound` of the screening), and the smaller one is nearer to it.
    """
    from ..controllability import acai
    from ..controllability import doc
    study, groups = context["study"], context["groups"]
    trim = payload.get("trim") or study.trim
    model, veh, f, B_f, props = design_model(study, groups, payload["ids"], payload.get("mass_kg"),
                                             trim=trim)
    t_r = float(payload["t_r"])
    opts = dict(CERTIFY_OPTIONS) if payload.get("certify") else {"certify": False}
    if study.steps is not None:
        opts = {}
    r = doc(model.A, model.B, model.u_min, model.u_max, t_r, steps=study.steps, **opts)
    bound = float(payload.get("bound", math.inf))
    value = min(float(r.value), bound)
    lower = min(float(r.lower), value) if (payload.get("certify") or study.steps is not None) else 0.0
    out = {"doc": value, "doc_engine": float(r.value), "doc_lower": lower, "bound": bound,
           "method": r.method, "direction": [float(x) for x in r.direction],
           "reach_direction": r.diagnostics.get("reach_direction")}
    if payload.get("acai"):
        t_max = np.array([float(p.thrust_at_throttle(1.0, groups.rho)) for p in props])
        out["acai"] = float(acai(B_f, 0.0, t_max, [float(np.sum(f)), 0.0, 0.0, 0.0]))
    out["sigma_ss"] = [float(x) for x in model.u_min * -1.0]
    return out
