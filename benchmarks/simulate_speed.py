"""Speed of the closed-loop simulation: seed 000 Fig. 7 scenario (20 s, 487 Hz, rotor lag, full model).

Usage::

    python3 benchmarks/simulate_speed.py [--repeats 5] [--substeps 2] [--rotorpy-repeats 1] [--no-rotorpy]

Prints the first-call time (in a fresh process this loads numba's on-disk cache,
or compiles on the very first run), then the median wall time per simulated
second and the real-time factor over ``--repeats`` runs after a warm-up.

RotorPy comparison (optional, not an nrotor dependency)::

    python3 -m pip install rotorpy        # v3.0.0 on PyPI

If it imports, the same script flies RotorPy's Hummingbird quadrotor with its
SE(3) controller through a 20 s step scenario (0.5 m position step at t = 0,
which the controller turns into attitude steps) at the same 487 Hz rate and
prints both figures side by side.  If it does not import, the script says why.
Timings are wall-clock on whatever else the machine is doing.
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def bench_nrotor(repeats: int, substeps: int) -> dict:
    from nrotor.analysis.simulation import simulate
    from nrotor.model.vehicle import load_vehicle
    v = load_vehicle(ROOT / "examples" / "mikrokopter_quad.toml")
    t0 = time.perf_counter()
    r = simulate(v, "seed-fig7", "full", substeps=substeps)
    first = time.perf_counter() - t0
    sim_s = float(r.time_s.size / 487.0)
    simulate(v, "seed-fig7", "full", substeps=substeps)          # warm-up
    walls = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        simulate(v, "seed-fig7", "full", substeps=substeps)
        walls.append(time.perf_counter() - t0)
    med = statistics.median(walls)
    return {"first_call_s": first, "median_wall_s": med, "per_sim_second_s": med / sim_s,
            "real_time_factor": sim_s / med, "simulated_s": sim_s, "repeats": repeats,
            "ticks": int(r.time_s.size), "rk4_steps": int(r.time_s.size) * substeps}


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
    med = statistics.median(walls)
    return {"median_wall_s": med, "per_sim_second_s": med / sim_s, "real_time_factor": sim_s / med,
            "simulated_s": sim_s, "repeats": repeats}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--substeps", type=int, default=2, help="RK4 steps per 1/487 s tick")
    ap.add_argument("--rotorpy-repeats", type=int, default=1)
    ap.add_argument("--no-rotorpy", action="store_true")
    a = ap.parse_args(argv)
    if a.repeats < 5:
        ap.error("--repeats must be >= 5")
    nr = bench_nrotor(a.repeats, a.substeps)
    print("nrotor  seed-fig7, 20 s, 487 Hz control, full rigid-body model + rotor lag, "
          f"{a.substeps} RK4 sub-steps per tick")
    print(f"  first call (numba cache load / compile): {nr['first_call_s']:.3f} s")
    print(f"  median wall time over {nr['repeats']} runs:   {nr['median_wall_s']:.4f} s "
          f"({nr['per_sim_second_s'] * 1e3:.2f} ms per simulated second)")
    print(f"  real-time factor:                        {nr['real_time_factor']:.0f}x  (target >= 100x)")
    if a.no_rotorpy:
        return 0
    rp = bench_rotorpy(a.rotorpy_repeats)
    if "error" in rp:
        print(f"RotorPy: {rp['error']}")
        return 0
    print("RotorPy 3  Hummingbird + SE3Control, 0.5 m position step, 20 s at 487 Hz")
    print(f"  median wall time over {rp['repeats']} run(s):   {rp['median_wall_s']:.3f} s "
          f"({rp['per_sim_second_s'] * 1e3:.1f} ms per simulated second)")
    print(f"  real-time factor:                        {rp['real_time_factor']:.2f}x")
    print(f"side by side (ms per simulated second): nrotor {nr['per_sim_second_s'] * 1e3:.2f}  |  "
          f"RotorPy {rp['per_sim_second_s'] * 1e3:.1f}  ({rp['per_sim_second_s'] / nr['per_sim_second_s']:.0f}x)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
