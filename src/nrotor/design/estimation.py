"""Estimation rules fitted on the shared FAST-UAV catalogues.

Seed 002 prints only a few rows of its 312-row data sheet, and most of them
only with K_V, U_b, D_p and H_p.  The missing values of the reconstructed
sheet (:mod:`nrotor.design.default_catalog`) come from the rules here, each
**fitted** on a public catalogue (read with :mod:`nrotor.design.importers`)
by least squares, with the fit quality reported (R² on the fitted scale and
the residual standard deviation ``sd``; for a log-log fit ``exp(sd)`` is the
typical factor between the rule and a catalogue value):

=====================  ===============================================  =======================
quantity               rule                                             fitted on
=====================  ===============================================  =======================
motor mass             ln m[g] = a + b ln T_max[N m]                    outrunner motors
winding resistance     ln R[ohm] = a + b ln K_V[rpm/V] + c ln m[g]      outrunner motors
no-load current        ln I_0[A] = a + b ln K_V[rpm/V] + c ln m[g]      outrunner motors
stator diameter        ln d_s[mm] = a + b ln m[g]                       outrunners, size in name
propeller C_T, C_P     C = a + b H/D (static, UIUC convention)          APC multirotor props
propeller mass         ln m[g] = a + b ln D[in]                         APC multirotor props
battery mass           ln m[kg] = a + b ln E[Wh]                        battery packs
battery C rate         median continuous C of the packs rated >= 10 C   battery packs
ESC mass               ln m[g] = a + b ln I_max[A]                      ESCs
=====================  ===============================================  =======================

"Outrunner motors" are the AXI, Scorpion and KDEDirect rows (117 of 204); the
maxon EC rows are industrial inrunners of another construction and are left
out of the motor fits.  The stator diameter is the first two digits of the
four-digit size code in the model name (``AXI 2203/52``, ``SII-3020``,
``KDE2315XF``: 22, 30, 23 mm).

Assumptions that are *not* fitted (no shared data holds them) are module
constants, named and documented below and in ``docs/catalogues.md``.

Sizing a motor for a propeller (:meth:`EstimationRules.size_motor`): the motor
is the lightest one whose maximum torque covers the propeller at full
throttle.  With mass m the rules give R(K_V, m) and I_0(K_V, m), hence K_e
(seed 002 eq. (10)) and K_t = K_e; the full-throttle speed ω solves seed 002
eq. (A2) at σ = 1, ``K_t/R (U_b - K_e ω) = c_M ω²``, with c_M of the
propeller rule; the mass is the fixed point ``m = m_rule(c_M ω(m)²)``
(largest root, found with :func:`scipy.optimize.brentq`).

Examples
--------
>>> fit = fit_loglog({"x": [1.0, 2.0, 4.0]}, [3.0, 6.0, 12.0], target="y")
>>> [round(c, 12) for c in fit.coefficients], round(fit.r2, 12)
([1.098612288668, 1.0], 1.0)
>>> round(float(fit.predict(x=8.0)), 9)
24.0
"""

from __future__ import annotations

import math
import os
import re
import sys
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np
import pandas as pd
from scipy.optimize import brentq

from ..io.errors import InputError
from ..io.units import G0, RPM

__all__ = [
    "Fit", "fit_loglog", "fit_linear", "EstimationRules", "MotorEstimate", "default_data_dir",
    "outrunner_stator_diameter_mm",
    "SIZING_AIR_DENSITY", "OUTER_TO_STATOR_DIAMETER", "REFERENCE_ROTORS", "REFERENCE_THRUST_TO_WEIGHT",
    "BATTERY_MASS_FRACTION", "CELL_RESISTANCE_OHM_AH", "ESC_VOLTAGE_DROP_V", "ESC_CURRENT_MARGIN",
    "NO_LOAD_VOLTAGE_V", "CELL_VOLTAGE_V",
]

#: air density used for sizing, kg/m^3 (ISA sea level, 15 degC)
SIZING_AIR_DENSITY = 1.225
#: outer (bell) diameter over stator diameter of an outrunner (assumption: typical
#: bell wall + magnet thickness; AXI 2203 is 27.7 mm over a 22 mm stator)
OUTER_TO_STATOR_DIAMETER = 1.25
#: the battery of a group is sized for a reference multicopter of this many rotors ...
REFERENCE_ROTORS = 4
#: ... whose full-throttle thrust is this multiple of its weight ...
REFERENCE_THRUST_TO_WEIGHT = 2.0
#: ... and whose battery is this share of its take-off mass (assumption)
BATTERY_MASS_FRACTION = 0.3
#: LiPo cell internal resistance times capacity, ohm * Ah (assumption: 3 mohm for a
#: 5 Ah cell; gives 9 mohm for a 3S 5 Ah pack, issue 3's reference battery has 10 mohm)
CELL_RESISTANCE_OHM_AH = 0.015
#: ESC voltage drop at its rated current, V (assumption: 19 A ESC -> 7.9 mohm, issue 3's 8 mohm)
ESC_VOLTAGE_DROP_V = 0.15
#: ESC rating over the motor's full-throttle current (rounded up to 5 A)
ESC_CURRENT_MARGIN = 1.2
#: voltage at which no-load currents are quoted (seed 002 section III.B.2)
NO_LOAD_VOLTAGE_V = 10.0
#: nominal LiPo cell voltage (seed 002 U_b = 3.7 V x cells)
CELL_VOLTAGE_V = 3.7

_OUTRUNNER_BRANDS = ("AXI", "SCORPION", "KDEDIRECT")


# ----------------------------------------------------------------------------- fits
@dataclass(frozen=True)
class Fit:
    """A least-squares rule ``g(y) = c0 + sum_k c_k h(x_k)``.

    ``form == "loglog"``: g = h = ln; ``form == "linear"``: g and h are identity.

    Attributes
    ----------
    target : str
        Name (with unit) of the fitted quantity.
    predictors : tuple of str
        Names (with units) of the predictors, in coefficient order.
    coefficients : tuple of float
        ``(c0, c1, ...)``.
    r2 : float
        Coefficient of determination on the fitted scale.
    residual_sd : float
        Standard deviation of the residuals on the fitted scale (n - p degrees of freedom).
    n : int
        Number of catalogue rows used.
    form : str
        ``"loglog"`` or ``"linear"``.
    """

    target: str
    predictors: tuple[str, ...]
    coefficients: tuple[float, ...]
    r2: float
    residual_sd: float
    n: int
    form: str = "loglog"

    def predict(self, **x) -> np.ndarray | float:
        """Evaluate the rule (keyword per predictor; arrays broadcast)."""
        missing = [p for p in self.predictors if p not in x]
        if missing:
            raise TypeError("missing predictor(s): " + ", ".join(missing))
        c = self.coefficients
        if self.form == "loglog":
            z = c[0] + sum(ck * np.log(np.asarray(x[p], dtype=float))
                           for ck, p in zip(c[1:], self.predictors))
            return np.exp(z)
        return c[0] + sum(ck * np.asarray(x[p], dtype=float) for ck, p in zip(c[1:], self.predictors))

    @property
    def spread_factor(self) -> float:
        """``exp(residual_sd)`` for a log-log rule: the typical factor of the scatter."""
        return math.exp(self.residual_sd) if self.form == "loglog" else float("nan")

    def to_dict(self) -> dict:
        d = asdict(self)
        d["predictors"] = list(self.predictors)
        d["coefficients"] = [float(v) for v in self.coefficients]
        return d


def _lstsq(y: np.ndarray, cols: list[np.ndarray], target: str, predictors: Sequence[str], form: str) -> Fit:
    y = np.asarray(y, dtype=float)
    A = np.column_stack([np.ones(len(y))] + cols)
    if len(y) <= A.shape[1]:
        raise InputError(f"needs more than {A.shape[1]} rows to fit", field=target, value=len(y))
    coef, *_ = np.linalg.lstsq(A, y, rcond=None)
    resid = y - A @ coef
    r2 = 1.0 - float(resid @ resid) / float(((y - y.mean()) ** 2).sum())
    sd = math.sqrt(float(resid @ resid) / (len(y) - A.shape[1]))
    return Fit(target, tuple(predictors), tuple(float(c) for c in coef), r2, sd, len(y), form)


def fit_loglog(x: Mapping[str, Sequence[float]], y: Sequence[float], target: str = "y") -> Fit:
    """Fit ``ln y = c0 + sum c_k ln x_k`` by least squares.

    All values must be finite and > 0 (else ``InputError``).
    """
    y = np.asarray(y, dtype=float)
    cols = [np.asarray(v, dtype=float) for v in x.values()]
    for name, v in [(target, y)] + list(zip(x.keys(), cols)):
        if not (np.all(np.isfinite(v)) and np.all(v > 0)):
            raise InputError("log-log fit needs finite values > 0", field=name)
    return _lstsq(np.log(y), [np.log(c) for c in cols], target, list(x.keys()), "loglog")


def fit_linear(x: Mapping[str, Sequence[float]], y: Sequence[float], target: str = "y") -> Fit:
    """Fit ``y = c0 + sum c_k x_k`` by least squares."""
    y = np.asarray(y, dtype=float)
    cols = [np.asarray(v, dtype=float) for v in x.values()]
    for name, v in [(target, y)] + list(zip(x.keys(), cols)):
        if not np.all(np.isfinite(v)):
            raise InputError("linear fit needs finite values", field=name)
    return _lstsq(y, cols, target, list(x.keys()), "linear")


def outrunner_stator_diameter_mm(name: str) -> float:
    """Stator diameter (mm) from an outrunner's size code: first two digits of the first 4-digit group.

    >>> outrunner_stator_diameter_mm("AXI 2203/52 GOLD LINE"), outrunner_stator_diameter_mm("KDE2315XF-885")
    (22.0, 23.0)
    >>> math.isnan(outrunner_stator_diameter_mm("EC 45"))
    True
    """
    m = re.search(r"(?<!\d)(\d{2})(\d{2})(?!\d)", name)
    return float(m.group(1)) if m else float("nan")


def default_data_dir() -> Path:
    """The shared data folder beside the repository checkout (``<repo>/../shared/data``)."""
    return Path(__file__).resolve().parents[3].parent / "shared" / "data"


# ----------------------------------------------------------------------------- results
@dataclass(frozen=True)
class MotorEstimate:
    """A motor sized for a propeller, and its full-throttle point (SI).

    Attributes
    ----------
    mass_kg, resistance_ohm, no_load_current_a, diameter_m : float
        Estimated motor data.
    max_current_a : float
        Current at full throttle with the sizing propeller (seed 002 (A1): K_t I = torque).
    max_torque_n_m : float
        Torque at full throttle = the motor's rated maximum torque.
    full_throttle_speed_rad_per_s : float
        ω solving (A2) at σ = 1.
    full_throttle_thrust_n : float
        c_T ω² of the sizing propeller at that speed.
    """

    mass_kg: float
    resistance_ohm: float
    no_load_current_a: float
    diameter_m: float
    max_current_a: float
    max_torque_n_m: float
    full_throttle_speed_rad_per_s: float
    full_throttle_thrust_n: float

    def to_dict(self) -> dict:
        return {k: float(v) for k, v in asdict(self).items()}


# ----------------------------------------------------------------------------- the rules
@dataclass(frozen=True)
class EstimationRules:
    """All fitted rules; build with :meth:`from_data` (or :meth:`from_tables`)."""

    motor_mass: Fit
    motor_resistance: Fit
    motor_no_load_current: Fit
    motor_stator_diameter: Fit
    prop_ct: Fit
    prop_cp: Fit
    prop_mass: Fit
    battery_mass: Fit
    battery_max_discharge_c: float
    esc_mass: Fit
    extra: dict = field(default_factory=dict)

    # -- construction ---------------------------------------------------------
    @classmethod
    def from_tables(cls, motors: pd.DataFrame, propellers: pd.DataFrame, batteries: pd.DataFrame,
                    escs: pd.DataFrame) -> "EstimationRules":
        """Fit every rule on SI catalogue tables (as :func:`nrotor.design.importers.import_fastuav` returns)."""
        brand = motors["manufacturer"].astype(str).str.strip().str.upper()
        out = motors[brand.isin(_OUTRUNNER_BRANDS)]
        if len(out) < 10:
            raise InputError("needs at least 10 outrunner motors (AXI, Scorpion, KDEDirect) to fit",
                             field="motors.manufacturer", value=len(out))
        for col in ("max_torque_n_m", "kv_rad_per_s_per_v", "mass_kg", "resistance_ohm",
                    "no_load_current_a"):
            if out[col].isna().any():
                raise InputError("outrunner motors need this value in every row", field=f"motors.{col}")
        m_g = out["mass_kg"].to_numpy() * 1e3
        kv = out["kv_rad_per_s_per_v"].to_numpy() / RPM
        mass = fit_loglog({"max_torque_n_m": out["max_torque_n_m"]}, m_g, "mass_g")
        res = fit_loglog({"kv_rpm_per_v": kv, "mass_g": m_g}, out["resistance_ohm"], "resistance_ohm")
        i0 = fit_loglog({"kv_rpm_per_v": kv, "mass_g": m_g}, out["no_load_current_a"], "no_load_current_a")
        ds = out["name"].map(outrunner_stator_diameter_mm).to_numpy()
        ok = np.isfinite(ds)
        stator = fit_loglog({"mass_g": m_g[ok]}, ds[ok], "stator_diameter_mm")

        ratio = (propellers["pitch_m"] / propellers["diameter_m"]).to_numpy()
        pok = propellers["ct_static"].notna() & propellers["cp_static"].notna()
        ct = fit_linear({"pitch_ratio": ratio[pok]}, propellers["ct_static"][pok], "ct_static")
        cp = fit_linear({"pitch_ratio": ratio[pok]}, propellers["cp_static"][pok], "cp_static")
        mok = propellers["mass_kg"].notna()
        pmass = fit_loglog({"diameter_in": propellers["diameter_m"][mok] / 0.0254},
                           propellers["mass_kg"][mok] * 1e3, "mass_g")

        e_wh = (batteries["voltage_v"] * batteries["capacity_c"] / 3600.0).to_numpy()
        bmass = fit_loglog({"energy_wh": e_wh}, batteries["mass_kg"], "mass_kg")
        c = batteries["max_discharge_c"].dropna()
        power_class = c[c >= 10]
        if len(power_class) == 0:
            raise InputError("no battery rated >= 10 C to set the C rate", field="batteries.max_discharge_c")
        c_rate = float(np.median(power_class))

        eok = escs["mass_kg"].notna()
        emass = fit_loglog({"max_current_a": escs["max_current_a"][eok]}, escs["mass_kg"][eok] * 1e3,
                           "mass_g")
        extra = {
            "motors_used": int(len(out)), "motors_total": int(len(motors)),
            "motors_with_stator_size": int(ok.sum()),
            "batteries_power_class": int(len(power_class)),
            "specific_energy_wh_per_kg_median": float(np.median(e_wh / batteries["mass_kg"].to_numpy())),
        }
        return cls(mass, res, i0, stator, ct, cp, pmass, bmass, c_rate, emass, extra)

    @classmethod
    def from_data(cls, data_dir: str | os.PathLike | None = None) -> "EstimationRules":
        """Fit on the FAST-UAV catalogues in ``data_dir/catalogs/fastuav`` (default: :func:`default_data_dir`)."""
        from .importers import import_fastuav_dir  # late: importers import catalog only
        base = Path(data_dir) if data_dir is not None else default_data_dir()
        folder = base / "catalogs" / "fastuav"
        if not folder.is_dir():
            raise InputError("FAST-UAV catalogue folder not found (pass the shared data folder)",
                             file=str(folder))
        t = import_fastuav_dir(folder)
        return cls.from_tables(t["motors"], t["propellers"], t["batteries"], t["escs"])

    def fits(self) -> dict[str, Fit]:
        """The fitted rules by name."""
        return {k: getattr(self, k) for k in (
            "motor_mass", "motor_resistance", "motor_no_load_current", "motor_stator_diameter",
            "prop_ct", "prop_cp", "prop_mass", "battery_mass", "esc_mass")}

    def to_dict(self) -> dict:
        d = {k: f.to_dict() for k, f in self.fits().items()}
        d["battery_max_discharge_c"] = self.battery_max_discharge_c
        d["extra"] = dict(self.extra)
        return d

    # -- propeller ------------------------------------------------------------
    def prop_coefficients(self, diameter_m, pitch_m, rho: float = SIZING_AIR_DENSITY):
        """(c_T, c_M) in N/(rad/s)² and N m/(rad/s)² from the static C_T, C_P rules.

        T = C_T ρ n² D⁴ with n = ω/(2π) gives c_T = C_T ρ D⁴/(4π²); the torque
        M = P/ω = C_P ρ n² D⁵/(2π) gives c_M = C_P ρ D⁵/(8π³).
        """
        d = np.asarray(diameter_m, dtype=float)
        ratio = np.asarray(pitch_m, dtype=float) / d
        ct = self.prop_ct.predict(pitch_ratio=ratio)
        cp = self.prop_cp.predict(pitch_ratio=ratio)
        return ct * rho * d ** 4 / (4 * math.pi ** 2), cp * rho * d ** 5 / (8 * math.pi ** 3)

    def prop_mass_kg(self, diameter_m) -> np.ndarray | float:
        return self.prop_mass.predict(diameter_in=np.asarray(diameter_m) / 0.0254) * 1e-3

    # -- motor ----------------------------------------------------------------
    def motor_from_mass(self, kv_rad_per_s_per_v: float, mass_kg: float) -> dict:
        """R, I_0 and outer diameter of a motor of given K_V and mass (SI)."""
        kv = kv_rad_per_s_per_v / RPM
        m_g = mass_kg * 1e3
        return {
            "resistance_ohm": float(self.motor_resistance.predict(kv_rpm_per_v=kv, mass_g=m_g)),
            "no_load_current_a": float(self.motor_no_load_current.predict(kv_rpm_per_v=kv, mass_g=m_g)),
            "diameter_m": float(self.motor_stator_diameter.predict(mass_g=m_g)) * OUTER_TO_STATOR_DIAMETER * 1e-3,
        }

    @staticmethod
    def full_throttle_speed(kv_rad_per_s_per_v, voltage_v, resistance_ohm, no_load_current_a, c_m,
                            no_load_voltage_v: float = NO_LOAD_VOLTAGE_V):
        """(ω, K_e) at σ = 1: root of seed 002 eq. (A2), ``K_t/R (U_b - K_e ω) = c_M ω²``.

        K_e = K_t from seed 002 eq. (10) (:func:`nrotor.model.components.back_emf_constant`), ω from
        :func:`nrotor.model.components.propulsor_speed_at_throttle` -- the component models, not a copy.
        """
        from ..model.components import back_emf_constant, propulsor_speed_at_throttle
        ke = back_emf_constant(kv_rad_per_s_per_v, no_load_current_a, no_load_voltage_v, resistance_ohm)
        w = propulsor_speed_at_throttle(1.0, c_m, ke, ke, resistance_ohm, voltage_v)
        if np.ndim(w) == 0:
            return float(w), float(ke)
        return w, ke

    def full_throttle(self, kv_rad_per_s_per_v: float, voltage_v: float, resistance_ohm: float,
                      no_load_current_a: float, diameter_m: float, pitch_m: float,
                      no_load_voltage_v: float = NO_LOAD_VOLTAGE_V) -> dict:
        """Full-throttle speed, torque, current and thrust of a given motor with a propeller."""
        c_t, c_m = self.prop_coefficients(diameter_m, pitch_m)
        w, ke = self.full_throttle_speed(kv_rad_per_s_per_v, voltage_v, resistance_ohm,
                                         no_load_current_a, c_m, no_load_voltage_v)
        torque = c_m * w * w
        return {"speed_rad_per_s": float(w), "torque_n_m": float(torque),
                "current_a": float(torque / ke), "thrust_n": float(c_t * w * w)}

    def size_motor(self, kv_rad_per_s_per_v: float, voltage_v: float, diameter_m: float,
                   pitch_m: float) -> MotorEstimate:
        """The lightest motor (by the mass rule) whose max torque covers the propeller at full throttle.

        Examples
        --------
        The fixed point: the rated torque of the returned mass equals the
        full-throttle torque of the propeller on that motor.

        >>> import math
        >>> r = EstimationRules.from_data()
        >>> e = r.size_motor(400 * 2 * math.pi / 60, 22.2, 17 * 0.0254, 5.8 * 0.0254)
        >>> m_rule = float(r.motor_mass.predict(max_torque_n_m=e.max_torque_n_m)) / 1e3
        >>> abs(m_rule / e.mass_kg - 1) < 1e-9
        True
        """
        if not (kv_rad_per_s_per_v > 0 and voltage_v > 0 and diameter_m > 0 and pitch_m > 0):
            raise InputError("K_V, voltage, diameter and pitch must be > 0",
                             field="size_motor", value=(kv_rad_per_s_per_v, voltage_v, diameter_m, pitch_m))
        c_t, c_m = self.prop_coefficients(diameter_m, pitch_m)

        kv = kv_rad_per_s_per_v / RPM

        def h(ln_m):
            # broadcasts over an array of ln(mass / kg): the fixed-point residual of the mass rule
            m_g = np.exp(ln_m) * 1e3
            r = self.motor_resistance.predict(kv_rpm_per_v=kv, mass_g=m_g)
            i0 = self.motor_no_load_current.predict(kv_rpm_per_v=kv, mass_g=m_g)
            w, _ = self.full_throttle_speed(kv_rad_per_s_per_v, voltage_v, r, i0, c_m)
            return ln_m - np.log(self.motor_mass.predict(max_torque_n_m=c_m * w * w) * 1e-3)

        # scan from heavy to light: the largest root is the motor that runs near its
        # no-load speed (a lighter root, if any, would be a stalled motor)
        grid = np.linspace(math.log(50.0), math.log(1e-4), 400)   # 50 kg ... 0.1 g
        hv = h(grid)
        idx = np.flatnonzero((hv[:-1] > 0) & (hv[1:] <= 0))
        if len(idx) == 0:
            raise InputError("no motor mass in 0.1 g .. 50 kg matches this propeller at full throttle",
                             field="size_motor", value=(kv_rad_per_s_per_v, voltage_v, diameter_m, pitch_m))
        i = int(idx[0])
        ln_m = brentq(lambda x: float(h(x)), grid[i + 1], grid[i], xtol=1e-14, rtol=1e-14)
        m = math.exp(ln_m)
        p = self.motor_from_mass(kv_rad_per_s_per_v, m)
        w, ke = self.full_throttle_speed(kv_rad_per_s_per_v, voltage_v, p["resistance_ohm"],
                                         p["no_load_current_a"], c_m)
        torque = float(c_m * w * w)
        return MotorEstimate(m, p["resistance_ohm"], p["no_load_current_a"], p["diameter_m"],
                             torque / float(ke), torque, float(w), float(c_t * w * w))

    # -- battery and ESC ------------------------------------------------------
    def battery_mass_kg(self, energy_wh) -> np.ndarray | float:
        return self.battery_mass.predict(energy_wh=energy_wh)

    def battery_energy_wh(self, mass_kg) -> float:
        """Inverse of the battery mass rule."""
        c0, c1 = self.battery_mass.coefficients
        return float(math.exp((math.log(mass_kg) - c0) / c1))

    def size_battery(self, voltage_v: float, full_throttle_thrust_n: float,
                     full_throttle_current_a: float) -> dict:
        """Battery of a group, for the reference multicopter of :data:`REFERENCE_ROTORS` rotors.

        Take-off mass ``m = N T_ft / (TW g)``; battery mass ``BATTERY_MASS_FRACTION m``;
        energy from the inverted mass rule; capacity = energy / U_b rounded to 3
        significant digits, mass from the rule at the rounded capacity.  The C rate
        is the fitted catalogue value, raised (in 5 C steps) if the reference
        vehicle's full-throttle current ``N I_ft`` needs more; internal resistance
        ``cells * CELL_RESISTANCE_OHM_AH / capacity``.
        """
        m_to = REFERENCE_ROTORS * full_throttle_thrust_n / (REFERENCE_THRUST_TO_WEIGHT * G0)
        e_wh = self.battery_energy_wh(BATTERY_MASS_FRACTION * m_to)
        cap_mah = _sig(e_wh / voltage_v * 1e3, 3)
        mass = float(self.battery_mass_kg(cap_mah * 1e-3 * voltage_v))
        cells = max(1, round(voltage_v / CELL_VOLTAGE_V))
        need_c = REFERENCE_ROTORS * full_throttle_current_a / (cap_mah * 1e-3)
        c_rate = self.battery_max_discharge_c
        if need_c > c_rate:
            c_rate = 5.0 * math.ceil(need_c / 5.0)
        return {"capacity_mah": cap_mah, "mass_kg": mass, "cells": cells, "max_discharge_c": c_rate,
                "resistance_ohm": cells * CELL_RESISTANCE_OHM_AH / (cap_mah * 1e-3)}

    def size_esc(self, motor_max_current_a: float) -> dict:
        """ESC rated ``ESC_CURRENT_MARGIN`` x the motor current (5 A steps); mass from the rule."""
        amps = 5.0 * math.ceil(ESC_CURRENT_MARGIN * motor_max_current_a / 5.0)
        return {"max_current_a": amps, "resistance_ohm": ESC_VOLTAGE_DROP_V / amps,
                "mass_kg": float(self.esc_mass.predict(max_current_a=amps)) * 1e-3}


def _sig(x: float, digits: int) -> float:
    """Round to ``digits`` significant digits (datasheet style)."""
    if x == 0 or not math.isfinite(x):
        return x
    return float(f"{x:.{digits}g}")


def fit_table_markdown(rules: EstimationRules) -> str:
    """The fits as a Markdown table (used for ``docs/catalogues.md``)."""
    lines = ["| rule | form | coefficients | R² | residual sd | spread factor | n |",
             "| --- | --- | --- | --- | --- | --- | --- |"]
    for name, f in rules.fits().items():
        if f.form == "loglog":
            rhs = " ".join([f"{f.coefficients[0]:.4g}"] + [f"{c:+.4g} ln {p}" for c, p in
                                                           zip(f.coefficients[1:], f.predictors)])
            form = f"ln {f.target} = {rhs}"
            spread = f"x{f.spread_factor:.2f}"
        else:
            rhs = " ".join([f"{f.coefficients[0]:.4g}"] + [f"{c:+.4g} {p}" for c, p in
                                                           zip(f.coefficients[1:], f.predictors)])
            form = f"{f.target} = {rhs}"
            spread = "-"
        lines.append(f"| {name} | {f.form} | {form} | {f.r2:.3f} | {f.residual_sd:.3g} | {spread} | {f.n} |")
    lines.append(f"| battery_max_discharge_c | median | {rules.battery_max_discharge_c:g} C | - | - | - | "
                 f"{rules.extra.get('batteries_power_class', '-')} |")
    return "\n".join(lines)


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m nrotor.design.estimation [DATA_DIR]``: print the fitted rules as Markdown."""
    argv = list(sys.argv[1:] if argv is None else argv)
    try:
        rules = EstimationRules.from_data(argv[0] if argv else None)
    except InputError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    print(fit_table_markdown(rules))
    return 0


if __name__ == "__main__":  # pragma: no cover - command-line entry
    raise SystemExit(main())
