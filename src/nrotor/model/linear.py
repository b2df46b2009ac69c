"""Linear hover models: seed 002 eqs. (5), (13)-(15), (20)-(22) and the 8-state thrust model.

Seed 002 model (``seed002_model``)
----------------------------------
State ``x = [dp_z, phi, theta, psi, v_z, w_x, w_y, w_z, dT_1 .. dT_n]`` (8 + n),
input ``u = [dsigma_1 .. dsigma_n]`` with the box of eq. (21),
``-sigma_ss,i <= dsigma_i <= 1 - sigma_ss,i``, and eq. (22)::

        [ 0  I_4  0          ]        [ 0       ]
    A = [ 0  0    J^-1 B_f   ]    B = [ 0       ]
        [ 0  0    diag(a_f)  ]        [ diag(b) ]

with ``J = diag(-m_a, J_xx, J_yy, J_zz)`` (eq. (5)), ``B_f`` the 4 x n
effectiveness matrix of eq. (17) and ``a_f``, ``b_sigma`` of eq. (15).

Choices where the seed is ambiguous (stated, and tested):

* **Sign of p_z.** Eq. (5) divides the lift row by ``-m_a``, so a thrust
  increase makes ``v_z`` *negative*: ``p_z`` and ``v_z`` are measured **down**
  (the NED z axis of the seed's ref. [21] and of nrotor's body frame), although
  the nomenclature calls ``p_z`` "altitude".  We keep eq. (5) literally; the
  altitude is ``h = -p_z``.
* **B_sigma.** Eq. (14) prints ``B_sigma`` as a column vector, but ``u`` has
  n entries (eq. (21)) and each throttle only drives its own propulsor (eq. (A5)),
  so ``B_sigma = diag(b_sigma,1 .. b_sigma,n)`` (n x n).
* The angles are small-angle Euler angles, so ``d(phi, theta, psi)/dt =
  (w_x, w_y, w_z)`` at hover (the identity block of eq. (22)).

8-state thrust model (``thrust_model``)
---------------------------------------
Du, Quan, Yang & Cai 2015 (JGCD 38(5)), used for ACAI: ``x = [dp_z, phi,
theta, psi, v_z, w_x, w_y, w_z]``, ``A = [[0, I_4], [0, 0]]``, ``B = [[0],
[J^-1 B_f]]`` with the rotor thrusts as inputs.  The physical box ``f in [0,
T_max]`` contains the hover trim ``f_ss`` which balances gravity, so gravity is
removed by shifting the box: ``u = f - f_ss in [-f_ss, T_max - f_ss]``.

Examples
--------
>>> import numpy as np
>>> from nrotor.model.allocation import effectiveness_matrix
>>> from nrotor.model.vehicle import Vehicle
>>> v = Vehicle.star(4, 0.25, 1.0, [0.01, 0.01, 0.02])
>>> m = seed002_model(effectiveness_matrix(v, 0.02), 1.0, [0.01, 0.01, 0.02],
...                   a_f=-20.0, b_sigma=50.0, sigma_ss=0.5)
>>> m.A.shape, m.B.shape, m.state_names[8], m.u_min.tolist()
((12, 12), (12, 4), 'dT_1', [-0.5, -0.5, -0.5, -0.5])
>>> float(m.A[4, 8])     # dv_z/dT_1 = 1 / (-m_a): p_z is down
-1.0
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

from ..io.errors import InputError
from ..io.units import G0

__all__ = ["LinearModel", "linear_model", "seed002_model", "thrust_model", "seed002_model_from_vehicle",
           "thrust_model_from_vehicle", "input_map", "BASE_STATES"]

#: the 8 rigid-body states shared by both models (seed 002 eq. (21))
BASE_STATES = ("dp_z", "phi", "theta", "psi", "v_z", "w_x", "w_y", "w_z")


@dataclass(frozen=True)
class LinearModel:
    """A continuous-time linear model ``x' = A x + B u`` with a box ``u_min <= u <= u_max``.

    The one linear-model type of nrotor: the models built from a vehicle here and the test systems of
    :mod:`nrotor.controllability.systems` (whose ``LinearSystem`` is this class).  Iterable as
    ``(A, B, u_min, u_max)``, so ``doc(*model, t_r)`` works.

    Attributes
    ----------
    A : ndarray (n_x, n_x)
    B : ndarray (n_x, n_u)
    u_min, u_max : ndarray (n_u,)
    state_names, input_names : tuple of str
    description : str
    parameters : dict
        The numbers the model was built from (free-form, JSON-safe).
    """

    A: np.ndarray
    B: np.ndarray
    u_min: np.ndarray
    u_max: np.ndarray
    state_names: tuple = ()
    input_names: tuple = ()
    description: str = ""
    parameters: dict = field(default_factory=dict)

    def __iter__(self):
        return iter((self.A, self.B, self.u_min, self.u_max))

    @property
    def n_states(self) -> int:
        return int(self.A.shape[0])

    @property
    def n_inputs(self) -> int:
        return int(self.B.shape[1])

    def to_dict(self) -> dict:
        """JSON-safe dict in the format ``nrotor doc SYSTEM.json`` reads."""
        return {"A": self.A.tolist(), "B": self.B.tolist(), "u_min": self.u_min.tolist(),
                "u_max": self.u_max.tolist(), "state_names": list(self.state_names),
                "input_names": list(self.input_names), "description": self.description,
                "parameters": dict(self.parameters)}

    def to_statespace(self):
        """The model as a ``control.StateSpace`` (outputs = all states)."""
        import control
        return control.ss(self.A, self.B, np.eye(self.n_states), np.zeros((self.n_states, self.n_inputs)))


# ----------------------------------------------------------------------------- checks
def _matrix_bf(B_f):
    B = np.asarray(B_f, dtype=float)
    if B.ndim != 2 or B.shape[0] != 4 or B.shape[1] < 1 or not np.all(np.isfinite(B)):
        raise InputError("B_f must be a finite 4 x n matrix (seed 002 eq. (17))", field="B_f",
                         value=list(np.shape(B_f)))
    return B


def input_map(B_f, mass_kg, inertia_diag):
    """``J^{-1} B_f`` of seed 002 eq. (22) with ``J = diag(-m_a, J_xx, J_yy, J_zz)`` (eq. (5)), batched.

    Row 0 maps rotor thrusts to the vertical acceleration ``dv_z/dt`` (``v_z`` positive down, hence
    ``-1/m_a``), rows 1-3 to the angular accelerations ``dw_x/dt, dw_y/dt, dw_z/dt`` (body frame).

    Parameters
    ----------
    B_f : array (..., 4, n)
        Effectiveness matrices, seed 002 eq. (17).
    mass_kg : array (...)
        ``m_a``, kg.
    inertia_diag : array (..., 3)
        ``J_xx, J_yy, J_zz``, kg m^2.

    Returns
    -------
    ndarray (..., 4, n)

    Examples
    --------
    >>> input_map(np.ones((4, 2)), 2.0, [0.5, 0.25, 0.125]).tolist()
    [[-0.5, -0.5], [2.0, 2.0], [4.0, 4.0], [8.0, 8.0]]
    """
    m = np.asarray(mass_kg, dtype=float)
    j = np.asarray(inertia_diag, dtype=float)
    jinv = np.stack([-1.0 / m, 1.0 / j[..., 0], 1.0 / j[..., 1], 1.0 / j[..., 2]], axis=-1)
    return np.asarray(B_f, dtype=float) * jinv[..., :, None]


def _checked_J(mass_kg, inertia_diag):
    """Validated ``(m_a, (J_xx, J_yy, J_zz))`` of seed 002 eq. (5)."""
    m = float(mass_kg)
    if not (np.isfinite(m) and m > 0):
        raise InputError("must be > 0", field="mass_kg", value=mass_kg)
    j = np.asarray(inertia_diag, dtype=float)
    if j.shape == (3, 3):
        j = np.diag(j).copy()
    if j.shape != (3,) or not np.all(np.isfinite(j)) or np.any(j <= 0):
        raise InputError("must be three positive values (J_xx, J_yy, J_zz), kg m^2", field="inertia_diag",
                         value=np.asarray(inertia_diag).tolist())
    return m, j


def _per_rotor(value, n, name, *, positive=False, negative=False):
    v = np.asarray(value, dtype=float)
    if v.ndim == 0:
        v = np.full(n, float(v))
    if v.shape != (n,) or not np.all(np.isfinite(v)):
        raise InputError(f"needs a finite scalar or one value per rotor ({n})", field=name,
                         value=np.asarray(value).tolist())
    if positive and np.any(v <= 0):
        raise InputError("must be > 0", field=name, value=v.tolist())
    if negative and np.any(v >= 0):
        raise InputError("must be < 0 (a stable propulsor, seed 002 eq. (15))", field=name, value=v.tolist())
    return v


# ----------------------------------------------------------------------------- models
def seed002_model(B_f: np.ndarray, mass_kg: float, inertia_diag: Sequence[float],
                  a_f: float | Sequence[float], b_sigma: float | Sequence[float],
                  sigma_ss: float | Sequence[float]) -> LinearModel:
    """Seed 002 eqs. (20)-(22): hover model with first-order propulsor dynamics.

    Parameters
    ----------
    B_f : array (4, n)
        Effectiveness matrix, seed 002 eq. (17) (rows lift, M_x, M_y, M_z), body frame.
    mass_kg : float
        ``m_a``, kg.
    inertia_diag : (3,) or (3, 3)
        ``J_xx, J_yy, J_zz`` about the body axes, kg m^2 (a 3 x 3 tensor's diagonal is used).
    a_f : float or (n,)
        Propulsor poles of eq. (15), 1/s (negative).
    b_sigma : float or (n,)
        Throttle-to-thrust-rate gains of eq. (15), N/s per unit throttle (positive).
    sigma_ss : float or (n,)
        Hover throttles in [0, 1]; the input box is ``[-sigma_ss, 1 - sigma_ss]`` (eq. (21)).

    Returns
    -------
    LinearModel
        ``8 + n`` states ``[dp_z (m, down), phi, theta, psi (rad), v_z (m/s, down),
        w_x, w_y, w_z (rad/s), dT_1..dT_n (N)]`` and ``n`` inputs ``dsigma_i``.
    """
    B = _matrix_bf(B_f)
    n = B.shape[1]
    m, j = _checked_J(mass_kg, inertia_diag)
    af = _per_rotor(a_f, n, "a_f", negative=True)
    bs = _per_rotor(b_sigma, n, "b_sigma", positive=True)
    ss = _per_rotor(sigma_ss, n, "sigma_ss")
    if np.any(ss < 0) or np.any(ss > 1):
        raise InputError("hover throttle must be in [0, 1] (eq. (21))", field="sigma_ss", value=ss.tolist())
    A = np.zeros((8 + n, 8 + n))
    A[0:4, 4:8] = np.eye(4)
    A[4:8, 8:] = input_map(B, m, j)
    A[8:, 8:] = np.diag(af)
    Bm = np.zeros((8 + n, n))
    Bm[8:, :] = np.diag(bs)
    states = BASE_STATES + tuple(f"dT_{i + 1}" for i in range(n))
    inputs = tuple(f"dsigma_{i + 1}" for i in range(n))
    return LinearModel(A, Bm, -ss, 1.0 - ss, states, inputs,
                       "seed 002 eqs. (20)-(22): x = [dp_z phi theta psi v_z w_x w_y w_z dT_1..dT_n], "
                       "u = dsigma; p_z, v_z positive down")


def thrust_model(B_f: np.ndarray, mass_kg: float, inertia_diag: Sequence[float],
                 t_max: float | Sequence[float], f_ss: Sequence[float] | None = None,
                 trim: str = "least_squares") -> LinearModel:
    """The 8-state hover model of Du et al. 2015 with rotor thrusts as inputs.

    Parameters
    ----------
    B_f : array (4, n)
        Seed 002 eq. (17) effectiveness (efficiency factors included).
    mass_kg, inertia_diag :
        As :func:`seed002_model`.
    t_max : float or (n,)
        Maximum thrust of each rotor, N.
    f_ss : (n,), optional
        Hover thrusts; default :func:`nrotor.model.trim.hover_trim` with ``trim``.
    trim : str
        Trim method when ``f_ss`` is not given.

    Returns
    -------
    LinearModel
        States ``[dp_z .. w_z]`` (8), inputs ``dT_i = T_i - T_ss,i`` in
        ``[-T_ss,i, T_max,i - T_ss,i]`` (gravity handled by shifting the box).

    Examples
    --------
    >>> from nrotor.model.allocation import effectiveness_matrix
    >>> from nrotor.model.vehicle import Vehicle
    >>> v = Vehicle.star(4, 0.25, 1.0, [0.01, 0.01, 0.02])
    >>> m = thrust_model(effectiveness_matrix(v, 0.02), 1.0, [0.01, 0.01, 0.02], t_max=6.0)
    >>> m.u_min.round(4).tolist(), m.u_max.round(4).tolist()
    ([-2.4517, -2.4517, -2.4517, -2.4517], [3.5483, 3.5483, 3.5483, 3.5483])
    """
    B = _matrix_bf(B_f)
    n = B.shape[1]
    m, j = _checked_J(mass_kg, inertia_diag)
    tmax = _per_rotor(t_max, n, "t_max", positive=True)
    if f_ss is None:
        from .trim import hover_trim
        fss = hover_trim(B, float(mass_kg) * G0, trim).thrusts_n
    else:
        fss = _per_rotor(f_ss, n, "f_ss")
    if np.any(fss < 0) or np.any(fss > tmax):
        raise InputError("hover thrusts must lie in [0, T_max]: the vehicle cannot hover",
                         field="f_ss", value=fss.tolist())
    A = np.zeros((8, 8))
    A[0:4, 4:8] = np.eye(4)
    Bm = np.zeros((8, n))
    Bm[4:8, :] = input_map(B, m, j)
    return LinearModel(A, Bm, -fss, tmax - fss, BASE_STATES, tuple(f"dT_{i + 1}" for i in range(n)),
                       "Du et al. 2015 8-state model: inputs dT = T - T_ss in [-T_ss, T_max - T_ss]; "
                       "p_z, v_z positive down")


# ----------------------------------------------------------------------------- from a vehicle file
def _vehicle_propulsion(vehicle, trim: str):
    """Shared steps: components, density, B_f with k_mu = c_M/c_T, hover trim."""
    from .allocation import effectiveness_matrix
    from .components import Propulsor, components_from_vehicle
    from .trim import hover_trim
    for key in ("propeller", "motor", "battery"):
        if not vehicle.has_section(key):
            raise InputError("required table is missing (the seed 002 model needs the propeller, motor "
                             "and battery)", file=vehicle.source, field=key)
    c = components_from_vehicle(vehicle)
    prop = Propulsor(c["propeller"], c["motor"], c["esc"], battery_voltage_v=c["battery"].voltage_v)
    rho = c["atmosphere"].density_kg_per_m3
    n = vehicle.n_rotors
    weight = vehicle.mass_kg * G0
    op = prop.steady_state(weight / n, rho)
    k_mu = float(np.asarray(op.c_m) / np.asarray(op.c_t))
    B_f = effectiveness_matrix(vehicle, k_mu)
    f_ss = hover_trim(B_f, weight, trim,
                      thrust_at_throttle=lambda s: np.full(n, float(prop.thrust_at_throttle(s, rho)))
                      ).thrusts_n
    return prop, rho, B_f, f_ss


def seed002_model_from_vehicle(vehicle, trim: str = "least_squares") -> LinearModel:
    """Seed 002 eqs. (20)-(22) built from a vehicle file's components.

    Steps (Algorithm 1, steps 4-5 of seed 002): ``c_T, c_M`` from the propeller
    model at the air density of ``[environment]`` (seed 002 uses 1.293 kg/m^3:
    set ``density_kg_per_m3 = 1.293`` to reproduce it), ``k_mu = c_M / c_T``
    (eq. (19), at the equal-share hover speed), ``B_f`` (eq. (17)), the hover
    thrusts ``f_ss`` (eq. (6), :func:`nrotor.model.trim.hover_trim` with ``trim``),
    and for each rotor the steady state (eqs. (11), (16)) and linearisation
    (eq. (15)) of the propulsor (A1) (:class:`nrotor.model.components.Propulsor`;
    ``J_i`` = motor rotor + propeller inertia).  All rotors use the file's one
    propeller/motor/ESC.

    Raises
    ------
    InputError
        A missing component table, no hover trim, or a hover throttle above 1.
    """
    prop, rho, B_f, f_ss = _vehicle_propulsion(vehicle, trim)
    lin = prop.linearise(f_ss, rho)
    sigma = np.asarray(lin.throttle, dtype=float)
    if np.any(sigma > 1.0):
        raise InputError(f"cannot hover: the seed 002 propulsor (A2) needs throttle {sigma.max():.3f} > 1",
                         file=vehicle.source, field="mass")
    I = vehicle.inertia_kg_m2
    return seed002_model(B_f, vehicle.mass_kg, np.diag(I), lin.a_f, lin.b_sigma, sigma)


def thrust_model_from_vehicle(vehicle, trim: str = "least_squares") -> LinearModel:
    """The 8-state thrust model with ``T_max`` = the (A1) steady thrust at full throttle."""
    prop, rho, B_f, f_ss = _vehicle_propulsion(vehicle, trim)
    t_max = float(prop.thrust_at_throttle(1.0, rho))
    if np.any(f_ss > t_max):
        raise InputError(f"cannot hover: hover thrust {f_ss.max():.4g} N > full-throttle thrust "
                         f"{t_max:.4g} N", file=vehicle.source, field="mass")
    return thrust_model(B_f, vehicle.mass_kg, np.diag(vehicle.inertia_kg_m2), t_max, f_ss)


def linear_model(vehicle, kind: str = "seed002", trim: str = "least_squares") -> LinearModel:
    """The linear model of a vehicle about hover: seed 002 eqs. (20)-(22) or the thrust-input form.

    Parameters
    ----------
    vehicle : Vehicle
        With propeller, motor and battery (the propulsor parameters of seed 002 eq. (15)).
    kind : {"seed002", "thrust"}
        ``"seed002"``: :func:`seed002_model_from_vehicle` (throttle inputs, thrust states);
        ``"thrust"``: :func:`thrust_model_from_vehicle` (rotor thrusts as inputs, 8 states).
    trim : str
        Hover trim method (:data:`nrotor.model.trim.TRIM_METHODS`).

    Returns
    -------
    LinearModel
    """
    if kind == "seed002":
        return seed002_model_from_vehicle(vehicle, trim)
    if kind == "thrust":
        return thrust_model_from_vehicle(vehicle, trim)
    raise InputError("must be 'seed002' or 'thrust'", field="kind", value=kind)
