"""Vectorised performance evaluation of many designs (the flyeval method of Shi, Dai, Zhang & Quan 2017).

:func:`evaluate_designs` takes numpy arrays (one element per design, broadcast together) and returns
arrays; there is no Python loop over designs, so 100,000 designs evaluate in milliseconds.  Inputs are
SI.  The physics -- the current/voltage chain at a thrust (:func:`hover_point`) and at a throttle
(:func:`uniform_throttle_point`), the battery's power balance (:func:`battery_point`) -- lives in
:mod:`nrotor.model.components.powertrain` and :mod:`nrotor.model.components.battery` (read the
former's docstring for the chain and the battery-sag model); they are re-exported here under their
old names.  Endurance is ``t = Q_usable / I_b`` (:func:`nrotor.model.components.endurance_s`).

Infeasible points (the battery cannot deliver the power, throttle above 1)
are returned as NaN together with a boolean ``ok`` array; the object API turns
them into warnings.

Examples
--------
>>> import numpy as np
>>> r = evaluate_designs(weight_n=14.7, n_rotors=4, c_t=1.2273e-5, c_m=2.151e-7, k_e=0.010675,
...                      i0=0.5, r_m=0.101, r_e=0.008, u_b=12.0, r_b=0.01, i_other=1.0,
...                      usable_charge_c=14400.0)
>>> round(float(r.hover_throttle), 3), round(float(r.hover_endurance_min), 2)
(0.553, 15.52)
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

from ..io.errors import InputError
from ..io.units import G0
from ..model.components.battery import battery_point, endurance_s
from ..model.components.powertrain import hover_point, motor_point, rated_throttle, uniform_throttle_point

__all__ = ["motor_point", "battery_point", "uniform_throttle_point", "hover_point", "evaluate_designs",
           "DesignResults"]


def _arr(name, v, *, positive=False, nonnegative=False):
    a = np.asarray(v, dtype=float)
    bad = ~np.isfinite(a)
    if positive:
        bad |= ~(a > 0)
    if nonnegative:
        bad |= ~(a >= 0)
    if np.any(bad):
        first = a[bad].ravel()[0] if a.ndim else a
        rule = "must be finite" + (" and > 0" if positive else " and >= 0" if nonnegative else "")
        raise InputError(rule, field=name, value=float(first))
    return a


@dataclass(frozen=True)
class DesignResults:
    """Arrays (one element per design) from :func:`evaluate_designs`; NaN where infeasible."""

    can_hover: np.ndarray
    hover_throttle: np.ndarray
    hover_omega_rad_per_s: np.ndarray
    hover_motor_current_a: np.ndarray
    hover_motor_voltage_v: np.ndarray
    hover_battery_current_a: np.ndarray
    hover_endurance_min: np.ndarray
    full_thrust_n: np.ndarray
    full_omega_rad_per_s: np.ndarray
    full_motor_current_a: np.ndarray
    full_battery_current_a: np.ndarray
    full_endurance_min: np.ndarray
    limit_thrust_n: np.ndarray
    max_payload_kg: np.ndarray
    max_tilt_deg: np.ndarray

    def to_dict(self) -> dict:
        """Lists (NaN -> None), JSON-safe."""
        out = {}
        for f in fields(self):
            a = np.asarray(getattr(self, f.name))
            out[f.name] = [None if (isinstance(x, float) and not np.isfinite(x)) else x
                           for x in a.ravel().tolist()]
        return out


def evaluate_designs(weight_n, n_rotors, c_t, c_m, k_e, i0, r_m, r_e, u_b, r_b, i_other,
                     usable_charge_c, throttle_limit=0.8, battery_sag=True, check=True, *,
                     motor_max_current_a=np.inf, esc_max_current_a=np.inf,
                     battery_max_current_a=np.inf) -> DesignResults:
    """Hover, full throttle, payload and tilt for many designs at once.

    Parameters
    ----------
    weight_n : array_like
        Take-off weight ``m g``, N.
    n_rotors : array_like
        Number of identical rotors sharing the weight equally.
    c_t, c_m, k_e, i0, r_m, r_e : array_like
        Propeller and motor/ESC constants (see :func:`~nrotor.model.components.powertrain.motor_point`).
    u_b, r_b, i_other : array_like
        Battery voltage (V), internal resistance (ohm), other loads (A).
    usable_charge_c : array_like
        Usable battery charge, C (1 mAh = 3.6 C).
    throttle_limit : array_like
        Throttle for the payload and tilt limits (default 0.8).
    battery_sag : bool
        ESC input voltage ``U_b - R_b I_b`` (default) or ``U_b``.
    check : bool
        Validate the inputs (finite, positive); skip in tight loops.
    motor_max_current_a, esc_max_current_a, battery_max_current_a : array_like, optional
        Current ratings (A, default none).  The payload and tilt are computed at the throttle limit or at
        the throttle where the first rating is reached, whichever is lower (as
        :func:`nrotor.analysis.performance.current_limited_throttle`; bisection to 2^-40).

    Returns
    -------
    DesignResults
        Max payload ``n T(sigma_lim)/g - W/g`` (kg; negative when the vehicle
        cannot even hover at the limit), max tilt ``arccos(W / (n T(sigma_lim)))``
        (deg, NaN when ``n T(sigma_lim) < W``).
    """
    if check:
        for name, v in (("weight_n", weight_n), ("n_rotors", n_rotors), ("c_t", c_t), ("c_m", c_m),
                        ("k_e", k_e), ("r_m", r_m), ("u_b", u_b), ("usable_charge_c", usable_charge_c)):
            _arr(name, v, positive=True)
        for name, v in (("i0", i0), ("r_e", r_e), ("r_b", r_b), ("i_other", i_other)):
            _arr(name, v, nonnegative=True)
        lim = _arr("throttle_limit", throttle_limit, positive=True)
        if np.any(lim > 1):
            raise InputError("must be in (0, 1]", field="throttle_limit", value=float(np.max(lim)))
    n = np.asarray(n_rotors, dtype=float)
    w_n = np.asarray(weight_n, dtype=float)
    h = hover_point(w_n / n, n, c_t, c_m, k_e, i0, r_m, r_e, u_b, r_b, i_other, battery_sag)
    ok = h["ok"]
    nan = np.nan
    i_b = np.where(ok, h["i_b"], nan)
    full = uniform_throttle_point(1.0, n, c_t, c_m, k_e, i0, r_m, r_e, u_b, r_b, i_other, battery_sag)
    i_rated = np.minimum(motor_max_current_a, esc_max_current_a)
    sig_lim = throttle_limit                 # a scalar stays a scalar (the common, fast case)
    if not (np.all(np.isinf(i_rated)) and np.all(np.isinf(battery_max_current_a))):
        def currents(sig):
            p = uniform_throttle_point(sig, n, c_t, c_m, k_e, i0, r_m, r_e, u_b, r_b, i_other, battery_sag)
            return p["i_m"], p["i_b"]
        rated, limited = rated_throttle(currents, i_rated, battery_max_current_a)
        if np.any(limited):
            sig_lim = np.minimum(throttle_limit, rated)
    lim = uniform_throttle_point(sig_lim, n, c_t, c_m, k_e, i0, r_m, r_e, u_b, r_b, i_other, battery_sag)
    lift_lim = n * lim["thrust"]
    with np.errstate(invalid="ignore", divide="ignore"):
        tilt = np.degrees(np.arccos(np.where(lift_lim >= w_n, w_n / lift_lim, nan)))
    q = np.asarray(usable_charge_c, dtype=float)
    out = dict(
        can_hover=ok,
        hover_throttle=np.where(ok, h["sigma"], nan),
        hover_omega_rad_per_s=h["omega"] + 0.0 * i_b,
        hover_motor_current_a=h["i_m"] + 0.0 * i_b,
        hover_motor_voltage_v=h["u_m"] + 0.0 * i_b,
        hover_battery_current_a=i_b,
        hover_endurance_min=endurance_s(q, i_b) / 60.0,
        full_thrust_n=full["thrust"],
        full_omega_rad_per_s=full["omega"],
        full_motor_current_a=full["i_m"],
        full_battery_current_a=full["i_b"],
        full_endurance_min=endurance_s(q, full["i_b"]) / 60.0,
        limit_thrust_n=lim["thrust"],
        max_payload_kg=(lift_lim - w_n) / G0,
        max_tilt_deg=tilt,
    )
    # every field has the common shape of the designs (full throttle does not depend on the weight)
    shape = np.broadcast_shapes(*(np.shape(v) for v in out.values()))
    return DesignResults(**{k: np.broadcast_to(v, shape).copy() for k, v in out.items()})
