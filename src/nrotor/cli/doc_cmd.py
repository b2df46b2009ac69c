"""``nrotor doc SYSTEM.json --tr T [--steps N] [--weights W] [--json]``.

SYSTEM.json holds a linear system ``x' = A x + B u`` with an input box::

    {"A": [[...], ...], "B": [[...], ...], "u_min": [...], "u_max": [...],
     "state_names": ["p_m", "v_m_per_s"], "weights": [1, 0.5]}

(``state_names`` and ``weights`` optional; ``--weights`` overrides the file's).
It prints the degree of controllability (``nrotor.controllability.doc``): the
exact N-step zero-order-hold value with ``--steps N``, the continuous-time value
otherwise.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from ..io.errors import InputError


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "doc", help="degree of controllability of a linear system {A, B, u_min, u_max}",
        description="Distance from the origin to the boundary of the recovery region within t_r "
                    "(seed 002 Definition 2).")
    p.add_argument("system", metavar="SYSTEM.json", help="JSON with A, B, u_min, u_max")
    p.add_argument("--tr", required=True, metavar="SECONDS", help="recovery time t_r, s (> 0)")
    p.add_argument("--steps", metavar="N", default=None,
                   help="exact N-step zero-order-hold region (default: continuous time)")
    p.add_argument("--weights", metavar="W1,W2,...", default=None,
                   help="diagonal state weighting: the DOC is measured in |W x|")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=run)


def _positive_float(text, field):
    try:
        v = float(text)
    except (TypeError, ValueError):
        raise InputError("must be a number of seconds", field=field, value=text) from None
    if not (math.isfinite(v) and v > 0):
        raise InputError("must be a finite time > 0 s", field=field, value=text)
    return v


def _steps(text):
    if text is None:
        return None
    try:
        v = int(text)
    except (TypeError, ValueError):
        raise InputError("must be an integer >= 1", field="--steps", value=text) from None
    if v < 1 or str(v) != str(text).strip():
        raise InputError("must be an integer >= 1", field="--steps", value=text)
    return v


def load_system(path: str):
    """Read and validate SYSTEM.json; returns ``(A, B, u_min, u_max, names, weights)``."""
    from ..controllability.discrete import check_system, weight_matrix
    p = Path(path)
    if not p.is_file():
        raise InputError("file not found", file=str(path))
    try:
        data = json.loads(p.read_text())
    except json.JSONDecodeError as e:
        raise InputError(f"is not valid JSON ({e.msg} at line {e.lineno})", file=str(path)) from None
    if not isinstance(data, dict):
        raise InputError("must be a JSON object with keys A, B, u_min, u_max", file=str(path))
    for key in ("A", "B", "u_min", "u_max"):
        if key not in data:
            raise InputError("is required", file=str(path), field=key)
    A, B, lo, hi, _ = check_system(data["A"], data["B"], data["u_min"], data["u_max"], None,
                                   source=str(path))
    n = A.shape[0]
    names = data.get("state_names")
    if names is not None:
        if not (isinstance(names, list) and len(names) == n and all(isinstance(s, str) for s in names)):
            raise InputError(f"must be a list of {n} strings (one per state)", file=str(path),
                             field="state_names", value=names)
    weights = data.get("weights")
    if weights is not None:
        weights = weight_matrix(weights, n, source=str(path), field="weights")
    return A, B, lo, hi, names, weights


def _weights_arg(text, n):
    from ..controllability.discrete import weight_matrix
    try:
        vals = [float(v) for v in text.split(",")]
    except ValueError:
        raise InputError("must be comma-separated numbers", field="--weights", value=text) from None
    return weight_matrix(vals, n, field="--weights")


def run(args) -> int:
    from ..controllability import doc
    t_r = _positive_float(args.tr, "--tr")
    steps = _steps(args.steps)
    A, B, lo, hi, names, weights = load_system(args.system)
    if args.weights is not None:
        weights = _weights_arg(args.weights, A.shape[0])
    res = doc(A, B, lo, hi, t_r, steps=steps, weights=weights)
    names = names or [f"x{i + 1}" for i in range(A.shape[0])]
    if args.json:
        out = res.to_dict()
        out["system"] = str(args.system)
        out["state_names"] = names
        print(json.dumps(out))
        return 0
    print(f"{args.system}: {A.shape[0]} states, {B.shape[1]} inputs")
    print(res)
    print("  nearest boundary normal by state:")
    for name, v in zip(names, np.asarray(res.direction)):
        print(f"    {name:<16s} {v:+.4f}")
    return 0
