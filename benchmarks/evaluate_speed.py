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
Timings taken on a shared machine are indicative only.
"""

from __future__ import annotations

import os

# one core: set before numpy/numba are imported
os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("MKL_NUM_THREADS", "1")
os.environ.setdefault("NUMBA_NUM_THREADS", "1")

import argparse  # noqa: E402
import statistics  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

from nrotor.model.components import air_density, back_emf_constant, eq8_coefficients  # noqa: E402
from nrotor.analysis.performance import evaluate  # noqa: E402
from nrotor.analysis.performance_vec import evaluate_designs  # noqa: E402
from nrotor.io.units import INCH, RPM  # noqa: E402
from nrotor.model.vehicle import load_vehicle  # noqa: E402

TARGET = 100_000.0  # designs per second, one core (issue 3)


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


def run_batch(d: dict, rho: float):
    c_t, c_m = eq8_coefficients(d["diameter_m"], d["pitch_m"], d["blades"], rho)
    k_e = back_emf_constant(d["kv"], d["i0"], d["u0"], d["r_m"])
    return evaluate_designs(d["weight"], d["n_rotors"], c_t, c_m, k_e, d["i0"], d["r_m"], d["r_e"],
                            d["u_b"], d["r_b"], d["i_other"], 0.8 * d["q"], throttle_limit=0.8)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--designs", type=int, default=100_000)
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--object-repeats", type=int, default=10)
    args = ap.parse_args(argv)
    if args.repeats < 5:
        ap.error("--repeats must be >= 5 (median over at least 5 runs)")
    d = random_designs(args.designs)
    rho = float(air_density(0.0))
    run_batch(d, rho)  # warm-up
    times = []
    for _ in range(args.repeats):
        t0 = time.perf_counter()
        r = run_batch(d, rho)
        times.append(time.perf_counter() - t0)
    med = statistics.median(times)
    rate = args.designs / med
    print(f"designs: {args.designs}, repeats: {args.repeats}, one core (OMP/NUMBA threads = 1)")
    print(f"hoverable designs: {int(np.sum(r.can_hover))} of {args.designs}")
    print(f"vectorised core: median {med * 1e3:.1f} ms per batch (min {min(times) * 1e3:.1f} ms, "
          f"max {max(times) * 1e3:.1f} ms)")
    print(f"  {rate:,.0f} designs/s   target {TARGET:,.0f} designs/s   ratio {rate / TARGET:.1f}x")

    ref = Path(__file__).resolve().parents[1] / "examples" / "reference_quad.toml"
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
