"""Atmosphere: ISA pressure law and density against closed forms and ISA table values."""

import math

import numpy as np
import pytest

from nrotor.model.components import Atmosphere, air_density, isa_pressure_pa, isa_temperature_k
from nrotor.io.errors import InputError
from nrotor.io.fields import Section


def test_isa_table_values():
    # ISA table (ICAO Doc 7488, 4 significant figures): rho = 1.225 at 0 m, 1.112 (1.1117) at
    # 1000 m, 1.007 (1.0065) at 2000 m, 0.7361 at 5000 m; tolerance 1e-4 relative = half a unit of
    # the table's last printed digit.
    for h, rho in [(0.0, 1.2250), (1000.0, 1.1117), (2000.0, 1.0065), (5000.0, 0.7361)]:
        assert air_density(h) == pytest.approx(rho, rel=1e-4)
    # pressure at 1000 m: 89874.6 Pa in the table (computed with R = 8.31432); 2e-6 relative covers
    # the CODATA-2014 R used here (8.3144598): the two differ by 1.7e-6 relative in the exponent.
    assert isa_pressure_pa(1000.0) == pytest.approx(89874.6, rel=2e-6)
    assert isa_temperature_k(1000.0) == pytest.approx(281.65, abs=1e-12)


def test_closed_form_hand_computation():
    # 10 m at 25 degC, by hand: T_isa = 288.15 - 0.065 = 288.085 K,
    # p = 101325 (1 - 0.0065*10/288.15)^(9.80665*0.0289644/(8.3144598*0.0065)) = 101325 * (0.99977443)^5.25588
    # = 101205.0 Pa; rho = p M/(R T) with T = 298.15 K.
    expo = 9.80665 * 0.0289644 / (8.3144598 * 0.0065)
    p = 101325.0 * (1.0 - 0.0065 * 10.0 / 288.15) ** expo
    assert p == pytest.approx(101205.0, abs=1.0)  # hand value rounded to 1 Pa
    rho = p * 0.0289644 / (8.3144598 * 298.15)
    assert air_density(10.0, 25.0) == pytest.approx(rho, rel=1e-14)  # same formula: rounding only


def test_seed002_density_reproduced():
    # seed 002 uses rho = 1.293 (0 degC, 101325 Pa). The ideal-gas value with M = 28.9644 g/mol is
    # 1.29225; the seed's 1.293 is the older rounded textbook value (1.2929), so agreement is
    # within 0.06 % -- tolerance 1e-3 relative (the seed prints 4 significant figures).
    rho0 = air_density(0.0, temperature_c=0.0)
    assert rho0 == pytest.approx(101325.0 * 0.0289644 / (8.3144598 * 273.15), rel=1e-14)
    assert rho0 == pytest.approx(1.293, rel=1e-3)


def test_broadcasts():
    h = np.array([[0.0], [1000.0]])
    t = np.array([0.0, 15.0, 30.0])
    rho = air_density(h, t)
    assert rho.shape == (2, 3)
    # warmer air at the same pressure is lighter, exactly by the ratio of absolute temperatures
    assert rho[0, 0] / rho[0, 2] == pytest.approx(303.15 / 273.15, rel=1e-14)


@pytest.mark.parametrize("h,t", [(12000.0, None), (-2000.0, None), (float("nan"), None),
                                 (0.0, -300.0)])
def test_bad_input(h, t):
    with pytest.raises(InputError):
        air_density(h, t)


def test_from_section_and_dict():
    a = Atmosphere.from_section(Section({"altitude_m": 10.0, "temperature_c": 25.0}, "v.toml",
                                        "environment"))
    assert a.density_kg_per_m3 == pytest.approx(float(air_density(10.0, 25.0)), rel=1e-15)
    assert a.to_dict()["density_kg_per_m3"] == a.density_kg_per_m3
    with pytest.raises(InputError, match="v.toml: environment.altitude_m"):
        Atmosphere.from_section(Section({"altitude_m": 20000.0}, "v.toml", "environment"))
    fixed = Atmosphere.from_section(Section({"density_kg_per_m3": 1.293}, "v.toml", "environment"))
    assert fixed.density_kg_per_m3 == 1.293
    assert math.isfinite(Atmosphere().density_kg_per_m3)


def test_density_alias_shared_with_the_rotor_model():
    # [environment] air_density_kg_per_m3 (read by nrotor.model.rotor) fixes the density here too
    a = Atmosphere.from_section(Section({"air_density_kg_per_m3": 1.2}, "v.toml", "environment"))
    assert a.density_kg_per_m3 == 1.2
    with pytest.raises(InputError, match="not both"):
        Atmosphere.from_section(Section({"air_density_kg_per_m3": 1.2, "density_kg_per_m3": 1.1},
                                        "v.toml", "environment"))
