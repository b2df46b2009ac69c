"""Propulsor = ESC + motor + propeller: seed 002 eqs. (9), (11), (13)-(16) and (A1)-(A6).

Seed 002 (A1), the model the DOC is computed on:

.. math:: \\dot\\varpi = f_\\varpi(\\varpi, σ) = \\frac{1}{J}\\left(\\frac{K_t}{R_m}(σ U_b - K_e \\varpi)
          - c_M \\varpi^2\\right)

**Choice (documented, tested):** (A1) is kept exactly as the seed writes it -- *no* ESC resistance and *no*
no-load current enter it (the seed's K_e of eq. (10) already subtracts I_m0 R_m).  The steady state,
:func:`propulsor_steady_state`, and the linearisation, :func:`propulsor_linearisation`, follow (A1).
:meth:`Propulsor.steady_state` additionally reports the practical current/voltage chain of Shi et al.
2017 (``chain_*`` fields: motor current M/K_t + I_0, motor voltage K_e ϖ + i_m R_m, throttle
(U_m + i_m R_e)/U_b with the ESC resistance) used by performance evaluation.

Steady state at thrust T (eqs. (11), (16) = (A2)): :math:`\\varpi_{ss} = \\sqrt{T/c_T}` and

.. math:: σ_{ss} = \\frac{K_e \\varpi_{ss} + R_m c_M \\varpi_{ss}^2 / K_t}{U_b}

(flag ``reachable = σ_ss ≤ 1``).  Conversely, at throttle σ the speed is the positive root of
:math:`c_M \\varpi^2 + (K_t K_e/R_m)\\varpi - K_t σ U_b/R_m = 0`, computed cancellation-free as
:math:`\\varpi = 2c/(b + \\sqrt{b^2 + 4 a c})` (:func:`propulsor_speed_at_throttle`).

Linearisation (eqs. (15), (A5)-(A6)):
:math:`a_f = -K_t K_e/(J R_m) - 2 c_M \\varpi_{ss}/J`, :math:`b_σ = 2 c_T \\varpi_{ss} K_t U_b/(J R_m)`.

Table propellers (coefficients depending on rpm): the steady state is the fixed point
ϖ = sqrt(T / c_T(ϖ)) (at a throttle: ϖ = ϖ(σ, c_M(ϖ))) of :func:`~.powertrain.speed_fixed_point`, the one
routine every path uses, and the linearisation freezes c_T, c_M at the operating point, as eq. (7)
assumes constants.

Examples
--------
>>> ss = propulsor_steady_state(1.2e-5, 2e-7, 0.0107, 0.0107, 0.101, 1e-4, 12.0, 3.675)
>>> round(float(ss.omega_rad_per_s), 2), round(float(ss.throttle), 4)
(553.4, 0.5416)
>>> lin = propulsor_linearisation(1.2e-5, 2e-7, 0.0107, 0.0107, 0.101, 1e-4, 12.0, 3.675)
>>> round(float(lin.a_f), 3), round(float(lin.b_sigma), 1)
(-13.549, 168.8)
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields
from typing import NamedTuple

import numpy as np

from ...io.errors import InputError
from .esc import ESC, esc_input_current, esc_throttle
from .motor import Motor, motor_current, motor_voltage
from .powertrain import (RPM_PER_RAD_S, motor_point, motor_speed_at_throttle, rotor_speed_at_thrust,
                         rotor_thrust, rotor_torque, speed_fixed_point)
from .propeller import Propeller


def _require_positive(**arrays):
    for name, v in arrays.items():
        a = np.asarray(v, dtype=float)
        bad = ~np.isfinite(a) | ~(a > 0)
        if np.any(bad):
            raise InputError("must be finite and > 0", field=name,
                             value=float(a[bad].ravel()[0]) if a.ndim else float(a))


def _require_nonnegative(**arrays):
    for name, v in arrays.items():
        a = np.asarray(v, dtype=float)
        bad = ~np.isfinite(a) | ~(a >= 0)
        if np.any(bad):
            raise InputError("must be finite and >= 0", field=name,
                             value=float(a[bad].ravel()[0]) if a.ndim else float(a))


def propulsor_f_omega(omega, sigma, c_m, k_e, k_t, r_m, j, u_b):
    """Seed 002 (A1): ``dϖ/dt = (K_t/R_m (σ U_b − K_e ϖ) − c_M ϖ²)/J`` in rad/s² (broadcast)."""
    omega = np.asarray(omega, dtype=float)
    return (k_t / r_m * (np.asarray(sigma) * u_b - k_e * omega) - c_m * omega ** 2) / j


def _arr(v):
    a = np.asarray(v)
    return a.item() if a.ndim == 0 else a.tolist()


class SteadyState(NamedTuple):
    """Arrays of :func:`propulsor_steady_state` (one element per design)."""

    omega_rad_per_s: np.ndarray   #: ϖ_ss = sqrt(T/c_T), rad/s (eq. 11)
    throttle: np.ndarray      #: σ_ss from (A2)/(16)
    torque_n_m: np.ndarray    #: c_M ϖ_ss², N·m
    current_a: np.ndarray     #: seed-model motor current (σU_b − K_e ϖ)/R_m = M/K_t, A
    reachable: np.ndarray     #: σ_ss <= 1

    def to_dict(self) -> dict:
        """JSON-safe dict (lists for arrays)."""
        return {k: _arr(v) for k, v in self._asdict().items()}


class Linearisation(NamedTuple):
    """Arrays of :func:`propulsor_linearisation`."""

    a_f: np.ndarray           #: 1/s, eq. (15)
    b_sigma: np.ndarray       #: N/s per unit throttle, eq. (15)
    omega_rad_per_s: np.ndarray   #: ϖ_ss
    throttle: np.ndarray      #: σ_ss
    reachable: np.ndarray     #: σ_ss <= 1

    def to_dict(self) -> dict:
        """JSON-safe dict (lists for arrays)."""
        return {k: _arr(v) for k, v in self._asdict().items()}


def propulsor_steady_state(c_t, c_m, k_e, k_t, r_m, j, u_b, thrust, *, check=True):
    """Steady state of (A1) at thrust ``thrust`` (N): eqs. (11) and (16)/(A2), vectorised.

    ``ϖ_ss = sqrt(T/c_T)`` (eq. (11)), torque ``c_M ϖ_ss²`` (eq. (7)), current ``M/K_t`` and
    ``σ_ss = (K_e ϖ_ss + R_m M/K_t)/U_b`` (eq. (16)): the chain of
    :mod:`~nrotor.model.components.powertrain` (:func:`~.motor.motor_current`,
    :func:`~.motor.motor_voltage`, :func:`~.esc.esc_throttle`) without no-load current and ESC
    resistance, which is what (A2) is.

    ``j`` does not change the steady state ((A2) is (A1) = 0, and 1/J only scales it); it is accepted
    so that this function and :func:`propulsor_linearisation` take the same arguments.
    ``check=False`` skips the input validation (for tight loops over validated catalogues).

    Returns
    -------
    SteadyState
        ``omega_rad_per_s, throttle, torque_n_m, current_a, reachable`` broadcast over the inputs.
    """
    if check:
        _require_positive(c_t=c_t, c_m=c_m, k_e=k_e, k_t=k_t, r_m=r_m, j=j, u_b=u_b)
        _require_nonnegative(thrust=thrust)
    omega = rotor_speed_at_thrust(thrust, c_t)
    torque = rotor_torque(omega, c_m)
    current = motor_current(torque, k_t)
    sigma = esc_throttle(motor_voltage(omega, current, k_e, r_m), current, 0.0, u_b)
    omega, sigma, torque, current = np.broadcast_arrays(omega, sigma, torque, current)
    return SteadyState(omega, sigma, torque, current, sigma <= 1.0)


def propulsor_linearisation(c_t, c_m, k_e, k_t, r_m, j, u_b, thrust, *, check=True):
    """a_f and b_σ of seed 002 eq. (15) at the steady state of thrust ``thrust`` (vectorised).

    ``ΔṪ = a_f ΔT + b_σ Δσ`` (eq. 13) with
    ``a_f = -K_t K_e/(J R_m) - 2 c_M ϖ_ss/J`` and ``b_σ = 2 c_T ϖ_ss K_t U_b/(J R_m)``, at the
    steady state of :func:`propulsor_steady_state` (``check`` as there).
    """
    ss = propulsor_steady_state(c_t, c_m, k_e, k_t, r_m, j, u_b, thrust, check=check)
    w = ss.omega_rad_per_s
    a_f = -k_t * k_e / (j * r_m) - 2.0 * c_m * w / j
    b_sigma = 2.0 * c_t * w * k_t * u_b / (j * r_m)
    a_f, b_sigma = np.broadcast_arrays(a_f, b_sigma)
    return Linearisation(a_f, b_sigma, w, ss.throttle, ss.reachable)


def propulsor_speed_at_throttle(sigma, c_m, k_e, k_t, r_m, u_b, *, check=True):
    """Steady speed of (A1) at throttle σ: positive root of ``c_M ϖ² + (K_tK_e/R_m) ϖ − K_t σ U_b/R_m``.

    Seed 002 (A2) solved for ϖ: :func:`~.powertrain.motor_speed_at_throttle` with the ESC output
    ``σ U_b`` on the motor resistance alone (no ESC resistance, no no-load current), computed
    without cancellation for small c_M.  ``check=False`` skips the input validation.

    Examples
    --------
    >>> round(float(propulsor_speed_at_throttle(1.0, 2e-7, 0.0107, 0.0107, 0.101, 12.0)), 1)
    959.2
    """
    if check:
        _require_positive(c_m=c_m, k_e=k_e, k_t=k_t, r_m=r_m, u_b=u_b)
        _require_nonnegative(sigma=sigma)
    return motor_speed_at_throttle(sigma, u_b, r_m, c_m, k_e, k_t)


def propulsor_thrust_at_throttle(sigma, c_t, c_m, k_e, k_t, r_m, u_b, *, check=True):
    """Steady thrust of (A1) at throttle σ: eq. (7) at :func:`propulsor_speed_at_throttle`, N.

    Examples
    --------
    >>> round(float(propulsor_thrust_at_throttle(1.0, 1.2e-5, 2e-7, 0.0107, 0.0107, 0.101, 12.0)), 3)
    11.04
    """
    return rotor_thrust(propulsor_speed_at_throttle(sigma, c_m, k_e, k_t, r_m, u_b, check=check), c_t)


@dataclass(frozen=True)
class PropulsorOperatingPoint:
    """One (or an array of) steady operating point(s) of a propulsor.

    Seed-model fields follow (A1)/(A2); ``chain_*`` fields add the no-load current and the ESC
    resistance (Shi et al. 2017's current/voltage chain).
    """

    thrust_n: object
    omega_rad_per_s: object
    rpm: object
    throttle: object
    torque_n_m: object
    current_a: object
    reachable: object
    c_t: object
    c_m: object
    chain_motor_current_a: object
    chain_motor_voltage_v: object
    chain_throttle: object
    chain_esc_input_current_a: object
    chain_reachable: object
    over_motor_current: object
    over_esc_current: object

    def to_dict(self) -> dict:
        return {f.name: _arr(getattr(self, f.name)) for f in fields(self)}


@dataclass(frozen=True)
class PropulsorLinearisation:
    """Seed 002 eq. (13)-(15) at an operating point: ``ΔṪ = a_f ΔT + b_σ Δσ``."""

    a_f: object            #: 1/s
    b_sigma: object        #: N/s
    omega_rad_per_s: object
    throttle: object
    thrust_n: object
    reachable: object

    @property
    def time_constant_s(self):
        """Propulsor time constant −1/a_f, s."""
        return -1.0 / np.asarray(self.a_f)

    def to_dict(self) -> dict:
        d = {f.name: _arr(getattr(self, f.name)) for f in fields(self)}
        d["time_constant_s"] = _arr(self.time_constant_s)
        return d


@dataclass(frozen=True)
class Propulsor:
    """ESC + motor + propeller at battery voltage ``battery_voltage_v`` (seed 002 §III.B.3).

    ``J = motor rotor inertia + propeller inertia`` (:attr:`inertia_kg_m2`).

    Examples
    --------
    >>> from nrotor.model.components import BladeElementPropeller, Motor
    >>> prop = BladeElementPropeller(diameter_m=0.254, pitch_m=0.1143, mass_kg=0.012)
    >>> mot = Motor(890 * math.pi / 30, 0.5, 10.0, 0.101, 0.055, 0.028, 19.0)
    >>> p = Propulsor(prop, mot, battery_voltage_v=12.0)
    >>> op = p.steady_state(3.675, 1.225)
    >>> round(float(op.rpm)), round(float(op.throttle), 3), bool(op.reachable)
    (5134, 0.529, True)
    """

    propeller: Propeller
    motor: Motor
    esc: ESC | None = None
    battery_voltage_v: float = field(kw_only=True)

    def __post_init__(self):
        if not isinstance(self.propeller, Propeller):
            raise InputError("must be a Propeller", field="propeller", value=type(self.propeller).__name__)
        if not isinstance(self.motor, Motor):
            raise InputError("must be a Motor", field="motor", value=type(self.motor).__name__)
        if self.esc is not None and not isinstance(self.esc, ESC):
            raise InputError("must be an ESC or None", field="esc", value=type(self.esc).__name__)
        _require_positive(battery_voltage_v=self.battery_voltage_v)

    @property
    def inertia_kg_m2(self) -> float:
        """J_i of seed 002 eq. (9): motor rotor plus propeller, kg·m²."""
        return float(self.motor.rotor_inertia_kg_m2 + self.propeller.inertia_kg_m2)

    @property
    def _esc_r(self) -> float:
        return 0.0 if self.esc is None else self.esc.resistance_ohm

    def _params(self):
        m = self.motor
        return m.k_e, m.k_t, m.resistance_ohm, self.inertia_kg_m2, self.battery_voltage_v

    def f_omega(self, omega, sigma, rho=1.225):
        """Seed 002 (A1) with this propulsor's parameters (rad/s²)."""
        _, c_m = self.propeller.coefficients(omega, rho)
        return propulsor_f_omega(omega, sigma, c_m, *self._params())

    def coefficients_at_thrust(self, thrust_n, rho, v_axial_m_per_s=0.0):
        """Speed and propeller constants at rotor thrust ``thrust_n`` (N, array allowed).

        ``(ϖ, c_T, c_M)`` with ``ϖ = sqrt(T/c_T(ϖ))`` (eq. (11)); for table propellers the fixed
        point of :func:`~.powertrain.speed_fixed_point`.
        """
        thrust = np.asarray(thrust_n, dtype=float)
        _require_nonnegative(thrust_n=thrust)
        return speed_fixed_point(self.propeller, rho, lambda ct, cm: rotor_speed_at_thrust(thrust, ct),
                                 thrust.shape, v_axial_m_per_s)

    def steady_state(self, thrust_n, rho, v_axial_m_per_s=0.0) -> PropulsorOperatingPoint:
        """Operating point at thrust ``thrust_n`` (N, array allowed): eqs. (11), (16)/(A2)."""
        _, ct, cm = self.coefficients_at_thrust(thrust_n, rho, v_axial_m_per_s)
        ss = propulsor_steady_state(ct, cm, *self._params(), thrust_n)
        m = self.motor
        _, _, i_m, u_m, _ = motor_point(thrust_n, ct, cm, m.k_e, m.no_load_current_a, m.resistance_ohm,
                                        self._esc_r)
        sig = esc_throttle(u_m, i_m, self._esc_r, self.battery_voltage_v)
        esc_max = np.inf if self.esc is None else self.esc.max_current_a
        return PropulsorOperatingPoint(
            thrust_n=np.asarray(thrust_n, dtype=float), omega_rad_per_s=ss.omega_rad_per_s,
            rpm=ss.omega_rad_per_s * RPM_PER_RAD_S, throttle=ss.throttle, torque_n_m=ss.torque_n_m,
            current_a=ss.current_a, reachable=ss.reachable, c_t=ct, c_m=cm,
            chain_motor_current_a=i_m, chain_motor_voltage_v=u_m, chain_throttle=sig,
            chain_esc_input_current_a=esc_input_current(sig, i_m), chain_reachable=sig <= 1.0,
            over_motor_current=i_m > m.max_current_a, over_esc_current=i_m > esc_max)

    def linearise(self, thrust_n, rho, v_axial_m_per_s=0.0) -> PropulsorLinearisation:
        """a_f, b_σ of seed 002 eq. (15) at the steady state of thrust ``thrust_n``."""
        _, ct, cm = self.coefficients_at_thrust(thrust_n, rho, v_axial_m_per_s)
        lin = propulsor_linearisation(ct, cm, *self._params(), thrust_n)
        return PropulsorLinearisation(lin.a_f, lin.b_sigma, lin.omega_rad_per_s, lin.throttle,
                                      np.asarray(thrust_n, dtype=float), lin.reachable)

    def at_throttle(self, sigma, rho, v_axial_m_per_s=0.0):
        """Steady speed and propeller constants of (A1) at throttle ``sigma``: ``(ϖ, c_T, c_M)``.

        :func:`propulsor_speed_at_throttle`; table propellers by :func:`~.powertrain.speed_fixed_point`.
        """
        sigma = np.asarray(sigma, dtype=float)
        k_e, k_t, r, _, u_b = self._params()
        return speed_fixed_point(
            self.propeller, rho, lambda ct, cm: propulsor_speed_at_throttle(sigma, cm, k_e, k_t, r, u_b),
            sigma.shape, v_axial_m_per_s)

    def speed_at_throttle(self, sigma, rho, v_axial_m_per_s=0.0):
        """Steady speed of (A1) at throttle ``sigma`` (rad/s); tables by fixed point on c_M(ϖ)."""
        return self.at_throttle(sigma, rho, v_axial_m_per_s)[0]

    def thrust_at_throttle(self, sigma, rho, v_axial_m_per_s=0.0):
        """Steady thrust of (A1) at throttle ``sigma`` (N); σ = 1 gives the maximum thrust."""
        w, ct, _ = self.at_throttle(sigma, rho, v_axial_m_per_s)
        return rotor_thrust(w, ct)

    def to_dict(self) -> dict:
        return {"propeller": self.propeller.to_dict(), "motor": self.motor.to_dict(),
                "esc": None if self.esc is None else self.esc.to_dict(),
                "battery_voltage_v": self.battery_voltage_v, "inertia_kg_m2": self.inertia_kg_m2}


__all__ = ["Propulsor", "PropulsorOperatingPoint", "PropulsorLinearisation", "SteadyState",
           "Linearisation", "propulsor_f_omega", "propulsor_steady_state", "propulsor_linearisation",
           "propulsor_speed_at_throttle", "propulsor_thrust_at_throttle"]
