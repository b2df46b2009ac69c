"""Pareto fronts and ranked tables over several objectives.

Each objective has a sense, ``"max"`` or ``"min"``.  Design *a* dominates *b*
when it is at least as good in every objective and strictly better in one.
Rows with a non-finite objective value (an infeasible or failed design) are
never on the front.

Examples
--------
>>> import numpy as np
>>> pts = np.array([[1.0, 5.0], [2.0, 4.0], [1.5, 3.0], [3.0, 1.0]])
>>> pareto_mask(pts, ["max", "max"]).tolist()
[True, True, False, True]
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

from ..io.errors import InputError

__all__ = ["pareto_mask", "pareto_ranks", "top_k"]


def _as_max(values, senses) -> np.ndarray:
    v = np.asarray(values, dtype=float)
    if v.ndim != 2:
        raise InputError("objective values must be a 2-D array (designs x objectives)", field="values")
    senses = list(senses)
    if len(senses) != v.shape[1]:
        raise InputError(f"needs one sense per objective ({v.shape[1]})", field="senses", value=senses)
    sign = []
    for s in senses:
        if s not in ("max", "min"):
            raise InputError("must be 'max' or 'min'", field="senses", value=s)
        sign.append(1.0 if s == "max" else -1.0)
    return v * np.array(sign)


def pareto_mask(values, senses: Sequence[str]) -> np.ndarray:
    """Boolean mask of the non-dominated rows of ``values`` (designs x objectives).

    Sort-and-sweep: rows are visited in decreasing lexicographic order, and a
    row is kept if no kept row dominates it; O(n f) per kept point.
    """
    v = _as_max(values, senses)
    n = v.shape[0]
    finite = np.all(np.isfinite(v), axis=1)
    idx = np.flatnonzero(finite)
    order = idx[np.lexsort(tuple(-v[idx, j] for j in reversed(range(v.shape[1]))))]
    kept: list[int] = []
    for i in order:
        if kept:
            k = v[kept]
            dominated = np.any(np.all(k >= v[i], axis=1) & np.any(k > v[i], axis=1))
            duplicate = np.any(np.all(k == v[i], axis=1))
            if dominated:
                continue
            if duplicate:  # equal points are all non-dominated
                kept.append(i)
                continue
        kept.append(i)
    mask = np.zeros(n, dtype=bool)
    mask[kept] = True
    return mask


def pareto_ranks(values, senses: Sequence[str]) -> np.ndarray:
    """Non-dominated sorting: rank 0 is the front, rank 1 the front of the rest, ...

    Non-finite rows get rank -1.
    """
    v = np.asarray(values, dtype=float)
    ranks = np.full(v.shape[0], -1, dtype=int)
    remaining = np.flatnonzero(np.all(np.isfinite(v), axis=1))
    r = 0
    while remaining.size:
        m = pareto_mask(v[remaining], senses)
        ranks[remaining[m]] = r
        remaining = remaining[~m]
        r += 1
    return ranks


def top_k(values, k: int, sense: str = "max") -> np.ndarray:
    """Indices of the ``k`` best finite values, best first (ties broken by index, stable)."""
    v = np.asarray(values, dtype=float)
    if sense not in ("max", "min"):
        raise InputError("must be 'max' or 'min'", field="sense", value=sense)
    idx = np.flatnonzero(np.isfinite(v))
    key = -v[idx] if sense == "max" else v[idx]
    order = idx[np.argsort(key, kind="stable")]
    return order[:k]
