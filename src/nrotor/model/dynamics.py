"""Nonlinear multicopter dynamics: the seed-000 form (eqs. (15)-(22)) and a full rigid-body model.

Both models are numba ``@njit(cache=True)`` functions on float64 arrays, so a
jitted control loop can call them.  Parameters travel as one tuple ``P``
(:meth:`PlantParams.arrays`), in this fixed order::

    P = (mass, g, J, J_inv, positions, axes, spins, efficiency, c_t, c_q, tau, J_r, arm, mode, R)

    mass       float        total mass m, kg
    g          float        gravity, m/s^2
    J          (3, 3)       inertia tensor about the centre of mass, body frame, kg m^2
    J_inv      (3, 3)       its inverse
    positions  (n, 3)       rotor hubs, body frame (x fwd, y right, z down), m
    axes       (n, 3)       unit thrust directions, body frame ((0, 0, -1) = up)
    spins      (n,)         w_i: +1 anticlockwise seen from above, -1 clockwise
    efficiency (n,)         thrust/torque factor (1 healthy, 0 failed)
    c_t        (n,)         T_i = e_i c_t Omega_i^2, N/(rad/s)^2
    c_q        (n,)         Q_i = e_i c_q Omega_i^2, N m/(rad/s)^2
    tau        (n,)         rotor time constants of eq. (15), s
    J_r        float        rotor inertia about its axis, kg m^2
    arm        float        rod length l (largest hub distance), m
    mode       int          rotor model: 0 = seed 000 first-order lag (eq. (15)) on speed commands,
                            1 = parts-based propulsor (:mod:`nrotor.model.propulsion`) on throttles
    R          (k,)         mode 1: :meth:`nrotor.model.propulsion.PropulsorRotor.arrays` (packed)
                            (c_T, c_M from its speed grid; c_t, c_q, tau above unused)

The rotor command ``u`` (n,) is a speed command in rad/s for mode 0 and a throttle in [0, 1] for
mode 1; :func:`rotor_outputs` gives thrust, drag torque and speed derivative for either.

Full model, state ``x_full`` (13 + n)
-------------------------------------
``[p_N, p_E, p_D, v_N, v_E, v_D, q0, q1, q2, q3, w_x, w_y, w_z, Omega_1..Omega_n]``:
position and velocity in the NED earth frame (m, m/s), unit quaternion
body->earth (scalar first), body rates (rad/s, body frame), rotor speeds (rad/s).
Newton-Euler with rotor gyroscopics::

    m dv/dt   = R(q) F_b + m g e_z,          F_b = sum_i a_i T_i
    J dw/dt   = M - w x (J w) - w x h_r - dh_r/dt
    M         = sum_i (p_i x a_i T_i - w_i Q_i a_i)           (= allocation.wrench_matrix)
    h_r       = J_r sum_i w_i Omega_i a_i                     (rotor angular momentum, body frame)
    tau_i dOmega_i/dt = Omega_cmd,i - Omega_i                 (seed 000 eq. (15); mode 0)
    J dOmega_i/dt = K_t (i_i - I_0) - c_M Omega_i^2           (seed 002 eq. (9); mode 1)

with ``T_i = e_i c_t Omega_i |Omega_i|`` and ``Q_i = e_i c_q Omega_i |Omega_i|``.
A rotor spinning anticlockwise seen from above (``w = +1``) has its angular
velocity along ``a_i`` (up), so its momentum is ``+J_r Omega a_i``; the drag
torque on the body is opposite to the spin.  ``Omega_cmd`` is the output of the
C_pwm map (:meth:`nrotor.model.rotor.RotorModel.omega_steady`), applied upstream.

Seed form, state ``x_seed`` (12 + n)
------------------------------------
``[X, Y, Z, dX, dY, dZ, phi, theta, psi, dphi, dtheta, dpsi, Omega_1..Omega_n]``,
eqs. (17)-(22) as written -- Euler-angle rates used as body rates, diagonal
inertia, the seed's gyroscopic terms ``+-J_r rate Omega_r`` with
``Omega_r = sum_i (-1)^i Omega^i = sum_i w_i Omega_i`` (eq. (16)) and
``J_r dOmega_r/dt`` in yaw -- with three documented changes:

1. roll moment ``-l sum T_i sin(phi_i)`` (the seed prints ``+``; ours follows
   our frame, seed 002 eq. (17); see :func:`nrotor.model.allocation.star_distributor`);
   written as ``M_x = -sum y_i T_i``, ``M_y = sum x_i T_i``, which is eq. (17)-(18)
   for a star and also covers other flat layouts;
2. yaw moment ``sum_i w_i Q_i = C_QT sum (-1)^i T^i`` without the extra ``l`` of
   eq. (19) (``C_QT`` is already a length: ``Q = C_QT T``, eq. (13));
3. eq. (22) ``cos(psi) cos(phi)`` is a misprint of ``cos(theta) cos(phi)`` (the
   vertical component of the body z axis; with ``cos psi`` a level vehicle
   yawed 90 deg would fall).

The angles ``phi, theta, psi`` are our ZYX Euler angles of the body w.r.t. NED
(roll right-wing-down, pitch nose-up, yaw clockwise seen from above positive).
With these angles eqs. (20)-(22) hold literally for the seed-frame position
``(X, Y, Z) = (-p_N, -p_E, -p_D)``: Z is up (height) as in the seed, and X, Y
point south and west.  :func:`seed_from_full` and :func:`full_from_seed` map
states between the two forms.

Examples
--------
>>> from nrotor.model.vehicle import Vehicle
>>> from nrotor.model.rotor import RotorModel
>>> v = Vehicle.star(4, 0.245, 0.855, [0.01, 0.01, 0.02])
>>> r = RotorModel(radius_m=0.126, thrust_coefficient=0.0158, torque_coefficient=0.0018)
>>> pp = PlantParams.from_vehicle(v, r)
>>> x = hover_state_full(pp)
>>> dx = rhs_full(x, x[13:].copy(), pp.arrays())
>>> bool(np.abs(dx).max() < 1e-9)            # hover is an equilibrium
True
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Callable

import numpy as np
from numba import njit

from ..io.errors import InputError
from .propulsion import NO_PROPULSION, propulsor_rotor, propulsor_supply_voltage

__all__ = [
    "PlantParams", "rhs_full", "rhs_seed", "step_full", "step_seed", "simulate_open_loop",
    "OpenLoopResult", "quat_to_rotation", "quat_from_euler", "euler_from_quat", "seed_from_full",
    "full_from_seed", "hover_state_full", "hover_state_seed", "body_wrench", "omega_r", "rotor_outputs",
]


# ----------------------------------------------------------------------------- parameters
@dataclass(frozen=True)
class PlantParams:
    """Physical parameters of the plant (see the module docstring for units and frames).

    Build with :meth:`from_vehicle` (a :class:`~nrotor.model.vehicle.Vehicle` and a
    :class:`~nrotor.model.rotor.RotorModel`) or :meth:`from_arrays`; pass
    :meth:`arrays` to the jitted functions.
    """

    mass: float
    g: float
    inertia: np.ndarray
    inertia_inv: np.ndarray
    positions: np.ndarray
    axes: np.ndarray
    spins: np.ndarray
    efficiency: np.ndarray
    c_t: np.ndarray
    c_q: np.ndarray
    tau: np.ndarray
    J_r: float
    arm: float
    mode: int = 0
    propulsion: np.ndarray = field(default_factory=NO_PROPULSION.copy)
    hover_speed: float = 0.0            #: mode 1: the propulsor's hover speed, rad/s

    @property
    def n_rotors(self) -> int:
        return int(self.positions.shape[0])

    @classmethod
    def from_arrays(cls, mass, g, inertia, positions, axes, spins, c_t, c_q, tau, J_r=0.0,
                    efficiency=None, arm=None) -> "PlantParams":
        """Validate and store arrays; scalars ``c_t``, ``c_q``, ``tau`` are broadcast to all rotors."""
        pos = np.ascontiguousarray(np.asarray(positions, dtype=float).reshape(-1, 3))
        n = pos.shape[0]
        if n < 1:
            raise InputError("needs at least one rotor", field="positions", value=0)
        ax = np.asarray(axes, dtype=float)
        ax = np.ascontiguousarray(np.broadcast_to(ax, (n, 3)).copy())
        norms = np.linalg.norm(ax, axis=1)
        if np.any(~np.isfinite(norms)) or np.any(norms <= 0):
            raise InputError("rotor axes must be finite non-zero vectors", field="axes", value=ax.tolist())
        ax /= norms[:, None]

        def per_rotor(val, name, positive=True):
            a = np.asarray(val, dtype=float)
            a = np.broadcast_to(a, (n,)).copy() if a.ndim == 0 else a.reshape(-1).copy()
            if a.shape != (n,) or not np.all(np.isfinite(a)) or (positive and np.any(a <= 0)):
                raise InputError(f"needs {'positive ' if positive else ''}finite value(s), one per rotor ({n})",
                                 field=name, value=np.asarray(val).tolist())
            return np.ascontiguousarray(a)

        sp = per_rotor(spins, "spins", positive=False)
        if not np.all(np.isin(sp, (-1.0, 1.0))):
            raise InputError("spins must be +1 or -1", field="spins", value=sp.tolist())
        eff = per_rotor(np.ones(n) if efficiency is None else efficiency, "efficiency", positive=False)
        if np.any(eff < 0) or np.any(eff > 1):
            raise InputError("efficiency must be in [0, 1]", field="efficiency", value=eff.tolist())
        J = np.asarray(inertia, dtype=float)
        J = np.diag(J) if J.shape == (3,) else J
        if J.shape != (3, 3) or not np.all(np.isfinite(J)) or not np.allclose(J, J.T) \
                or np.any(np.linalg.eigvalsh(J) <= 0):
            raise InputError("inertia must be 3 positive values or a symmetric positive-definite 3x3",
                             field="inertia", value=np.asarray(inertia).tolist())
        for name, val in (("mass", mass), ("g", g)):
            if not (np.isfinite(val) and val > 0):
                raise InputError("must be a finite number > 0", field=name, value=val)
        if not (np.isfinite(J_r) and J_r >= 0):
            raise InputError("must be >= 0", field="J_r", value=J_r)
        arm_v = float(np.max(np.hypot(pos[:, 0], pos[:, 1]))) if arm is None else float(arm)
        return cls(float(mass), float(g), np.ascontiguousarray(J), np.ascontiguousarray(np.linalg.inv(J)),
                   pos, ax, sp, eff, per_rotor(c_t, "c_t"), per_rotor(c_q, "c_q", positive=False),
                   per_rotor(tau, "tau"), float(J_r), arm_v)

    @classmethod
    def from_vehicle(cls, vehicle, rotor_model) -> "PlantParams":
        """Geometry, mass and inertia from the vehicle; ``c_t``, ``c_q`` (:meth:`RotorModel.dimensional`),
        ``tau``, ``J_r`` and ``g`` from the rotor model.

        ``rotor_model`` is a seed-000 :class:`~nrotor.model.rotor.RotorModel` (mode 0) or a parts-based
        :class:`~nrotor.model.propulsion.PropulsorRotor` (mode 1; ``c_t``, ``c_q`` are then its hover values,
        used only for the hover speed and the linear model).
        """
        c_t, c_q = rotor_model.dimensional()
        pp = cls.from_arrays(vehicle.mass_kg, rotor_model.gravity_m_per_s2, vehicle.inertia_kg_m2,
                             vehicle.positions_m, np.array([r.axis for r in vehicle.rotors]),
                             vehicle.spins, c_t, c_q, rotor_model.time_constant_s,
                             rotor_model.inertia_kg_m2, vehicle.efficiencies, vehicle.arm_length_m)
        if getattr(rotor_model, "kind", "seed000") == "propulsor":
            pp = replace(pp, mode=1, propulsion=rotor_model.arrays(),
                         hover_speed=float(rotor_model.hover_omega_rad_per_s))
        return pp

    def arrays(self) -> tuple:
        """The tuple ``P`` for the jitted functions (order in the module docstring)."""
        return (self.mass, self.g, self.inertia, self.inertia_inv, self.positions, self.axes, self.spins,
                self.efficiency, self.c_t, self.c_q, self.tau, self.J_r, self.arm, self.mode, self.propulsion)

    def hover_omega(self) -> np.ndarray:
        """Equal rotor speeds with ``sum_i e_i c_t Omega^2 (-a_z,i) = m g``, rad/s (flat layouts).

        Parts-based rotors: the propulsor's hover speed (rpm-dependent coefficients solved there).
        """
        if self.mode == 1:
            return np.full(self.n_rotors, self.hover_speed)
        lift = float(np.sum(self.efficiency * self.c_t * -self.axes[:, 2]))
        if not lift > 0:
            raise InputError("rotors give no upward thrust", field="axes")
        return np.full(self.n_rotors, math.sqrt(self.mass * self.g / lift))

    def to_dict(self) -> dict:
        def clean(v):
            if isinstance(v, np.ndarray):
                return v.tolist()
            if isinstance(v, tuple):
                return [clean(x) for x in v]
            return v
        return {k: clean(v) for k, v in self.__dict__.items()}


# ----------------------------------------------------------------------------- kinematics helpers
@njit(cache=True)
def quat_to_rotation(q):
    """Rotation matrix body->earth of a unit quaternion ``q = (q0, q1, q2, q3)`` (scalar first)."""
    w, x, y, z = q[0], q[1], q[2], q[3]
    R = np.empty((3, 3))
    R[0, 0] = 1 - 2 * (y * y + z * z)
    R[0, 1] = 2 * (x * y - w * z)
    R[0, 2] = 2 * (x * z + w * y)
    R[1, 0] = 2 * (x * y + w * z)
    R[1, 1] = 1 - 2 * (x * x + z * z)
    R[1, 2] = 2 * (y * z - w * x)
    R[2, 0] = 2 * (x * z - w * y)
    R[2, 1] = 2 * (y * z + w * x)
    R[2, 2] = 1 - 2 * (x * x + y * y)
    return R


@njit(cache=True)
def quat_from_euler(phi, theta, psi):
    """Quaternion (scalar first) of ZYX Euler angles: ``R = Rz(psi) Ry(theta) Rx(phi)``."""
    cr, sr = math.cos(phi / 2), math.sin(phi / 2)
    cp, sp = math.cos(theta / 2), math.sin(theta / 2)
    cy, sy = math.cos(psi / 2), math.sin(psi / 2)
    q = np.empty(4)
    q[0] = cr * cp * cy + sr * sp * sy
    q[1] = sr * cp * cy - cr * sp * sy
    q[2] = cr * sp * cy + sr * cp * sy
    q[3] = cr * cp * sy - sr * sp * cy
    return q


@njit(cache=True)
def euler_from_quat(q):
    """ZYX Euler angles ``(phi, theta, psi)`` of a unit quaternion (scalar first), rad."""
    w, x, y, z = q[0], q[1], q[2], q[3]
    phi = math.atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    s = 2 * (w * y - z * x)
    s = min(1.0, max(-1.0, s))
    theta = math.asin(s)
    psi = math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    out = np.empty(3)
    out[0] = phi
    out[1] = theta
    out[2] = psi
    return out


@njit(cache=True)
def body_wrench(omega_rotors, P):
    """Body force (N) and moment (N m) of the rotors at speeds ``omega_rotors``: (F_b, M_b).

    Same map as ``allocation.wrench_matrix(positions, axes, spins, c_q / c_t, efficiency) @ T``.
    """
    positions, axes, spins = P[4], P[5], P[6]
    n = positions.shape[0]
    F = np.zeros(3)
    M = np.zeros(3)
    Ts, Qs, _ = rotor_outputs(omega_rotors, omega_rotors, P)   # T, Q do not depend on the command
    for i in range(n):
        T = Ts[i]
        Q = Qs[i]
        a0, a1, a2 = axes[i, 0], axes[i, 1], axes[i, 2]
        p0, p1, p2 = positions[i, 0], positions[i, 1], positions[i, 2]
        F[0] += a0 * T
        F[1] += a1 * T
        F[2] += a2 * T
        M[0] += (p1 * a2 - p2 * a1) * T - spins[i] * Q * a0
        M[1] += (p2 * a0 - p0 * a2) * T - spins[i] * Q * a1
        M[2] += (p0 * a1 - p1 * a0) * T - spins[i] * Q * a2
    return F, M


@njit(cache=True)
def omega_r(omega_rotors, spins):
    """Seed 000 eq. (16): ``Omega_r = sum_i (-1)^i Omega^i = sum_i w_i Omega_i``, rad/s.

    With the star's spins ``w_i = (-1)^i`` (odd rotors clockwise) the two forms are the same; the
    ``w_i`` form also covers other layouts.  ``J_r Omega_r`` is the rotors' net angular momentum
    about the upward axis (positive when the anticlockwise rotors dominate).

    Examples
    --------
    >>> float(omega_r(np.array([400.0, 410.0, 400.0, 410.0]), np.array([-1.0, 1.0, -1.0, 1.0])))
    20.0
    """
    s = 0.0
    for i in range(omega_rotors.shape[0]):
        s += spins[i] * omega_rotors[i]
    return s


# ----------------------------------------------------------------------------- rotors
@njit(cache=True)
def rotor_outputs(omega, cmd, P):
    """Thrust ``T`` (N), drag torque ``Q`` (N m, both times the efficiency) and ``dOmega/dt`` (rad/s²).

    Mode 0: ``T = e c_t Omega|Omega|``, ``Q = e c_q Omega|Omega|``, ``tau dOmega/dt = cmd - Omega`` (seed 000
    eqs. (1), (2), (15)); mode 1: the parts-based propulsor on throttles ``cmd``
    (:func:`nrotor.model.propulsion.propulsor_rates`, seed 002 eqs. (7)-(9)).
    """
    mode = P[13]
    n = omega.shape[0]
    T = np.empty(n)
    Q = np.empty(n)
    od = np.empty(n)
    u_e = propulsor_supply_voltage(omega, cmd, P[14]) if mode == 1 else 0.0
    for i in range(n):
        T[i], Q[i], od[i] = _rotor(omega[i], cmd[i], u_e, i, P)
    return T, Q, od


@njit(cache=True, inline="always")
def _rotor(om, cmd, u_e, i, P):
    """One rotor of :func:`rotor_outputs` (scalars; inlined into the right-hand sides)."""
    eff = P[7][i]
    if P[13] == 1:
        T, M, od, _ = propulsor_rotor(om, cmd, u_e, P[14])
        return eff * T, eff * M, od
    om2 = om * abs(om)
    return eff * P[8][i] * om2, eff * P[9][i] * om2, (cmd - om) / P[10][i]


# ----------------------------------------------------------------------------- full model
@njit(cache=True)
def rhs_full(x, omega_cmd, P):
    """Time derivative of the full-model state ``x_full`` (13 + n) for rotor speed commands (n,), rad/s."""
    mass, g, J, Jinv, positions, axes, spins, J_r = P[0], P[1], P[2], P[3], P[4], P[5], P[6], P[11]
    n = axes.shape[0]
    dx = np.empty(x.shape[0])
    q0, q1, q2, q3 = x[6], x[7], x[8], x[9]
    w0, w1, w2 = x[10], x[11], x[12]
    # rotor forces and moments (body_wrench, inlined), rotor dynamics (_rotor), rotor angular momentum h_r
    F0 = F1 = F2 = 0.0
    M0 = M1 = M2 = 0.0
    h0 = h1 = h2 = 0.0
    hd0 = hd1 = hd2 = 0.0
    u_e = propulsor_supply_voltage(x[13:13 + n], omega_cmd, P[14]) if P[13] == 1 else 0.0
    for i in range(n):
        om = x[13 + i]
        T, Q, od = _rotor(om, omega_cmd[i], u_e, i, P)
        a0, a1, a2 = axes[i, 0], axes[i, 1], axes[i, 2]
        p0, p1, p2 = positions[i, 0], positions[i, 1], positions[i, 2]
        F0 += a0 * T
        F1 += a1 * T
        F2 += a2 * T
        M0 += (p1 * a2 - p2 * a1) * T - spins[i] * Q * a0
        M1 += (p2 * a0 - p0 * a2) * T - spins[i] * Q * a1
        M2 += (p0 * a1 - p1 * a0) * T - spins[i] * Q * a2
        dx[13 + i] = od
        hs = J_r * spins[i] * om
        hds = J_r * spins[i] * od
        h0 += hs * a0
        h1 += hs * a1
        h2 += hs * a2
        hd0 += hds * a0
        hd1 += hds * a1
        hd2 += hds * a2
    # J dw/dt = M - w x (J w + h_r) - dh_r/dt
    L0 = J[0, 0] * w0 + J[0, 1] * w1 + J[0, 2] * w2 + h0
    L1 = J[1, 0] * w0 + J[1, 1] * w1 + J[1, 2] * w2 + h1
    L2 = J[2, 0] * w0 + J[2, 1] * w1 + J[2, 2] * w2 + h2
    r0 = M0 - (w1 * L2 - w2 * L1) - hd0
    r1 = M1 - (w2 * L0 - w0 * L2) - hd1
    r2 = M2 - (w0 * L1 - w1 * L0) - hd2
    dx[10] = Jinv[0, 0] * r0 + Jinv[0, 1] * r1 + Jinv[0, 2] * r2
    dx[11] = Jinv[1, 0] * r0 + Jinv[1, 1] * r1 + Jinv[1, 2] * r2
    dx[12] = Jinv[2, 0] * r0 + Jinv[2, 1] * r1 + Jinv[2, 2] * r2
    # m dv/dt = R(q) F + m g e_z  (R as in quat_to_rotation)
    R00 = 1 - 2 * (q2 * q2 + q3 * q3)
    R01 = 2 * (q1 * q2 - q0 * q3)
    R02 = 2 * (q1 * q3 + q0 * q2)
    R10 = 2 * (q1 * q2 + q0 * q3)
    R11 = 1 - 2 * (q1 * q1 + q3 * q3)
    R12 = 2 * (q2 * q3 - q0 * q1)
    R20 = 2 * (q1 * q3 - q0 * q2)
    R21 = 2 * (q2 * q3 + q0 * q1)
    R22 = 1 - 2 * (q1 * q1 + q2 * q2)
    dx[0] = x[3]
    dx[1] = x[4]
    dx[2] = x[5]
    dx[3] = (R00 * F0 + R01 * F1 + R02 * F2) / mass
    dx[4] = (R10 * F0 + R11 * F1 + R12 * F2) / mass
    dx[5] = (R20 * F0 + R21 * F1 + R22 * F2) / mass + g
    # quaternion kinematics: dq/dt = 1/2 q (x) (0, w)
    dx[6] = 0.5 * (-q1 * w0 - q2 * w1 - q3 * w2)
    dx[7] = 0.5 * (q0 * w0 + q2 * w2 - q3 * w1)
    dx[8] = 0.5 * (q0 * w1 + q3 * w0 - q1 * w2)
    dx[9] = 0.5 * (q0 * w2 + q1 * w1 - q2 * w0)
    return dx


@njit(cache=True)
def step_full(x, omega_cmd, dt, P):
    """One RK4 step of :func:`rhs_full` (command held), then renormalise the quaternion."""
    k1 = rhs_full(x, omega_cmd, P)
    k2 = rhs_full(x + 0.5 * dt * k1, omega_cmd, P)
    k3 = rhs_full(x + 0.5 * dt * k2, omega_cmd, P)
    k4 = rhs_full(x + dt * k3, omega_cmd, P)
    xn = x + (dt / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
    nq = math.sqrt(xn[6] ** 2 + xn[7] ** 2 + xn[8] ** 2 + xn[9] ** 2)
    for k in range(6, 10):
        xn[k] /= nq
    return xn


# ----------------------------------------------------------------------------- seed form
@njit(cache=True)
def rhs_seed(x, omega_cmd, P):
    """Time derivative of the seed-form state ``x_seed`` (12 + n): seed 000 eqs. (15)-(22)."""
    mass, g, J, positions, spins, J_r = P[0], P[1], P[2], P[4], P[6], P[11]
    n = positions.shape[0]
    Ix, Iy, Iz = J[0, 0], J[1, 1], J[2, 2]
    dx = np.empty(x.shape[0])
    phi, th, psi = x[6], x[7], x[8]
    dphi, dth, dpsi = x[9], x[10], x[11]
    T_sum = 0.0
    Mx = 0.0
    My = 0.0
    Mz = 0.0
    Om_r = 0.0
    Om_r_dot = 0.0
    u_e = propulsor_supply_voltage(x[12:12 + n], omega_cmd, P[14]) if P[13] == 1 else 0.0
    for i in range(n):
        Om = x[12 + i]
        T, Qi, od = _rotor(Om, omega_cmd[i], u_e, i, P)
        T_sum += T
        Mx -= positions[i, 1] * T          # -l T sin(phi_i)
        My += positions[i, 0] * T          # +l T cos(phi_i)
        Mz += spins[i] * Qi                # C_QT (-1)^i T^i
        dx[12 + i] = od
        Om_r += spins[i] * Om              # eq. (16), as omega_r()
        Om_r_dot += spins[i] * od
    dx[9] = (dth * dpsi * (Iy - Iz) + J_r * dth * Om_r + Mx) / Ix          # eq. (17)
    dx[10] = (dphi * dpsi * (Iz - Ix) - J_r * dphi * Om_r + My) / Iy       # eq. (18)
    dx[11] = (dth * dphi * (Ix - Iy) + J_r * Om_r_dot + Mz) / Iz           # eq. (19)
    sphi, cphi = math.sin(phi), math.cos(phi)
    sth, cth = math.sin(th), math.cos(th)
    spsi, cpsi = math.sin(psi), math.cos(psi)
    dx[3] = T_sum * (spsi * sphi + cpsi * sth * cphi) / mass              # eq. (20)
    dx[4] = T_sum * (-cpsi * sphi + spsi * sth * cphi) / mass             # eq. (21)
    dx[5] = T_sum * (cth * cphi) / mass - g                                # eq. (22), cos(theta) read
    for k in range(3):
        dx[k] = x[3 + k]
        dx[6 + k] = x[9 + k]
    return dx


@njit(cache=True)
def step_seed(x, omega_cmd, dt, P):
    """One RK4 step of :func:`rhs_seed` (command held)."""
    k1 = rhs_seed(x, omega_cmd, P)
    k2 = rhs_seed(x + 0.5 * dt * k1, omega_cmd, P)
    k3 = rhs_seed(x + 0.5 * dt * k2, omega_cmd, P)
    k4 = rhs_seed(x + dt * k3, omega_cmd, P)
    return x + (dt / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)



# ----------------------------------------------------------------------------- state mapping
def seed_from_full(x_full: np.ndarray) -> np.ndarray:
    """Map a full-model state to the seed form.

    ``(X, Y, Z) = -(p_N, p_E, p_D)``, ``(dX, dY, dZ) = -v``, angles = ZYX Euler
    angles of ``q``, angle rates = Euler-angle rates from the body rates (exact
    kinematics), rotor speeds copied.
    """
    x = np.asarray(x_full, dtype=float)
    n = x.shape[0] - 13
    out = np.empty(12 + n)
    out[0:3] = -x[0:3]
    out[3:6] = -x[3:6]
    e = euler_from_quat(np.ascontiguousarray(x[6:10]))
    out[6:9] = e
    out[9:12] = _body_to_euler_rates(e) @ x[10:13]
    out[12:] = x[13:]
    return out


def full_from_seed(x_seed: np.ndarray) -> np.ndarray:
    """Inverse of :func:`seed_from_full`."""
    x = np.asarray(x_seed, dtype=float)
    n = x.shape[0] - 12
    out = np.empty(13 + n)
    out[0:3] = -x[0:3]
    out[3:6] = -x[3:6]
    out[6:10] = quat_from_euler(x[6], x[7], x[8])
    out[10:13] = np.linalg.solve(_body_to_euler_rates(x[6:9]), x[9:12])
    out[13:] = x[12:]
    return out


def _body_to_euler_rates(e) -> np.ndarray:
    """Matrix W with [dphi, dtheta, dpsi] = W @ body rates (ZYX angles)."""
    phi, th = float(e[0]), float(e[1])
    sp, cp, tt, ct = math.sin(phi), math.cos(phi), math.tan(th), math.cos(th)
    return np.array([[1.0, sp * tt, cp * tt], [0.0, cp, -sp], [0.0, sp / ct, cp / ct]])


def hover_state_full(params: PlantParams) -> np.ndarray:
    """Full-model state at rest, level, at the origin, rotors at hover speed."""
    x = np.zeros(13 + params.n_rotors)
    x[6] = 1.0
    x[13:] = params.hover_omega()
    return x


def hover_state_seed(params: PlantParams) -> np.ndarray:
    """Seed-form state at rest, level, at the origin, rotors at hover speed."""
    x = np.zeros(12 + params.n_rotors)
    x[12:] = params.hover_omega()
    return x


# ----------------------------------------------------------------------------- open loop
@dataclass
class OpenLoopResult:
    """Open-loop trajectory: ``t`` (N,), ``x`` (N, state size), ``model`` ("full" or "seed")."""

    model: str
    t: np.ndarray
    x: np.ndarray

    def euler(self) -> np.ndarray:
        """(N, 3) ZYX Euler angles, rad, for either model."""
        if self.model == "seed":
            return self.x[:, 6:9].copy()
        return np.array([euler_from_quat(np.ascontiguousarray(r[6:10])) for r in self.x])

    def to_dict(self) -> dict:
        return {"model": self.model, "t": self.t.tolist(), "x": self.x.tolist()}


def simulate_open_loop(model: str, x0, omega_cmd_fn: Callable[[float, np.ndarray], np.ndarray],
                       t_end: float, dt: float, params) -> OpenLoopResult:
    """Integrate a model with RK4 at fixed step ``dt`` (for tests and plots).

    Parameters
    ----------
    model : {"full", "seed"}
    x0 : array
        Initial state (``13 + n`` for ``full``, ``12 + n`` for ``seed``).
    omega_cmd_fn : callable
        ``omega_cmd_fn(t, x) -> (n,)`` rotor speed commands (rad/s), held over each step.
    t_end, dt : float
        Duration and step, s.
    params : PlantParams or tuple
        The plant (a tuple is taken as ``PlantParams.arrays()``).
    """
    if model not in ("full", "seed"):
        raise InputError("must be 'full' or 'seed'", field="model", value=model)
    P = params.arrays() if isinstance(params, PlantParams) else tuple(params)
    n = P[4].shape[0]
    size = 13 + n if model == "full" else 12 + n
    x = np.asarray(x0, dtype=float).copy()
    if x.shape != (size,) or not np.all(np.isfinite(x)):
        raise InputError(f"initial state must be {size} finite numbers for the {model} model", field="x0",
                         value=list(x.shape))
    if not (dt > 0 and t_end > 0 and math.isfinite(dt) and math.isfinite(t_end)):
        raise InputError("need t_end > 0 and dt > 0", field="dt", value=(t_end, dt))
    steps = int(round(t_end / dt))
    step = step_full if model == "full" else step_seed
    t = np.arange(steps + 1) * dt
    xs = np.empty((steps + 1, size))
    xs[0] = x
    for k in range(steps):
        cmd = np.ascontiguousarray(np.asarray(omega_cmd_fn(t[k], x), dtype=float).reshape(n))
        x = step(x, cmd, dt, P)
        xs[k + 1] = x
    return OpenLoopResult(model, t, xs)
