"""Cascaded SISO attitude controllers of seed 000 §4 (eqs. (26)-(28), Table 2).

Loop structure (our reading of the seed's closed-loop transfer functions;
``D``, ``I`` are the Table 2 blocks, ``P`` the gains, all at 487 Hz):

* **roll/pitch rate, PD, eq. (26)** ``G = K_p LM / (1 + K_p LM K_D H)``: the
  D block sits in the *feedback* path on the filtered gyro rate ``w~``::

      U_phi = P_rate * (w_sp - D_rate(w~))

* **roll/pitch angle, PID, eq. (27)** ``G = K_I K_p G_vel / s H / (1 + K_D K_I
  K_p G_vel / s H)``: D on the estimated angle in the feedback path, I and P
  on the error, the output is the rate set-point of the inner loop::

      w_sp = s_ar * P_ang * I_ang(phi_ref - D_ang(phi^))

* **yaw rate, PID, eq. (28)**::

      U_psi = P_yaw * I_yaw(r_ref - D_yaw(r~))

Every Table 2 D block has unit DC gain, so "D in the feedback path" is a lead
filter on the measurement (measurement plus filtered derivative); at steady
state the loops regulate the measured signal itself to the set-point.

``s_ar`` (``angle_output_scale``, default 1) converts the angle controller's
output to the rate loop's set-point units.  Seed 000 does not state the units
of Table 2; with ``s_ar = 1`` the angle loop gain ``2.114 /s`` bounds the
angle-loop crossover near 2 rad/s for *any* arrangement of the blocks (the D
lead adds at most its high-frequency gain 10 above its zero at 11 rad/s), so
the seed's 0.196 s angle rise time cannot be reached.  The scale is therefore
one of the quantities identified from the seed's angle step
(:mod:`nrotor.analysis.identify`, ``docs/control_seed000.md``).

The ``[control]`` table of a vehicle file
-----------------------------------------
::

    [control]
    preset = "seed000_table2"   # optional starting point (the only preset); loops below override it
    sample_rate_hz = 487        # controller rate (default 487, seed 000 §5)
    angle_output_scale = 1.0    # s_ar above (default 1)

    [control.roll_rate]         # also pitch_rate, yaw_rate, roll_angle, pitch_angle
    p = 0.447                   # proportional gain P
    i = 0.9979                  # a of I(z) = (1 - a z^-1)/(1 - z^-1); 1 (default) = no integral
    d = [10.0, 9.72, 0.72]      # [b0, b1, c] of D(z) = (b0 - b1 z^-1)/(1 - c z^-1); default [1, 0, 0] = no D

Without a preset every loop must give ``p``.  Coefficients are dimensionless
numbers in the seed's (unstated) command units.

Examples
--------
>>> c = CascadeConfig.seed000_table2()
>>> c.loop("roll_rate").p, c.loop("yaw_rate").i
(0.447, 0.846)
>>> round(c.loop("roll_angle").integral_gain_per_s(c.dt), 4)   # (1 - a) / dt
1.0227
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np
from numba import njit

from ..io.errors import InputError
from ..io.fields import Section
from . import discrete as _discrete
from .discrete import (SAMPLE_RATE_HZ, DiscreteTF, derivative_block, fo_step, gain_block, integral_block,
                       refresh_numba_cache)

_discrete_file = _discrete.__file__

__all__ = ["LOOPS", "LoopGains", "CascadeConfig", "CascadeController", "cascade_step",
           "ROLL_RATE", "PITCH_RATE", "YAW_RATE", "ROLL_ANGLE", "PITCH_ANGLE"]

#: loop names, in the order of the packed arrays
LOOPS = ("roll_rate", "pitch_rate", "yaw_rate", "roll_angle", "pitch_angle")
ROLL_RATE, PITCH_RATE, YAW_RATE, ROLL_ANGLE, PITCH_ANGLE = range(5)
PRESETS = ("seed000_table2",)


@dataclass(frozen=True)
class LoopGains:
    """One loop's Table 2 row.

    Attributes
    ----------
    p : float
        Proportional gain ``P``.
    i : float
        ``a`` of ``I(z) = (1 - a z^-1)/(1 - z^-1)``; ``a = 1`` gives ``I = 1``.
    d : tuple of float
        ``(b0, b1, c)`` of ``D(z) = (b0 - b1 z^-1)/(1 - c z^-1)``; ``(1, 0, 0)`` gives ``D = 1``.
    """

    p: float
    i: float = 1.0
    d: tuple = (1.0, 0.0, 0.0)

    def blocks(self, dt: float, name: str = "loop") -> tuple[DiscreteTF, DiscreteTF, DiscreteTF]:
        """``(P, I, D)`` as :class:`~nrotor.control.discrete.DiscreteTF`."""
        return (gain_block(self.p, dt, f"{name}.p"), integral_block(self.i, dt, f"{name}.i"),
                derivative_block(*self.d, dt=dt, name=f"{name}.d"))

    def integral_gain_per_s(self, dt: float) -> float:
        """Continuous-equivalent integral gain of ``I(z)``: ``(1 - a) / dt`` (1/s)."""
        return (1.0 - self.i) / dt

    def to_dict(self) -> dict:
        return {"p": float(self.p), "i": float(self.i), "d": [float(x) for x in self.d]}


_TABLE2 = {
    "roll_rate": LoopGains(0.447, 1.0, (10.0, 9.72, 0.72)),
    "pitch_rate": LoopGains(0.447, 1.0, (10.0, 9.72, 0.72)),
    "yaw_rate": LoopGains(4.467, 0.846, (10.0, 9.02, 0.02)),
    "roll_angle": LoopGains(2.114, 0.9979, (10.0, 9.777, 0.777)),
    "pitch_angle": LoopGains(2.114, 0.9979, (10.0, 9.777, 0.777)),
}


@dataclass(frozen=True)
class CascadeConfig:
    """Gains of the five loops, the controller rate and the angle-to-rate scale."""

    loops: dict
    sample_rate_hz: float = SAMPLE_RATE_HZ
    angle_output_scale: float = 1.0
    preset: str | None = None

    @property
    def dt(self) -> float:
        return 1.0 / self.sample_rate_hz

    def loop(self, name: str) -> LoopGains:
        return self.loops[name]

    def with_loop(self, name: str, gains: LoopGains) -> "CascadeConfig":
        loops = dict(self.loops)
        loops[name] = gains
        return replace(self, loops=loops)

    @classmethod
    def seed000_table2(cls, angle_output_scale: float = 1.0) -> "CascadeConfig":
        """Seed 000 Table 2, exactly as printed (sample time 1/487 s)."""
        return cls(dict(_TABLE2), SAMPLE_RATE_HZ, angle_output_scale, "seed000_table2")

    @classmethod
    def from_section(cls, s: Section) -> "CascadeConfig":
        """Read the ``[control]`` table (schema in the module docstring)."""
        s.reject_unknown(("preset", "sample_rate", "angle_output_scale") + LOOPS)
        preset = s.string("preset", None, choices=PRESETS)
        rate = s.quantity("sample_rate", "frequency", SAMPLE_RATE_HZ, positive=True)
        scale = s.number("angle_output_scale", 1.0, positive=True)
        base = dict(_TABLE2) if preset else {}
        loops = {}
        for name in LOOPS:
            ls = s.sub(name)
            ls.reject_unknown(("p", "i", "d"))
            old = base.get(name)
            if old is None and not ls.has("p"):
                raise ls.error("p", "required field is missing (or set control.preset)")
            p = ls.number("p", old.p if old else None, nonnegative=True)
            i = ls.number("i", old.i if old else 1.0, minimum=-1.0, maximum=1.0)
            d = ls.vector("d", 3, list(old.d) if old else [1.0, 0.0, 0.0])
            if abs(d[2]) >= 1:
                raise ls.error("d", "pole c of D(z) = (b0 - b1 z^-1)/(1 - c z^-1) must satisfy |c| < 1", d)
            if d[0] == d[1] and d[2] != 1:
                raise ls.error("d", "D(z) with b0 = b1 has zero DC gain: the loop would not regulate", d)
            loops[name] = LoopGains(p, i, tuple(d))
        return cls(loops, rate, scale, preset)

    @classmethod
    def from_vehicle(cls, vehicle) -> "CascadeConfig":
        """The vehicle's ``[control]`` table (Table 2 if the table is absent)."""
        if not vehicle.has_section("control"):
            return cls.seed000_table2()
        return cls.from_section(vehicle.section("control"))

    def packed(self) -> tuple[np.ndarray, np.ndarray, float]:
        """Arrays for :func:`cascade_step`: gains (5,), coefficients (5, 2, 3) [I, D], scale."""
        gains = np.array([self.loops[n].p for n in LOOPS])
        coef = np.zeros((5, 2, 3))
        for k, n in enumerate(LOOPS):
            _, i_blk, d_blk = self.loops[n].blocks(self.dt, n)
            coef[k, 0] = i_blk.packed()
            coef[k, 1] = d_blk.packed()
        return gains, coef, float(self.angle_output_scale)

    def to_dict(self) -> dict:
        return {"preset": self.preset, "sample_rate_hz": float(self.sample_rate_hz),
                "angle_output_scale": float(self.angle_output_scale),
                "loops": {n: self.loops[n].to_dict() for n in LOOPS}}


@njit(cache=True)
def cascade_step(gains, coef, scale, state, ref, meas, angle_closed):
    """One 487 Hz tick of the five loops (jitted).

    Parameters
    ----------
    gains, coef, scale
        From :meth:`CascadeConfig.packed`.
    state : ndarray (5, 2)
        Filter states ``[I, D]`` per loop (updated in place).
    ref : ndarray (5,)
        Set-points ``[roll_rate, pitch_rate, yaw_rate, roll_angle, pitch_angle]``
        (rad/s, rad); the roll/pitch rate entries are used only where the angle
        loop is open.
    meas : ndarray (5,)
        Measurements ``[p~, q~, r~, phi^, theta^]``: filtered body rates (rad/s)
        and estimated roll/pitch angles (rad).
    angle_closed : ndarray (2,) of bool
        Whether the roll / pitch angle loop is closed.

    Returns
    -------
    out : ndarray (5,)
        ``[U_phi, U_theta, U_psi, w_sp_roll, w_sp_pitch]``.
    """
    out = np.zeros(5)
    for ax in range(2):
        la = 3 + ax
        dm = fo_step(coef[la, 1], state[la, 1:2], meas[la])
        e = ref[la] - dm
        ie = fo_step(coef[la, 0], state[la, 0:1], e)
        if angle_closed[ax]:
            wsp = scale * gains[la] * ie
        else:
            wsp = ref[ax]
        out[3 + ax] = wsp
        dr = fo_step(coef[ax, 1], state[ax, 1:2], meas[ax])
        ir = fo_step(coef[ax, 0], state[ax, 0:1], wsp - dr)
        out[ax] = gains[ax] * ir
    dy = fo_step(coef[2, 1], state[2, 1:2], meas[2])
    iy = fo_step(coef[2, 0], state[2, 0:1], ref[2] - dy)
    out[2] = gains[2] * iy
    return out


refresh_numba_cache(cascade_step, [__file__, _discrete_file])


@dataclass
class CascadeController:
    """Plain-Python cascade with :class:`DiscreteTF` blocks (same equations as :func:`cascade_step`).

    Used for tests and for stepping a controller by hand; the simulation runs
    the jitted :func:`cascade_step`.
    """

    config: CascadeConfig
    angle_closed: tuple = (True, True)
    _blocks: dict = field(init=False, repr=False)

    def __post_init__(self):
        self._blocks = {n: self.config.loop(n).blocks(self.config.dt, n) for n in LOOPS}

    def update(self, ref, meas) -> np.ndarray:
        """One tick; arguments and result as :func:`cascade_step`."""
        out = np.zeros(5)
        for ax in range(2):
            rate_name, ang_name = LOOPS[ax], LOOPS[3 + ax]
            p_a, i_a, d_a = self._blocks[ang_name]
            e = ref[3 + ax] - d_a.step(meas[3 + ax])
            ie = i_a.step(e)
            wsp = self.config.angle_output_scale * p_a.step(ie) if self.angle_closed[ax] else ref[ax]
            out[3 + ax] = wsp
            p_r, i_r, d_r = self._blocks[rate_name]
            out[ax] = p_r.step(i_r.step(wsp - d_r.step(meas[ax])))
        p_y, i_y, d_y = self._blocks["yaw_rate"]
        out[2] = p_y.step(i_y.step(ref[2] - d_y.step(meas[2])))
        return out
