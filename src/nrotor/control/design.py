"""Gain design for any n from the linearised model (seed 000 §5: phase margin > 60 deg).

Two rules, both working on the discrete loop transfer functions of
:func:`nrotor.control.plant.loop_tfs`:

:func:`design_gains`
    Keeps the *shape* of each Table 2 block (the I zero and the D lead) and
    chooses each loop's proportional gain ``P`` as the largest one (highest
    crossover, hence bandwidth) whose loop gain still has phase margin
    ``>= pm_deg`` and gain margin ``>= gm_db``.  Inner loops first: roll, pitch
    and yaw rate, then roll and pitch angle around the designed rate loops.
    The loop gain is linear in ``P``, so margins are read off one dense
    frequency response per loop (``|P/P0 L0(e^{jw dt})| = 1`` for the gain
    crossover); the result is then checked with ``control.stability_margins``
    and the closed-loop poles.

:func:`scale_gains`
    Transfers a tuned controller to another vehicle by keeping every rate-loop
    gain ``P b / I`` (command-to-acceleration gain) equal, so the loop
    transfer functions -- and margins, bandwidths and step responses -- are
    those of the reference whenever the rotor lag and filters are the same
    (angle gains are unchanged: the closed rate loop they see is the same).

Examples
--------
>>> from pathlib import Path
>>> from nrotor.model.vehicle import load_vehicle
>>> v = load_vehicle(Path(__file__).resolve().parents[3] / "examples" / "mikrokopter_quad.toml")
>>> d = design_gains(v, pm_deg=60.0)
>>> all(x.phase_margin_deg >= 59.9 and x.stable for x in d.loops.values())
True
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from ..io.errors import InputError
from ..model.rotor import RotorModel
from .cascade import LOOPS, CascadeConfig
from .plant import LinearPlant, freq_response, linear_plant, loop_tfs

__all__ = ["LoopDesign", "DesignResult", "design_gains", "scale_gains"]

_ORDER = ("roll_rate", "pitch_rate", "yaw_rate", "roll_angle", "pitch_angle")


@dataclass(frozen=True)
class LoopDesign:
    """Design outcome for one loop.

    Attributes
    ----------
    name : str
    p : float
        Chosen proportional gain.
    phase_margin_deg, gain_margin_db : float or None
        From ``control.stability_margins`` on the final loop gain (gain margin
        for a gain increase).
    crossover_rad_per_s : float or None
        Gain crossover frequency.
    bandwidth_rad_per_s : float
        -3 dB bandwidth of the closed loop (set-point to true output).
    stable : bool
        All closed-loop poles inside the unit circle.
    limited_by : str
        ``phase_margin``, ``gain_margin`` or ``search_range`` (what stopped a larger gain).
    """

    name: str
    p: float
    phase_margin_deg: float | None
    gain_margin_db: float | None
    crossover_rad_per_s: float | None
    bandwidth_rad_per_s: float
    stable: bool
    limited_by: str

    def to_dict(self) -> dict:
        d = asdict(self)
        return {k: (None if isinstance(v, float) and not math.isfinite(v) else v) for k, v in d.items()}


@dataclass(frozen=True)
class DesignResult:
    """Designed controller and per-loop margins."""

    config: CascadeConfig
    loops: dict
    pm_deg: float
    gm_db: float
    plant: LinearPlant

    def to_dict(self) -> dict:
        return {"pm_spec_deg": self.pm_deg, "gm_spec_db": self.gm_db, "config": self.config.to_dict(),
                "loops": {k: v.to_dict() for k, v in self.loops.items()}, "plant": self.plant.to_dict()}


def _margins_vs_gain(L0, ks, dt):
    """Phase margin (deg) and gain margin (dB) of ``k L0`` for each ``k`` (dense frequency grid)."""
    w = np.logspace(-2, math.log10(math.pi / dt * 0.999), 6000)
    h = freq_response(L0, w)
    mag = np.abs(h)
    ph = np.unwrap(np.angle(h))
    pms, gms = [], []
    # phase crossovers: phase = -180 deg (mod 360)
    t = (ph + np.pi) / (2 * np.pi)
    pc = np.nonzero(np.floor(t[:-1]) != np.floor(t[1:]))[0]
    for k in ks:
        lm = np.log(k * mag)
        gc = np.nonzero(np.sign(lm[:-1]) != np.sign(lm[1:]))[0]
        if gc.size == 0:
            pms.append(np.inf if np.all(lm < 0) else -np.inf)
            gms.append(np.inf)
            continue
        pm = min(((ph[i] + ph[i + 1]) / 2 + np.pi) % (2 * np.pi) for i in gc)
        pm = math.degrees(pm if pm <= np.pi else pm - 2 * np.pi)
        w_gc = w[gc[-1]]
        above = [i for i in pc if w[i] > w_gc]
        gm = min((-20 * math.log10(k * mag[i]) for i in above), default=np.inf)
        pms.append(pm)
        gms.append(gm)
    return np.array(pms), np.array(gms)


def design_gains(vehicle, rotor_model: RotorModel | None = None, template: CascadeConfig | None = None, *,
                 pm_deg: float = 60.0, gm_db: float = 6.0, gain_range: tuple = (0.02, 50.0),
                 n_grid: int = 241, sensors=None) -> DesignResult:
    """Choose the five proportional gains for a phase-margin spec (see module docstring).

    Parameters
    ----------
    vehicle : Vehicle
    rotor_model : RotorModel, optional
        Default: the vehicle's ``[rotor]``.
    template : CascadeConfig, optional
        Block shapes (I, D) and starting gains; default the vehicle's ``[control]``.
    pm_deg, gm_db : float
        Minimum phase margin (deg) and gain margin (dB) of every loop.
    gain_range : (float, float)
        Search range as factors of the template gains.
    n_grid : int
        Gains tried per loop (log-spaced).

    Returns
    -------
    DesignResult
    """
    if not (0 < pm_deg < 90):
        raise InputError("phase-margin spec must be between 0 and 90 deg", field="pm_deg", value=pm_deg)
    if not (gm_db >= 0):
        raise InputError("gain-margin spec must be >= 0 dB", field="gm_db", value=gm_db)
    rm = RotorModel.from_vehicle(vehicle) if rotor_model is None else rotor_model
    cfg = CascadeConfig.from_vehicle(vehicle) if template is None else template
    plant = linear_plant(vehicle, rm, cfg.dt)
    factors = np.logspace(math.log10(gain_range[0]), math.log10(gain_range[1]), n_grid)
    limited = {}
    for name in _ORDER:
        p0 = cfg.loop(name).p
        if not p0 > 0:
            raise InputError("template gain must be > 0 to scale it", field=f"control.{name}.p", value=p0)
        L0 = loop_tfs(vehicle, rm, cfg, sensors=sensors, plant=plant)[name].open_loop
        pms, gms = _margins_vs_gain(L0, factors, cfg.dt)
        ok = (pms >= pm_deg) & (gms >= gm_db)
        if not np.any(ok):
            raise InputError(f"no gain in {gain_range[0]:g}..{gain_range[1]:g} x the template meets "
                             f"PM >= {pm_deg:g} deg and GM >= {gm_db:g} dB", field=f"control.{name}.p", value=p0)
        # the largest gain of the feasible run that contains the smallest feasible gain
        first = int(np.argmax(ok))
        last = first
        while last + 1 < ok.size and ok[last + 1]:
            last += 1
        if last == ok.size - 1:
            limited[name] = "search_range"
        else:
            limited[name] = "phase_margin" if pms[last + 1] < pm_deg else "gain_margin"
        loop = cfg.loop(name)
        cfg = cfg.with_loop(name, type(loop)(float(p0 * factors[last]), loop.i, loop.d))
    tfs = loop_tfs(vehicle, rm, cfg, sensors=sensors, plant=plant)
    loops = {}
    for name in LOOPS:
        m = tfs[name].margins()
        loops[name] = LoopDesign(name, cfg.loop(name).p, m["phase_margin_deg"], m["gain_margin_db"],
                                 m["gain_crossover_rad_per_s"], tfs[name].bandwidth_rad_per_s(),
                                 tfs[name].is_stable(), limited[name])
    return DesignResult(cfg, loops, float(pm_deg), float(gm_db), plant)


def scale_gains(reference_vehicle, reference_rotor: RotorModel, config: CascadeConfig, vehicle,
                rotor_model: RotorModel) -> CascadeConfig:
    """Rate-loop gains rescaled so that ``P b / I`` matches the reference (see module docstring)."""
    ref = linear_plant(reference_vehicle, reference_rotor, config.dt)
    new = linear_plant(vehicle, rotor_model, config.dt)
    out = config
    for k, name in enumerate(("roll_rate", "pitch_rate", "yaw_rate")):
        f = (ref.b[k] / ref.inertia[k]) / (new.b[k] / new.inertia[k])
        loop = config.loop(name)
        out = out.with_loop(name, type(loop)(loop.p * f, loop.i, loop.d))
    return out
