"""``nrotor tune VEHICLE.toml [--pm DEG] [--gm DB] [--bandwidth-factor K] [--write FILE] [--json]``.

Tunes the five attitude gains of a vehicle (:func:`nrotor.analysis.tuning.tune`: the largest gains
with phase margin >= ``--pm`` (default 60 deg, seed 000 §5), gain margin >= ``--gm`` (6 dB) and every
crossover <= ``K / tau`` (K = 2, tau the rotor time constant)) and prints them as a ``[control]`` table
to paste into the vehicle file.  ``--write FILE`` saves a copy of the vehicle file with that table
(the input file is never overwritten).  ``--json`` prints one object::

    {"vehicle": ..., "rotor": "seed000" | "propulsor", "time_constant_s": ..., "pm_spec_deg": ...,
     "gm_spec_db": ..., "max_crossover_rad_per_s": ..., "config": {...}, "loops": {...},
     "control_toml": "...", "written": FILE | null}
"""

from __future__ import annotations

import json
import math
from pathlib import Path

from ..io.errors import InputError


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "tune", help="attitude gains designed for the vehicle (phase margin, bandwidth)",
        description="Tune the cascaded attitude gains for a vehicle and print them as a [control] table.")
    p.add_argument("vehicle", metavar="VEHICLE.toml", help="vehicle file ([rotor] constants or the parts)")
    p.add_argument("--pm", metavar="DEG", default="60", help="minimum phase margin, deg (default 60)")
    p.add_argument("--gm", metavar="DB", default="6", help="minimum gain margin, dB (default 6)")
    p.add_argument("--bandwidth-factor", metavar="K", default="2",
                   help="crossover limit K / tau, tau = rotor time constant (default 2)")
    p.add_argument("--write", metavar="FILE", default=None,
                   help="write a copy of the vehicle file with the designed [control] table")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=run)


def _number(text, field, lo, hi):
    try:
        v = float(text)
    except ValueError:
        raise InputError(f"must be a number in ({lo:g}, {hi:g})", field=field, value=text) from None
    if not (math.isfinite(v) and lo < v < hi) and not (field == "--gm" and v == 0):
        raise InputError(f"must be a number in ({lo:g}, {hi:g})", field=field, value=text)
    return v


def run(args) -> int:
    from ..analysis.tuning import tune, write_vehicle_with_gains
    from ..model.vehicle import load_vehicle
    pm = _number(args.pm, "--pm", 0.0, 90.0)
    gm = _number(args.gm, "--gm", 0.0, 60.0)
    k = _number(args.bandwidth_factor, "--bandwidth-factor", 0.0, 1e6)
    if args.write is not None and Path(args.write).resolve() == Path(args.vehicle).resolve():
        raise InputError("--write must name a new file, not the input vehicle file", field="--write",
                         value=args.write)
    vehicle = load_vehicle(args.vehicle)
    result = tune(vehicle, pm_deg=pm, gm_db=gm, bandwidth_factor=k)
    written = None
    if args.write:
        written = str(write_vehicle_with_gains(args.vehicle, result, args.write))
        load_vehicle(written)      # the written file must load
    if args.json:
        d = result.to_dict()
        d.update({"vehicle": vehicle.name, "control_toml": result.to_toml(), "written": written})
        print(json.dumps(d))
        return 0
    print(f"# {vehicle.name} ({vehicle.n_rotors} rotors, {result.rotor} rotor model, "
          f"tau = {result.time_constant_s:.4g} s)")
    for line in result.table().splitlines():
        print("# " + line)
    print(result.to_toml(), end="")
    if written:
        print(f"# written: {written}")
    return 0
