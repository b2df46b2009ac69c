"""Benchmark: hover + full throttle + payload for 100,000 random designs on one core.

Usage::

    python benchmarks/evaluate_speed.py [--designs 100000] [--repeats 7]

Each design is a random combination (seeded, ``numpy.random.default_rng(2019)``)
of a propeller (diameter 8-18 in, pitch 3.5-6.5 in, 2 or 3 blades), a motor
(Kv 300-1400 rpm/V, no-load 0.3-1.5 A at 10 V, 30-250 mOhm), an ESC (5-15
mOhm), a battery (3-6 cells, 3000-16000 mAh, 20 % reserve, 5-30 mOhm) and a
take-off weight (8-60 N) on 4, 6 or 8 rotors.  The timed work is everything a
sweep needs per design: seed 002 eq. (8) propeller constants, eq. (10) motor
constant, and :func:`nrotor.analysis.performance_vec.evaluate_designs` (hover, full
throttle, payload and tilt at throttle 0.8).  The median over the repeats is
reported next to the target (100,000 designs/s on one core), with the
per-design time of the object API (:func:`nrotor.analysis.performance.evaluate`, which
also does the trim, the forward-flight sweep and the warnings) for comparison.

Before and after in one run: the same batch is also timed with ``evaluate_designs`` as it was
at ``--baseline-rev`` (default: the commit before the power-train chain moved into
``nrotor.model.components.powertrain``), read with ``git show`` and loaded as a temporary module
(its relative imports resolve to today's ``nrotor.io``); the two are timed alternately, and the
medians, their ratio and the largest difference of the results are printed.  Without git (an
installed copy) the baseline is skipped.  Timings taken on a shared machine are indicative only.
"""

from __future__ import annotations

import os

# one core: set before numpy/numba are imported
os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("MKL_NUM_THREADS", "1")
os.environ.setdefault("NUMBA_NUM_THREADS", "1")

import argparse  # noqa: E402
import re  # noqa: E402
import statistics  # noqa: E402
import subprocess  # noqa: E402
import time  # noqa: E402
import types  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

from nrotor.model.components import air_density, back_emf_constant, eq8_coefficients  # noqa: E402
from nrotor.analysis.performance import evaluate  # noqa: E402
from nrotor.analysis.performance_vec import evaluate_designs  # noqa: E402
from nrotor.io.units import INCH, RPM  # noqa: E402
from nrotor.model.vehicle import load_vehicle  # noqa: E402

TARGET = 100_000.0  # designs per second, one core (issue 3)
ROOT = Path(__file__).resolve().parents[1]
#: the commit before the chain moved into nrotor.model.components.powertrain (issue 8, "one home")
BASELINE_REV = "08f0a1e"
BASELINE_PATH = "src/nrotor/analysis/performance_vec.py"


def baseline_evaluate_designs(rev: str = BASELINE_REV):
    """``evaluate_designs`` as it was at git revision ``rev`` (None when git cannot show it)."""
    try:
        src = subprocess.run(["git", "-C", str(ROOT), "show", f"{rev}:{BASELINE_PATH}"], check=True,
                             capture_output=True, text=True).stdout
    except (OSError, subprocess.CalledProcessError):
        return None
    mod = types.ModuleType("nrotor.analysis._baseline_performance_vec")
    mod.__package__ = "nrotor.analysis"
    exec(compile(src, f"{rev}:{BASELINE_PATH}", "exec"), mod.__dict__)
    return mod.evaluate_designs


def random_designs(n: int, seed: int = 2019) -> dict:
    rng = np.random.default_rng(seed)
    cells = rng.integers(3, 7, n)
    return dict(
        diameter_m=rng.uniform(8, 18, n) * INCH, pitch_m=rng.uniform(3.5, 6.5, n) * INCH,
        blades=rng.choice([2, 3], n), kv=rng.uniform(300, 1400, n) * RPM, i0=rng.uniform(0.3, 1.5, n),
        u0=np.full(n, 10.0), r_m=rng.uniform(0.03, 0.25, n), r_e=rng.uniform(0.005, 0.015, n),
        u_b=cells * 3.7, q=rng.uniform(3000, 16000, n) * 3.6, r_b=rng.uniform(0.005, 0.03, n),
        weight=rng.uniform(8, 60, n), n_rotors=rng.choice([4, 6, 8], n), i_other=np.full(n, 1.0),
    )


def run_batch(d: dict, rho: float, evaluate_fn=evaluate_designs):
    c_t, c_m = eq8_coefficients(d["diameter_m"], d["pitch_m"], d["blades"], rho)
    k_e = back_emf_constant(d["kv"], d["i0"], d["u0"], d["r_m"])
    return evaluate_fn(d["weight"], d["n_rotors"], c_t, c_m, k_e, d["i0"], d["r_m"], d["r_e"],
                       d["u_b"], d["r_b"], d["i_other"], 0.8 * d["q"], throttle_limit=0.8)


def _today_key(key: str) -> str:
    """A baseline result name in today's unit spelling (``_rad_s`` -> ``_rad_per_s``, ``_mps`` -> ``_m_per_s``)."""
    return re.sub(r"_rad_s$", "_rad_per_s", re.sub(r"_mps$", "_m_per_s", re.sub(r"_kg_m3$", "_kg_per_m3", key)))


def _max_rel_diff(a, b) -> float:
    """Largest relative difference between the baseline's results ``a`` and today's ``b``."""
    out = 0.0
    today = b.to_dict()
    for k, x in a.to_dict().items():
        for u, v in zip(x, today[_today_key(k)]):
            if isinstance(u, bool) or u is None or v is None:
                if u != v:
                    return float("inf")
            elif u != v:
                out = max(out, abs(u - v) / max(abs(u), 1e-300))
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--designs", type=int, default=100_000)
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--object-repeats", type=int, default=10)
    ap.add_argument("--baseline-rev", default=BASELINE_REV, help="git revision of the baseline")
    ap.add_argument("--no-baseline", action="store_true", help="time today's code only")
    args = ap.parse_args(argv)
    if args.repeats < 5:
        ap.error("--repeats must be >= 5 (median over at least 5 runs)")
    d = random_designs(args.designs)
    rho = float(air_density(0.0))
    base_fn = None if args.no_baseline else baseline_evaluate_designs(args.baseline_rev)
    run_batch(d, rho)  # warm-up
    if base_fn is not None:
        run_batch(d, rho, base_fn)
    times, base_times = [], []
    for _ in range(args.repeats):       # alternate, so that load changes hit both alike
        t0 = time.perf_counter()
        r = run_batch(d, rho)
        times.append(time.perf_counter() - t0)
        if base_fn is not None:
            t0 = time.perf_counter()
            rb = run_batch(d, rho, base_fn)
            base_times.append(time.perf_counter() - t0)
    med = statistics.median(times)
    rate = args.designs / med
    print(f"designs: {args.designs}, repeats: {args.repeats}, one core (OMP/NUMBA threads = 1)")
    print(f"hoverable designs: {int(np.sum(r.can_hover))} of {args.designs}")
    print(f"vectorised core: median {med * 1e3:.1f} ms per batch (min {min(times) * 1e3:.1f} ms, "
          f"max {max(times) * 1e3:.1f} ms)")
    print(f"  {rate:,.0f} designs/s   target {TARGET:,.0f} designs/s   ratio {rate / TARGET:.1f}x")
    if base_fn is not None:
        bmed = statistics.median(base_times)
        print(f"baseline ({args.baseline_rev}, evaluate_designs before the chain moved to model/): median "
              f"{bmed * 1e3:.1f} ms per batch (min {min(base_times) * 1e3:.1f} ms) = "
              f"{args.designs / bmed:,.0f} designs/s")
        print(f"  now / baseline speed: {bmed / med:.3f}  (>= 1: not slower); largest relative "
              f"difference of the results: {_max_rel_diff(rb, r):.2g}")

    ref = ROOT / "examples" / "reference_quad.toml"
    v = load_vehicle(ref)
    evaluate(v)
    ot = []
    for _ in range(args.object_repeats):
        t0 = time.perf_counter()
        evaluate(v)
        ot.append(time.perf_counter() - t0)
    om = statistics.median(ot)
    print(f"object API evaluate(vehicle) (trim, forward-flight sweep, warnings): {om * 1e3:.2f} ms per "
          f"design = {1 / om:,.0f} designs/s; the core is {om / (med / args.designs):,.0f}x faster per design")
    print("(timings on a shared machine are indicative only)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
