"""Gain selection (tuning) for any n from the linearised model (seed 000 §5: phase margin > 60 deg).

Two rules, both working on the discrete loop transfer functions of
:func:`nrotor.control.plant.loop_tfs`:

:func:`select_gains`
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
>>> d = select_gains(v, pm_deg=60.0)
>>> all(x.phase_margin_deg >= 59.9 and x.stable for x in d.loops.values())
True
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from ..io.errors import InputError
from ..model.propulsion import rotor_model_for
from ..model.rotor import RotorModel
from .cascade import LOOPS, CascadeConfig
from .plant import LinearPlant, freq_response, linear_plant, loop_tfs

__all__ = ["LoopSelection", "GainSelection", "select_gains", "scale_gains", "scale_block_frequencies"]

_ORDER = ("roll_rate", "pitch_rate", "yaw_rate", "roll_angle", "pitch_angle")


@dataclass(frozen=True)
class LoopSelection:
    """Selected gain and margins of one loop.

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
        ``phase_margin``, ``gain_margin``, ``bandwidth`` or ``search_range`` (what stopped a larger gain).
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
class GainSelection:
    """Selected controller and per-loop margins."""

    config: CascadeConfig
    loops: dict
    pm_deg: float
    gm_db: float
    plant: LinearPlant

    def to_dict(self) -> dict:
        return {"pm_spec_deg": self.pm_deg, "gm_spec_db": self.gm_db, "config": self.config.to_dict(),
                "loops": {k: v.to_dict() for k, v in self.loops.items()}, "plant": self.plant.to_dict()}


def scale_block_frequencies(loop, alpha: float):
    """The loop's I zero and D zero/pole moved to ``alpha`` times their frequencies (``P`` unchanged).

    A discrete root ``z = e^{-w dt}`` maps to ``z^alpha`` (the matched-pole-zero image of ``s -> alpha s``);
    ``D`` keeps unit DC gain (``b0' = (1 - c')/(1 - z0')``), ``I`` with ``a = 1`` (no integral) stays 1,
    and a D block ``(1, 0, 0)`` (none) stays none.

    Examples
    --------
    >>> from nrotor.control.cascade import LoopGains
    >>> g = scale_block_frequencies(LoopGains(0.447, 0.9979, (10.0, 9.72, 0.72)), 1.0)
    >>> g.i, [round(x, 12) for x in g.d]
    (0.9979, [10.0, 9.72, 0.72])
    """
    if alpha == 1.0:
        return loop
    i = loop.i if loop.i >= 1.0 or loop.i <= 0.0 else loop.i ** alpha
    b0, b1, c = loop.d
    if b1 == 0.0 and c == 0.0:
        d = loop.d
    else:
        z0 = b1 / b0
        z0n = z0 ** alpha if z0 > 0 else z0
        cn = c ** alpha if c > 0 else c
        b0n = (1.0 - cn) / (1.0 - z0n)
        d = (b0n, b0n * z0n, cn)
    return type(loop)(loop.p, i, d)


def _margins_vs_gain(L0, ks, dt, with_crossover=False):
    """Phase margin (deg) and gain margin (dB) of ``k L0`` for each ``k`` (dense frequency grid).

    With ``with_crossover``, also the highest gain-crossover frequency (rad/s; 0 if ``|k L0| < 1`` everywhere).
    """
    w = np.logspace(-2, math.log10(math.pi / dt * 0.999), 6000)
    h = freq_response(L0, w)
    mag = np.abs(h)
    ph = np.unwrap(np.angle(h))
    pms, gms, wcs = [], [], []
    # phase crossovers: phase = -180 deg (mod 360)
    t = (ph + np.pi) / (2 * np.pi)
    pc = np.nonzero(np.floor(t[:-1]) != np.floor(t[1:]))[0]
    for k in ks:
        lm = np.log(k * mag)
        gc = np.nonzero(np.sign(lm[:-1]) != np.sign(lm[1:]))[0]
        if gc.size == 0:
            pms.append(np.inf if np.all(lm < 0) else -np.inf)
            gms.append(np.inf)
            wcs.append(0.0 if np.all(lm < 0) else np.inf)
            continue
        pm = min(((ph[i] + ph[i + 1]) / 2 + np.pi) % (2 * np.pi) for i in gc)
        pm = math.degrees(pm if pm <= np.pi else pm - 2 * np.pi)
        w_gc = w[gc[-1]]
        above = [i for i in pc if w[i] > w_gc]
        gm = min((-20 * math.log10(k * mag[i]) for i in above), default=np.inf)
        pms.append(pm)
        gms.append(gm)
        wcs.append(float(w_gc))
    if with_crossover:
        return np.array(pms), np.array(gms), np.array(wcs)
    return np.array(pms), np.array(gms)


def select_gains(vehicle, rotor_model: RotorModel | None = None, template: CascadeConfig | None = None, *,
                 pm_deg: float = 60.0, gm_db: float = 6.0, gain_range: tuple = (0.02, 50.0),
                 n_grid: int = 241, sensors=None, max_crossover_rad_per_s: float = math.inf,
                 shape_scales=(1.0,)) -> GainSelection:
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
    sensors : SensorConfig, optional
        Filters in the loops (default: the vehicle's ``[sensors]``).
    max_crossover_rad_per_s : float
        Largest gain-crossover frequency allowed in any loop, rad/s (default: no limit).
    shape_scales : sequence of float
        Frequency scales ``alpha`` of each loop's I and D blocks to try
        (:func:`scale_block_frequencies`; default ``(1,)``: the template's shapes).  Per loop they are
        tried nearest 1 first; the first ``alpha`` for which some ``P`` meets the spec is kept.

    Returns
    -------
    GainSelection
    """
    if not (0 < pm_deg < 90):
        raise InputError("phase-margin spec must be between 0 and 90 deg", field="pm_deg", value=pm_deg)
    if not (gm_db >= 0):
        raise InputError("gain-margin spec must be >= 0 dB", field="gm_db", value=gm_db)
    rm = rotor_model_for(vehicle) if rotor_model is None else rotor_model
    cfg = CascadeConfig.from_vehicle(vehicle) if template is None else template
    plant = linear_plant(vehicle, rm, cfg.dt)
    factors = np.logspace(math.log10(gain_range[0]), math.log10(gain_range[1]), n_grid)
    limited = {}
    for name in _ORDER:
        p0 = cfg.loop(name).p
        if not p0 > 0:
            raise InputError("template gain must be > 0 to scale it", field=f"control.{name}.p", value=p0)
        best = None      # (alpha, gains, limited_by)
        for alpha in sorted(shape_scales, key=lambda a: abs(math.log(a))):
            trial = cfg.with_loop(name, scale_block_frequencies(cfg.loop(name), alpha))
            L0 = loop_tfs(vehicle, rm, trial, sensors=sensors, plant=plant)[name].open_loop
            pms, gms, wcs = _margins_vs_gain(L0, factors, cfg.dt, with_crossover=True)
            ok = (pms >= pm_deg) & (gms >= gm_db) & (wcs <= max_crossover_rad_per_s)
            # a gain with |k L0| < 1 at every frequency has no crossover: "feasible" but it does not
            # regulate; loops with integral action pass through such gains and then a conditionally
            # stable band before the useful run, so only gains with a crossover count
            ok &= wcs > 0
            if not np.any(ok):
                continue
            # the largest gain of the feasible run that contains the smallest feasible gain
            first = int(np.argmax(ok))
            last = first
            while last + 1 < ok.size and ok[last + 1]:
                last += 1
            if last == ok.size - 1:
                why = "search_range"
            else:
                why = ("phase_margin" if pms[last + 1] < pm_deg else "gain_margin"
                       if gms[last + 1] < gm_db else "bandwidth")
            loop = trial.loop(name)
            best = (alpha, type(loop)(float(p0 * factors[last]), loop.i, loop.d), why)
            break
        if best is None:
            raise InputError(f"no gain in {gain_range[0]:g}..{gain_range[1]:g} x the template meets "
                             f"PM >= {pm_deg:g} deg and GM >= {gm_db:g} dB"
                             + (f" with crossover <= {max_crossover_rad_per_s:.4g} rad/s"
                                if math.isfinite(max_crossover_rad_per_s) else ""),
                             field=f"control.{name}.p", value=p0)
        limited[name] = best[2]
        cfg = cfg.with_loop(name, best[1])
    tfs = loop_tfs(vehicle, rm, cfg, sensors=sensors, plant=plant)
    loops = {}
    for name in LOOPS:
        m = tfs[name].margins()
        loops[name] = LoopSelection(name, cfg.loop(name).p, m["phase_margin_deg"], m["gain_margin_db"],
                                 m["gain_crossover_rad_per_s"], tfs[name].bandwidth_rad_per_s(),
                                 tfs[name].is_stable(), limited[name])
    return GainSelection(cfg, loops, float(pm_deg), float(gm_db), plant)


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
