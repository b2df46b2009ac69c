"""Plot the reference quad's forward-flight sweep: docs/img/performance_forward_flight.png.

    python docs/scripts/performance_forward_flight.py
"""

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from nrotor.analysis.performance import evaluate  # noqa: E402
from nrotor.model.vehicle import load_vehicle  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]


def main():
    ev = evaluate(load_vehicle(ROOT / "examples" / "reference_quad.toml"))
    ff = ev.forward_flight
    fig, ax = plt.subplots(1, 3, figsize=(12, 3.6))
    ax[0].plot(ff.tilt_deg, ff.speed_m_per_s)
    ax[0].set(xlabel="tilt, deg", ylabel="speed, m/s", title="level flight: W tan(theta) = 1/2 rho CdS V^2")
    ax[1].plot(ff.speed_m_per_s, ff.battery_current_a)
    ax[1].set(xlabel="speed, m/s", ylabel="battery current, A", title="battery current")
    ax[2].plot(ff.speed_m_per_s, ff.range_m / 1000)
    ax[2].plot([ff.best_range_speed_m_per_s], [ff.max_range_m / 1000], "o",
               label=f"max range {ff.max_range_m / 1000:.2f} km at {ff.best_range_speed_m_per_s:.1f} m/s")
    ax[2].set(xlabel="speed, m/s", ylabel="range, km", title="range = V Q / I_b")
    ax[2].legend(fontsize=8)
    for a in ax:
        a.grid(alpha=0.3)
    fig.suptitle(f"reference quad, throttle limit {ev.throttle_limit:g}: max speed {ev.max_speed_m_per_s:.1f} m/s "
                 f"at {ev.max_tilt_deg:.1f} deg", fontsize=10)
    fig.tight_layout()
    out = ROOT / "docs" / "img" / "performance_forward_flight.png"
    fig.savefig(out, dpi=110)
    print(out)


if __name__ == "__main__":
    main()
