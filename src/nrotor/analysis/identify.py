"""Identify unknown rotor / controller parameters from target step metrics (seed 000 §5).

Seed 000 prints its simulated 0.4 rad angle step (rise time 0.196 s, overshoot
9.2 %) but not the rotor time constant ``tau``, the ``C_pwm`` gain, or the
units of Table 2.  :func:`identify` adjusts a chosen set of these so that the
closed-loop nonlinear simulation (:func:`nrotor.analysis.simulation.simulate`, the
``seed-steps`` angle test) reproduces target metrics, with
``scipy.optimize.least_squares`` on the logarithms of the parameters and
relative residuals ``(achieved - target) / target``.

Parameters that can be identified (``unknowns``):

``pwm_gain``
    ``[rotor] pwm_gain_rad_per_s`` (``C_pwm`` slope, rad/s per command unit).
``angle_output_scale``
    ``[control] angle_output_scale`` (angle controller output to rate set-point).
``time_constant``
    ``[rotor] time_constant_s`` (``tau`` of eq. (15)).

During the fit the rise time is measured with crossings interpolated between
samples (a continuous function of the parameters); the reported metrics of the
final point use the sample-based convention of :mod:`nrotor.control.metrics`.
:attr:`IdentificationResult.sensitivity` gives ``d log(metric) / d log(param)``
at the solution for *every* candidate parameter, which shows which ones the
targets can pin down.

Examples
--------
>>> from pathlib import Path
>>> from nrotor.model.vehicle import load_vehicle
>>> v = load_vehicle(Path(__file__).resolve().parents[3] / "examples" / "mikrokopter_quad.toml")
>>> r = identify(v, {"rise_time_s": 0.196, "overshoot_pct": 9.2}, max_nfev=30)
>>> r.success, abs(r.achieved["rise_time_s"] - 0.196) < 0.003
(True, True)
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
from scipy.optimize import least_squares

from ..control.cascade import CascadeConfig
from ..io.errors import InputError
from ..model.rotor import RotorModel

__all__ = ["UNKNOWNS", "IdentificationResult", "identify", "step_response_metrics"]

UNKNOWNS = ("pwm_gain", "angle_output_scale", "time_constant")
TARGET_KEYS = ("rise_time_s", "overshoot_pct", "settling_time_s")


@dataclass
class IdentificationResult:
    """Outcome of :func:`identify`.

    Attributes
    ----------
    values : dict
        Identified parameter values (SI: rad/s per unit, -, s).
    fixed : dict
        The other candidate parameters, at the values used.
    targets, achieved : dict
        Target metrics and those of the identified model (sample-based).
    residuals : dict
        Relative residuals at the solution (interpolated rise time).
    sensitivity : dict
        ``{param: {metric: d log metric / d log param}}`` at the solution.
    success : bool
        The optimiser converged and every |residual| < 1 %.
    n_evaluations : int
    loop : str
    """

    values: dict
    fixed: dict
    targets: dict
    achieved: dict
    residuals: dict
    sensitivity: dict
    success: bool
    n_evaluations: int
    loop: str
    model: str

    def to_dict(self) -> dict:
        return {"values": self.values, "fixed": self.fixed, "targets": self.targets, "achieved": self.achieved,
                "residuals": self.residuals, "sensitivity": self.sensitivity, "success": bool(self.success),
                "n_evaluations": int(self.n_evaluations), "loop": self.loop, "model": self.model}


def _current(rotor: RotorModel, ctrl: CascadeConfig) -> dict:
    return {"pwm_gain": rotor.pwm_gain_rad_per_s, "angle_output_scale": ctrl.angle_output_scale,
            "time_constant": rotor.time_constant_s}


def _apply(rotor: RotorModel, ctrl: CascadeConfig, p: dict):
    rm = replace(rotor, pwm_gain_rad_per_s=p["pwm_gain"], time_constant_s=p["time_constant"])
    # keep the maximum steady speed (pwm_max * gain) when the gain changes
    if math.isfinite(rotor.pwm_max):
        rm = replace(rm, pwm_max=rotor.pwm_max * rotor.pwm_gain_rad_per_s / p["pwm_gain"])
    return rm, replace(ctrl, angle_output_scale=p["angle_output_scale"])


def step_response_metrics(vehicle, params: dict | None = None, loop: str = "roll_angle", model: str = "full",
                          interpolate: bool = False, rotor_model: RotorModel | None = None,
                          controller: CascadeConfig | None = None):
    """Metrics of one ``seed-steps`` loop test with some parameters replaced (``params``: see UNKNOWNS)."""
    from ..control.metrics import step_metrics
    from .simulation import simulate
    rm = RotorModel.from_vehicle(vehicle) if rotor_model is None else rotor_model
    cfg = CascadeConfig.from_vehicle(vehicle) if controller is None else controller
    p = _current(rm, cfg)
    p.update(params or {})
    rm, cfg = _apply(rm, cfg, p)
    res = simulate(vehicle, "seed-steps", model, rotor_model=rm, controller=cfg, loops=(loop,))
    run = res.runs[loop]
    if not interpolate:
        return run.metrics[loop]
    sc_t = 0.5
    sel = run.time_s >= sc_t - 1e-9
    y = run.signals[loop]
    k0 = int(np.argmax(sel))
    return step_metrics(run.time_s[sel], y[sel], t_step=sc_t, amplitude=run.metrics[loop].amplitude,
                        y0=float(y[k0 - 1]), interpolate=True)


def identify(vehicle, targets: dict, unknowns=("pwm_gain", "angle_output_scale"), *, loop: str = "roll_angle",
             model: str = "full", x0: dict | None = None, bounds: dict | None = None,
             max_nfev: int = 60) -> IdentificationResult:
    """Fit ``unknowns`` so that the ``loop`` step test meets ``targets``.

    Parameters
    ----------
    vehicle : Vehicle
        Gives every other parameter (and the starting values of the unknowns).
    targets : dict
        Metric name (``rise_time_s``, ``overshoot_pct``, ``settling_time_s``) to target value.
    unknowns : sequence of str
        Names from :data:`UNKNOWNS`; at most as many as targets.
    loop : str
        The ``seed-steps`` test to match (default ``roll_angle``: 0.4 rad).
    model : {"full", "seed"}
    x0 : dict, optional
        Starting values (default: the vehicle's).
    bounds : dict, optional
        ``{param: (low, high)}`` (defaults: gain 1-1000 rad/s, scale 0.1-100, tau 5 ms-0.5 s).
    max_nfev : int
        Simulation budget of the optimiser.

    Returns
    -------
    IdentificationResult
    """
    unknowns = tuple(unknowns)
    bad = [u for u in unknowns if u not in UNKNOWNS]
    if bad or not unknowns or len(set(unknowns)) != len(unknowns):
        raise InputError("unknowns must be distinct names from " + ", ".join(UNKNOWNS), field="unknowns",
                         value=list(unknowns))
    tkeys = [k for k in targets]
    if not tkeys or any(k not in TARGET_KEYS for k in tkeys):
        raise InputError("targets must map some of " + ", ".join(TARGET_KEYS) + " to values", field="targets",
                         value=targets)
    for k in tkeys:
        v = targets[k]
        if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
            raise InputError("target values must be finite and > 0", field=f"targets.{k}", value=v)
    if len(unknowns) > len(tkeys):
        raise InputError(f"{len(unknowns)} unknowns cannot be identified from {len(tkeys)} target(s)",
                         field="unknowns", value=list(unknowns))
    rm0 = RotorModel.from_vehicle(vehicle)
    cfg0 = CascadeConfig.from_vehicle(vehicle)
    start = _current(rm0, cfg0)
    start.update(x0 or {})
    bnd = {"pwm_gain": (1.0, 1000.0), "angle_output_scale": (0.1, 100.0), "time_constant": (0.005, 0.5)}
    bnd.update(bounds or {})
    lo = np.log([bnd[u][0] for u in unknowns])
    hi = np.log([bnd[u][1] for u in unknowns])
    z0 = np.clip(np.log([start[u] for u in unknowns]), lo + 1e-9, hi - 1e-9)
    count = [0]

    def metrics_at(p):
        count[0] += 1
        return step_response_metrics(vehicle, p, loop, model, interpolate=True, rotor_model=rm0, controller=cfg0)

    def params_of(z):
        p = dict(start)
        p.update({u: float(math.exp(zi)) for u, zi in zip(unknowns, z)})
        return p

    def resid(z):
        try:
            m = metrics_at(params_of(z)).to_dict()
        except InputError:
            return np.full(len(tkeys), 10.0)     # diverged: far from any target
        return np.array([((m[k] if m[k] is not None else 10 * targets[k]) - targets[k]) / targets[k]
                         for k in tkeys])

    sol = least_squares(resid, z0, bounds=(lo, hi), diff_step=1e-3, x_scale=1.0, max_nfev=max_nfev,
                        xtol=1e-10, ftol=1e-10)
    best = params_of(sol.x)
    r = resid(sol.x)
    final = step_response_metrics(vehicle, best, loop, model, rotor_model=rm0, controller=cfg0).to_dict()
    # sensitivities of the (interpolated) metrics to every candidate parameter
    base = metrics_at(best).to_dict()
    sens = {}
    for name in UNKNOWNS:
        p = dict(best)
        p[name] = best[name] * 1.01
        m = metrics_at(p).to_dict()
        sens[name] = {k: float((math.log(m[k]) - math.log(base[k])) / math.log(1.01))
                      for k in tkeys if m[k] and base[k]}
    return IdentificationResult(
        values={u: best[u] for u in unknowns},
        fixed={u: best[u] for u in UNKNOWNS if u not in unknowns},
        targets=dict(targets), achieved={k: final[k] for k in tkeys},
        residuals={k: float(x) for k, x in zip(tkeys, r)}, sensitivity=sens,
        success=bool(sol.status > 0 and np.all(np.abs(r) < 0.01)), n_evaluations=count[0], loop=loop,
        model=model)
