"""Attitude gains designed for a vehicle: the default spec, the ``[control]`` table, ``nrotor tune``.

A vehicle file without controller gains (no ``[control]`` table, or one without ``preset`` and loop
tables) is flown with gains from :func:`tune`, which calls the gain selection of
:func:`nrotor.control.gains.select_gains` (seed 000 §5: "the controller gains were chosen so that the
phase margin would be higher than 60 deg") with this **default spec**:

* phase margin ``>= 60 deg`` (the seed's rule) and gain margin ``>= 6 dB`` in every loop;
* every loop's gain crossover ``<= k_bw / tau`` with ``k_bw = 2`` (:data:`BANDWIDTH_FACTOR`), where ``tau`` is
  the rotor time constant (seed 000 eq. (15); for a parts-based rotor ``tau = -1/a_f`` of seed 002 eq. (15)).
  The loops may not ask the rotors to follow commands much faster than the rotors themselves respond:
  without it the yaw-rate loop, whose plant has the rotor-inertia zero of seed 000 eq. (25), reaches PM 60
  deg at crossovers of several hundred rad/s, i.e. bang-bang rotor commands on real hardware;
* the block shapes (I zeros, D leads) of seed 000 Table 2; inner loops first (roll, pitch, yaw rate),
  then the angle loops around the designed rate loops; each loop gets the largest ``P`` that meets the spec.

Examples
--------
>>> from pathlib import Path

import numpy as np
>>> from nrotor.model.vehicle import load_vehicle
>>> v = load_vehicle(Path(__file__).resolve().parents[3] / "examples" / "reference_quad.toml")
>>> t = tune(v)
>>> all(l.phase_margin_deg >= 59.9 and l.stable for l in t.loops.values())
True
>>> print(t.to_toml().splitlines()[0])
[control]
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..control.cascade import LOOPS, CascadeConfig
from ..control.discrete import SAMPLE_RATE_HZ
from ..control.gains import select_gains
from ..io.errors import InputError
from ..model.propulsion import rotor_model_for

__all__ = ["tune", "TuneResult", "BANDWIDTH_FACTOR", "DEFAULT_PM_DEG", "DEFAULT_GM_DB", "has_gains", "controller_rate_hz",
           "controller_for", "write_vehicle_with_gains"]

DEFAULT_PM_DEG = 60.0     #: seed 000 §5
DEFAULT_GM_DB = 6.0       #: usual minimum gain margin
BANDWIDTH_FACTOR = 2.0    #: crossover limit k_bw / tau
GAIN_RANGE = (1e-4, 1e3)  #: search range, factors of the Table 2 gains (vehicles span ~4 decades of plant gain)
GAIN_GRID = 561           #: log-spaced gains tried per loop (~3 % apart)
#: frequency scales of the Table 2 I/D shapes tried per loop (Table 2's zeros sit at 0.1-75 rad/s, tuned
#: for the MikroKopter; a loop held below its integral zero by the bandwidth limit needs them lower)
SHAPE_SCALES = tuple(float(x) for x in np.logspace(-1.5, 0.5, 9))


@dataclass(frozen=True)
class TuneResult:
    """Tuned gains and how they meet the spec.

    Attributes
    ----------
    config : CascadeConfig
        The designed controller (Table 2 shapes, designed ``P``).
    loops : dict of LoopSelection
        Per loop: ``p``, ``phase_margin_deg``, ``gain_margin_db``, ``crossover_rad_per_s``,
        ``bandwidth_rad_per_s``, ``stable``, ``limited_by``.
    pm_deg, gm_db : float
        Spec: minimum phase margin (deg) and gain margin (dB).
    max_crossover_rad_per_s : float
        Spec: crossover limit ``k_bw / tau``, rad/s.
    time_constant_s : float
        Rotor time constant ``tau`` used, s.
    rotor : str
        ``"seed000"`` (``[rotor]`` constants) or ``"propulsor"`` (parts).
    """

    config: CascadeConfig
    loops: dict
    pm_deg: float
    gm_db: float
    max_crossover_rad_per_s: float
    time_constant_s: float
    rotor: str

    def to_toml(self) -> str:
        """The gains as a vehicle-file ``[control]`` table (Table 2 block shapes written out)."""
        c = self.config
        lines = ["[control]", f"# tuned by nrotor tune: PM >= {self.pm_deg:g} deg, GM >= {self.gm_db:g} dB, "
                 f"crossover <= {self.max_crossover_rad_per_s:.4g} rad/s (= {BANDWIDTH_FACTOR:g}/tau, "
                 f"tau = {self.time_constant_s:.4g} s)",
                 f"sample_rate_hz = {c.sample_rate_hz:.10g}",
                 f"angle_output_scale = {c.angle_output_scale:.10g}"]
        for name in LOOPS:
            g = c.loop(name)
            d = self.loops[name]
            pm = "-" if d.phase_margin_deg is None else f"{d.phase_margin_deg:.1f}"
            wc = "-" if d.crossover_rad_per_s is None else f"{d.crossover_rad_per_s:.3g}"
            lines += ["", f"[control.{name}]   # PM {pm} deg, crossover {wc} rad/s, limited by {d.limited_by}",
                      f"p = {g.p:.6g}", f"i = {g.i:.10g}", "d = [" + ", ".join(f"{x:.10g}" for x in g.d) + "]"]
        return "\n".join(lines) + "\n"

    def table(self) -> str:
        """Plain-text table of the designed loops."""
        head = f"{'loop':<13}{'P':>10}{'PM [deg]':>10}{'GM [dB]':>9}{'crossover [rad/s]':>19}{'limited by':>14}"
        rows = [head]
        for name in LOOPS:
            d = self.loops[name]
            f = lambda x, p: "-" if x is None or not math.isfinite(x) else f"{x:.{p}f}"  # noqa: E731
            rows.append(f"{name:<13}{d.p:>10.4g}{f(d.phase_margin_deg, 1):>10}{f(d.gain_margin_db, 1):>9}"
                        f"{f(d.crossover_rad_per_s, 1):>19}{d.limited_by:>14}")
        return "\n".join(rows)

    def __str__(self) -> str:
        return (f"TuneResult({self.rotor} rotor, tau = {self.time_constant_s:.4g} s)\n" + self.table())

    def to_dict(self) -> dict:
        return {"pm_spec_deg": self.pm_deg, "gm_spec_db": self.gm_db,
                "max_crossover_rad_per_s": self.max_crossover_rad_per_s, "time_constant_s": self.time_constant_s,
                "rotor": self.rotor, "config": self.config.to_dict(),
                "loops": {k: v.to_dict() for k, v in self.loops.items()}}


def tune(vehicle, *, pm_deg: float = DEFAULT_PM_DEG, gm_db: float = DEFAULT_GM_DB,
         bandwidth_factor: float = BANDWIDTH_FACTOR, rotor_model=None,
         template: CascadeConfig | None = None) -> TuneResult:
    """Tune the five attitude gains of ``vehicle`` for the default (or a given) spec.

    Parameters
    ----------
    vehicle : Vehicle
        With a ``[rotor]`` table or the parts (``[propeller]``, ``[motor]``, ``[battery]``).
    pm_deg, gm_db : float
        Minimum phase margin (deg) and gain margin (dB) of every loop.
    bandwidth_factor : float
        Crossover limit ``bandwidth_factor / tau`` (``inf``: no limit).
    rotor_model : RotorModel or PropulsorRotor, optional
        Default: the vehicle's (:func:`nrotor.model.propulsion.rotor_model_for`).
    template : CascadeConfig, optional
        Block shapes and starting gains (default seed 000 Table 2 at the vehicle's controller rate).

    Returns
    -------
    TuneResult
    """
    if not (bandwidth_factor > 0):
        raise InputError("must be > 0", field="bandwidth_factor", value=bandwidth_factor)
    rm = rotor_model_for(vehicle) if rotor_model is None else rotor_model
    if template is None:
        # Table 2 at the vehicle's controller rate: a [control] table may set the rate without any gains
        template = CascadeConfig.seed000_table2()
        rate = controller_rate_hz(vehicle)
        if rate != template.sample_rate_hz:
            template = CascadeConfig(template.loops, rate, template.angle_output_scale, template.preset)
    tau = float(rm.time_constant_s)
    w_max = bandwidth_factor / tau
    d = select_gains(vehicle, rm, template, pm_deg=pm_deg, gm_db=gm_db, max_crossover_rad_per_s=w_max,
                     gain_range=GAIN_RANGE, n_grid=GAIN_GRID, shape_scales=SHAPE_SCALES)
    cfg = CascadeConfig(d.config.loops, d.config.sample_rate_hz, d.config.angle_output_scale, None)
    return TuneResult(cfg, d.loops, float(pm_deg), float(gm_db), float(w_max), tau, rm.kind)


def controller_rate_hz(vehicle) -> float:
    """The ``[control]`` ``sample_rate_*`` of the vehicle (default 487 Hz, seed 000 §5), with or without gains."""
    if has_gains(vehicle):
        return float(CascadeConfig.from_vehicle(vehicle).sample_rate_hz)
    if not vehicle.has_section("control"):
        return float(SAMPLE_RATE_HZ)
    s = vehicle.section("control")
    s.reject_unknown(("preset", "sample_rate", "angle_output_scale") + LOOPS)
    return float(s.quantity("sample_rate", "frequency", SAMPLE_RATE_HZ, positive=True))


def has_gains(vehicle) -> bool:
    """True if the vehicle file sets controller gains (a ``[control]`` preset or loop tables)."""
    if not vehicle.has_section("control"):
        return False
    s = vehicle.section("control")
    return s.has("preset") or any(s.has(name) for name in LOOPS)


def controller_for(vehicle, rotor_model=None) -> CascadeConfig:
    """The vehicle's controller: its ``[control]`` gains, or :func:`tune`'s with the default spec."""
    if has_gains(vehicle):
        return CascadeConfig.from_vehicle(vehicle)
    return tune(vehicle, rotor_model=rotor_model).config


def write_vehicle_with_gains(source: str | Path, result: TuneResult, out: str | Path) -> Path:
    """Write ``source`` (a vehicle TOML) to ``out`` with its ``[control]`` tables replaced by ``result``.

    Every other line of the file (comments included) is kept; the written file is re-read to check it.
    """
    src = Path(source)
    lines = src.read_text().splitlines()
    kept, skipping = [], False
    for line in lines:
        head = line.strip()
        if head.startswith("["):
            name = head.strip("[]").split("#")[0].strip().strip("[]").strip()
            skipping = name == "control" or name.startswith("control.")
        if not skipping:
            kept.append(line)
    while kept and not kept[-1].strip():
        kept.pop()
    text = "\n".join(kept) + "\n\n" + result.to_toml()
    try:
        tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:   # pragma: no cover - guarded: the table is generated
        raise InputError(f"the written file would not parse: {e}", file=str(out)) from None
    out = Path(out)
    out.write_text(text)
    return out
