"""Steady operating points of the power train (propeller + motor + ESC + battery), batched.

Each relation below lives here once, as a numpy function whose arguments broadcast (one element per
design, or per rotor on the last axis), and every evaluation path calls it: the object API
(:class:`~nrotor.model.components.Propulsor`, :func:`nrotor.analysis.performance.evaluate`), the
vectorised performance core (:func:`nrotor.analysis.performance_vec.evaluate_designs`), the study
screening (:func:`nrotor.design.evaluate_design.screen`) and the linear model.  The single-component
equations they are built from stay in their component modules: :func:`~.motor.motor_current`,
:func:`~.motor.motor_voltage`, :func:`~.esc.esc_output_voltage`, :func:`~.esc.esc_input_current`,
:func:`~.battery.battery_point`.

The chain at a rotor thrust (Shi, Dai, Zhang & Quan 2017, the practical current/voltage chain that
seed 002 cites as Ref. [5]; per rotor, propeller constants ``c_T``, ``c_M`` of seed 002 eq. (7)):

1. speed ``w = sqrt(T / c_T)`` (seed 002 eq. (11)), torque ``M = c_M w^2`` (eq. (7));
2. motor current ``I_m = M / K_t + I_0``, motor voltage ``U_m = K_e w + I_m R_m`` (eq. (9) with the
   no-load current; ``K_t = K_e`` in SI, eq. (10));
3. ESC output voltage ``U_o = U_m + I_m R_e`` (ESC series resistance);
4. ESC: ideal PWM averaging, ``U_o = sigma U_e``, and the ESC draws ``I_e = sigma I_m``;
5. battery: ``I_b = sum_i sigma_i I_m,i + I_other``; with sag the ESC input voltage is
   ``U_e = U_b - R_b I_b``, so ``(I_b - I_other)(U_b - R_b I_b) = sum_i U_o,i I_m,i`` (a quadratic in
   ``I_b``, :func:`~.battery.battery_point`); without sag ``U_e = U_b``.

At a common throttle ``sigma`` the same equations give the quadratic in ``w`` of
:func:`motor_speed_at_throttle` with the supply ``U_b - R_b I_other`` and the series resistance
``R_s = R_m + R_e + n R_b sigma^2`` (:func:`uniform_throttle_point`).  Seed 002's own propulsor (A1)
is the special case ``I_0 = R_e = R_b = 0`` (:mod:`~.propulsor`).

Propellers whose coefficients depend on the speed (measured tables) make every operating point a
fixed point ``w = S(c_T(w), c_M(w))``; :func:`speed_fixed_point` is the one routine that solves it.

Examples
--------
>>> [round(float(x), 4) for x in motor_point(4.0, 1e-5, 2e-7, 0.01, 0.5, 0.1, 0.01)]
[632.4555, 0.08, 8.5, 7.1746, 7.2596]
>>> p = uniform_throttle_point(1.0, 4, 1.2e-5, 2e-7, 0.0107, 0.5, 0.1, 0.0, 12.0, 0.0)
>>> round(float(p["u_m"]), 9)      # full throttle, no ESC or battery loss: U_m = U_b
12.0
"""

from __future__ import annotations

import math

import numpy as np

from .battery import battery_point, battery_terminal_voltage
from .esc import esc_input_current, esc_output_voltage
from .motor import motor_current, motor_voltage
from .propeller import TablePropeller

__all__ = ["rotor_speed_at_thrust", "rotor_thrust", "rotor_torque", "motor_speed_at_throttle",
           "motor_point", "motor_point_at_speed", "supply_point", "rotors_point", "hover_point",
           "uniform_throttle_point", "throttle_point", "rated_throttle", "speed_fixed_point",
           "FIXED_POINT_RTOL", "FIXED_POINT_MAX_ITER"]

#: relative step at which :func:`speed_fixed_point` stops (``|w_new - w| <= rtol max(w, 1 rad/s)``)
FIXED_POINT_RTOL = 1e-14
#: iteration limit of :func:`speed_fixed_point` (C_T varies slowly with rpm: ~10-30 steps suffice)
FIXED_POINT_MAX_ITER = 100

RPM_PER_RAD_S = 30.0 / math.pi


# ----------------------------------------------------------------------------- propeller, eqs. (7), (11)
def rotor_speed_at_thrust(thrust_n, c_t):
    """Steady rotor speed at thrust ``T``: ``w = sqrt(T / c_T)`` (seed 002 eq. (11)), rad/s.

    Parameters
    ----------
    thrust_n : array_like
        Rotor thrust ``T >= 0``, N (along the rotor axis).
    c_t : array_like
        Thrust coefficient of seed 002 eq. (7), N/(rad/s)^2.

    Examples
    --------
    >>> round(float(rotor_speed_at_thrust(4.0, 1e-5)), 6)
    632.455532
    """
    return np.sqrt(np.asarray(thrust_n, dtype=float) / c_t)


def rotor_thrust(omega_rad_per_s, c_t):
    """Thrust ``T = c_T w^2`` (seed 002 eq. (7)), N.

    Examples
    --------
    >>> round(float(rotor_thrust(500.0, 1.2e-5)), 12)
    3.0
    """
    return c_t * np.asarray(omega_rad_per_s, dtype=float) ** 2


def rotor_torque(omega_rad_per_s, c_m):
    """Reaction torque ``M = c_M w^2`` (seed 002 eq. (7)), N m.

    Examples
    --------
    >>> round(float(rotor_torque(500.0, 2e-7)), 12)
    0.05
    """
    return c_m * np.asarray(omega_rad_per_s, dtype=float) ** 2


# ----------------------------------------------------------------------------- motor at a voltage
def motor_speed_at_throttle(sigma, supply_voltage_v, series_resistance_ohm, c_m, k_e, k_t,
                            no_load_current_a=0.0):
    """Steady speed of a motor driving a propeller at ESC throttle ``sigma``.

    The ESC puts ``U = sigma U_s`` (seed 002 §III.B.2, ``U_s`` its supply voltage) on the motor
    through a series resistance ``R_s``; seed 002 eq. (9) at ``dw/dt = 0`` with the no-load current,
    ``K_t (I - I_0) = c_M w^2`` and ``I = (U - K_e w) / R_s``, gives

    .. math:: c_M w^2 + \\frac{K_t K_e}{R_s} w - K_t\\left(\\frac{σ U_s}{R_s} - I_0\\right) = 0,

    whose positive root is computed without cancellation as ``w = 2c / (b + sqrt(b^2 + 4 c_M c))``
    (``b = K_t K_e / R_s``, ``c = K_t σ U_s / R_s - K_t I_0``).  When the throttle cannot drive the
    no-load current (``c <= 0``) the rotor stands still, ``w = 0``.  Seed 002 (A2) is
    ``U_s = U_b``, ``R_s = R_m``, ``I_0 = 0`` (:func:`~.propulsor.propulsor_speed_at_throttle`); the
    Shi et al. chain uses the sagging battery, ``U_s = U_b - R_b I_other`` and
    ``R_s = R_m + R_e + n R_b sigma^2`` (:func:`uniform_throttle_point`).

    Parameters
    ----------
    sigma : array_like
        Throttle in [0, 1].
    supply_voltage_v : array_like
        ESC supply voltage ``U_s``, V.
    series_resistance_ohm : array_like
        ``R_s > 0``, ohm.
    c_m : array_like
        Torque coefficient of seed 002 eq. (7), N m/(rad/s)^2.
    k_e, k_t : array_like
        Back-EMF (V s/rad) and torque (N m/A) constants, seed 002 eq. (10) in SI.
    no_load_current_a : array_like
        ``I_0 >= 0``, A.

    Returns
    -------
    ndarray
        ``w >= 0``, rad/s.

    Examples
    --------
    >>> round(float(motor_speed_at_throttle(1.0, 12.0, 0.101, 2e-7, 0.0107, 0.0107)), 1)
    959.2
    >>> float(motor_speed_at_throttle(0.001, 10.0, 0.1, 2e-7, 0.0107, 0.0107, 0.5))   # below I_0 R_s
    0.0
    """
    a = np.asarray(c_m, dtype=float)
    b = k_t * k_e / series_resistance_ohm
    c = k_t * np.asarray(sigma, dtype=float) * supply_voltage_v / series_resistance_ohm
    if np.ndim(no_load_current_a) or no_load_current_a != 0.0:
        c = c - k_t * no_load_current_a
    cpos = np.maximum(c, 0.0)
    return 2.0 * cpos / (b + np.sqrt(b * b + 4.0 * a * cpos))


# ----------------------------------------------------------------------------- the chain at a thrust
def motor_point(thrust_n, c_t, c_m, k_e, i0, r_m, r_e=0.0):
    """Motor and ESC-output operating point at a given rotor thrust (chain steps 1-3).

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
        Speed (rad/s, eq. (11)), torque (N m, eq. (7)), motor current (A), motor voltage (V),
        ESC output voltage ``U_m + I_m R_e`` (V).

    Examples
    --------
    >>> [round(float(x), 4) for x in motor_point(4.0, 1e-5, 2e-7, 0.01, 0.5, 0.1, 0.01)]
    [632.4555, 0.08, 8.5, 7.1746, 7.2596]
    """
    w = rotor_speed_at_thrust(thrust_n, c_t)
    return (w,) + motor_point_at_speed(w, c_m, k_e, i0, r_m, r_e)


def motor_point_at_speed(omega_rad_per_s, c_m, k_e, i0, r_m, r_e=0.0):
    """Chain steps 2-3 at a known rotor speed: torque, motor current and voltage, ESC output voltage.

    ``M = c_M w^2`` (seed 002 eq. (7)), ``I_m = M / K_t + I_0``, ``U_m = K_e w + I_m R_m`` (eq. (9)
    with the no-load current, ``K_t = K_e``), ``U_o = U_m + I_m R_e``.

    Returns
    -------
    torque, i_m, u_m, u_out : ndarray
        N m, A, V, V.

    Examples
    --------
    >>> [round(float(x), 4) for x in motor_point_at_speed(632.4555, 2e-7, 0.01, 0.5, 0.1, 0.01)]
    [0.08, 8.5, 7.1746, 7.2596]
    """
    torque = rotor_torque(omega_rad_per_s, c_m)
    i_m = motor_current(torque, k_e, i0)
    u_m = motor_voltage(omega_rad_per_s, i_m, k_e, r_m)
    return torque, i_m, u_m, esc_output_voltage(u_m, i_m, r_e)


def supply_point(u_out, i_m, u_b, r_b, i_other=0.0, battery_sag=True):
    """ESCs and battery for rotors that share one battery (chain steps 4-5).

    Parameters
    ----------
    u_out, i_m : array_like (..., n)
        ESC output voltages (V) and motor currents (A) of :func:`motor_point`; the **last axis**
        runs over the rotors on the battery.
    u_b, r_b, i_other : array_like (...)
        Battery voltage (V), internal resistance (ohm), other loads (A).
    battery_sag : bool
        ESC input voltage ``U_b - R_b I_b`` (True) or ``U_b``.

    Returns
    -------
    sigma, i_esc : ndarray (..., n)
        Throttles ``U_o / U_e`` (may exceed 1: check it) and ESC input currents ``sigma I_m`` (A).
    i_b, u_e, ok : ndarray (...)
        Battery current (A), ESC input voltage (V), and whether the battery can deliver the power
        ``sum_i U_o,i I_m,i`` (:func:`~.battery.battery_point`).
    """
    i_b, u_e, ok = battery_point(np.sum(u_out * i_m, axis=-1), u_b, r_b, i_other, battery_sag)
    sigma = u_out / u_e[..., None]
    return sigma, esc_input_current(sigma, i_m), i_b, u_e, ok


def rotors_point(thrust_n, c_t, c_m, k_e, i0, r_m, r_e, u_b, r_b, i_other=0.0, battery_sag=True):
    """Hover of rotors with individual thrusts on one battery: the whole chain (steps 1-5).

    :func:`motor_point` then :func:`supply_point`.

    Parameters
    ----------
    thrust_n : array_like (..., n)
        Rotor thrusts, N; the **last axis** runs over the rotors that share one battery.
    c_t, c_m, k_e, i0, r_m, r_e : array_like
        Per-rotor constants (broadcast against ``thrust_n``), see :func:`motor_point`.
    u_b, r_b, i_other : array_like (...)
        Battery voltage (V), internal resistance (ohm) and other loads (A), one per battery.
    battery_sag : bool
        ESC input voltage ``U_b - R_b I_b`` (True) or ``U_b``.

    Returns
    -------
    dict of ndarray
        Per rotor (..., n): ``omega, torque, i_m, u_m, u_out, sigma, i_esc``; per battery (...):
        ``i_b, u_e, ok`` (``ok`` False where the battery cannot deliver the power; ``sigma``
        may exceed 1: check it).

    Examples
    --------
    >>> p = rotors_point([3.0, 4.0], 1e-5, 2e-7, 0.01, 0.5, 0.1, 0.0, 12.0, 0.0, 1.0)
    >>> round(float(p["i_b"] - 1.0 - p["i_esc"].sum()), 12)     # I_b = sum sigma_i I_m,i + I_other
    0.0
    """
    w, torque, i_m, u_m, u_out = motor_point(thrust_n, c_t, c_m, k_e, i0, r_m, r_e)
    sigma, i_esc, i_b, u_e, ok = supply_point(u_out, i_m, u_b, r_b, i_other, battery_sag)
    return {"omega": w, "torque": torque, "i_m": i_m, "u_m": u_m, "u_out": u_out, "sigma": sigma,
            "i_esc": i_esc, "i_b": i_b, "u_e": u_e, "ok": ok}


def hover_point(thrust_per_rotor_n, n_rotors, c_t, c_m, k_e, i0, r_m, r_e, u_b, r_b, i_other=0.0,
                battery_sag=True):
    """Hover with ``n`` identical rotors each giving ``T``: the whole chain (steps 1-5).

    :func:`rotors_point` for ``n`` equal rotors, with the battery power ``n U_o I_m`` computed without
    expanding the rotor axis (one element per design).

    Returns
    -------
    dict of ndarray
        ``omega, torque, i_m, u_m, u_out, sigma, i_esc, i_b, u_e, ok`` where ``ok``
        is False when the battery cannot deliver the power or ``sigma > 1``.

    Examples
    --------
    >>> h = hover_point(3.675, 4, 1.2273e-5, 2.151e-7, 0.010675, 0.5, 0.101, 0.008, 12.0, 0.01, 1.0)
    >>> round(float(h["sigma"]), 3), bool(h["ok"])
    (0.553, True)
    """
    w, torque, i_m, u_m, u_out = motor_point(thrust_per_rotor_n, c_t, c_m, k_e, i0, r_m, r_e)
    n = np.asarray(n_rotors, dtype=float)
    i_b, u_e, ok = battery_point(n * u_out * i_m, u_b, r_b, i_other, battery_sag)
    sigma = u_out / u_e
    ok = ok & (sigma <= 1.0)
    return {"omega": w, "torque": torque, "i_m": i_m, "u_m": u_m, "u_out": u_out, "sigma": sigma,
            "i_esc": esc_input_current(sigma, i_m), "i_b": i_b, "u_e": u_e, "ok": ok}


# ----------------------------------------------------------------------------- the chain at a throttle
def uniform_throttle_point(sigma, n_rotors, c_t, c_m, k_e, i0, r_m, r_e, u_b, r_b, i_other=0.0,
                           battery_sag=True):
    """All ``n`` rotors at throttle ``sigma``: speed, thrust and currents (closed form).

    ``U_o = sigma U_e``, ``U_e = U_b - R_b (n sigma I_m + I_other)`` (sag) make the motor see the
    voltage ``sigma (U_b - R_b I_other)`` through ``R_s = R_m + R_e + n R_b sigma^2``
    (:func:`motor_speed_at_throttle`).  If the throttle cannot overcome the no-load current the
    rotor stands still (``w = 0``).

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
        u_supply = np.maximum(u_b - r_b * i_other, 0.0)    # other loads cannot pull the supply below 0
    else:
        r_s = r_m + r_e + 0.0 * s
        u_supply = u_b
    w = motor_speed_at_throttle(s, u_supply, r_s, c_m, k_e, k_e, i0)
    torque = rotor_torque(w, c_m)
    # a stopped rotor (throttle below the no-load current) draws the stall current
    i_m = np.where(w > 0, motor_current(torque, k_e, i0), s * u_supply / r_s)
    u_m = motor_voltage(w, i_m, k_e, r_m)
    i_esc = esc_input_current(s, i_m)
    i_b = n * i_esc + i_other
    u_e = np.maximum(battery_terminal_voltage(u_b, i_b, r_b), 0.0) if battery_sag else u_b + 0.0 * i_b
    return {"omega": w, "thrust": rotor_thrust(w, c_t), "torque": torque, "i_m": i_m, "u_m": u_m,
            "i_esc": i_esc, "i_b": i_b, "u_e": u_e}


def throttle_point(sigma, c_t, c_m, k_e, i0, r_m, r_e, u_b, r_b, i_other=0.0, on=None, iterations=8):
    """Rotors of any kinds on one battery, all at throttle ``sigma``: speeds, thrusts and currents.

    The general case of :func:`uniform_throttle_point` (which has a closed form only for ``n``
    identical rotors): each rotor sees ``sigma U_e`` through ``R_m + R_e``
    (:func:`motor_speed_at_throttle`), and the ESC input voltage is the battery's terminal voltage
    ``U_e = U_b - R_b (sum_i sigma I_m,i(U_e) + I_other)``.  ``F(U) = U - U_b + R_b (sum_i sigma
    I_m,i(U) + I_other)`` rises with ``U`` (``F' >= 1``: more voltage, more current), so the root
    is unique; Newton's method from ``U_b - R_b I_other`` with the exact derivative
    (``dI_m/dU = 2 c_M w (dw/dU) / K_t``, ``dw/dU = (K_t sigma / R_s) / (2 c_M w + K_t K_e / R_s)``)
    converges quadratically (the first step is within R_b I_b / U_b ~ 1-10 %; ``iterations`` = 8 reach the
    last bits; tested against the closed form).

    Parameters
    ----------
    sigma : float or array_like (...)
        Common throttle in [0, 1].
    c_t, c_m, k_e, i0, r_m, r_e : array_like (..., n)
        Per-rotor constants; the **last axis** runs over the rotors.
    u_b, r_b, i_other : array_like (...)
        Battery voltage (V), internal resistance (ohm), other loads (A).
    on : bool array (..., n), optional
        Rotors on this battery (default all); the others draw nothing and report zeros.

    Returns
    -------
    dict of ndarray
        Per rotor (..., n): ``omega, thrust, torque, i_m, u_m, i_esc``; per battery (...):
        ``i_b, u_e``.

    Examples
    --------
    >>> p = throttle_point(1.0, [1.2e-5] * 4, [2e-7] * 4, [0.0107] * 4, [0.5] * 4, [0.1] * 4, [0.0] * 4,
    ...                    12.0, 0.02)
    >>> q = uniform_throttle_point(1.0, 4, 1.2e-5, 2e-7, 0.0107, 0.5, 0.1, 0.0, 12.0, 0.02)
    >>> bool(abs(float(p["omega"][0]) - float(q["omega"])) < 1e-12 * float(q["omega"]))
    True
    """
    c_t, c_m, k_e, i0, r_m, r_e = np.broadcast_arrays(*(np.asarray(v, dtype=float)
                                                        for v in (c_t, c_m, k_e, i0, r_m, r_e)))
    shape = c_t.shape
    s = np.broadcast_to(np.asarray(sigma, dtype=float)[..., None] if np.ndim(sigma) else
                        np.asarray(sigma, dtype=float), shape)
    mask = np.ones(shape, dtype=bool) if on is None else np.broadcast_to(np.asarray(on, dtype=bool), shape)
    u_b = np.asarray(u_b, dtype=float)
    r_b = np.asarray(r_b, dtype=float)
    i_other = np.asarray(i_other, dtype=float)
    r_s = r_m + r_e
    b = k_e * k_e / r_s

    def currents(u_e):
        w = motor_speed_at_throttle(s, u_e[..., None], r_s, c_m, k_e, k_e, i0)
        i_m = np.where(w > 0, motor_current(rotor_torque(w, c_m), k_e, i0), s * u_e[..., None] / r_s)
        # dI_m/dU_e: spinning rotor through the speed, a stalled one through its resistance
        di = np.where(w > 0, 2.0 * c_m * w / k_e * (k_e * s / r_s) / (2.0 * c_m * w + b), s / r_s)
        return w, np.where(mask, i_m, 0.0), np.where(mask, di, 0.0)

    hi = np.broadcast_to(np.maximum(u_b - r_b * i_other, 0.0), shape[:-1]).astype(float).copy()
    u_e = hi.copy()
    for _ in range(iterations):
        _, i_m, di = currents(u_e)
        F = u_e - u_b + r_b * (np.sum(s * i_m, axis=-1) + i_other)
        dF = 1.0 + r_b * np.sum(s * di, axis=-1)
        u_e = np.clip(u_e - F / dF, 0.0, hi)
    w, i_m, _ = currents(u_e)
    w = np.where(mask, w, 0.0)
    torque = rotor_torque(w, c_m)
    i_esc = esc_input_current(s, i_m)
    return {"omega": w, "thrust": rotor_thrust(w, c_t), "torque": torque, "i_m": i_m,
            "u_m": np.where(mask, motor_voltage(w, i_m, k_e, r_m), 0.0), "i_esc": i_esc,
            "i_b": np.sum(i_esc, axis=-1) + i_other, "u_e": u_e}


def rated_throttle(currents, motor_limit_a, battery_limit_a, iterations=40):
    """The highest common throttle at which no current exceeds its rating (batched).

    ``currents(sigma) -> (i_m, i_b)`` gives the motor and pack currents at throttle ``sigma`` (any of the
    operating-point functions above); both rise with the throttle, so the answer is found by bisection
    on [0, 1] (``iterations`` halvings: 40 give 1e-12).  ``motor_limit_a`` is the smaller of the motor's
    and the ESC's rating.  Returns ``(sigma, limited)``: 1 where full throttle is within every rating.

    Examples
    --------
    >>> f = lambda s: (10.0 * np.asarray(s), 40.0 * np.asarray(s))
    >>> s, lim = rated_throttle(f, 8.0, np.inf)
    >>> round(float(s), 9), bool(lim)
    (0.8, True)
    """
    def over(sig):
        i_m, i_b = currents(sig)
        return (np.asarray(i_m) > motor_limit_a) | (np.asarray(i_b) > battery_limit_a)

    limited = over(1.0)
    if not np.any(limited):
        return np.ones(np.shape(limited)), limited
    lo, hi = np.zeros(np.shape(limited)), np.ones(np.shape(limited))
    for _ in range(iterations):
        mid = 0.5 * (lo + hi)
        o = np.broadcast_to(over(mid), mid.shape)
        hi = np.where(o, mid, hi)
        lo = np.where(o, lo, mid)
    return np.where(limited, lo, 1.0), limited


# ----------------------------------------------------------------------------- speed-dependent propellers
def _start_omega(propeller) -> float:
    """Fixed-point start: the middle of a table's rpm range (so a table with ``extrapolation =
    "error"`` is queried where it has data), rad/s; 0 for speed-independent propellers.  Any other
    speed-dependent propeller names its start (``fixed_point_start_rad_per_s``)."""
    if isinstance(propeller, TablePropeller):
        lo, hi = propeller.table.rpm_range
        return 0.5 * (lo + hi) / RPM_PER_RAD_S
    return float(getattr(propeller, "fixed_point_start_rad_per_s", 0.0))


def _speed_dependent(propeller) -> bool:
    """True for propellers whose coefficients depend on the speed (tables; ``speed_dependent = True``)."""
    return isinstance(propeller, TablePropeller) or bool(getattr(propeller, "speed_dependent", False))


def speed_fixed_point(propeller, rho, speed, shape=(), v_axial_m_per_s=0.0, rtol=FIXED_POINT_RTOL,
                      max_iter=FIXED_POINT_MAX_ITER):
    """Operating speed of a propeller whose coefficients may depend on the speed.

    Every steady operating point fixes the speed through the propeller constants of seed 002
    eq. (7): ``w = S(c_T, c_M)`` -- e.g. ``S = sqrt(T / c_T)`` at a thrust (eq. (11)), or
    :func:`motor_speed_at_throttle` at a throttle.  Seed 002 takes ``c_T``, ``c_M`` constant; a
    measured table makes them functions of the speed, and the operating point is the fixed point
    ``w = S(c_T(w), c_M(w))``, found by iteration (C_T and C_P vary slowly with rpm, so it contracts
    fast).  The iteration starts in the middle of the table's rpm range and stops when every element
    moved by at most ``rtol max(w, 1 rad/s)``.  Speed-independent propellers take one evaluation.

    Parameters
    ----------
    propeller : Propeller
        Any :class:`~nrotor.model.components.Propeller`.
    rho : float
        Air density, kg/m^3.
    speed : callable
        ``speed(c_t, c_m) -> w`` (arrays of ``shape``), rad/s.
    shape : tuple
        Shape of the operating points (of ``speed``'s result).
    v_axial_m_per_s : float
        Axial inflow speed (only tables with advance-ratio data use it), m/s.

    Returns
    -------
    w, c_t, c_m : ndarray
        The speed and the propeller constants **at that speed**.

    Examples
    --------
    >>> from nrotor.model.components import BladeElementPropeller
    >>> p = BladeElementPropeller(diameter_m=0.254, pitch_m=0.1143, mass_kg=0.012)
    >>> w, ct, cm = speed_fixed_point(p, 1.225, lambda ct, cm: rotor_speed_at_thrust(3.0, ct))
    >>> round(float(rotor_thrust(w, ct)), 12)
    3.0
    """
    ct, cm = propeller.coefficients(np.full(shape, _start_omega(propeller)), rho, v_axial_m_per_s)
    w = speed(ct, cm)
    if not _speed_dependent(propeller):
        return w, ct, cm
    for _ in range(max_iter):
        ct, cm = propeller.coefficients(w, rho, v_axial_m_per_s)
        w_new = speed(ct, cm)
        done = np.all(np.abs(w_new - w) <= rtol * np.maximum(w, 1.0))
        w = w_new
        if done:
            break
    ct, cm = propeller.coefficients(w, rho, v_axial_m_per_s)
    return w, ct, cm
