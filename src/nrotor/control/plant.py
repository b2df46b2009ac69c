"""Linearised attitude model (seed 000 eqs. (23)-(25)) and the loop transfer functions.

Around hover (all rotors at ``Omega_h``, ``sum c_T Omega_h^2 = m g``) a change
``dU`` of one attitude command moves each rotor command by ``D[i, axis] dU``
(distributor, seed 000 eq. (14)), its steady speed by ``g_pwm D[i, axis] dU``
(``C_pwm`` map) and, through the rotor lag ``1/(tau s + 1)`` (eq. (15)), its
thrust by ``2 c_T Omega_h`` per rad/s.  With the effectiveness matrix ``B_f``
(seed 002 eq. (17): arms and ``k_mu = c_Q / c_T``) the body moments are:

* roll (eq. (23)):  ``p(s) / U_phi(s) = b_phi / (I_x s (tau s + 1))``,
  ``b_phi = sum_i B_f[1, i] e_i 2 c_T Omega_h g_pwm D[i, 1]``;
* pitch (eq. (24)): the same with row/column 2 and ``I_y``;
* yaw (eq. (25)):   ``r(s) / U_psi(s) = (b_psi + j_psi s) / (I_z s (tau s + 1))``
  with ``b_psi`` from the drag-torque row ``w_i k_mu`` and the rotor-inertia
  reaction ``j_psi = sum_i w_i J_r g_pwm D[i, 3]`` (the seed's ``J_r Omega_r s``
  term; spinning a rotor up turns the body the same way its drag torque does).

For a star with the eq. (14) distributor this is ``b_phi = (n/2) l 2 c_T
Omega_h g_pwm`` (``sum sin^2 = n/2``), ``b_psi = n 2 c_Q Omega_h g_pwm`` and
``j_psi = n J_r g_pwm``, for any even ``n``.  Seed 000 eq. (19) writes the yaw
moment as ``C_QT l sum T``; we use the reaction torque ``Q = C_QT T`` of each
rotor (the physical moment, consistent with the nonlinear models; the extra
``l`` of eq. (19) is dimensionally a misprint).

The continuous plants are sampled with a zero-order hold at the controller
rate (exact for a command held over each 1/487 s tick, as the simulation
does), and closed with the discrete controllers of :mod:`.cascade` and the
discrete sensor filters (``H_vel`` gyro low-pass, ``H_ang`` complementary
filter), following eqs. (26)-(28).  Loop gains are broken at the plant input.

Examples
--------
>>> import control
>>> lp = LinearPlant(b=(1.0, 1.0, 0.5), j_yaw=0.0, inertia=(0.01, 0.01, 0.02), tau=0.05,
...                  dt=1 / 487, omega_hover=370.0)
>>> tf = lp.rate_tf("roll", discrete=False)
>>> [float(c) for c in tf.den[0][0]]          # I_x tau s^2 + I_x s
[0.0005, 0.01, 0.0]
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import control
import numpy as np

from ..model.allocation import effectiveness_matrix, general_distributor, star_distributor
from ..io.errors import InputError
from ..model.dynamics import PlantParams
from .cascade import LOOPS, CascadeConfig

__all__ = ["LinearPlant", "linear_plant", "vehicle_distributor", "LoopTF", "loop_tfs"]

_AX = {"roll": 0, "pitch": 1, "yaw": 2}


def vehicle_distributor(vehicle, k_mu_m: float | None = None) -> np.ndarray:
    """Distributor for a vehicle: seed 000 eq. (14) for a star, pseudo-inverse otherwise.

    The pseudo-inverse of ``B_f`` (``nrotor.model.allocation.general_distributor``) is
    rescaled column by column so that on a star it equals eq. (14) (columns
    ``1/n``, ``2/(n l)``, ``2/(n l)``, ``1/(n k_mu)`` undone), keeping Table 2
    gains meaningful for other layouts.
    """
    if vehicle.layout == "star":
        return star_distributor(vehicle.n_rotors)
    if k_mu_m is None:
        raise InputError("a non-star layout needs k_mu to build its distributor", field="frame.layout",
                         value=vehicle.layout)
    D = general_distributor(effectiveness_matrix(vehicle, k_mu_m))
    n = vehicle.n_rotors
    l_arm = vehicle.arm_length_m
    return D * np.array([n, n * l_arm / 2.0, n * l_arm / 2.0, n * k_mu_m])


@dataclass(frozen=True)
class LinearPlant:
    """Linearised rotational dynamics around hover, seed 000 eqs. (23)-(25).

    Attributes
    ----------
    b : (float, float, float)
        Moment per unit command ``dM / dU`` for roll, pitch, yaw (steady rotor speed), N m.
    j_yaw : float
        Yaw moment per unit command rate from the rotor-inertia reaction, N m s.
    inertia : (float, float, float)
        ``I_x, I_y, I_z``, kg m^2.
    tau : float
        Rotor time constant, s (eq. (15)).
    dt : float
        Controller sample time, s.
    omega_hover : float
        Hover rotor speed, rad/s.
    """

    b: tuple
    j_yaw: float
    inertia: tuple
    tau: float
    dt: float
    omega_hover: float

    def rate_tf(self, axis: str, discrete: bool = True):
        """Body rate per command, ``(b + j s) / (I s (tau s + 1))`` (ZOH-sampled if ``discrete``)."""
        k = _AX[axis]
        j = self.j_yaw if axis == "yaw" else 0.0
        num = [j, self.b[k]] if j else [self.b[k]]
        tf = control.tf(num, [self.inertia[k] * self.tau, self.inertia[k], 0.0])
        return control.sample_system(tf, self.dt, "zoh") if discrete else tf

    def angle_tf(self, axis: str, discrete: bool = True):
        """Angle per command, ``b / (I s^2 (tau s + 1))`` (ZOH-sampled if ``discrete``)."""
        k = _AX[axis]
        tf = control.tf([self.b[k]], [self.inertia[k] * self.tau, self.inertia[k], 0.0, 0.0])
        return control.sample_system(tf, self.dt, "zoh") if discrete else tf

    def rate_angle_ss(self, axis: str):
        """ZOH-sampled state space from the command to ``[body rate, angle]`` (one input, two outputs).

        States: lagged command ``x1`` (``tau x1' = u - x1``), rate ``w`` (``I w' = b x1 + j x1'``)
        and angle (``angle' = w``).
        """
        k = _AX[axis]
        b, inertia, tau = self.b[k], self.inertia[k], self.tau
        j = self.j_yaw if axis == "yaw" else 0.0
        A = np.array([[-1.0 / tau, 0.0, 0.0],
                      [(b - j / tau) / inertia, 0.0, 0.0],
                      [0.0, 1.0, 0.0]])
        B = np.array([[1.0 / tau], [j / (tau * inertia)], [0.0]])
        C = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])
        return control.sample_system(control.ss(A, B, C, np.zeros((2, 1))), self.dt, "zoh")

    def to_dict(self) -> dict:
        return {"b_n_m": list(map(float, self.b)), "j_yaw_n_m_s": float(self.j_yaw),
                "inertia_kg_m2": list(map(float, self.inertia)), "tau_s": float(self.tau),
                "dt_s": float(self.dt), "omega_hover_rad_per_s": float(self.omega_hover)}


def linear_plant(vehicle, rotor_model, dt: float = 1.0 / 487.0) -> LinearPlant:
    """Build :class:`LinearPlant` from a vehicle and its :class:`~nrotor.model.rotor.RotorModel`.

    Uses the distributor of :func:`vehicle_distributor`, the ``C_pwm`` gain,
    ``c_T``, ``c_Q`` at hover, the rotor inertia ``J_r``, the diagonal of the
    inertia tensor and each rotor's efficiency.
    """
    c_t, c_q = rotor_model.dimensional()
    w_h = float(PlantParams.from_vehicle(vehicle, rotor_model).hover_omega()[0])   # the plant's own hover
    k_mu = c_q / c_t
    D = vehicle_distributor(vehicle, k_mu)
    B = effectiveness_matrix(vehicle, k_mu)       # includes the efficiencies
    g = rotor_model.command_gain_rad_per_s        # C_pwm gain, or 1/(2 c_T w_h) for thrust commands
    dT = 2.0 * c_t * w_h * g                      # thrust per unit command, N
    b = tuple(float(B[1 + k] @ (dT * D[:, 1 + k])) for k in range(3))
    j = float(np.sum(vehicle.spins * vehicle.efficiencies * rotor_model.inertia_kg_m2 * g * D[:, 3]))
    inertia = tuple(float(x) for x in np.diag(vehicle.inertia_kg_m2))
    for k, name in enumerate(("roll", "pitch", "yaw")):
        if not b[k] > 0:
            raise InputError(f"the distributor gives no positive {name} moment per command (b = {b[k]:.3g})",
                             file=vehicle.source, field="frame", value=b[k])
    return LinearPlant(b, j, inertia, float(rotor_model.time_constant_s), float(dt), float(w_h))


@dataclass
class LoopTF:
    """Transfer functions of one loop (discrete, sample time ``dt``).

    Attributes
    ----------
    name : str
    open_loop : control.StateSpace
        Loop gain (rate loops broken at the plant input, angle loops at the rate
        set-point with the rate loop closed); ``open_loop_tf`` as a transfer function.
    closed_loop : control.StateSpace
        Set-point to the true body rate / angle; ``closed_loop_tf`` as a transfer function.
    controller : control.StateSpace
        Forward controller ``s P I(z)`` (error to command / rate set-point).

    Both are one interconnected state space (each block once), so the
    closed-loop poles are exactly those of the loop, with no cancelled
    pole/zero pairs.
    """

    name: str
    open_loop: object
    closed_loop: object
    controller: object

    def margins(self) -> dict:
        """Stability margins of the loop gain (``control.stability_margins``, all crossings).

        Returns the smallest phase margin over the gain crossovers, the gain
        margin for a gain *increase* (smallest over phase crossovers above the
        gain crossover) and, for conditionally stable loops (double integrator
        plus PI in the angle loops), the gain-*reduction* margin below it; dB,
        deg, rad/s; ``None`` where there is no crossing.
        """
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            gm, pm, _, wpc, wgc, _ = control.stability_margins(control.tf(self.open_loop), returnall=True)
        gm, pm, wpc, wgc = (np.atleast_1d(np.asarray(a, dtype=float)) for a in (gm, pm, wpc, wgc))
        ok = np.isfinite(pm) & np.isfinite(wgc)
        if np.any(ok):
            k = int(np.argmin(np.where(ok, pm, np.inf)))
            pm_min, w_gc = float(pm[k]), float(wgc[k])
        else:
            pm_min, w_gc = None, None
        up = [(g, w) for g, w in zip(gm, wpc) if np.isfinite(g) and g > 0 and (w_gc is None or w > w_gc)]
        down = [(g, w) for g, w in zip(gm, wpc) if np.isfinite(g) and g > 0 and w_gc is not None and w < w_gc]
        g_up = min(up) if up else None
        g_dn = max(down) if down else None
        return {"phase_margin_deg": pm_min, "gain_crossover_rad_per_s": w_gc,
                "gain_margin_db": float(20 * np.log10(g_up[0])) if g_up else None,
                "phase_crossover_rad_per_s": float(g_up[1]) if g_up else None,
                "gain_reduction_margin_db": float(-20 * np.log10(g_dn[0])) if g_dn else None}

    def bandwidth_rad_per_s(self) -> float:
        """First frequency where ``|closed_loop|`` falls 3 dB below its DC gain (rad/s)."""
        return closed_loop_bandwidth(self.closed_loop)

    def is_stable(self) -> bool:
        """All closed-loop poles strictly inside the unit circle."""
        return bool(np.all(np.abs(control.poles(self.closed_loop)) < 1.0))

    @property
    def open_loop_tf(self):
        """:attr:`open_loop` as a ``control.TransferFunction``."""
        return control.tf(self.open_loop)

    @property
    def closed_loop_tf(self):
        """:attr:`closed_loop` as a ``control.TransferFunction``."""
        return control.tf(self.closed_loop)

    def to_dict(self) -> dict:
        """Margins, bandwidth and stability (JSON-safe)."""
        bw = self.bandwidth_rad_per_s()
        return {"name": self.name, **self.margins(), "bandwidth_rad_per_s": bw if math.isfinite(bw) else None,
                "stable": self.is_stable()}


def freq_response(sys, w) -> np.ndarray:
    """Complex response of a discrete SISO system at ``z = exp(j w dt)`` (via its transfer function)."""
    tf = control.tf(sys)
    z = np.exp(1j * np.asarray(w, dtype=float) * sys.dt)
    return np.polyval(tf.num[0][0], z) / np.polyval(tf.den[0][0], z)


def closed_loop_bandwidth(sys) -> float:
    """-3 dB bandwidth of a discrete closed loop, by a dense frequency sweep up to Nyquist."""
    dt = sys.dt
    w = np.logspace(-2, math.log10(math.pi / dt * 0.999), 4000)
    mag = np.abs(freq_response(sys, w))
    dc = abs(complex(freq_response(sys, np.array([0.0]))[0]))
    below = np.nonzero(mag < dc / math.sqrt(2.0))[0]
    if below.size == 0:
        return float("nan")
    k = below[0]
    if k == 0:
        return float(w[0])
    # log-linear interpolation between the bracketing samples
    m0, m1 = math.log(mag[k - 1]), math.log(mag[k])
    target = math.log(dc / math.sqrt(2.0))
    f = (target - m0) / (m1 - m0)
    return float(math.exp(math.log(w[k - 1]) + f * (math.log(w[k]) - math.log(w[k - 1]))))


def _blk(tf):
    return tf.to_control()


def loop_tfs(vehicle, rotor_model, controller: CascadeConfig, sensors=None,
             plant: LinearPlant | None = None) -> dict:
    """Open- and closed-loop transfer functions of the five loops (seed 000 eqs. (26)-(28)).

    Parameters
    ----------
    vehicle, rotor_model
        The vehicle and its rotor model (ignored when ``plant`` is given).
    controller : CascadeConfig
    sensors : nrotor.model.sensors.SensorConfig, optional
        Gyro low-pass cutoff and complementary-filter time constant (default:
        the vehicle's ``[sensors]`` table).
    plant : LinearPlant, optional

    Returns
    -------
    dict
        Loop name (``roll_rate`` ... ``pitch_angle``) to :class:`LoopTF`.

    Notes
    -----
    The measured angle is built exactly as the simulation computes it: the
    complementary filter ``[k dt z/(z - k), (1 - k) z/(z - k)]`` fed with the
    filtered gyro ``H_vel`` of the sampled body rate and with the sampled true
    angle (both from the same ZOH plant), not with a numerical derivative.
    """
    from ..model.sensors import complementary_gain, gyro_tf
    dt = controller.dt
    if plant is None:
        plant = linear_plant(vehicle, rotor_model, dt)
    if sensors is None:
        from ..model.sensors import SensorConfig
        sensors = SensorConfig.from_vehicle(vehicle, dt)
    h_vel = gyro_tf(sensors.gyro_cutoff_hz, dt)
    # complementary filter est = k est_prev + k dt rate + (1 - k) angle, i.e. the 1 x 2
    # [k dt z/(z - k), (1 - k) z/(z - k)] of nrotor.model.sensors.complementary_tf, as one state space
    kc = complementary_gain(sensors.complementary_time_constant_s, dt)
    comp_ss = control.ss([[kc]], [[kc * dt, 1.0 - kc]], [[kc]], [[kc * dt, 1.0 - kc]], dt)
    out = {}
    for axis, rate_name, ang_name in (("roll", "roll_rate", "roll_angle"), ("pitch", "pitch_rate", "pitch_angle"),
                                      ("yaw", "yaw_rate", None)):
        P2 = plant.rate_angle_ss(axis)                    # command -> [rate, angle]
        P1 = _rate_only(P2)                               # command -> rate (no angle state)
        p_v, i_v, d_v = (_blk(x) for x in controller.loop(rate_name).blocks(dt, rate_name))
        c_v = control.ss(p_v * i_v)
        h_fb = control.ss(d_v * h_vel)
        L_v = h_fb * P1 * c_v
        out[rate_name] = LoopTF(rate_name, L_v, control.feedback(P1 * c_v, h_fb), c_v)
        if ang_name is None:
            continue
        fb_v = h_fb * control.ss(np.zeros((0, 0)), np.zeros((0, 2)), np.zeros((1, 0)), np.array([[1.0, 0.0]]), dt)
        inner = control.feedback(P2 * c_v, fb_v)          # rate set-point -> [rate, angle], rate loop closed
        # estimated angle from [rate, angle]: complementary filter on the filtered gyro and the true angle
        meas = comp_ss * _diag2(control.ss(h_vel), dt)
        p_a, i_a, d_a = (_blk(x) for x in controller.loop(ang_name).blocks(dt, ang_name))
        c_a = control.ss(controller.angle_output_scale * p_a * i_a)
        fb_a = control.ss(d_a) * meas
        L_a = fb_a * inner * c_a
        cl = control.feedback(inner * c_a, fb_a)          # angle set-point -> [rate, angle]
        out[ang_name] = LoopTF(ang_name, L_a, cl[1, 0], c_a)
    return {n: out[n] for n in LOOPS}


def _rate_only(P2):
    """Drop the angle state (last) of :meth:`LinearPlant.rate_angle_ss`: command -> rate."""
    return control.ss(P2.A[:2, :2], P2.B[:2], P2.C[:1, :2], P2.D[:1], P2.dt)


def _diag2(h, dt):
    """2 x 2 system ``diag(h, 1)``."""
    one = control.ss(np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), np.ones((1, 1)), dt)
    return control.append(h, one)


def _inv_one_plus(L):
    """``1 / (1 + L)`` as a transfer function."""
    return control.feedback(control.tf([1.0], [1.0], L.dt), L)
