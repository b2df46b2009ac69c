"""DOC / ACAI speed: our engine vs plain facet enumeration, side by side, one core.

Run from the repository root::

    python benchmarks/doc_speed.py            # full table (the plain 14-state row takes ~1 min)
    python benchmarks/doc_speed.py --json     # one JSON object instead
    python benchmarks/doc_speed.py --markdown # the table for docs/controllability.md

Rows (issue 4 targets, median on one core):

* 14-state coaxial hexacopter of seed 002 (6 inputs), t_r = 0.1 s, N = 4: ours vs plain
  enumeration of all C(24, 13) = 2,496,144 subsets (both values printed);
* 8-state thrust model, N = 8: ours; plain projected from a timed sample of its
  C(48, 7) = 73,629,072 subsets;
* ACAI of a 12-rotor star: per call (facets cached per B_f) and the first call;
* continuous time (``doc(..., steps=None)``): value only, and value + certified lower bound;
* cold process: import + first 14-state N = 4 call in a fresh interpreter (numba cache warm).

Timings on a machine shared with other jobs are indicative only.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import json  # noqa: E402
import math  # noqa: E402
import statistics  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

from doc_reference import plain_inradius, plain_region_generators  # noqa: E402

from nrotor.model.allocation import effectiveness_from_geometry  # noqa: E402
from nrotor.controllability import acai, doc  # noqa: E402
from nrotor.controllability.acai import _facets_cached  # noqa: E402
from nrotor.controllability.systems import coaxial_hexacopter_model, thrust_model_hexacopter  # noqa: E402
from nrotor.model.vehicle import star_rotors  # noqa: E402


def median_time(fn, repeat=5, min_total=0.2):
    """Median wall time of ``fn()`` over ``repeat`` runs (more runs for very fast calls)."""
    times, out = [], None
    start = time.perf_counter()
    while len(times) < repeat or (time.perf_counter() - start < min_total and len(times) < 10000):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), out


def plain_case(s, t_r, steps, sample=None):
    M = plain_region_generators(s.A, s.B, t_r, steps)
    lo = np.tile(s.u_min, steps)
    hi = np.tile(s.u_max, steps)
    total = math.comb(M.shape[1], M.shape[0] - 1)
    t0 = time.perf_counter()
    value, _, tried = plain_inradius(M, lo, hi, max_subsets=sample)
    dt = time.perf_counter() - t0
    if sample is not None and tried < total:
        return None, dt / tried * total, tried, total
    return value, dt, tried, total


def cold_first_call():
    code = ("import time; t0 = time.perf_counter();"
            "from nrotor.controllability import doc;"
            "from nrotor.controllability.systems import coaxial_hexacopter_model as f;"
            "s = f(); r = doc(s.A, s.B, s.u_min, s.u_max, 0.1, steps=4);"
            "print(time.perf_counter() - t0)")
    env = dict(os.environ)
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env,
                         check=True)
    return float(out.stdout.strip().splitlines()[-1])


def run(skip_plain=False):
    rows = []
    hexa = coaxial_hexacopter_model()
    thrust = thrust_model_hexacopter()

    # warm the numba cache / compile in this process first
    doc(hexa.A, hexa.B, hexa.u_min, hexa.u_max, 0.1, steps=2)
    doc(hexa.A, hexa.B, hexa.u_min, hexa.u_max, 0.1, steps=3)

    t, r = median_time(lambda: doc(hexa.A, hexa.B, hexa.u_min, hexa.u_max, 0.1, steps=4))
    row = {"case": "14-state coaxial hexacopter, t_r = 0.1 s, N = 4 (exact)", "ours_s": t,
           "ours_value": r.value, "target_s": 0.5, "hyperplanes": r.diagnostics["n_hyperplanes"],
           "plain_subsets": r.diagnostics["plain_subsets"]}
    if not skip_plain:
        v, tp, tried, total = plain_case(hexa, 0.1, 4)
        row.update(plain_s=tp, plain_value=v, plain_note="full enumeration",
                   ratio=tp / t, rel_diff=abs(v - r.value) / v)
    rows.append(row)

    t, r = median_time(lambda: doc(thrust.A, thrust.B, thrust.u_min, thrust.u_max, 0.1, steps=8))
    row = {"case": "8-state thrust model, t_r = 0.1 s, N = 8 (exact)", "ours_s": t,
           "ours_value": r.value, "target_s": 1.0, "hyperplanes": r.diagnostics["n_hyperplanes"],
           "plain_subsets": r.diagnostics["plain_subsets"]}
    if not skip_plain:
        _, tp, tried, total = plain_case(thrust, 0.1, 8, sample=400_000)
        row.update(plain_s=tp, plain_value=None,
                   plain_note=f"projected from {tried:,} of {total:,} subsets", ratio=tp / t)
    rows.append(row)

    rotors = star_rotors(12, 0.6)
    Bf = effectiveness_from_geometry([q.position_m for q in rotors], [q.axis for q in rotors],
                                     [q.spin for q in rotors], 0.05)
    G = [9.80665 * 20, 0.0, 0.0, 0.0]
    _facets_cached.cache_clear()
    t0 = time.perf_counter()
    acai(Bf, 0.0, 40.0, G)
    first = time.perf_counter() - t0
    t, v = median_time(lambda: acai(Bf, 0.0, 40.0, G), repeat=200)
    rows.append({"case": "ACAI, 12-rotor star (facets cached per B_f)", "ours_s": t, "ours_value": v,
                 "target_s": 1e-3, "first_call_s": first})

    try:
        import nrotor.controllability.continuous  # noqa: F401
        have_ct = True
    except ImportError:
        have_ct = False
    if have_ct:
        doc(hexa.A, hexa.B, hexa.u_min, hexa.u_max, 0.1, certify=False)
        t, r = median_time(lambda: doc(hexa.A, hexa.B, hexa.u_min, hexa.u_max, 0.1, certify=False))
        rows.append({"case": "continuous, 14-state, t_r = 0.1 s: value (upper bound)", "ours_s": t,
                     "ours_value": r.value, "target_s": 0.02})
        t, r = median_time(lambda: doc(hexa.A, hexa.B, hexa.u_min, hexa.u_max, 0.1), repeat=3)
        rows.append({"case": "continuous, 14-state, t_r = 0.1 s: value + certified lower",
                     "ours_s": t, "ours_value": r.value, "lower": r.lower, "gap": r.gap,
                     "target_s": 2.0})

    rows.append({"case": "cold process: import + first 14-state N = 4 call", "ours_s": cold_first_call(),
                 "ours_value": None})
    return rows


def _fmt_t(t):
    if t is None:
        return "-"
    if t < 1e-3:
        return f"{t * 1e6:.0f} us"
    if t < 1:
        return f"{t * 1e3:.1f} ms"
    return f"{t:.2f} s"


def table(rows, markdown=False):
    head = ["case", "ours", "target", "plain", "ratio", "value (ours)", "value (plain) / note"]
    lines = []
    for r in rows:
        note = r.get("plain_note", "")
        pv = r.get("plain_value")
        pvs = f"{pv:.12g}" if pv is not None else ""
        if "rel_diff" in r:
            note = f"{note}, relative difference {r['rel_diff']:.1e}"
        if "gap" in r:
            note = f"lower {r['lower']:.6g}, gap {100 * r['gap']:.3f} %"
        if "first_call_s" in r:
            note = f"first call (facet enumeration) {_fmt_t(r['first_call_s'])}"
        val = r.get("ours_value")
        lines.append([r["case"], _fmt_t(r["ours_s"]), _fmt_t(r.get("target_s")),
                      _fmt_t(r.get("plain_s")), f"{r['ratio']:.0f}x" if "ratio" in r else "-",
                      f"{val:.12g}" if val is not None else "-",
                      (pvs + (" (" + note + ")" if note and pvs else note)).strip()])
    if markdown:
        out = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
        out += ["| " + " | ".join(x) + " |" for x in lines]
        return "\n".join(out)
    widths = [max(len(h), *(len(x[i]) for x in lines)) for i, h in enumerate(head)]
    out = ["  ".join(h.ljust(w) for h, w in zip(head, widths))]
    out += ["  ".join(c.ljust(w) for c, w in zip(x, widths)) for x in lines]
    return "\n".join(out)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--markdown", action="store_true")
    ap.add_argument("--skip-plain", action="store_true", help="omit the plain enumeration rows")
    a = ap.parse_args(argv)
    rows = run(skip_plain=a.skip_plain)
    if a.json:
        print(json.dumps({"rows": rows}, default=float))
    else:
        print(table(rows, markdown=a.markdown))
    return 0


if __name__ == "__main__":
    sys.exit(main())
