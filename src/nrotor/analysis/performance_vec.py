"""Vectorised performance core (the flyeval method of Shi, Dai, Zhang & Quan 2017).

Every function takes numpy arrays (one element per design, broadcast
together) and returns arrays; there is no Python loop over designs, so
100,000 designs evaluate in milliseconds.  Inputs are SI.  The object API in
:mod:`nrotor.analysis.performance` calls these functions.

The chain (per rotor, propeller constants ``c_T``, ``c_M`` of seed 002 eq. (7)):

1. speed ``w = sqrt(T / c_T)``, torque ``M = c_M w^2``;
2. motor current ``I_m = M / K_t + I_0`` (Shi et al.: ``M = K_t (I_m - I_0)``),
   motor voltage ``U_m = K_e w + I_m R_m`` (``K_t = K_e`` in SI, seed 002 eq. (10));
3. ESC output voltage ``U_o = U_m + I_m R_e`` (ESC series resistance);
4. ESC: ideal PWM averaging, ``U_o = sigma U_e`` and the ESC draws
   ``I_e = sigma I_m`` from the battery (input power = output power);
5. battery: ``I_b = sum_i sigma_i I_m,i + I_other``; with ``battery_sag=True``
   (the default) the ESC input voltage sags with the pack's internal
   resistance, ``U_e = U_b - R_b I_b`` (Shi et al.'s ESC input voltage); with
   ``battery_sag=False``, ``U_e = U_b``;
6. endurance ``t = Q_usable / I_b``.

With sag, steps 4-5 couple all rotors through ``U_e``.  Writing ``P = sum_i
U_o,i I_m,i`` (power the ESCs deliver), ``(I_b - I_other)(U_b - R_b I_b) =
P`` is a quadratic in ``I_b`` whose smaller root is the operating point (the
larger one is past the battery's maximum-power point); when it has no real
root the battery cannot deliver ``P`` at all.  At a common throttle ``sigma``
the same equations give a quadratic in ``w``:
``(c_M R_s / K_t) w^2 + K_e w + I_0 R_s - sigma (U_b - R_b I_other) = 0``
with ``R_s = R_m + R_e + n R_b sigma^2``.  Both are solved in closed form
(cancellation-free forms of the quadratic formula).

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


def motor_point(thrust_n, c_t, c_m, k_e, i0, r_m, r_e=0.0):
    """Motor and ESC-output operating point at a given rotor thrust (steps 1-3).

    Parameters
    ----------
    thrust_n : array_like
        Rotor thrust ``T >= 0``, N.
    c_t, c_m : array_like
        ``T = c_T w^2``, ``M = c_M w^2`` (seed 002 eq. (7)), N/(rad/s)^2 and N m/(rad/s)^2.
    k_e : array_like
        Back-EMF constant ``K_e = K_t``, V s/rad (seed 002 eq. (10) in SI).
    i0, r_m, r_e : array_like
        No-load current (A), motor and ESC resistance (ohm).

    Returns
    -------
    omega, torque, i_m, u_m, u_out : ndarray
        Speed (rad/s), torque (N m), motor current (A), motor voltage (V),
        ESC output voltage ``U_m + I_m R_e`` (V).

    Examples
    --------
    >>> [round(float(x), 4) for x in motor_point(4.0, 1e-5, 2e-7, 0.01, 0.5, 0.1, 0.01)]
    [632.4555, 0.08, 8.5, 7.1746, 7.2596]
    """
    w = np.sqrt(np.asarray(thrust_n, dtype=float) / c_t)
    torque = c_m * w * w
    i_m = torque / k_e + i0
    u_m = k_e * w + i_m * r_m
    return w, torque, i_m, u_m, u_m + i_m * r_e


def battery_point(esc_power_w, u_b, r_b, i_other=0.0, battery_sag=True):
    """Battery current and ESC input voltage for a total ESC output power (steps 4-5).

    Solves ``(I_b - I_other)(U_b - R_b I_b) = P`` (sag) or ``I_b = P / U_b + I_other``.

    Returns
    -------
    i_b, u_e, ok : ndarray
        Battery current (A), ESC input voltage (V), and whether the battery
        can deliver ``P`` (``False`` -> NaN in ``i_b``, ``u_e``).

    Examples
    --------
    >>> [round(float(x), 4) for x in battery_point(120.0, 12.0, 0.0, 1.0)[:2]]
    [11.0, 12.0]
    >>> i_b, u_e, ok = battery_point(120.0, 12.0, 0.05, 1.0)
    >>> round(float((i_b - 1.0) * u_e), 9)      # power balance holds
    120.0
    """
    p = np.asarray(esc_power_w, dtype=float)
    u_b = np.asarray(u_b, dtype=float)
    r_b = np.asarray(r_b, dtype=float)
    if not battery_sag:
        i_b = p / u_b + i_other
        return i_b, np.broadcast_to(u_b, i_b.shape) * 1.0, np.ones(i_b.shape, dtype=bool)
    beta = u_b + r_b * i_other
    c = p + u_b * i_other
    disc = beta * beta - 4.0 * r_b * c
    ok = disc >= 0
    with np.errstate(invalid="ignore"):
        i_b = np.where(ok, 2.0 * c / (beta + np.sqrt(np.where(ok, disc, 0.0))), np.nan)
    return i_b, u_b - r_b * i_b, ok


def uniform_throttle_point(sigma, n_rotors, c_t, c_m, k_e, i0, r_m, r_e, u_b, r_b, i_other=0.0,
                           battery_sag=True):
    """All ``n`` rotors at throttle ``sigma``: speed, thrust and currents (closed form).

    ``U_o = sigma U_e``, ``U_e = U_b - R_b (n sigma I_m + I_other)`` (sag) give
    ``(c_M R_s/K_t) w^2 + K_e w + I_0 R_s - sigma (U_b - R_b I_other) = 0`` with
    ``R_s = R_m + R_e + n R_b sigma^2``.  If the throttle cannot overcome the
    no-load current the rotor stands still (``w = 0``).

    Returns
    -------
    dict of ndarray
        ``omega, thrust, torque, i_m, u_m, i_esc, i_b, u_e``.

    Examples
    --------
    >>> p = uniform_throttle_point(1.0, 4, 1.2e-5, 2e-7, 0.0107, 0.5, 0.1, 0.0, 12.0, 0.0)
    >>> round(float(p["u_m"]), 9)      # full throttle, no ESC or battery loss: U_m = U_b
    12.0
    """
    s = np.asarray(sigma, dtype=float)
    n = np.asarray(n_rotors, dtype=float)
    if battery_sag:
        r_s = r_m + r_e + n * r_b * s * s
        u_src = s * (u_b - r_b * i_other)
    else:
        r_s = r_m + r_e + 0.0 * s
        u_src = s * u_b
    c = u_src - i0 * r_s
    a = c_m * r_s / k_e
    turning = c > 0
    cpos = np.where(turning, c, 0.0)
    w = 2.0 * cpos / (k_e + np.sqrt(k_e * k_e + 4.0 * a * cpos))
    torque = c_m * w * w
    i_m = np.where(turning, torque / k_e + i0, u_src / r_s)
    u_m = k_e * w + i_m * r_m
    i_esc = s * i_m
    i_b = n * i_esc + i_other
    u_e = (u_b - r_b * i_b) if battery_sag else u_b + 0.0 * i_b
    return {"omega": w, "thrust": c_t * w * w, "torque": torque, "i_m": i_m, "u_m": u_m,
            "i_esc": i_esc, "i_b": i_b, "u_e": u_e}


def hover_point(thrust_per_rotor_n, n_rotors, c_t, c_m, k_e, i0, r_m, r_e, u_b, r_b, i_other=0.0,
                battery_sag=True):
    """Hover with ``n`` identical rotors each giving ``T``: the whole chain (steps 1-5).

    Returns
    -------
    dict of ndarray
        ``omega, torque, i_m, u_m, u_out, sigma, i_esc, i_b, u_e, ok`` where ``ok``
        is False when the battery cannot deliver the power or ``sigma > 1``.
    """
    w, torque, i_m, u_m, u_out = motor_point(thrust_per_rotor_n, c_t, c_m, k_e, i0, r_m, r_e)
    n = np.asarray(n_rotors, dtype=float)
    i_b, u_e, ok = battery_point(n * u_out * i_m, u_b, r_b, i_other, battery_sag)
    sigma = u_out / u_e
    ok = ok & (sigma <= 1.0)
    return {"omega": w, "torque": torque, "i_m": i_m, "u_m": u_m, "u_out": u_out, "sigma": sigma,
            "i_esc": sigma * i_m, "i_b": i_b, "u_e": u_e, "ok": ok}


@dataclass(frozen=True)
class DesignResults:
    """Arrays (one element per design) from :func:`evaluate_designs`; NaN where infeasible."""

    can_hover: np.ndarray
    hover_throttle: np.ndarray
    hover_omega_rad_s: np.ndarray
    hover_motor_current_a: np.ndarray
    hover_motor_voltage_v: np.ndarray
    hover_battery_current_a: np.ndarray
    hover_endurance_min: np.ndarray
    full_thrust_n: np.ndarray
    full_omega_rad_s: np.ndarray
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
                     usable_charge_c, throttle_limit=0.8, battery_sag=True, check=True) -> DesignResults:
    """Hover, full throttle, payload and tilt for many designs at once.

    Parameters
    ----------
    weight_n : array_like
        Take-off weight ``m g``, N.
    n_rotors : array_like
        Number of identical rotors sharing the weight equally.
    c_t, c_m, k_e, i0, r_m, r_e : array_like
        Propeller and motor/ESC constants (see :func:`motor_point`).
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
    lim = uniform_throttle_point(throttle_limit, n, c_t, c_m, k_e, i0, r_m, r_e, u_b, r_b, i_other,
                                 battery_sag)
    lift_lim = n * lim["thrust"]
    with np.errstate(invalid="ignore", divide="ignore"):
        tilt = np.degrees(np.arccos(np.where(lift_lim >= w_n, w_n / lift_lim, nan)))
    q = np.asarray(usable_charge_c, dtype=float)
    out = dict(
        can_hover=ok,
        hover_throttle=np.where(ok, h["sigma"], nan),
        hover_omega_rad_s=h["omega"] + 0.0 * i_b,
        hover_motor_current_a=h["i_m"] + 0.0 * i_b,
        hover_motor_voltage_v=h["u_m"] + 0.0 * i_b,
        hover_battery_current_a=i_b,
        hover_endurance_min=q / i_b / 60.0,
        full_thrust_n=full["thrust"],
        full_omega_rad_s=full["omega"],
        full_motor_current_a=full["i_m"],
        full_battery_current_a=full["i_b"],
        full_endurance_min=q / full["i_b"] / 60.0,
        limit_thrust_n=lim["thrust"],
        max_payload_kg=(lift_lim - w_n) / G0,
        max_tilt_deg=tilt,
    )
    # every field has the common shape of the designs (full throttle does not depend on the weight)
    shape = np.broadcast_shapes(*(np.shape(v) for v in out.values()))
    return DesignResults(**{k: np.broadcast_to(v, shape).copy() for k, v in out.items()})
