"""Seed-002 linear test systems for the controllability engine.

These are fixtures used by the tests, the benchmark (``benchmarks/doc_speed.py``) and the
continuous-time DOC: the seed-002 models of :mod:`nrotor.model.linear`
(:func:`~nrotor.model.linear.seed002_model`, :func:`~nrotor.model.linear.thrust_model`) evaluated at
fixed, documented numbers instead of component data.  ``LinearSystem`` is
:class:`nrotor.model.linear.LinearModel`.

14-state model, seed 002 eqs. (20)-(22)
---------------------------------------
State ``x = [dp_z, phi, theta, psi, v_z, w_x, w_y, w_z, dT_1 .. dT_6]`` (m, rad,
rad, rad, m/s, rad/s x3, N; body frame x fwd, y right, z down), input
``u = [dsigma_1 .. dsigma_6]`` (throttle perturbations, dimensionless) in the box
``[-sigma_ss, 1 - sigma_ss]`` (seed 002 eq. (21)), and

    A = [[0, I4, 0], [0, 0, J^-1 B_f], [0, 0, diag(a_f)]],   B = [0; 0; diag(b_sigma)]

with ``J = diag(-m, J_xx, J_yy, J_zz)`` (the ``-m``: lift is upward, ``v_z`` is
positive down).  ``B_f`` is seed 002 eq. (17) for the seed's coaxial hexacopter
(Fig. 4): a quad in plus configuration around a coaxial centre pair
(:func:`nrotor.model.vehicle.star_with_centre_pair_rotors`).

Default numbers (a plausible 10 kg vehicle; *assumed*, the seed's 312-row data
sheet is not public):

* mass 10 kg, arm 0.6 m (disk diameter about 1.5 m with 14-17 in propellers,
  seed 002 SV), ``J_xx = J_yy = 0.6``, ``J_zz = 1.1`` kg m^2, ``k_mu = 0.015`` m;
* hover throttle ``sigma_ss = 0.5`` for every propulsor, equal hover thrust
  ``T_ss = m g / 6``;
* propulsor poles ``a_f = -20`` s^-1 (outer, 50 ms) and ``-15`` s^-1 (centre,
  larger propellers).  Seed 002 eq. (15),
  ``a_f = -K_t K_e / (J R_m) - 2 c_M w_ss / J``, for its Table 2 ID 118
  (465 rpm/V, 22.2 V, 14 x 4.8 in) with *estimated* ``K_e = K_t = 60 / (2 pi KV)
  = 0.0205`` V s/rad, ``R_m = 0.1`` ohm, rotor + propeller inertia
  ``J = 2.6e-4`` kg m^2 and hover torque ``c_M w_ss^2 = k_mu T_ss = 0.25`` N m at
  ``w_ss = 600`` rad/s gives ``-16 - 3 = -19`` s^-1;
* thrust sensitivity from ``T ~ sigma^2`` (speed proportional to throttle,
  thrust proportional to speed squared, seed 002 eq. (7)):
  ``dT/dsigma = 2 T_ss / sigma_ss`` and, at steady state of eq. (13),
  ``b_sigma = -a_f dT/dsigma``.

8-state thrust model
--------------------
``x = [dp_z, phi, theta, psi, v_z, w_x, w_y, w_z]``, inputs the six thrust
perturbations ``dT_i`` (N) in ``[-T_ss, T_max - T_ss]``:
``A = [[0, I4], [0, 0]]``, ``B = [0; J^-1 B_f]`` (propulsor lag neglected).

Examples
--------
>>> s = coaxial_hexacopter_model()
>>> s.A.shape, s.B.shape, float(s.u_min[0]), float(s.u_max[0])
((14, 14), (14, 6), -0.5, 0.5)
>>> t = thrust_model_hexacopter()
>>> t.A.shape, t.B.shape
((8, 8), (8, 6))
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..io.units import G0
from ..model.allocation import effectiveness_from_geometry
from ..model.linear import LinearModel, seed002_model, thrust_model
from ..model.vehicle import star_with_centre_pair_rotors

__all__ = ["LinearSystem", "coaxial_hexacopter_model", "thrust_model_hexacopter",
           "hexacopter_effectiveness", "double_integrator"]

#: the linear-model type (``x' = A x + B u``, input box, names, parameters): one class for the test
#: systems here and the vehicle models of :mod:`nrotor.model.linear`
LinearSystem = LinearModel


def hexacopter_effectiveness(arm_length_m: float = 0.6, k_mu_m: float = 0.015,
                             efficiency=None) -> np.ndarray:
    """4 x 6 ``B_f`` (seed 002 eq. (17)) of the seed's coaxial hexacopter layout.

    Rotors 1-4: plus-configuration quad (rotor 1 on +x, clockwise from above),
    rotors 5-6: the coaxial centre pair (upper anticlockwise).  ``efficiency``
    (6 values in [0, 1]) scales the columns (0 = failed rotor).
    """
    rotors = star_with_centre_pair_rotors(4, arm_length_m)
    pos = np.array([r.position_m for r in rotors])
    axes = np.array([r.axis for r in rotors])
    spins = np.array([r.spin for r in rotors], dtype=float)
    return effectiveness_from_geometry(pos, axes, spins, k_mu_m, efficiency)


_STATES8 = ("dp_z_m", "phi_rad", "theta_rad", "psi_rad", "v_z_m_per_s", "w_x_rad_per_s",
            "w_y_rad_per_s", "w_z_rad_per_s")


def coaxial_hexacopter_model(mass_kg: float = 10.0, arm_length_m: float = 0.6,
                             inertia_kg_m2=(0.6, 0.6, 1.1), k_mu_m: float = 0.015,
                             sigma_ss: float = 0.5, a_f_outer: float = -20.0,
                             a_f_centre: float = -15.0, efficiency=None) -> LinearModel:
    """14-state model of seed 002 eqs. (20)-(22) for the coaxial hexacopter.

    :func:`nrotor.model.linear.seed002_model` with the fixture's numbers (module notes) and state
    names carrying their units.

    Parameters
    ----------
    mass_kg, arm_length_m, inertia_kg_m2, k_mu_m
        Vehicle mass (kg), arm (m), principal inertia (kg m^2), torque/thrust ratio (m).
    sigma_ss : float
        Hover throttle of every propulsor (0 < sigma_ss < 1); input box eq. (21).
    a_f_outer, a_f_centre : float
        Propulsor poles (s^-1, negative), seed 002 eq. (15).
    efficiency : sequence of 6 floats, optional
        Rotor efficiency factors (0 = failed).

    Returns
    -------
    LinearModel
        ``b_sigma = -a_f * 2 T_ss / sigma_ss`` (see the module notes).
    """
    Bf = hexacopter_effectiveness(arm_length_m, k_mu_m, efficiency)
    a_f = np.array([a_f_outer] * 4 + [a_f_centre] * 2, dtype=float)
    t_ss = mass_kg * G0 / 6.0
    b_sigma = -a_f * 2.0 * t_ss / sigma_ss
    m = seed002_model(Bf, mass_kg, inertia_kg_m2, a_f, b_sigma, sigma_ss)
    return replace(m, state_names=_STATES8 + tuple(f"dT_{i + 1}_N" for i in range(6)),
                   parameters={"mass_kg": mass_kg, "arm_length_m": arm_length_m,
                               "inertia_kg_m2": list(map(float, inertia_kg_m2)), "k_mu_m": k_mu_m,
                               "sigma_ss": sigma_ss, "a_f_per_s": a_f.tolist(),
                               "b_sigma_N_per_s": b_sigma.tolist(), "T_ss_N": t_ss})


def thrust_model_hexacopter(mass_kg: float = 10.0, arm_length_m: float = 0.6,
                            inertia_kg_m2=(0.6, 0.6, 1.1), k_mu_m: float = 0.015,
                            thrust_max_N: float | None = None, efficiency=None) -> LinearModel:
    """8-state thrust-input model of the coaxial hexacopter (no propulsor lag).

    :func:`nrotor.model.linear.thrust_model` with inputs ``dT_i`` in ``[-T_ss, T_max - T_ss]`` N,
    ``T_ss = m g / 6`` and ``T_max`` defaulting to ``4 T_ss`` (``T ~ sigma^2`` with ``sigma_ss = 0.5``).
    """
    Bf = hexacopter_effectiveness(arm_length_m, k_mu_m, efficiency)
    t_ss = mass_kg * G0 / 6.0
    t_max = 4.0 * t_ss if thrust_max_N is None else float(thrust_max_N)
    m = thrust_model(Bf, mass_kg, inertia_kg_m2, t_max, np.full(6, t_ss))
    return replace(m, state_names=_STATES8, input_names=tuple(f"dT_{i + 1}_N" for i in range(6)),
                   parameters={"mass_kg": mass_kg, "arm_length_m": arm_length_m,
                               "inertia_kg_m2": list(map(float, inertia_kg_m2)), "k_mu_m": k_mu_m,
                               "T_ss_N": t_ss, "T_max_N": t_max})


def double_integrator(u_max: float = 1.0) -> LinearModel:
    """``p'' = u``, ``|u| <= u_max``: state ``[p, v]``."""
    return LinearModel(np.array([[0.0, 1.0], [0.0, 0.0]]), np.array([[0.0], [1.0]]),
                       np.array([-u_max]), np.array([u_max]), ("p_m", "v_m_per_s"), ("u",),
                       "double integrator", {"u_max": u_max})
