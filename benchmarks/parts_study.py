"""The real-parts camera-quad study on two catalogues, from the command line as a user runs it.

1. ``examples/quad_real_parts_study.toml`` on the bundled catalogue (``src/nrotor/data/parts``);
2. the same study on the FAST-UAV catalogues in ``../shared/data/catalogs/fastuav`` (read through
   ``nrotor.design.importers.import_fastuav``, written as nrotor catalogues into a temporary folder,
   never into the repository), filtered to the parts of this vehicle class: motors 40-300 g and
   200-1500 rpm/V, propellers 9-15 in, ESCs 15-80 A, packs of 3-6 cells and 2,000-12,000 mAh.

FAST-UAV's motor table has no outer diameters; they are estimated from the mass with the fit of
``nrotor.design.estimation`` (they only set the rotor-inertia estimate) and marked estimated.

Prints both runs side by side: combinations, time, feasible count, the winner's parts and figures.

    python benchmarks/parts_study.py [--workers 2]
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SHARED = ROOT.parent / "shared" / "data" / "catalogs" / "fastuav"
STUDY = ROOT / "examples" / "quad_real_parts_study.toml"


def fastuav_catalogues(folder: Path) -> dict:
    import numpy as np

    from nrotor.design.catalog import save_catalog
    from nrotor.design.importers import import_fastuav
    m = import_fastuav(SHARED / "motors.csv", "motors")
    kv = m["kv_rad_per_s_per_v"] * 30 / np.pi
    m = m[(m["mass_kg"] >= 0.040) & (m["mass_kg"] <= 0.300) & (kv >= 200) & (kv <= 1500)
          & m["max_current_a"].notna()].copy()
    # outer diameter from the mass: a solid-cylinder outrunner of aspect ~0.7 and density ~3,000 kg/m^3
    # (d = (4 m / (pi 0.7 rho))^(1/3)); only the rotor-inertia estimate uses it
    est = (4 * m["mass_kg"] / (np.pi * 0.7 * 3000.0)) ** (1 / 3)
    miss = m["diameter_m"].isna()
    m.loc[miss, "diameter_m"] = est[miss]
    m.loc[miss, "estimated"] = [("|".join(x for x in (e, "diameter") if x)) for e in m.loc[miss, "estimated"]]
    p = import_fastuav(SHARED / "apc_mr_propellers.csv", "propellers")
    d_in = p["diameter_m"] / 0.0254
    p = p[(d_in >= 9) & (d_in <= 15) & p["mass_kg"].notna() & p["ct_static"].notna()].copy()
    e = import_fastuav(SHARED / "escs.csv", "escs")
    e = e[(e["max_current_a"] >= 15) & (e["max_current_a"] <= 80) & e["mass_kg"].notna()].copy()
    b = import_fastuav(SHARED / "batteries.csv", "batteries")
    mah = b["capacity_c"] / 3.6
    b = b[(b["cells"] >= 3) & (b["cells"] <= 6) & (mah >= 2000) & (mah <= 12000) & b["mass_kg"].notna()].copy()
    out = {}
    for kind, df in (("motors", m), ("propellers", p), ("escs", e), ("batteries", b)):
        path = folder / f"{kind}.csv"
        save_catalog(df.reset_index(drop=True), path, kind)
        out[kind] = (path, len(df))
    return out


def run(study: Path, workers: int, store: Path) -> tuple[float, dict]:
    t = time.perf_counter()
    r = subprocess.run([sys.executable, "-m", "nrotor", "optimize", str(study), "--json", "--quiet",
                        "--workers", str(workers), "--store", str(store), "--overwrite"],
                       capture_output=True, text=True)
    dt = time.perf_counter() - t
    if r.returncode != 0:
        raise SystemExit(f"{study}: {r.stderr.strip()}")
    return dt, json.loads(r.stdout)


def summary(dt: float, d: dict) -> dict:
    s = d["scenarios"][0]
    w = s["winner"] or {}
    return {"time_s": dt, "designs": s["n_designs"], "feasible": s["n_feasible"], "docs": s["n_evaluated"],
            "winner": "; ".join(f"{p['kind']}: {p['name']}" for p in w.get("parts", [])) or "-",
            "hover_min": w.get("hover_endurance_min"), "mass_kg": w.get("mass_kg"),
            "thrust_to_weight": w.get("thrust_to_weight"), "doc_scaled": w.get("doc_scaled"),
            "full_motor_a": w.get("full_throttle_motor_current_a")}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--workers", type=int, default=2)
    a = ap.parse_args(argv)
    if not SHARED.is_dir():
        print(f"needs the FAST-UAV catalogues in {SHARED}")
        return 1
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        cats = fastuav_catalogues(tmp)
        text = STUDY.read_text(encoding="utf-8")
        for kind, (path, _) in cats.items():
            text = text.replace(f'{kind} = "bundled"', f'{kind} = "{path}"')
        text = text.replace('name = "camera quadcopter from real parts"',
                            'name = "camera quadcopter from the FAST-UAV catalogues"')
        fast = tmp / "fastuav_study.toml"
        fast.write_text(text, encoding="utf-8")
        rows = {"bundled catalogue": summary(*run(STUDY, a.workers, tmp / "a.sqlite")),
                "FAST-UAV catalogues": summary(*run(fast, a.workers, tmp / "b.sqlite"))}
        print("FAST-UAV rows after the class filter: " + ", ".join(f"{k} {n}" for k, (_, n) in cats.items()))
    keys = ["time_s", "designs", "feasible", "docs", "hover_min", "mass_kg", "thrust_to_weight", "doc_scaled",
            "full_motor_a", "winner"]
    print(f"{'':20s}" + "".join(f"{k:>24s}" for k in rows))
    for k in keys:
        vals = []
        for r in rows.values():
            v = r[k]
            vals.append(f"{v:24.4g}" if isinstance(v, float) else f"{str(v)[:24]:>24s}")
        print(f"{k:20s}" + "".join(vals))
    for name, r in rows.items():
        print(f"{name} winner: {r['winner']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
