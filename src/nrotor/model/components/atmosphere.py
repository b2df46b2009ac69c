"""Air density from altitude and temperature (ISA troposphere pressure law).

The pressure follows the International Standard Atmosphere troposphere law

.. math:: p(h) = p_0 \\left(1 - \\frac{L h}{T_0}\\right)^{g M / (R L)}

with :math:`p_0 = 101325` Pa, :math:`T_0 = 288.15` K, lapse rate :math:`L = 0.0065` K/m,
:math:`g = 9.80665` m/s², molar mass of dry air :math:`M = 0.0289644` kg/mol and
:math:`R = 8.3144598` J/(mol K).  The density is the ideal-gas law :math:`\\rho = p M / (R T)` with
``T`` the *given* air temperature (a hot or cold day at the same pressure altitude) or, when none is
given, the ISA temperature :math:`T_0 - L h`.

Seed 002 (§III.B.1) uses :math:`\\rho = 1.293` kg/m³, the textbook density of dry air at 0 °C and
101325 Pa; :func:`air_density` gives 1.2922 there (the seed rounds the older value 1.2929).

Examples
--------
>>> round(float(air_density(0.0)), 4)
1.225
>>> round(float(air_density(0.0, temperature_c=0.0)), 4)
1.2922
>>> air_density([0.0, 1000.0]).round(4).tolist()
[1.225, 1.1117]
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from ...io.errors import InputError
from ...io.units import G0

P0_PA = 101325.0          #: ISA sea-level pressure, Pa
T0_K = 288.15             #: ISA sea-level temperature, K
LAPSE_K_PER_M = 0.0065    #: ISA troposphere lapse rate, K/m
M_AIR_KG_PER_MOL = 0.0289644  #: molar mass of dry air, kg/mol
R_J_PER_MOL_K = 8.3144598     #: universal gas constant, J/(mol K)
ZERO_C_K = 273.15         #: 0 degC in kelvin
TROPOPAUSE_M = 11000.0    #: top of the ISA troposphere, m
MIN_ALTITUDE_M = -1000.0  #: lowest altitude accepted (Dead Sea shore is -430 m)
SEED002_RHO = 1.293       #: seed 002 §III.B.1 standard density, kg/m^3
ISA_SEA_LEVEL_RHO = 1.225  #: ISA sea-level density, kg/m^3 (rounded)

_EXPONENT = G0 * M_AIR_KG_PER_MOL / (R_J_PER_MOL_K * LAPSE_K_PER_M)


def _check_altitude(h, field="altitude_m", file=None):
    h = np.asarray(h, dtype=float)
    bad = ~np.isfinite(h) | (h < MIN_ALTITUDE_M) | (h > TROPOPAUSE_M)
    if np.any(bad):
        raise InputError(f"must be finite and in [{MIN_ALTITUDE_M:g}, {TROPOPAUSE_M:g}] m "
                         "(ISA troposphere)", file=file, field=field, value=_first(h, bad))
    return h


def _first(a, bad):
    v = np.asarray(a)[bad].ravel()[0] if np.ndim(a) else float(a)
    return float(v)


def isa_temperature_k(altitude_m):
    """ISA temperature :math:`T_0 - L h` in K.

    Examples
    --------
    >>> float(isa_temperature_k(1000.0))
    281.65
    """
    h = _check_altitude(altitude_m)
    return T0_K - LAPSE_K_PER_M * h


def isa_pressure_pa(altitude_m):
    """ISA troposphere static pressure :math:`p_0 (1 - L h/T_0)^{gM/(RL)}` in Pa.

    Examples
    --------
    >>> round(float(isa_pressure_pa(1000.0)), 1)
    89874.8
    """
    h = _check_altitude(altitude_m)
    return P0_PA * (1.0 - LAPSE_K_PER_M * h / T0_K) ** _EXPONENT


def air_density(altitude_m, temperature_c=None):
    """Air density in kg/m³ at ``altitude_m`` (ISA pressure) and air temperature ``temperature_c``.

    Parameters
    ----------
    altitude_m : float or array_like
        Geopotential altitude above mean sea level, m, in [-1000, 11000] (troposphere).
    temperature_c : float or array_like, optional
        Air temperature in °C (> -273.15).  Default: the ISA temperature at that altitude.

    Returns
    -------
    numpy.ndarray or float
        :math:`\\rho = p(h) M / (R T)`, broadcast over the inputs.

    Raises
    ------
    InputError
        Altitude outside the troposphere or temperature at or below absolute zero.

    Examples
    --------
    >>> round(float(air_density(10.0, 25.0)), 4)
    1.1825
    """
    p = isa_pressure_pa(altitude_m)
    if temperature_c is None:
        t = isa_temperature_k(altitude_m)
    else:
        tc = np.asarray(temperature_c, dtype=float)
        bad = ~np.isfinite(tc) | (tc <= -ZERO_C_K)
        if np.any(bad):
            raise InputError("must be finite and > -273.15 degC", field="temperature_c",
                             value=_first(tc, bad))
        t = tc + ZERO_C_K
    rho = p * M_AIR_KG_PER_MOL / (R_J_PER_MOL_K * t)
    return rho


@dataclass(frozen=True)
class Atmosphere:
    """Flight conditions: altitude and (optionally) air temperature.

    Read from a vehicle file's ``[environment]`` table with ``altitude_m`` (any length unit) and
    ``temperature_c`` (°C), or ``density_kg_per_m3`` (alias ``air_density_kg_per_m3``, the name the
    seed-000 rotor model reads) to fix the density directly.

    Examples
    --------
    >>> Atmosphere(altitude_m=1000.0).density_kg_per_m3.__round__(4)
    1.1117
    >>> Atmosphere(density_kg_m3_override=1.293).density_kg_per_m3
    1.293
    """

    altitude_m: float = 0.0
    temperature_c: float | None = None
    density_kg_m3_override: float | None = None

    def __post_init__(self):
        _check_altitude(self.altitude_m)
        if self.temperature_c is not None:
            air_density(self.altitude_m, self.temperature_c)
        if self.density_kg_m3_override is not None and not (
                np.isfinite(self.density_kg_m3_override) and self.density_kg_m3_override > 0):
            raise InputError("must be > 0", field="density_kg_per_m3",
                             value=self.density_kg_m3_override)

    @property
    def density_kg_per_m3(self) -> float:
        """Air density, kg/m³ (the override when given, else :func:`air_density`)."""
        if self.density_kg_m3_override is not None:
            return float(self.density_kg_m3_override)
        return float(air_density(self.altitude_m, self.temperature_c))

    @classmethod
    def from_section(cls, section) -> "Atmosphere":
        """Read ``altitude_*``, ``temperature_c`` and ``density_kg_per_m3`` (all optional)."""
        # gravity_* is read from the same table by the seed-000 rotor model
        section.reject_unknown(("altitude", "temperature", "density", "air_density", "gravity",
                                "name", "notes"))
        h = section.quantity("altitude", "length", 0.0)
        t = section.number("temperature_c", None, minimum=-273.0)
        rho = section.quantity("density", "density", None, positive=True)
        # ``air_density_kg_per_m3`` is the name the seed-000 rotor model reads from the same table
        rho_alias = section.quantity("air_density", "density", None, positive=True)
        if rho is not None and rho_alias is not None:
            raise section.error("air_density_kg_per_m3",
                                "give density_kg_per_m3 or air_density_kg_per_m3, not both",
                                section.raw("air_density_kg_per_m3"))
        rho = rho if rho is not None else rho_alias
        try:
            return cls(h, t, rho)
        except InputError as err:
            key = {"altitude_m": section.name("altitude_m"),
                   "temperature_c": section.name("temperature_c")}.get(err.field, err.field)
            raise InputError(err.rule, file=section.file, field=key, value=err.value) from None

    def to_dict(self) -> dict:
        d = asdict(self)
        d["density_kg_per_m3"] = self.density_kg_per_m3
        return d
