"""Available control authority index (ACAI; Du, Quan, Yang & Cai 2015).

The attainable set of virtual controls (lift, roll, pitch, yaw moment) is the
zonotope ``Pi = {B_f f : f_min <= f <= f_max}`` in R^4, ``B_f`` the
effectiveness matrix of seed 002 eq. (17).  For a required virtual control
``G`` (e.g. hover: ``[m g, 0, 0, 0]``) the ACAI is the signed distance from
``G`` to the boundary of ``Pi``:

* ``G`` inside: ``min`` over facets of ``h_Pi(c) - c . G`` (facet offset minus
  normal . G; unit normals ``c``, both signs), the distance to the nearest
  facet plane, which for a convex set is the distance to the boundary;
* ``G`` outside: minus the Euclidean distance from ``G`` to ``Pi``, from the
  exact projection ``min_f |B_f f - G|`` over the box (bounded least squares,
  ``scipy.optimize.lsq_linear`` with the active-set BVLS method);
* ``Pi`` flat (rank ``B_f`` < 4, e.g. a failed quad rotor): 0 if ``G`` is in
  ``Pi``, else minus the distance.

Facet normals depend only on ``B_f``; normals and offsets are cached per
``(B_f, f_min, f_max)`` (bytes), so repeated calls cost one small mat-vec.

Examples
--------
The documented example of the authors' lab: plus quad, arm 0.28 m,
``k_mu = 0.1``, thrust in [0, 6] N, hover lift 15 N:

>>> import numpy as np
>>> from nrotor.model.allocation import effectiveness_from_geometry
>>> from nrotor.model.vehicle import star_rotors
>>> rotors = star_rotors(4, 0.28)
>>> Bf = effectiveness_from_geometry([r.position_m for r in rotors], [r.axis for r in rotors],
...                                  [r.spin for r in rotors], 0.1)
>>> round(acai(Bf, 0.0, 6.0, [15.0, 0, 0, 0]), 12)
0.72994739382
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from ..io.errors import InputError
from .result import json_safe
from .zonotope import facet_normals

__all__ = ["acai", "acai_details", "AcaiResult", "attainable_facets"]


@dataclass
class AcaiResult:
    """Signed ACAI with the facet or the projection that gives it.

    Attributes
    ----------
    value : float
        Signed distance from ``G`` to the boundary of ``Pi`` (negative outside).
    inside : bool
        ``G`` in ``Pi`` (``value >= 0``).
    normal : ndarray (4,)
        Inside: unit outward normal of the nearest facet.  Outside: unit vector
        from the nearest point of ``Pi`` to ``G``.
    nearest : ndarray (4,) or None
        Outside: the projection of ``G`` on ``Pi``; the thrusts ``f`` reaching it
        are ``thrusts``.
    thrusts : ndarray or None
    n_facets : int
        Facet hyperplanes of ``Pi`` (pairs of parallel facets).
    """

    value: float
    inside: bool
    normal: np.ndarray
    nearest: np.ndarray | None
    thrusts: np.ndarray | None
    n_facets: int

    def to_dict(self) -> dict:
        """JSON-safe dict."""
        return json_safe(self.__dict__)


def _box(v, n, name):
    a = np.asarray(v, dtype=float)
    if a.ndim == 0:
        a = np.full(n, float(a))
    if a.shape != (n,):
        raise InputError(f"needs a scalar or one value per rotor ({n})", field=name,
                         value=np.asarray(v).tolist())
    if not np.all(np.isfinite(a)):
        raise InputError("must be finite", field=name, value=a.tolist())
    return a


@lru_cache(maxsize=4096)
def _facets_cached(bf_bytes: bytes, shape: tuple, lo_bytes: bytes, hi_bytes: bytes):
    bf = np.frombuffer(bf_bytes, dtype=float).reshape(shape)
    lo = np.frombuffer(lo_bytes, dtype=float)
    hi = np.frombuffer(hi_bytes, dtype=float)
    normals = facet_normals(bf)
    both = np.vstack([normals, -normals])
    proj = both @ bf
    offsets = np.maximum(proj * lo, proj * hi).sum(axis=1)
    both.setflags(write=False)
    offsets.setflags(write=False)
    return both, offsets, normals.shape[0]


def attainable_facets(Bf, f_min, f_max):
    """Unit outward facet normals ``C`` (both signs, rows) and offsets ``h`` of ``Pi``.

    ``Pi = {v : C v <= h}``; empty arrays when ``Pi`` is flat.

    >>> C, h = attainable_facets(np.eye(2), 0.0, 1.0)
    >>> sorted(zip(C.tolist(), h.tolist()))
    [([-1.0, -0.0], 0.0), ([-0.0, -1.0], 0.0), ([0.0, 1.0], 1.0), ([1.0, 0.0], 1.0)]
    """
    bf = np.ascontiguousarray(np.asarray(Bf, dtype=float))
    if bf.ndim != 2 or not np.all(np.isfinite(bf)):
        raise InputError("must be a finite 2-D matrix (rows: lift, M_x, M_y, M_z)", field="Bf",
                         value=list(np.shape(Bf)))
    n = bf.shape[1]
    lo = np.ascontiguousarray(_box(f_min, n, "f_min"))
    hi = np.ascontiguousarray(_box(f_max, n, "f_max"))
    if np.any(lo > hi):
        i = int(np.nonzero(lo > hi)[0][0])
        raise InputError("f_min must be <= f_max", field=f"f_min[{i}]", value=[lo[i], hi[i]])
    C, h, _ = _facets_cached(bf.tobytes(), bf.shape, lo.tobytes(), hi.tobytes())
    return C, h


def acai_details(Bf, f_min, f_max, G) -> AcaiResult:
    """ACAI with its facet / projection (see :func:`acai`)."""
    bf = np.ascontiguousarray(np.asarray(Bf, dtype=float))
    C, h = attainable_facets(bf, f_min, f_max)
    n = bf.shape[1]
    lo = _box(f_min, n, "f_min")
    hi = _box(f_max, n, "f_max")
    g = np.asarray(G, dtype=float).reshape(-1)
    if g.shape != (bf.shape[0],) or not np.all(np.isfinite(g)):
        raise InputError(f"must be {bf.shape[0]} finite numbers (a row of Bf each)", field="G",
                         value=np.asarray(G).tolist())
    if C.shape[0]:
        margins = h - C @ g
        k = int(np.argmin(margins))
        if margins[k] >= 0.0:
            return AcaiResult(float(margins[k]), True, C[k].copy(), None, None, C.shape[0] // 2)
    # outside (or Pi flat): exact Euclidean projection on Pi
    fixed = hi - lo <= 0
    if np.all(fixed):
        f = lo.copy()
    else:
        from scipy.optimize import lsq_linear   # lazy: keeps `import nrotor.controllability` cheap
        free = ~fixed
        rhs = g - bf[:, fixed] @ lo[fixed]
        sol = lsq_linear(bf[:, free], rhs, bounds=(lo[free], hi[free]), method="bvls",
                         tol=1e-14, max_iter=1000)
        f = lo.copy()
        f[free] = np.clip(sol.x, lo[free], hi[free])
    nearest = bf @ f
    diff = g - nearest
    dist = float(np.linalg.norm(diff))
    scale = max(1.0, float(np.linalg.norm(g)))
    if dist <= 1e-12 * scale:
        # on the boundary (or inside a flat Pi): distance to the boundary is 0
        return AcaiResult(0.0, True, np.zeros_like(g), nearest, f, C.shape[0] // 2)
    return AcaiResult(-dist, False, diff / dist, nearest, f, C.shape[0] // 2)


def acai(Bf, f_min, f_max, G) -> float:
    """Available control authority index: signed distance from ``G`` to the boundary of ``Pi``.

    Parameters
    ----------
    Bf : array (4, n)
        Effectiveness matrix (seed 002 eq. (17); rows lift, M_x, M_y, M_z), failures
        as zero / scaled columns.
    f_min, f_max : float or array (n,)
        Thrust bounds per rotor, N.
    G : array (4,)
        Required virtual control, e.g. ``[m g, 0, 0, 0]`` (N, N m, N m, N m).

    Returns
    -------
    float
        Positive inside (distance to the nearest facet), negative outside (minus
        the Euclidean distance to ``Pi``), 0 on the boundary or inside a flat ``Pi``.
    """
    return acai_details(Bf, f_min, f_max, G).value
