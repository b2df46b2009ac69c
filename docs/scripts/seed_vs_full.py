"""Seed-000 form (eqs. (17)-(22)) versus the full rigid-body model: where they agree and where they part.

Makes ``docs/img/seed_vs_full_small.png`` and ``docs/img/seed_vs_full_large.png`` and prints the largest
attitude difference of each manoeuvre.  Run from the repository root::

    python docs/scripts/seed_vs_full.py

Vehicle: the MikroKopter quad of seed 000 Table 1 (arm 0.245 m, 0.855 kg), inertia from the parts with
motors + propellers as point masses at the hubs, rods as slender rods, battery and flight controller as
point masses at the centre; rotor C_T = 0.0158 (Table 1) with a 10-inch-propeller C_Q = 0.0018, rotor inertia
6e-5 kg m^2 (assumed).  Both models start from the same physical state and get the same constant rotor
speeds (hover speeds with a small roll differential), open loop, RK4 at 1 ms.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from nrotor.model.dynamics import (PlantParams, full_from_seed, hover_state_seed,  # noqa: E402
                             simulate_open_loop)
from nrotor.model.rotor import RotorModel  # noqa: E402
from nrotor.model.vehicle import Part, Vehicle  # noqa: E402

OUT = Path(__file__).resolve().parents[1] / "img"


def mikrokopter() -> PlantParams:
    parts = [Part("motor+propeller", 0.069 + 0.008, placement="each_rotor"),
             Part("rod", 0.035, "rod", placement="each_arm"),
             Part("battery", 0.238), Part("flight control board", 0.169)]
    v = Vehicle.star(4, 0.245, parts=parts, rotor_radius_m=0.126)
    r = RotorModel(radius_m=0.126, thrust_coefficient=0.0158, torque_coefficient=0.0018,
                   time_constant_s=0.05, inertia_kg_m2=6e-5)
    return PlantParams.from_vehicle(v, r)


def run(pp: PlantParams, angles, rates, roll_diff, t_end=1.0, dt=1e-3):
    cmd = pp.hover_omega()
    cmd[1] -= roll_diff
    cmd[3] += roll_diff
    xs = hover_state_seed(pp)
    xs[12:] = cmd
    xs[6:9] = angles
    xs[9:12] = rates
    rs = simulate_open_loop("seed", xs, lambda t, x: cmd, t_end, dt, pp)
    rf = simulate_open_loop("full", full_from_seed(xs), lambda t, x: cmd, t_end, dt, pp)
    es, ef = rs.euler(), rf.euler()
    diff = np.angle(np.exp(1j * (es - ef)))
    return rs.t, es, ef, diff


def plot(name, title, t, es, ef, diff):
    fig, (ax, bx) = plt.subplots(2, 1, figsize=(7.5, 6.0), sharex=True, height_ratios=[2, 1])
    labels = ["roll $\\phi$", "pitch $\\theta$", "yaw $\\psi$"]
    colors = ["C0", "C1", "C2"]
    for k in range(3):
        ax.plot(t, np.unwrap(ef[:, k]), color=colors[k], label=f"{labels[k]} full model")
        ax.plot(t, np.unwrap(es[:, k]), color=colors[k], ls="--", label=f"{labels[k]} seed eqs. (17)-(22)")
    ax.set_ylabel("angle (rad)")
    ax.set_title(title)
    ax.legend(fontsize=7, ncol=2)
    ax.grid(alpha=0.3)
    for k in range(3):
        bx.semilogy(t[1:], np.abs(diff[1:, k]) + 1e-16, color=colors[k], label=labels[k])
    bx.set_ylabel("|seed - full| (rad)")
    bx.set_xlabel("time (s)")
    bx.legend(fontsize=7)
    bx.grid(alpha=0.3, which="both")
    fig.tight_layout()
    OUT.mkdir(parents=True, exist_ok=True)
    fig.savefig(OUT / name, dpi=110)
    plt.close(fig)


def main() -> int:
    pp = mikrokopter()
    cases = [
        ("seed_vs_full_small.png", "Small angles near hover: 0.05 rad roll, 0.025 rad pitch, 0.05 rad/s rates",
         [0.05, 0.025, 0.0], [0.05, 0.0, 0.05], 0.05),
        ("seed_vs_full_large.png", "Large angles: 60 deg roll, 1 rad/s yaw rate, 0.3 rad/s pitch rate",
         [math.radians(60), 0.0, 0.0], [0.0, 0.3, 1.0], 0.5),
    ]
    for name, title, ang, rates, d in cases:
        t, es, ef, diff = run(pp, ang, rates, d)
        plot(name, title, t, es, ef, diff)
        worst = np.abs(diff).max(axis=0)
        print(f"{name}: max |seed - full| over 1 s: roll {worst[0]:.3g}, pitch {worst[1]:.3g}, "
              f"yaw {worst[2]:.3g} rad")
    print(f"inertia diag (kg m^2): {np.round(np.diag(pp.inertia), 5).tolist()}, hover speed "
          f"{pp.hover_omega()[0]:.1f} rad/s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
