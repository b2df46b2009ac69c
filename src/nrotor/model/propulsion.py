"""Rotor dynamics from the parts: ESC + motor + propeller + battery, for simulation and control design.

A vehicle described by its ``[propeller]``, ``[motor]``, ``[esc]`` and ``[battery]`` tables flies on
this model; no seed-000 ``thrust_coefficient`` / ``pwm_gain`` is needed.  Per rotor ``i`` with speed
``ϖ_i`` (rad/s) and throttle ``σ_i`` in [0, 1] (the ESC command, as on a real ESC):

* ESC (seed 002 §III.B.2): output voltage ``σ_i U_e`` from the ESC input (battery terminal) voltage
  ``U_e``; its resistance ``R_e`` is in series with the motor's ``R_m`` (``R_s = R_m + R_e``);
* motor (seed 002 eq. (9), extended by the no-load current): ``i_i = (σ_i U_e − K_e ϖ_i)/R_s``, shaft
  torque ``K_t (i_i − I_0)``.  Seed 002 uses the no-load current ``I_m0`` only inside ``K_e`` (eq. (10));
  here ``I_0`` is also the friction and iron loss it measures, acting only while the rotor turns, as in the
  current chain of Shi et al. 2017 that the performance evaluation uses (so both agree at steady state);
* battery with sag: ``U_e = U_b − R_b (Σ_i σ_i i_i + I_other)``; with the currents above this is linear
  in ``U_e`` and solved in closed form at every instant:
  ``U_e = (U_b − R_b I_other + (R_b/R_s) Σ σ_i K_e ϖ_i) / (1 + (R_b/R_s) Σ σ_i²)``;
* propeller (seed 002 eqs. (7)-(8) or a measured table): ``T_i = c_T(ϖ_i) ϖ_i²``,
  ``M_i = c_M(ϖ_i) ϖ_i²``; coefficients that depend on rpm (measured tables) are sampled once on a uniform
  speed grid (to 1.25 U_b/K_e) from the propeller object itself and interpolated linearly; the hover point
  and the thrust curve are solved on that grid model, so a simulated hover is an exact equilibrium of the
  integrated model (it differs from the exact-table hover of the performance path by < 1e-4, tested);
* rotor: ``J dϖ_i/dt = K_t (i_i − I_0) − M_i`` (seed 002 eq. (9)); ``J`` = motor rotor + propeller.

With ``R_e = R_b = I_0 = 0`` this is seed 002 (A1) exactly, ``dϖ/dt = (K_t/R_m (σ U_b − K_e ϖ) − c_M ϖ²)/J``
(:func:`nrotor.model.components.propulsor.propulsor_f_omega`, tested equal).  Its steady state with every
rotor at the same throttle is the current chain of the performance evaluation
(:func:`nrotor.model.components.powertrain.uniform_throttle_point`, same equations solved for ``dϖ/dt = 0``;
tested equal), so a simulated hover sits exactly at the evaluated hover point.

Linearised about hover it is seed 002 eq. (13)-(15): ``ΔṪ = a_f ΔT + b_σ Δσ`` with
``a_f = −K_t K_e/(J R_s) − 2 c_M ϖ_ss/J`` -- the seed-000 first-order lag (eq. (15)) with
``τ = −1/a_f`` (:attr:`PropulsorRotor.time_constant_s`).  Assumptions: static (hover) propeller
coefficients (no inflow from climb or tilt), identical rotors, one battery; a throttle below the one
that overcomes ``I_0`` leaves a stopped rotor stopped; at zero throttle the ESC brakes the motor
(``i < 0``, active freewheeling, as BLHeli-class ESCs do).

Command path (``the thrust curve``)
----------------------------------
Controllers and the distributor work in **thrust per rotor, N** (the command unit of a parts-based
vehicle).  Each thrust command becomes a throttle through the inverse of the propulsor's static map
``σ ↦ T_ss(σ)`` -- the vehicle's steady thrust curve with all rotors at ``σ`` (battery sag included),
as PX4's thrust-curve parameter does -- sampled on a throttle grid and inverted by interpolation
(monotone).  At hover the inverse map therefore returns the evaluated hover throttle.

Examples
--------
>>> from pathlib import Path
>>> from nrotor.model.vehicle import load_vehicle
>>> v = load_vehicle(Path(__file__).resolve().parents[3] / "examples" / "reference_quad.toml")
>>> r = PropulsorRotor.from_vehicle(v)
>>> 0.01 < r.time_constant_s < 0.2 and 0.0 < r.hover_throttle < 1.0
True
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numba import njit

from ..io.errors import InputError
from ..io.units import G0

__all__ = ["PropulsorRotor", "rotor_model_for", "propulsor_rates", "propulsor_rotor", "propulsor_supply_voltage",
           "esc_input_voltage", "thrust_curve_throttle", "inverse_thrust_table", "throttle_from_table",
           "NO_PROPULSION", "OMEGA_GRID_POINTS", "THROTTLE_GRID_POINTS"]

#: speed-grid points for rpm-dependent propeller coefficients (linear interpolation between them)
OMEGA_GRID_POINTS = 512
#: throttle-grid points of the static thrust curve used to turn thrust commands into throttles
THROTTLE_GRID_POINTS = 401


# ----------------------------------------------------------------------------- jitted physics
@njit(cache=True)
def esc_input_voltage(omega, sigma, k_e, r_s, u_b, r_b, i_other):
    """ESC input (battery terminal) voltage ``U_e`` of n rotors at speeds ``omega`` and throttles ``sigma``.

    Solves ``U_e = U_b − R_b (Σ σ_i i_i + I_other)`` with ``i_i = (σ_i U_e − K_e ϖ_i)/R_s`` (seed 002 eq. (9)
    with ESC and battery resistance), which is linear in ``U_e``.  Volts.
    """
    g = r_b / r_s
    num = 0.0
    den = 0.0
    for i in range(omega.shape[0]):
        si = min(1.0, max(0.0, sigma[i]))       # the ESC clips its command to [0, 1]
        num += si * omega[i]
        den += si * si
    return (u_b - r_b * i_other + g * k_e * num) / (1.0 + g * den)


#: layout of the packed parameter vector ``R`` (:meth:`PropulsorRotor.arrays`): scalars, then the c_T and
#: c_M grids (``R[N_SCALARS:N_SCALARS + G]``, ``R[N_SCALARS + G:]``) on the uniform speed grid ``k h``
#: (reciprocals stored so the hot path multiplies instead of dividing)
R_K_E, R_K_T, R_R_S, R_I0, R_J, R_U_B, R_R_B, R_I_OTHER, R_INV_H, R_G, R_INV_R_S, R_INV_J = range(12)
N_SCALARS = 12


@njit(cache=True)
def propulsor_supply_voltage(omega, sigma, R):
    """:func:`esc_input_voltage` with the parameters of ``R`` (:meth:`PropulsorRotor.arrays`), V."""
    return esc_input_voltage(omega, sigma, R[R_K_E], R[R_R_S], R[R_U_B], R[R_R_B], R[R_I_OTHER])


@njit(cache=True)
def propulsor_rotor(w, sigma, u_e, R):
    """One rotor: thrust (N), propeller torque (N m), ``dϖ/dt`` (rad/s²) and motor current (A).

    ``u_e`` is the ESC input voltage (:func:`propulsor_supply_voltage`).  Seed 002 eqs. (7)-(9):
    ``T = c_T(ϖ) ϖ|ϖ|``, ``M = c_M(ϖ) ϖ|ϖ|``, ``i = (σ U_e − K_e ϖ)/R_s``,
    ``J dϖ/dt = K_t (i − I_0) − M`` (no-load current only while turning).  Scalars only, no allocation:
    the simulation's plant calls it inside its right-hand side.
    """
    k_e, k_t, i0, inv_h, inv_r_s, inv_j = R[R_K_E], R[R_K_T], R[R_I0], R[R_INV_H], R[R_INV_R_S], R[R_INV_J]
    g = int(R[R_G])
    ct0 = N_SCALARS           # c_T grid starts here, c_M grid at ct0 + g
    cm0 = N_SCALARS + g
    # the grid is uniform from 0 (:meth:`PropulsorRotor.build`): O(1) linear interpolation, held at the end
    last = g - 1
    aw = abs(w)
    x = aw * inv_h
    k = int(x)
    if k >= last:
        ct = R[ct0 + last]
        cm = R[cm0 + last]
    else:
        f = x - k
        ct = R[ct0 + k] + f * (R[ct0 + k + 1] - R[ct0 + k])
        cm = R[cm0 + k] + f * (R[cm0 + k + 1] - R[cm0 + k])
    w2 = w * aw
    T = ct * w2
    M = cm * w2
    si = min(1.0, max(0.0, sigma))
    c = (si * u_e - k_e * w) * inv_r_s
    q = k_t * c - M
    if w > 0.0:
        q -= k_t * i0
    elif q <= k_t * i0:      # a stopped rotor stays stopped until the motor beats its friction
        q = 0.0
    else:
        q -= k_t * i0
    return T, M, q * inv_j, c


@njit(cache=True)
def propulsor_rates(omega, sigma, R):
    """Thrust (N), propeller torque (N m), speed derivative (rad/s²) and motor current (A) of n rotors.

    Parameters
    ----------
    omega : (n,) rotor speeds, rad/s
    sigma : (n,) throttles (clipped to [0, 1])
    R : ndarray
        :meth:`PropulsorRotor.arrays`: ``[K_e, K_t, R_s, I_0, J, U_b, R_b, I_other, 1/h, G, 1/R_s, 1/J,
        c_T grid (G), c_M grid (G)]`` (speed grid ``k h``, ``k = 0..G-1``).

    Returns
    -------
    T, M, domega, current : (n,) arrays
        Seed 002 eqs. (7)-(9) with the ESC, no-load current and battery sag of the module docstring
        (ESC input voltage as :func:`esc_input_voltage`).
    """
    n = omega.shape[0]
    T = np.empty(n)
    M = np.empty(n)
    dw = np.empty(n)
    cur = np.empty(n)
    u_e = propulsor_supply_voltage(omega, sigma, R)
    for i in range(n):
        T[i], M[i], dw[i], cur[i] = propulsor_rotor(omega[i], sigma[i], u_e, R)
    return T, M, dw, cur


#: the propulsion vector of a plant without parts-based rotors (seed-000 form): a valid layout (unit
#: constants, a two-point zero grid) that is never evaluated
NO_PROPULSION = np.concatenate(([1.0, 1.0, 1.0, 0.0, 1.0, 1.0, 0.0, 0.0, 1.0, 2.0, 1.0, 1.0], np.zeros(4)))


def thrust_curve_throttle(thrust_n, curve_thrust_n, curve_throttle):
    """Throttle for a thrust command by the inverse static map (clipped to the curve's ends)."""
    return np.interp(thrust_n, curve_thrust_n, curve_throttle)


#: points of the inverse thrust curve tabulated on a uniform thrust grid for the simulation's O(1) lookup
INVERSE_CURVE_POINTS = 2049


def inverse_thrust_table(curve_thrust_n, curve_throttle, points: int = INVERSE_CURVE_POINTS) -> np.ndarray:
    """``[1/dT, sigma(0), sigma(dT), ..., sigma(T_max)]``: the inverse static map on a uniform thrust grid.

    Sampled from :func:`thrust_curve_throttle`; :func:`throttle_from_table` reads it in O(1).  With 2049
    points the re-interpolation moves the throttle by < 1e-4 (tested; largest at the start-up knee).
    """
    t = np.linspace(0.0, float(curve_thrust_n[-1]), points)
    return np.ascontiguousarray(np.concatenate(([1.0 / (t[1] - t[0])],
                                                thrust_curve_throttle(t, curve_thrust_n, curve_throttle))))


@njit(cache=True)
def throttle_from_table(thrust_n, table):
    """Throttle for a thrust command from :func:`inverse_thrust_table` (linear, clipped to its ends)."""
    last = table.shape[0] - 2
    if thrust_n <= 0.0:
        return table[1]
    x = thrust_n * table[0]
    k = int(x)
    if k >= last:
        return table[1 + last]
    f = x - k
    return table[1 + k] + f * (table[2 + k] - table[1 + k])


# ----------------------------------------------------------------------------- the rotor model
class _GridPropeller:
    """c_T(ϖ), c_M(ϖ) sampled on a uniform speed grid (the simulation's propeller), for the power train's
    fixed point (:func:`nrotor.model.components.powertrain.speed_fixed_point`); linear in ϖ between nodes,
    held beyond the last, at the density it was sampled at."""

    def __init__(self, grid, ctg, cmg, speed_dependent):
        self.grid, self.ctg, self.cmg = grid, ctg, cmg
        self.speed_dependent = bool(speed_dependent)
        self.fixed_point_start_rad_per_s = 0.5 * float(grid[-1]) / 1.25

    def coefficients(self, omega_rad_per_s, rho=None, v_axial_m_per_s=0.0):
        w = np.asarray(omega_rad_per_s, dtype=float)
        return np.interp(w, self.grid, self.ctg), np.interp(w, self.grid, self.cmg)


@dataclass(frozen=True)
class PropulsorRotor:
    """Parts-based rotor model of a vehicle (see the module docstring); the same interface as
    :class:`nrotor.model.rotor.RotorModel` where simulation and control design use one.

    Build with :meth:`from_vehicle`.  The command unit is thrust per rotor, N.

    Attributes
    ----------
    propeller, motor, esc, battery, atmosphere
        The component objects (:mod:`nrotor.model.components`).
    n_rotors : int
    weight_n : float
        Vehicle weight ``m g``, N.
    other_current_a : float
        Avionics and payload current drawn from the battery, A.
    hover_thrust_n, hover_omega_rad_per_s, hover_throttle : float
        Equal-thrust hover point (``n T = m g`` for a flat layout).
    curve_throttle, curve_thrust_n : ndarray
        The static thrust curve (all rotors at each throttle).
    """

    propeller: object
    motor: object
    esc: object
    battery: object
    atmosphere: object
    n_rotors: int
    weight_n: float
    other_current_a: float
    gravity_m_per_s2: float
    hover_thrust_n: float
    hover_omega_rad_per_s: float
    hover_throttle: float
    omega_grid: np.ndarray = field(repr=False)
    ct_grid: np.ndarray = field(repr=False)
    cm_grid: np.ndarray = field(repr=False)
    curve_throttle: np.ndarray = field(repr=False)
    curve_thrust_n: np.ndarray = field(repr=False)

    kind = "propulsor"

    # -------------------------------------------------------------- construction
    @classmethod
    def from_vehicle(cls, vehicle, other_current_a: float | None = None) -> "PropulsorRotor":
        """From the vehicle's ``[propeller]``, ``[motor]``, ``[esc]``, ``[battery]``, ``[environment]``.

        Raises
        ------
        InputError
            A missing table (named, with what would supply it), or a vehicle that cannot hover on
            these parts (hover thrust above the full-throttle thrust).
        """
        from .components import power_train_from_vehicle

        c = power_train_from_vehicle(vehicle, "a parts-based rotor", other_current_a)
        lift = float(np.sum(vehicle.efficiencies * np.array([-r.axis[2] for r in vehicle.rotors])))
        if not lift > 0:
            raise InputError("rotors give no lift at equal thrust", file=vehicle.source, field="frame",
                             value=lift)
        weight = vehicle.mass_kg * G0
        return cls.build(c["propeller"], c["motor"], c["esc"], c["battery"], c["atmosphere"],
                         vehicle.n_rotors, weight, weight / lift, c["other_current_a"], source=vehicle.source)

    @classmethod
    def build(cls, propeller, motor, esc, battery, atmosphere, n_rotors: int, weight_n: float,
              hover_thrust_n: float, other_current_a: float = 0.0, *, source=None) -> "PropulsorRotor":
        """From component objects; ``hover_thrust_n`` is the thrust per rotor at hover."""
        from .components.powertrain import rotor_speed_at_thrust, speed_fixed_point, uniform_throttle_point

        rho = float(atmosphere.density_kg_per_m3)
        r_e = 0.0 if esc is None else float(esc.resistance_ohm)
        # c_T, c_M sampled once on a uniform speed grid up to beyond the no-load speed U_b/K_e (no steady
        # speed exceeds it): the model the simulation integrates.  Its hover point and thrust curve are
        # solved on the same grid model, so the simulated hover is an exact equilibrium of what is
        # integrated (the grid differs from the table by < 1e-5 where a table point falls between nodes).
        grid = np.linspace(0.0, 1.25 * float(battery.voltage_v) / float(motor.k_e), OMEGA_GRID_POINTS)
        ctg, cmg = propeller.coefficients(np.maximum(grid, grid[1] * 1e-3), rho)
        ctg = np.ascontiguousarray(np.broadcast_to(ctg, grid.shape), float)
        cmg = np.ascontiguousarray(np.broadcast_to(cmg, grid.shape), float)
        gp = _GridPropeller(grid, ctg, cmg, not np.all(ctg == ctg[0]) or not np.all(cmg == cmg[0]))
        w_h = float(speed_fixed_point(gp, rho, lambda ct, cm: rotor_speed_at_thrust(hover_thrust_n, ct))[0])
        # static thrust curve: every rotor at throttle s (battery sag included), the performance chain
        # (uniform_throttle_point), by the one fixed point of the power train
        s = np.linspace(0.0, 1.0, THROTTLE_GRID_POINTS)
        args = (s, n_rotors)
        rest = (motor.k_e, motor.no_load_current_a, motor.resistance_ohm, r_e, battery.voltage_v,
                battery.resistance_ohm, other_current_a)
        speed = lambda ct, cm: uniform_throttle_point(*args, ct, cm, *rest)["omega"]  # noqa: E731
        _, ct, cm = speed_fixed_point(gp, rho, speed, s.shape)
        p = uniform_throttle_point(*args, ct, cm, *rest)
        thrust = np.asarray(p["thrust"], dtype=float)
        if not thrust[-1] > hover_thrust_n:
            raise InputError(f"the parts cannot hover this vehicle: full-throttle thrust {thrust[-1]:.3g} N per "
                             f"rotor is below the hover thrust {hover_thrust_n:.3g} N", file=source,
                             field="propeller", value=float(thrust[-1]))
        # the curve is flat (0) until the throttle overcomes the no-load current; keep the strictly
        # increasing part (and its start) so it can be inverted
        keep = np.concatenate(([True], np.diff(thrust) > 0))
        first = max(int(np.argmax(thrust > 0)) - 1, 0)
        keep[:first] = False
        sig_curve, thr_curve = s[keep], thrust[keep]
        sigma_h = float(np.interp(hover_thrust_n, thr_curve, sig_curve))
        return cls(propeller, motor, esc, battery, atmosphere, int(n_rotors), float(weight_n),
                   float(other_current_a), float(G0), float(hover_thrust_n), w_h, sigma_h,
                   np.ascontiguousarray(grid), ctg, cmg,
                   np.ascontiguousarray(sig_curve), np.ascontiguousarray(thr_curve))

    # -------------------------------------------------------------- physical constants
    @property
    def air_density_kg_per_m3(self) -> float:
        return float(self.atmosphere.density_kg_per_m3)

    @property
    def esc_resistance_ohm(self) -> float:
        return 0.0 if self.esc is None else float(self.esc.resistance_ohm)

    @property
    def series_resistance_ohm(self) -> float:
        """``R_s = R_m + R_e``, ohm."""
        return float(self.motor.resistance_ohm) + self.esc_resistance_ohm

    @property
    def inertia_kg_m2(self) -> float:
        """Rotor inertia ``J`` (motor rotor + propeller, seed 002 eq. (9)), kg m²."""
        return float(self.motor.rotor_inertia_kg_m2 + self.propeller.inertia_kg_m2)

    def dimensional(self, omega=None) -> tuple[float, float]:
        """``(c_T, c_M)`` at ``omega`` (default hover), N/(rad/s)² and N m/(rad/s)²."""
        w = self.hover_omega_rad_per_s if omega is None else float(omega)
        return (float(np.interp(w, self.omega_grid, self.ct_grid)), float(np.interp(w, self.omega_grid,
                                                                                        self.cm_grid)))

    @property
    def a_f(self) -> float:
        """Seed 002 eq. (15) at hover, ``a_f = −K_t K_e/(J R_s) − 2 c_M ϖ_ss/J``, 1/s."""
        _, c_m = self.dimensional()
        m = self.motor
        j = self.inertia_kg_m2
        return float(-m.k_t * m.k_e / (j * self.series_resistance_ohm) - 2.0 * c_m * self.hover_omega_rad_per_s / j)

    @property
    def time_constant_s(self) -> float:
        """Propulsor time constant ``τ = −1/a_f`` at hover (seed 002 eq. (15) ↔ seed 000 eq. (15)), s."""
        return -1.0 / self.a_f

    # -------------------------------------------------------------- command map (thrust, N)
    @property
    def command_min(self) -> float:
        """Smallest thrust command, N (0: rotors do not reverse)."""
        return 0.0

    @property
    def command_max(self) -> float:
        """Full-throttle steady thrust per rotor, N (all rotors at full throttle)."""
        return float(self.curve_thrust_n[-1])

    @property
    def command_gain_rad_per_s(self) -> float:
        """Steady speed per unit command at hover, ``dϖ/dT = 1/(2 c_T ϖ_h)``, rad/s per N."""
        c_t, _ = self.dimensional()
        return 1.0 / (2.0 * c_t * self.hover_omega_rad_per_s)

    def command_for_omega(self, omega):
        """Thrust command that holds speed ``omega`` at steady state: ``c_T(ϖ) ϖ²``, N."""
        w = np.asarray(omega, dtype=float)
        return (np.interp(np.abs(w), self.omega_grid, self.ct_grid) * w * np.abs(w))[()]

    def throttle_for_thrust(self, thrust_n):
        """Inverse static map (the thrust curve): throttle giving steady thrust ``thrust_n``."""
        return thrust_curve_throttle(np.asarray(thrust_n, dtype=float), self.curve_thrust_n,
                                     self.curve_throttle)[()]

    @property
    def inverse_table(self) -> np.ndarray:
        """The inverse thrust curve on a uniform thrust grid (:func:`inverse_thrust_table`)."""
        return inverse_thrust_table(self.curve_thrust_n, self.curve_throttle)

    def arrays(self) -> np.ndarray:
        """The packed parameter vector ``R`` of :func:`propulsor_rates` (one array: cheap to pass)."""
        m = self.motor
        g = self.omega_grid
        head = np.empty(N_SCALARS)
        head[R_K_E], head[R_K_T], head[R_I0] = m.k_e, m.k_t, m.no_load_current_a
        head[R_R_S], head[R_INV_R_S] = self.series_resistance_ohm, 1.0 / self.series_resistance_ohm
        head[R_J], head[R_INV_J] = self.inertia_kg_m2, 1.0 / self.inertia_kg_m2
        head[R_U_B], head[R_R_B] = self.battery.voltage_v, self.battery.resistance_ohm
        head[R_I_OTHER] = self.other_current_a
        head[R_INV_H], head[R_G] = 1.0 / float(g[1] - g[0]), g.shape[0]
        return np.ascontiguousarray(np.concatenate((head, self.ct_grid, self.cm_grid)))

    def to_dict(self) -> dict:
        """JSON-safe summary (the hover point, time constant and command range)."""
        return {"kind": self.kind, "n_rotors": self.n_rotors, "hover_thrust_n": self.hover_thrust_n,
                "hover_omega_rad_per_s": self.hover_omega_rad_per_s, "hover_throttle": self.hover_throttle,
                "time_constant_s": self.time_constant_s, "inertia_kg_m2": self.inertia_kg_m2,
                "command_max_n": self.command_max, "other_current_a": self.other_current_a}


def rotor_model_for(vehicle):
    """The vehicle's rotor model: the seed-000 ``[rotor]`` table if present, else the parts.

    A file with both describes the rotor by ``[rotor]`` for simulation and control (so a seed
    reproduction keeps its numbers) while performance uses the parts.
    """
    from .rotor import RotorModel
    if vehicle.has_section("rotor"):
        return RotorModel.from_vehicle(vehicle)
    if all(vehicle.has_section(k) for k in ("propeller", "motor", "battery")):
        return PropulsorRotor.from_vehicle(vehicle)
    raise InputError("no rotor description: give a [rotor] table (seed-000 constants: radius, "
                     "thrust_coefficient, torque_coefficient, pwm_gain) or the parts [propeller], [motor] and "
                     "[battery]", file=vehicle.source, field="rotor")

