"""Speed of the closed-loop simulation: seed 000 Fig. 7 scenario (20 s, 487 Hz, rotor lag, full model).

Usage::

    python3 benchmarks/simulate_speed.py [--repeats 7] [--substeps 2] [--rotorpy-repeats 1] [--no-rotorpy]

Measures ``nrotor.analysis.simulation.simulate(vehicle, "seed-fig7")`` (20 s, 487 Hz control, full
rigid-body model, rotor dynamics, 2 RK4 sub-steps per tick) for two vehicles in one run, on one core:

* constants: examples/mikrokopter_quad.toml (seed-000 ``[rotor]`` constants; the baseline, previously
  measured at 625x real time);
* parts: examples/mikrokopter_quad_parts.toml (propeller, motor, ESC, battery; no ``[rotor]``), or
  examples/reference_quad.toml if that file is missing or does not simulate (the script prints which).

For each it prints the first-call time (in a fresh process this loads numba's on-disk cache, or compiles
on the very first run; for a vehicle without ``[control]`` gains it includes designing them), then, over
``--repeats`` (>= 7) runs after one warm-up call, the median, min and max wall time per simulated second
and real-time factor, side by side.  ``simulate`` designs the controller on every call when the file
has no ``[control]`` gains (``nrotor.analysis.tuning.controller_for``), so a second row per vehicle
times the integration alone (rotor model and controller built once and passed in).  Then the ratio
parts/constants and whether the parts-based case meets the target of >= 500x real time on one core.
numba, OpenMP and BLAS threads are set to 1 below, before anything imports them.

RotorPy comparison (optional, not an nrotor dependency)::

    python3 -m pip install rotorpy        # v3.0.0 on PyPI

If it imports, the same script flies RotorPy's Hummingbird quadrotor with its
SE(3) controller through a 20 s step scenario (0.5 m position step at t = 0,
which the controller turns into attitude steps) at the same 487 Hz rate and
prints it beside the nrotor figures.  If it does not import, the script says why.
Timings are wall-clock on whatever else the machine is doing (the load average is printed).
"""

from __future__ import annotations

import os

for _var in ("NUMBA_NUM_THREADS", "OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS",
             "NUMEXPR_NUM_THREADS", "VECLIB_MAXIMUM_THREADS"):
    os.environ[_var] = "1"          # one core: set before numpy / numba are imported

import argparse
import statistics
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CONSTANTS = ROOT / "examples" / "mikrokopter_quad.toml"
PARTS = (ROOT / "examples" / "mikrokopter_quad_parts.toml", ROOT / "examples" / "reference_quad.toml")
TARGET_X = 500.0               # parts-based vehicle, one core
PREVIOUS_CONSTANTS_X = 625.0   # earlier measurement of the constants case


def _stats(walls: list[float], sim_s: float) -> dict:
    med, lo, hi = statistics.median(walls), min(walls), max(walls)
    return {"median_wall_s": med, "min_wall_s": lo, "max_wall_s": hi,
            "per_sim_second_s": med / sim_s, "per_sim_second_min_s": lo / sim_s,
            "per_sim_second_max_s": hi / sim_s,
            "real_time_factor": sim_s / med, "real_time_factor_min": sim_s / hi,
            "real_time_factor_max": sim_s / lo}


def _timed(fn, repeats: int) -> list[float]:
    fn()                                                         # warm-up
    walls = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        walls.append(time.perf_counter() - t0)
    return walls


def bench_nrotor(path: Path, repeats: int, substeps: int) -> dict:
    from nrotor.analysis.simulation import rotor_model_for, simulate
    from nrotor.analysis.tuning import controller_for
    from nrotor.model.vehicle import load_vehicle
    v = load_vehicle(path)
    t0 = time.perf_counter()
    r = simulate(v, "seed-fig7", substeps=substeps)
    first = time.perf_counter() - t0
    ticks = int(r.time_s.size)
    sim_s = float(ticks * (r.time_s[1] - r.time_s[0]))
    rm = rotor_model_for(v)
    t0 = time.perf_counter()
    cfg = controller_for(v, rm)
    controller_s = time.perf_counter() - t0
    full = _stats(_timed(lambda: simulate(v, "seed-fig7", substeps=substeps), repeats), sim_s)
    integ = _stats(_timed(lambda: simulate(v, "seed-fig7", substeps=substeps, rotor_model=rm,
                                           controller=cfg), repeats), sim_s)
    return {"file": path.relative_to(ROOT).as_posix(), "rotor_kind": rm.kind, "first_call_s": first,
            "controller_s": controller_s, "simulate": full, "integration": integ, "simulated_s": sim_s,
            "repeats": repeats, "ticks": ticks, "rk4_steps": ticks * substeps}


def bench_parts(repeats: int, substeps: int) -> tuple[dict, str]:
    """The first of PARTS that simulates; the note says which and why any was skipped."""
    notes = []
    for path in PARTS:
        if not path.exists():
            notes.append(f"{path.relative_to(ROOT).as_posix()} does not exist")
            continue
        try:
            res = bench_nrotor(path, repeats, substeps)
        except Exception as e:  # a file that does not load or simulate falls through to the next
            notes.append(f"{path.relative_to(ROOT).as_posix()} does not simulate ({type(e).__name__}: {e})")
            continue
        if res["rotor_kind"] != "propulsor":
            notes.append(f"{res['file']} is not parts-based (rotor model {res['rotor_kind']})")
            continue
        return res, "; ".join(notes)
    raise SystemExit("no parts-based vehicle simulates: " + "; ".join(notes))


def bench_rotorpy(repeats: int) -> dict:
    try:
        import numpy as np
        from rotorpy.controllers.quadrotor_control import SE3Control
        from rotorpy.environments import Environment
        from rotorpy.trajectories.hover_traj import HoverTraj
        from rotorpy.vehicles.hummingbird_params import quad_params
        from rotorpy.vehicles.multirotor import Multirotor
    except Exception as e:  # any import failure is reported, not raised
        return {"error": f"RotorPy not available ({type(e).__name__}: {e}); "
                         f"install with: python3 -m pip install rotorpy"}
    walls = []
    for _ in range(repeats):
        env = Environment(vehicle=Multirotor(quad_params), controller=SE3Control(quad_params),
                          trajectory=HoverTraj(x0=np.array([0.5, 0.0, 0.0])), sim_rate=487)
        t0 = time.perf_counter()
        out = env.run(t_final=20.0, terminate=False, plot=False, verbose=False)
        walls.append(time.perf_counter() - t0)
    sim_s = float(out["time"][-1])
    return {**_stats(walls, sim_s), "simulated_s": sim_s, "repeats": repeats}


def _row(label: str, first: str, s: dict) -> str:
    return (f"{label:<34} {first:>9}  {s['per_sim_second_s'] * 1e3:8.2f} {s['per_sim_second_min_s'] * 1e3:8.2f} "
            f"{s['per_sim_second_max_s'] * 1e3:8.2f}  {s['real_time_factor']:8.1f} {s['real_time_factor_min']:8.1f} "
            f"{s['real_time_factor_max']:8.1f}")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--substeps", type=int, default=2, help="RK4 steps per 1/487 s tick")
    ap.add_argument("--rotorpy-repeats", type=int, default=1)
    ap.add_argument("--no-rotorpy", action="store_true")
    a = ap.parse_args(argv)
    if a.repeats < 7:
        ap.error("--repeats must be >= 7")
    c = bench_nrotor(CONSTANTS, a.repeats, a.substeps)
    p, skipped = bench_parts(a.repeats, a.substeps)
    rp = None if a.no_rotorpy else bench_rotorpy(a.rotorpy_repeats)

    print("seed-fig7, 20 s, 487 Hz control, full rigid-body model + rotor dynamics, "
          f"{a.substeps} RK4 sub-steps per tick ({c['rk4_steps']} RK4 steps); one thread "
          f"(NUMBA/OMP/BLAS threads = 1); load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} CPUs")
    print(f"constants: {c['file']}  (rotor model: {c['rotor_kind']})")
    print(f"parts:     {p['file']}  (rotor model: {p['rotor_kind']})"
          + (f"  [{skipped}]" if skipped else ""))
    print(f"first call = numba cache load / compile (+ controller design if the file has no [control] gains); "
          f"median/min/max over {a.repeats} runs after a warm-up")
    print()
    print(f"{'':<34} {'first':>9}  {'ms per simulated second':^26}  {'real-time factor (x)':^26}")
    print(f"{'case':<34} {'call (s)':>9}  {'median':>8} {'min':>8} {'max':>8}  {'median':>8} {'min':>8} {'max':>8}")
    print(_row("constants  simulate(v, 'seed-fig7')", f"{c['first_call_s']:.3f}", c["simulate"]))
    print(_row("constants  integration only", "", c["integration"]))
    print(_row("parts      simulate(v, 'seed-fig7')", f"{p['first_call_s']:.3f}", p["simulate"]))
    print(_row("parts      integration only", "", p["integration"]))
    if rp is not None and "error" not in rp:
        print(_row(f"RotorPy 3 Hummingbird+SE3 ({rp['repeats']} run)", "", rp))
    print()
    print(f"controller design per simulate() call: constants {c['controller_s'] * 1e3:.1f} ms, "
          f"parts {p['controller_s'] * 1e3:.1f} ms"
          + ("  (parts file has no [control] gains: simulate() tunes on every call)"
             if p["controller_s"] > 10 * c["controller_s"] else ""))
    for key, what in (("simulate", "simulate(v, 'seed-fig7')"), ("integration", "integration only")):
        ratio = p[key]["per_sim_second_s"] / c[key]["per_sim_second_s"]
        x = p[key]["real_time_factor"]
        print(f"parts/constants wall time, {what}: {ratio:.2f}  "
              f"(parts {x:.0f}x vs constants {c[key]['real_time_factor']:.0f}x real time)")
    x = p["simulate"]["real_time_factor"]
    xi = p["integration"]["real_time_factor"]
    print(f"target parts >= {TARGET_X:.0f}x real time on one core: "
          f"simulate(v, 'seed-fig7') {x:.0f}x -> {'MET' if x >= TARGET_X else 'NOT MET'}; "
          f"integration only {xi:.0f}x -> {'MET' if xi >= TARGET_X else 'NOT MET'}")
    print(f"constants baseline: {c['simulate']['real_time_factor']:.0f}x now, "
          f"{PREVIOUS_CONSTANTS_X:.0f}x previously measured")
    if rp is None:
        return 0
    if "error" in rp:
        print(f"RotorPy: {rp['error']}")
        return 0
    print("RotorPy 3  Hummingbird + SE3Control, 0.5 m position step, 20 s at 487 Hz")
    print(f"side by side (ms per simulated second, median): constants {c['simulate']['per_sim_second_s'] * 1e3:.2f}"
          f"  |  parts {p['simulate']['per_sim_second_s'] * 1e3:.2f}  |  "
          f"RotorPy {rp['per_sim_second_s'] * 1e3:.1f}  "
          f"(RotorPy/constants {rp['per_sim_second_s'] / c['simulate']['per_sim_second_s']:.0f}x, "
          f"RotorPy/parts {rp['per_sim_second_s'] / p['simulate']['per_sim_second_s']:.0f}x)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
