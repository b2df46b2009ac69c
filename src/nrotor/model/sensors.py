"""Sensor block of seed 000 (Fig. 2): gyro low-pass ``H_vel`` and complementary angle filter ``H_ang``.

Both run at the control rate (487 Hz in the seed; ``dt = 1/487`` s).

Gyro low-pass ``H_vel``
    First-order IIR ``y_k = y_{k-1} + alpha (x_k - y_{k-1})``, i.e.
    ``H(z) = alpha / (1 - (1 - alpha) z^-1)``.  ``alpha`` is chosen so that the
    *discrete* filter is exactly 3 dB down at the cutoff ``f_c``
    (:func:`lpf_alpha`): with ``c = cos(2 pi f_c dt)``,
    ``alpha = c - 1 + sqrt(c^2 - 4 c + 3)``.  The continuous counterpart is
    ``1 / (s / (2 pi f_c) + 1)``.  Default cutoff 40 Hz (assumed: the seed does
    not give one; 40 Hz is well above the ~1-3 Hz attitude bandwidth and well below
    the 243.5 Hz Nyquist rate).

Complementary filter ``H_ang``
    ``a_k = k (a_{k-1} + dt r_k) + (1 - k) a_acc,k`` with gyro rate ``r`` and
    accelerometer angle ``a_acc``; ``k = tau / (tau + dt)``.  From the rate it is
    ``k dt / (1 - k z^-1)``, from the accelerometer angle ``(1 - k) / (1 - k z^-1)``;
    continuous limits ``tau / (tau s + 1)`` and ``1 / (tau s + 1)``.  The two
    paths are complementary: for a true angle ``theta`` with ``r = d theta / dt``
    and ``a_acc = theta``, the estimate is ``theta``.  A constant gyro bias ``b``
    gives a steady angle error ``tau b`` (instead of the ramp ``b t`` of pure
    integration).  Default ``tau = 0.5`` s (assumed).

Noise (optional) is Gaussian, drawn from a seeded :class:`numpy.random.Generator`,
plus a constant bias; the jitted step functions take the measured values, so a
jitted loop draws its noise beforehand (:meth:`GyroFilter.noise`).

Examples
--------
>>> round(lpf_alpha(40.0, 1 / 487), 4)
0.3965
>>> f = GyroFilter(cutoff_hz=40.0)
>>> [round(f.step(1.0), 4) for _ in range(3)]       # step response: 1 - (1 - alpha)^k
[0.3965, 0.6358, 0.7802]
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import control
import numpy as np
from numba import njit

from ..io.errors import InputError
from ..io.fields import Section

__all__ = [
    "SEED_SAMPLE_RATE_HZ", "lpf_alpha", "complementary_gain", "gyro_lpf_step", "complementary_step",
    "accel_angles", "gyro_tf", "complementary_tf", "angle_estimate_tf", "GyroFilter", "ComplementaryFilter",
    "SensorConfig",
]

SEED_SAMPLE_RATE_HZ = 487.0   #: seed 000 §5: all controllers discrete at 1/487 s
DEFAULT_GYRO_CUTOFF_HZ = 40.0
DEFAULT_COMPLEMENTARY_TAU_S = 0.5


def _check_rate(cutoff_hz, dt):
    if not (isinstance(dt, (int, float)) and math.isfinite(dt) and dt > 0):
        raise InputError("sample time must be > 0 s", field="dt", value=dt)
    if not (isinstance(cutoff_hz, (int, float)) and math.isfinite(cutoff_hz) and cutoff_hz > 0):
        raise InputError("cutoff must be > 0 Hz", field="cutoff_hz", value=cutoff_hz)
    if cutoff_hz >= 0.5 / dt:
        raise InputError(f"cutoff must be below the Nyquist frequency {0.5 / dt:g} Hz", field="cutoff_hz",
                         value=cutoff_hz)


def lpf_alpha(cutoff_hz: float, dt: float) -> float:
    """Smoothing factor of the first-order IIR with its -3 dB point exactly at ``cutoff_hz``.

    Solves ``|alpha / (1 - (1 - alpha) e^{-j w dt})|^2 = 1/2`` at ``w = 2 pi f_c``:
    ``alpha = c - 1 + sqrt(c^2 - 4 c + 3)`` with ``c = cos(w dt)``.
    """
    _check_rate(cutoff_hz, dt)
    c = math.cos(2.0 * math.pi * cutoff_hz * dt)
    return c - 1.0 + math.sqrt(c * c - 4.0 * c + 3.0)


def complementary_gain(time_constant_s: float, dt: float) -> float:
    """``k = tau / (tau + dt)`` of the complementary filter."""
    if not (math.isfinite(time_constant_s) and time_constant_s > 0):
        raise InputError("time constant must be > 0 s", field="time_constant_s", value=time_constant_s)
    if not (math.isfinite(dt) and dt > 0):
        raise InputError("sample time must be > 0 s", field="dt", value=dt)
    return time_constant_s / (time_constant_s + dt)


@njit(cache=True)
def gyro_lpf_step(y_prev, x, alpha):
    """One step of ``H_vel``: ``y = y_prev + alpha (x - y_prev)`` (scalars or arrays)."""
    return y_prev + alpha * (x - y_prev)


@njit(cache=True)
def complementary_step(angle_prev, rate, accel_angle, dt, k):
    """One step of ``H_ang``: ``k (angle_prev + rate dt) + (1 - k) accel_angle``."""
    return k * (angle_prev + rate * dt) + (1.0 - k) * accel_angle


@njit(cache=True)
def accel_angles(f_b):
    """Roll and pitch (rad) from a body-frame specific force ``f_b`` (m/s^2) at rest or in steady flight.

    The accelerometer reads ``f_b = R^T (a - g e_z)``; at rest this is
    ``g (sin theta, -sin phi cos theta, -cos phi cos theta)``, so
    ``phi = atan2(-f_y, -f_z)`` and ``theta = atan2(f_x, sqrt(f_y^2 + f_z^2))``.
    """
    out = np.empty(2)
    out[0] = math.atan2(-f_b[1], -f_b[2])
    out[1] = math.atan2(f_b[0], math.sqrt(f_b[1] ** 2 + f_b[2] ** 2))
    return out


# ----------------------------------------------------------------------------- transfer functions
def gyro_tf(cutoff_hz: float = DEFAULT_GYRO_CUTOFF_HZ, dt: float | None = None) -> control.TransferFunction:
    """``H_vel``: ``1/(s/w_c + 1)`` (``dt=None``) or ``alpha/(1 - (1-alpha) z^-1)`` with sample time ``dt``.

    Examples
    --------
    >>> h = gyro_tf(40.0, 1 / 487)
    >>> round(abs(complex(h(np.exp(2j * np.pi * 40.0 / 487)))) ** 2, 6)   # -3 dB at the cutoff
    0.5
    """
    if dt is None:
        _check_rate(cutoff_hz, 1e-12)
        wc = 2.0 * math.pi * cutoff_hz
        return control.tf([wc], [1.0, wc])
    a = lpf_alpha(cutoff_hz, dt)
    return control.tf([a, 0.0], [1.0, -(1.0 - a)], dt)


def complementary_tf(time_constant_s: float = DEFAULT_COMPLEMENTARY_TAU_S,
                     dt: float | None = None) -> control.TransferFunction:
    """``H_ang`` as a 1 x 2 transfer function from ``[gyro rate, accelerometer angle]`` to the estimate.

    Continuous (``dt=None``): ``[tau/(tau s + 1), 1/(tau s + 1)]``; discrete:
    ``[k dt z/(z - k), (1 - k) z/(z - k)]`` with ``k = tau/(tau + dt)``.
    """
    if dt is None:
        complementary_gain(time_constant_s, 1.0)      # raises InputError for a bad tau
        tau = time_constant_s
        return control.tf([[[tau], [1.0]]], [[[tau, 1.0], [tau, 1.0]]])
    k = complementary_gain(time_constant_s, dt)
    return control.tf([[[k * dt, 0.0], [1.0 - k, 0.0]]], [[[1.0, -k], [1.0, -k]]], dt)


def angle_estimate_tf(time_constant_s: float = DEFAULT_COMPLEMENTARY_TAU_S,
                      cutoff_hz: float | None = DEFAULT_GYRO_CUTOFF_HZ,
                      dt: float | None = None) -> control.TransferFunction:
    """SISO ``H_ang`` from the true angle to its estimate, for loop analysis.

    The gyro path sees the angle's derivative through ``H_vel`` (``cutoff_hz=None``: an
    ideal gyro), the accelerometer path sees the angle itself.  Continuous:
    ``H = H_vel(s) tau s / (tau s + 1) + 1 / (tau s + 1)``; discrete: the derivative is the
    backward difference ``(1 - z^-1)/dt``.  ``H(0) = 1``; with an ideal gyro ``H = 1``.
    """
    c = complementary_tf(time_constant_s, dt)
    h_rate, h_acc = c[0, 0], c[0, 1]
    if dt is None:
        deriv = control.tf([1.0, 0.0], [1.0])
        hv = gyro_tf(cutoff_hz) if cutoff_hz is not None else control.tf([1.0], [1.0])
    else:
        deriv = control.tf([1.0, -1.0], [dt, 0.0], dt)
        hv = gyro_tf(cutoff_hz, dt) if cutoff_hz is not None else control.tf([1.0], [1.0], dt)
    return control.minreal(h_rate * hv * deriv + h_acc, verbose=False)


# ----------------------------------------------------------------------------- classes
def _rng(seed):
    return np.random.default_rng(seed)


@dataclass
class GyroFilter:
    """Gyro with optional bias and seeded white noise, followed by ``H_vel``.

    ``step(true_rate)`` returns the filtered measurement; arrays (one axis per entry) work too.
    """

    cutoff_hz: float = DEFAULT_GYRO_CUTOFF_HZ
    sample_rate_hz: float = SEED_SAMPLE_RATE_HZ
    noise_std: float = 0.0
    bias: float = 0.0
    seed: int | None = None
    y: object = 0.0
    _rng: np.random.Generator = field(init=False, repr=False)

    def __post_init__(self):
        if not (math.isfinite(self.sample_rate_hz) and self.sample_rate_hz > 0):
            raise InputError("must be > 0 Hz", field="sample_rate_hz", value=self.sample_rate_hz)
        if not (math.isfinite(self.noise_std) and self.noise_std >= 0):
            raise InputError("must be >= 0", field="noise_std", value=self.noise_std)
        if not math.isfinite(self.bias):
            raise InputError("must be finite", field="bias", value=self.bias)
        self.alpha = lpf_alpha(self.cutoff_hz, self.dt)
        self._rng = _rng(self.seed)

    @property
    def dt(self) -> float:
        return 1.0 / self.sample_rate_hz

    def noise(self, size=None) -> np.ndarray:
        """Measurement error draws (bias + noise) for a jitted loop, from the seeded generator."""
        if self.noise_std == 0.0:
            return self.bias + np.zeros(size if size is not None else ())
        return self.bias + self.noise_std * self._rng.standard_normal(size)

    def step(self, true_rate):
        """Measure (true + bias + noise) and filter one sample."""
        shape = np.shape(true_rate)
        meas = np.asarray(true_rate, dtype=float) + self.noise(shape if shape else None)
        self.y = gyro_lpf_step(np.asarray(self.y, dtype=float), meas, self.alpha)
        return float(self.y) if np.ndim(self.y) == 0 else self.y

    def filter(self, signal) -> np.ndarray:
        """Filter a whole sequence (first axis = time) from the current state."""
        s = np.asarray(signal, dtype=float)
        out = np.empty_like(s)
        for k in range(s.shape[0]):
            out[k] = self.step(s[k])
        return out


@dataclass
class ComplementaryFilter:
    """Angle estimate from gyro rate and accelerometer angle (``H_ang``), with optional accelerometer noise."""

    time_constant_s: float = DEFAULT_COMPLEMENTARY_TAU_S
    sample_rate_hz: float = SEED_SAMPLE_RATE_HZ
    accel_noise_std: float = 0.0
    seed: int | None = None
    angle: object = 0.0
    _rng: np.random.Generator = field(init=False, repr=False)

    def __post_init__(self):
        if not (math.isfinite(self.sample_rate_hz) and self.sample_rate_hz > 0):
            raise InputError("must be > 0 Hz", field="sample_rate_hz", value=self.sample_rate_hz)
        if not (math.isfinite(self.accel_noise_std) and self.accel_noise_std >= 0):
            raise InputError("must be >= 0", field="accel_noise_std", value=self.accel_noise_std)
        self.k = complementary_gain(self.time_constant_s, self.dt)
        self._rng = _rng(self.seed)

    @property
    def dt(self) -> float:
        return 1.0 / self.sample_rate_hz

    def step(self, rate, accel_angle):
        """One update from the (already measured) gyro rate and the accelerometer angle."""
        shape = np.shape(accel_angle)
        acc = np.asarray(accel_angle, dtype=float)
        if self.accel_noise_std > 0:
            acc = acc + self.accel_noise_std * self._rng.standard_normal(shape if shape else None)
        self.angle = complementary_step(np.asarray(self.angle, dtype=float), np.asarray(rate, dtype=float),
                                        acc, self.dt, self.k)
        return float(self.angle) if np.ndim(self.angle) == 0 else self.angle

    def run(self, rates, accel_angles_seq) -> np.ndarray:
        """Run over sequences (first axis = time)."""
        r = np.asarray(rates, dtype=float)
        a = np.asarray(accel_angles_seq, dtype=float)
        out = np.empty(np.broadcast(r, a).shape)
        for k in range(out.shape[0]):
            out[k] = self.step(r[k], a[k])
        return out


@dataclass(frozen=True)
class SensorConfig:
    """The ``[sensors]`` table of a vehicle file (all optional).

    Fields: ``sample_rate_hz`` (487), ``gyro_cutoff_hz`` (40), ``complementary_time_constant_s``
    (0.5), ``gyro_noise_std_rad_per_s`` (0), ``gyro_bias_rad_per_s`` (0),
    ``accel_angle_noise_std_rad`` (0), ``seed`` (none: fresh entropy; give an integer for
    reproducible noise).
    """

    sample_rate_hz: float = SEED_SAMPLE_RATE_HZ
    gyro_cutoff_hz: float = DEFAULT_GYRO_CUTOFF_HZ
    complementary_time_constant_s: float = DEFAULT_COMPLEMENTARY_TAU_S
    gyro_noise_std_rad_per_s: float = 0.0
    gyro_bias_rad_per_s: float = 0.0
    accel_angle_noise_std_rad: float = 0.0
    seed: int | None = None

    @classmethod
    def from_section(cls, s: Section) -> "SensorConfig":
        s.reject_unknown(("sample_rate", "gyro_cutoff", "complementary_time_constant", "gyro_noise_std",
                          "gyro_bias", "accel_angle_noise_std", "seed"))
        rate = s.quantity("sample_rate", "frequency", SEED_SAMPLE_RATE_HZ, positive=True)
        cut = s.quantity("gyro_cutoff", "frequency", DEFAULT_GYRO_CUTOFF_HZ, positive=True)
        if cut >= rate / 2:
            raise s.error("gyro_cutoff_hz", f"must be below the Nyquist frequency {rate / 2:g} Hz", cut)
        seed = s.number("seed", None, integer=True, nonnegative=True)
        return cls(rate, cut,
                   s.quantity("complementary_time_constant", "time", DEFAULT_COMPLEMENTARY_TAU_S, positive=True),
                   s.quantity("gyro_noise_std", "angular_speed", 0.0, nonnegative=True),
                   s.quantity("gyro_bias", "angular_speed", 0.0),
                   s.quantity("accel_angle_noise_std", "angle", 0.0, nonnegative=True),
                   seed)

    @classmethod
    def from_vehicle(cls, vehicle, dt: float | None = None) -> "SensorConfig":
        """The vehicle's ``[sensors]`` table; with ``dt``, run at the controller rate ``1/dt``.

        The filters run at the controller rate: a ``[sensors]`` ``sample_rate_hz`` different from
        ``1/dt`` is an error; without one the table takes ``1/dt``.
        """
        sc = cls.from_section(vehicle.section("sensors"))
        if dt is None:
            return sc
        if not vehicle.section("sensors").has_quantity("sample_rate", "frequency"):
            sc = replace(sc, sample_rate_hz=1.0 / dt)
        if abs(sc.dt - dt) > 1e-12 * dt:
            raise InputError(f"sensors must run at the controller rate {1 / dt:g} Hz", file=vehicle.source,
                             field="sensors.sample_rate_hz", value=sc.sample_rate_hz)
        return sc

    @property
    def dt(self) -> float:
        return 1.0 / self.sample_rate_hz

    @property
    def gyro_alpha(self) -> float:
        return lpf_alpha(self.gyro_cutoff_hz, self.dt)

    @property
    def complementary_k(self) -> float:
        return complementary_gain(self.complementary_time_constant_s, self.dt)

    def gyro_filter(self) -> GyroFilter:
        """A :class:`GyroFilter` with this table's cutoff, rate, noise, bias and seed."""
        return GyroFilter(self.gyro_cutoff_hz, self.sample_rate_hz, self.gyro_noise_std_rad_per_s,
                          self.gyro_bias_rad_per_s, self.seed)

    def complementary_filter(self) -> ComplementaryFilter:
        """A :class:`ComplementaryFilter` with this table's time constant, rate, noise and seed."""
        seed = None if self.seed is None else self.seed + 1   # independent stream from the gyro's
        return ComplementaryFilter(self.complementary_time_constant_s, self.sample_rate_hz,
                                   self.accel_angle_noise_std_rad, seed)

    def to_dict(self) -> dict:
        return dict(self.__dict__)
