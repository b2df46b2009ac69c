"""Exact inradius of a zonotope about the origin, exploiting grouped generators.

A zonotope ``Z = {sum_j g_j u_j : lo_j <= u_j <= hi_j}`` (``lo_j <= 0 <= hi_j``)
is the intersection of the half-spaces ``c . x <= h_Z(c)`` over its facet
normals ``c``, with the support function

    h_Z(c) = sum_j max(lo_j g_j . c, hi_j g_j . c).

Every facet lies in a hyperplane spanned by ``n - 1`` linearly independent
generators, and every such hyperplane carries two facets (normals ``+c`` and
``-c``).  So the distance from the origin to the boundary is

    d(0, dZ) = min over facet-hyperplane normals c (unit, both signs) of h_Z(c).

This is the state-norm DOC of seed 002 (Definition 2) once ``Z`` is the
recovery region of eq. (26); :mod:`nrotor.controllability.discrete` builds it.

Structure
---------
Plain enumeration tries all ``C(p, n - 1)`` generator subsets.  Here the
generators are split into *groups* (for a DOC: one group per input, whose
generators ``G^k H e_i`` lie in the input's Krylov subspace ``K_i``).  A facet
hyperplane meets each group in a subspace ``V_i`` spanned by some of its
generators, so hyperplanes are enumerated as tuples of per-group subspaces
(the *flats* of each group: spans of independent generator subsets; a full
``K_i`` is one flat however its generators are picked) whose dimensions add to
``n - 1`` and which are jointly independent.  A depth-first search over groups
keeps an orthonormal basis of the orthogonal complement of the span chosen so
far (Householder updates), prunes a branch as soon as a choice is dependent on
it or the remaining groups cannot reach ``n - 1`` dimensions, and evaluates
``h(+c)`` and ``h(-c)`` at each leaf, keeping the minimum (numba, compiled once
and cached on disk).  With ``d_i = dim K_i`` and ``N_i`` generators per group
the number of leaves is the coefficient of ``x^(n-1)`` in
``prod_i (sum_{k<d_i} C(N_i, k) x^k + x^(d_i))``, far below ``C(p, n - 1)``
when ``d_i < N_i`` (seed 002's 14-state model, N = 4: 1.1e5 instead of 2.5e6).

Generators of zero length or with a zero-width box (``lo_j = hi_j``) are
dropped, and so are generators shorter than 1e-14 times the longest one (pure
rounding noise would otherwise add spurious directions).

Rank tolerance: generators are normalised to unit length; a generator set is
dependent when a Householder pivot (the norm of a unit vector's component
outside the span so far) is below ``rank_tol`` (default 1e-10, far above the
1e-15 rounding level and far below the ~1e-4 smallest genuine pivot of the
systems tested).

Examples
--------
The square ``[-1, 2] x [-3, 1]`` is 1 away from its nearest side:

>>> import numpy as np
>>> zd = zonotope_inradius(np.eye(2), [-1, -3], [2, 1])
>>> round(zd.value, 12), zd.direction.round(12).tolist()
(1.0, [-1.0, 0.0])
>>> float(support(np.eye(2), [-1, -3], [2, 1], np.array([0.0, 1.0])))
1.0
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field
from typing import Sequence

import numpy as np
from numba import njit

from ..io.errors import InputError

__all__ = ["ZonotopeDistance", "zonotope_inradius", "support", "facet_normals",
           "count_tuples", "RANK_TOL"]

#: default rank tolerance on unit-normalised generators (see the module notes)
RANK_TOL = 1e-10
#: default cap on the number of facet tuples a call may enumerate
MAX_TUPLES = 50_000_000


@dataclass
class ZonotopeDistance:
    """Distance from the origin to the boundary of a zonotope.

    Attributes
    ----------
    value : float
        ``min_c h(c) / |T c|`` over facet normals ``c`` (``T`` = ``normal_map``,
        identity by default): the Euclidean distance from 0 to the boundary of
        ``Z`` (or of its image, see :func:`zonotope_inradius`).  0 when the
        zonotope is flat.
    direction : ndarray
        Unit outward normal of the nearest facet (``T c / |T c|``).
    n_hyperplanes : int
        Facet hyperplanes evaluated (one per independent tuple; a hyperplane
        reached through several generator choices is counted each time).
    diagnostics : dict
        ``groups`` (sizes), ``group_dims``, ``n_tuples_bound``, ``rank``, notes.
    """

    value: float
    direction: np.ndarray
    n_hyperplanes: int
    diagnostics: dict = field(default_factory=dict)


# ----------------------------------------------------------------------------- support
def support(generators, lo, hi, c) -> np.ndarray | float:
    """Support function ``h_Z(c) = sum_j max(lo_j g_j . c, hi_j g_j . c)``.

    Parameters
    ----------
    generators : array (n, p)
        Generators as columns.
    lo, hi : array (p,)
        Coefficient bounds.
    c : array (n,) or (..., n)
        Direction(s), rows.

    Returns
    -------
    float or ndarray (...)

    Examples
    --------
    >>> support(np.array([[1.0, 1.0], [0.0, 1.0]]), [0, -1], [1, 1],
    ...         np.array([[1.0, 0.0], [0.0, -1.0]])).tolist()
    [2.0, 1.0]
    """
    g = np.asarray(generators, dtype=float)
    lo = np.asarray(lo, dtype=float)
    hi = np.asarray(hi, dtype=float)
    proj = np.asarray(c, dtype=float) @ g
    h = np.maximum(proj * lo, proj * hi).sum(axis=-1)
    return float(h) if np.ndim(h) == 0 else h


# ----------------------------------------------------------------------------- numba kernel
@njit(cache=True)
def _enumerate(gens, lo, hi, tmat, use_t, gstart, ck, ccol, basis, cap, tol, store, out):
    """Depth-first search over per-group flats; see the module notes.

    Returns (best value, best unit normal c (signed), number of leaves).
    """
    n, p = gens.shape
    m = gstart.shape[0] - 1
    ns = np.zeros((m + 1, n, n))
    for a in range(n):
        ns[0, a, a] = 1.0
    qs = np.zeros(m + 1, np.int64)
    qs[0] = n
    cur = np.zeros(m + 1, np.int64)
    cur[0] = gstart[0]
    w = np.empty((n, n))
    v = np.empty(n)
    cvec = np.empty(n)
    best = np.inf
    best_c = np.zeros(n)
    count = 0
    depth = 0
    if m == 0:
        return best, best_c, count
    while depth >= 0:
        if cur[depth] >= gstart[depth + 1]:
            depth -= 1
            continue
        ch = cur[depth]
        cur[depth] += 1
        k = ck[ch]
        q = qs[depth]
        need = q - 1
        if k > need or need - k > cap[depth + 1]:
            continue
        nold = ns[depth]
        nnew = ns[depth + 1]
        for a in range(n):
            for b in range(q):
                nnew[a, b] = nold[a, b]
        # W = N^T V  (q x k)
        c0 = ccol[ch]
        for j in range(k):
            for a in range(q):
                s = 0.0
                for b in range(n):
                    s += nold[b, a] * basis[b, c0 + j]
                w[a, j] = s
        ok = True
        for j in range(k):
            alpha = 0.0
            for a in range(j, q):
                alpha += w[a, j] * w[a, j]
            alpha = math.sqrt(alpha)
            if alpha < tol:
                ok = False
                break
            # Householder vector mapping w[j:q, j] to -sign(w_j) alpha e_1
            sgn = 1.0 if w[j, j] >= 0.0 else -1.0
            vn = 0.0
            for a in range(j, q):
                v[a] = w[a, j]
            v[j] += sgn * alpha
            for a in range(j, q):
                vn += v[a] * v[a]
            if vn == 0.0:
                continue
            # apply H = I - 2 v v^T / vn to the remaining columns of W
            for jj in range(j + 1, k):
                s = 0.0
                for a in range(j, q):
                    s += v[a] * w[a, jj]
                s = 2.0 * s / vn
                for a in range(j, q):
                    w[a, jj] -= s * v[a]
            # and to the complement basis from the right: N[:, j:q] H
            for b in range(n):
                s = 0.0
                for a in range(j, q):
                    s += nnew[b, a] * v[a]
                s = 2.0 * s / vn
                for a in range(j, q):
                    nnew[b, a] -= s * v[a]
        if not ok:
            continue
        qn = q - k
        if k > 0:
            for a in range(qn):
                for b in range(n):
                    nnew[b, a] = nnew[b, a + k]
        qs[depth + 1] = qn
        if depth + 1 == m:
            # leaf: the complement is one unit vector, the facet normal (up to sign)
            for b in range(n):
                cvec[b] = nnew[b, 0]
            hp = 0.0
            hm = 0.0
            for j in range(p):
                s = 0.0
                for b in range(n):
                    s += cvec[b] * gens[b, j]
                x1 = lo[j] * s
                x2 = hi[j] * s
                if x1 > x2:
                    hp += x1
                    hm -= x2
                else:
                    hp += x2
                    hm -= x1
            tn = 1.0
            if use_t:
                tn = 0.0
                for a in range(n):
                    s = 0.0
                    for b in range(n):
                        s += tmat[a, b] * cvec[b]
                    tn += s * s
                tn = math.sqrt(tn)
            if tn > 0.0:
                if hp / tn < best:
                    best = hp / tn
                    for b in range(n):
                        best_c[b] = cvec[b]
                if hm / tn < best:
                    best = hm / tn
                    for b in range(n):
                        best_c[b] = -cvec[b]
            if store and count < out.shape[0]:
                for b in range(n):
                    out[count, b] = cvec[b]
            count += 1
        else:
            depth += 1
            cur[depth] = gstart[depth]
    return best, best_c, count


# ----------------------------------------------------------------------------- preparation
def _check_inputs(generators, lo, hi):
    g = np.asarray(generators, dtype=float)
    if g.ndim != 2:
        raise InputError("must be a 2-D array (n, p) of generator columns", field="generators",
                         value=list(np.shape(generators)))
    p = g.shape[1]
    lo = np.broadcast_to(np.asarray(lo, dtype=float), (p,)).copy() if np.ndim(lo) == 0 \
        else np.asarray(lo, dtype=float)
    hi = np.broadcast_to(np.asarray(hi, dtype=float), (p,)).copy() if np.ndim(hi) == 0 \
        else np.asarray(hi, dtype=float)
    if lo.shape != (p,) or hi.shape != (p,):
        raise InputError(f"needs one bound per generator ({p})", field="lo/hi",
                         value=[list(lo.shape), list(hi.shape)])
    for name, arr in (("generators", g), ("lo", lo), ("hi", hi)):
        if not np.all(np.isfinite(arr)):
            raise InputError("must be finite", field=name, value="non-finite entry")
    if np.any(lo > 0) or np.any(hi < 0):
        j = int(np.nonzero((lo > 0) | (hi < 0))[0][0])
        raise InputError("the box must contain 0 (lo <= 0 <= hi) so the origin is in the zonotope",
                         field=f"lo/hi[{j}]", value=[float(lo[j]), float(hi[j])])
    return g, lo, hi


def _parallel_groups(unit: np.ndarray, tol: float) -> list[np.ndarray]:
    """Group unit generators by parallel direction (the structure detected when none is given)."""
    p = unit.shape[1]
    labels = -np.ones(p, dtype=int)
    groups = []
    for j in range(p):
        if labels[j] >= 0:
            continue
        cos = np.abs(unit[:, j] @ unit)
        members = np.nonzero((labels < 0) & (cos > 1.0 - tol))[0]
        labels[members] = len(groups)
        groups.append(members)
    return groups


def _group_dim(unit: np.ndarray, tol: float) -> int:
    """Dimension of the span of a group's unit generators (singular values > tol * max(s_1, 1))."""
    sv = np.linalg.svd(unit, compute_uv=False)
    return int(np.sum(sv > tol * max(sv[0], 1.0))) if sv.size else 0


def _group_flats(unit: np.ndarray, tol: float, d: int):
    """Flats of one group of dimension ``d``: list of (k, orthonormal n x k basis), deduplicated."""
    n, p = unit.shape
    u = np.linalg.svd(unit, full_matrices=False)[0]
    flats = [(0, np.zeros((n, 0)))]
    if d == 0:
        return d, flats
    for k in range(1, d):
        combs = np.array(list(itertools.combinations(range(p), k)), dtype=int)
        sub = unit[:, combs].transpose(1, 0, 2)          # (C, n, k)
        uu, ss, _ = np.linalg.svd(sub, full_matrices=False)
        good = ss[:, -1] > tol * np.maximum(ss[:, 0], 1.0)
        seen = set()
        for ci in np.nonzero(good)[0]:
            basis = uu[ci]
            resid = np.linalg.norm(unit - basis @ (basis.T @ unit), axis=0)
            key = tuple(np.nonzero(resid < 10.0 * tol)[0])   # members: in the flat to ~tol
            if key in seen:
                continue
            seen.add(key)
            flats.append((k, basis))
    flats.append((d, u[:, :d]))
    return d, flats


def count_tuples(group_sizes: Sequence[int], group_dims: Sequence[int], n: int) -> int:
    """Upper bound on the facet tuples the search visits (leaves, before independence).

    Coefficient of ``x^(n-1)`` in ``prod_i (sum_{k<d_i} C(N_i, k) x^k + x^(d_i))``.

    >>> count_tuples([4] * 6, [3] * 6, 14)      # seed 002 14-state model, N = 4
    106536
    >>> count_tuples([24], [14], 14) == math.comb(24, 13)   # one generic group: plain count
    True
    """
    poly = np.zeros(1, dtype=object)
    poly[0] = 1
    for size, d in zip(group_sizes, group_dims):
        f = np.zeros(d + 1, dtype=object)
        for k in range(d):
            f[k] = math.comb(size, k)
        f[d] = 1
        poly = np.convolve(poly, f)
    return int(poly[n - 1]) if n - 1 < len(poly) else 0


class _Prepared:
    """Generators split into groups with their flats, packed for the kernel."""

    def __init__(self, g, lo, hi, groups, rank_tol, max_tuples=MAX_TUPLES):
        n, p = g.shape
        norms = np.linalg.norm(g, axis=0)
        scale = norms.max() if p else 0.0
        live = (norms > 1e-14 * scale) & (hi - lo > 0) if p else np.zeros(0, bool)
        self.n = n
        self.g, self.lo, self.hi = g[:, live], lo[live], hi[live]
        index = -np.ones(p, dtype=int)
        index[live] = np.arange(int(live.sum()))
        unit = self.g / np.linalg.norm(self.g, axis=0) if self.g.shape[1] else self.g
        self.rank = int(np.linalg.matrix_rank(unit, tol=rank_tol * max(1.0, math.sqrt(unit.shape[1]))))\
            if unit.shape[1] else 0
        if groups is None:
            grp = _parallel_groups(unit, rank_tol)
            self.detected = True
        else:
            grp = []
            seen = np.zeros(p, dtype=bool)
            for gi, members in enumerate(groups):
                members = np.asarray(members, dtype=int).ravel()
                if members.size and (members.min() < 0 or members.max() >= p):
                    raise InputError(f"indices must be in 0..{p - 1}", field=f"groups[{gi}]",
                                     value=members.tolist())
                if np.any(seen[members]):
                    raise InputError("groups must not overlap", field=f"groups[{gi}]",
                                     value=members.tolist())
                seen[members] = True
                grp.append(members)
            if not seen.all():
                grp.append(np.nonzero(~seen)[0])       # ungrouped generators: own group
            grp = [index[mm][index[mm] >= 0] for mm in grp]
            self.detected = False
        grp = [mm for mm in grp if mm.size]
        self.groups = grp
        self.sizes = [len(mm) for mm in grp]
        dims = [_group_dim(unit[:, mm], rank_tol) for mm in grp]
        self.dims = dims
        self.tuples = count_tuples(self.sizes, dims, n) if n >= 1 else 0
        if self.tuples > max_tuples and self.rank == n:
            raise InputError(f"needs up to {self.tuples} facet tuples (> max_tuples = {max_tuples}); "
                             "use fewer steps, better groups, or the continuous-time DOC",
                             field="generators", value=[n, p])
        flats = [_group_flats(unit[:, mm], rank_tol, d)[1] for mm, d in zip(grp, dims)]
        gstart, ck, ccol, cols = [0], [], [], []
        col = 0
        for fl in flats:
            for k, basis in fl:
                ck.append(k)
                ccol.append(col)
                cols.append(basis)
                col += k
            gstart.append(len(ck))
        self.gstart = np.array(gstart, dtype=np.int64)
        self.ck = np.array(ck, dtype=np.int64)
        self.ccol = np.array(ccol, dtype=np.int64)
        self.basis = np.ascontiguousarray(np.hstack(cols)) if col else np.zeros((n, 1))
        cap = np.zeros(len(grp) + 1, dtype=np.int64)
        for i in range(len(grp) - 1, -1, -1):
            cap[i] = cap[i + 1] + dims[i]
        self.cap = cap

    def run(self, tmat, rank_tol, store):
        n = self.n
        use_t = tmat is not None
        t = np.ascontiguousarray(tmat, dtype=float) if use_t else np.eye(1)
        out = np.zeros((self.tuples if store else 0, n))
        best, c, count = _enumerate(np.ascontiguousarray(self.g), self.lo, self.hi, t, use_t,
                                    self.gstart, self.ck, self.ccol, self.basis, self.cap,
                                    rank_tol, store, out)
        return best, c, count, out[:min(count, out.shape[0])]


def _flat_direction(g: np.ndarray) -> np.ndarray:
    """A unit vector orthogonal to every generator (the zonotope is flat)."""
    n = g.shape[0]
    if g.shape[1] == 0:
        e = np.zeros(n)
        e[0] = 1.0
        return e
    u, _, _ = np.linalg.svd(g, full_matrices=True)
    return u[:, -1]


def zonotope_inradius(generators, lo, hi, groups=None, *, normal_map=None,
                      rank_tol: float = RANK_TOL, max_tuples: int = MAX_TUPLES) -> ZonotopeDistance:
    """Exact distance from the origin to the boundary of a zonotope (or of a linear image of it).

    Parameters
    ----------
    generators : array (n, p)
        Generators ``g_j`` as columns.
    lo, hi : array (p,) or scalar
        Coefficient box ``lo_j <= u_j <= hi_j``; must contain 0 (else
        :class:`~nrotor.io.errors.InputError`).
    groups : list of index arrays, optional
        Partition of the generators into groups spanning low-dimensional
        subspaces (e.g. one group per input).  Any partition gives the exact
        answer; good groups make it fast.  When ``None``, parallel generators are
        merged into one group each (the only structure detected automatically).
    normal_map : array (n, n), optional
        ``T``: the result is ``min_c h_Z(c) / |T c|`` over facet normals ``c``,
        which is the inradius of the image ``S Z`` for ``S = T^-T`` (``S``
        itself is never formed).  For a recovery region ``R = -G^-N Reach``
        pass ``T = -(G^N)^T`` (see :mod:`nrotor.controllability.discrete`).
    rank_tol : float
        Rank tolerance on unit generators (module notes).
    max_tuples : int
        Refuse (InputError) when the search bound exceeds this many tuples.

    Returns
    -------
    ZonotopeDistance
        ``value = 0`` with a ``note`` when the zonotope is not full-dimensional.

    Examples
    --------
    A hexagon: three unit generators 120 degrees apart with box [-1, 1] has
    inradius ``2 cos 30 deg = sqrt(3)``.

    >>> ang = np.deg2rad([0, 120, 240])
    >>> hexagon = np.vstack([np.cos(ang), np.sin(ang)])
    >>> round(zonotope_inradius(hexagon, -1, 1).value ** 2, 12)
    3.0
    """
    g, lo, hi = _check_inputs(generators, lo, hi)
    n = g.shape[0]
    if normal_map is not None:
        normal_map = np.asarray(normal_map, dtype=float)
        if normal_map.shape != (n, n) or not np.all(np.isfinite(normal_map)):
            raise InputError(f"must be a finite {n} x {n} matrix", field="normal_map",
                             value=list(normal_map.shape))
    prep = _Prepared(g, lo, hi, groups, rank_tol, max_tuples)
    diag = {"n": n, "n_generators": int(g.shape[1]), "n_live_generators": int(prep.g.shape[1]),
            "rank": prep.rank, "groups": prep.sizes, "group_dims": prep.dims,
            "groups_detected": prep.detected, "n_tuples_bound": prep.tuples,
            "plain_subsets": math.comb(int(prep.g.shape[1]), n - 1) if n >= 1 else 0,
            "rank_tol": rank_tol}
    if prep.rank < n:
        c = _flat_direction(prep.g)
        if normal_map is not None:
            tc = normal_map @ c
            c = tc / np.linalg.norm(tc) if np.linalg.norm(tc) > 0 else c
        diag["note"] = f"degenerate: the zonotope is not full-dimensional (rank {prep.rank} < {n})"
        return ZonotopeDistance(0.0, c, 0, diag)
    best, c, count, _ = prep.run(normal_map, rank_tol, store=False)
    if normal_map is not None:
        tc = normal_map @ c
        nrm = np.linalg.norm(tc)
        direction = tc / nrm if nrm > 0 else c
    else:
        direction = c
    diag["n_hyperplanes"] = int(count)
    return ZonotopeDistance(float(best), direction, int(count), diag)


def _dedupe_normals(normals: np.ndarray, decimals: int = 9) -> np.ndarray:
    if normals.shape[0] == 0:
        return normals
    lead = np.argmax(np.abs(normals) > 1e-7, axis=1)
    sign = np.sign(normals[np.arange(normals.shape[0]), lead])
    sign[sign == 0] = 1.0
    canon = normals * sign[:, None]
    _, idx = np.unique(np.round(canon, decimals) + 0.0, axis=0, return_index=True)
    return canon[np.sort(idx)] + 0.0


def facet_normals(generators, groups=None, *, rank_tol: float = RANK_TOL,
                  max_tuples: int = 2_000_000) -> np.ndarray:
    """Distinct unit normals (one per +/- pair) of the facet hyperplanes of a zonotope.

    Parameters
    ----------
    generators : array (n, p)
    groups : list of index arrays, optional
        As in :func:`zonotope_inradius`.
    max_tuples : int
        Refuse larger searches (the normals of every leaf are stored before
        deduplication: ``max_tuples * n`` floats).

    Returns
    -------
    ndarray (K, n)
        Empty when the generators do not span ``R^n``.

    Examples
    --------
    >>> facet_normals(np.array([[1.0, 0.0, 1.0], [0.0, 1.0, 1.0]])).round(6).tolist()
    [[0.707107, -0.707107], [1.0, 0.0], [0.0, 1.0]]
    """
    g = np.asarray(generators, dtype=float)
    p = g.shape[1]
    prep = _Prepared(g, -np.ones(p), np.ones(p), groups, rank_tol, max_tuples)
    if prep.rank < g.shape[0]:
        return np.zeros((0, g.shape[0]))
    _, _, _, out = prep.run(None, rank_tol, store=True)
    return _dedupe_normals(out)
