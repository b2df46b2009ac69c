"""The parts-based example vehicles: mikrokopter_quad_parts, hexacopter and octocopter.

Each file describes its rotors by real parts (a measured UIUC propeller table written inline, the
AXI 2217/20 data-sheet motor, a BL-Ctrl ESC, a 3S LiPo; sources in the files and docs/examples.md).
The expectations here are computed by hand in the test from

* the part masses of seed 000 Table 1 (quad) and of the example files' [[parts]] (hex, octo),
* the measured propeller re-read from ``../shared/data`` with numpy (not the repo's reader),
* the data-sheet numbers of the motor, ESC and battery, and
* the current/voltage chain written out in docs/performance.md (Shi et al. 2017),

not from nrotor's functions.
"""

import json
import math
from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import brentq

from nrotor import InputError
from nrotor.analysis.performance import evaluate
from nrotor.cli import main
from nrotor.model.components import components_from_vehicle, read_uiuc_static
from nrotor.model.vehicle import load_vehicle

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
UIUC = (Path(__file__).resolve().parents[2] / "shared" / "data" / "propellers" / "uiuc_static"
        / "apcsf_10x4.7_static_kt0835.txt")
G = 9.80665                                  # standard gravity, m/s^2 (the repo's G0)
# ISA sea level (docs/components.md): rho = p0 M / (R T0)
RHO = 101325.0 * 0.0289644 / (8.3144598 * 288.15)
D = 10 * 0.0254                              # 10-inch propeller, m (the UIUC run's nominal diameter)

# Masses by hand from the parts: n x (propeller + motor + rod) + battery + board, kg.
#   quad (seed 000 Table 1): 4 x (8 + 69 + 35) g + 238 g + 169 g = 855 g, as Table 1's total 0.855 kg
#   hexacopter.toml:         6 x (8 + 69 + 45) g + 350 g + 200 g = 1282 g
#   octocopter.toml:         8 x (8 + 69 + 50) g + 450 g + 250 g = 1716 g
VEHICLES = {
    "mikrokopter_quad_parts.toml": dict(n=4, mass=0.855, q_mah=2200.0, r_b=0.030),
    "hexacopter.toml": dict(n=6, mass=1.282, q_mah=3300.0, r_b=0.025),
    "octocopter.toml": dict(n=8, mass=1.716, q_mah=4200.0, r_b=0.020),
}
# Common parts (values as stated in the files, with their sources there):
KV = 840.0 * math.pi / 30.0                  # AXI 2217/20, rad/s per V
I0, U0, RM = 0.55, 10.0, 0.185               # AXI 2217/20: no-load current at 10 V, winding resistance
RE = 0.010                                   # BL-Ctrl, assumed 10 mOhm
UB = 3 * 3.7                                 # 3S LiPo, 3.7 V per cell
I_OTHER = 0.5                                # avionics, A
USABLE = 0.8                                 # usable fraction of the capacity


def _measured():
    """The UIUC run by hand: header line, then rows ``RPM CT CP``."""
    a = np.loadtxt(UIUC, skiprows=1)
    return a[:, 0], a[:, 1], a[:, 2]


def _coefficients(omega):
    """c_T, c_M (N/(rad/s)^2, N m/(rad/s)^2) of the measured run at omega, linear in rpm, held at the
    ends (the files' extrapolation = "clamp"); c_T = C_T rho D^4/(4 pi^2), c_M = C_P rho D^5/(8 pi^3)."""
    rpm, ct, cp = _measured()
    r = omega * 30.0 / math.pi
    return (np.interp(r, rpm, ct) * RHO * D ** 4 / (4 * math.pi ** 2),
            np.interp(r, rpm, cp) * RHO * D ** 5 / (8 * math.pi ** 3))


def _ke():
    """Seed 002 eq. (10) in SI: K_e = (U0 - I0 R)/(Kv U0), V s/rad; K_t = K_e."""
    return (U0 - I0 * RM) / (KV * U0)


def _hover_by_hand(n, mass, q_mah, r_b):
    t = mass * G / n                          # hover thrust per rotor, seed 000 eq. (8): m g / n
    w = 400.0
    for _ in range(200):                      # T = c_T(w) w^2, fixed point on the measured c_T
        w = math.sqrt(t / _coefficients(w)[0])
    ke = _ke()
    m = _coefficients(w)[1] * w ** 2          # torque
    i_m = m / ke + I0                         # motor current, M = K_t (I - I0)
    u_o = ke * w + i_m * RM + i_m * RE        # ESC output voltage (motor back-EMF + both resistances)
    p = n * u_o * i_m                         # power through the ESCs
    # battery sag: (I_b - I_other)(U_b - R_b I_b) = P, the smaller root
    b = UB + r_b * I_OTHER
    i_b = (b - math.sqrt(b * b - 4 * r_b * (UB * I_OTHER + p))) / (2 * r_b)
    u_e = UB - r_b * i_b
    q_c = q_mah * 3.6                         # 1 mAh = 3.6 C
    return dict(thrust=t, omega=w, rpm=w * 30 / math.pi, throttle=u_o / u_e, battery_current=i_b,
                endurance_min=USABLE * q_c / i_b / 60.0)


def _full_throttle_by_hand(n, r_b):
    """sigma = 1 on every rotor: K_e w + I_m (R_m + R_e) = U_b - R_b (n I_m + I_other), solved for w."""
    ke = _ke()

    def residual(w):
        i_m = _coefficients(w)[1] * w ** 2 / ke + I0
        return ke * w + i_m * (RM + RE) - (UB - r_b * (n * i_m + I_OTHER))

    w = brentq(residual, 10.0, 2000.0, xtol=1e-12, rtol=1e-14)
    return dict(omega=w, rpm=w * 30 / math.pi, thrust=_coefficients(w)[0] * w ** 2)


@pytest.fixture(scope="module", params=sorted(VEHICLES))
def case(request):
    v = load_vehicle(EXAMPLES / request.param)
    return request.param, v, evaluate(v)


def test_inline_propeller_tables_are_the_shared_uiuc_run():
    # The files carry apcsf_10x4.7_static_kt0835.txt inline (so they run without ../shared); every row
    # must be the measured one: exact equality (the numbers are copied, not fitted).
    ref = read_uiuc_static(UIUC)
    rpm, ct, cp = _measured()
    for f in VEHICLES:
        prop = components_from_vehicle(load_vehicle(EXAMPLES / f))["propeller"]
        t = prop.table
        assert np.array_equal(t.rpm, rpm), f
        assert np.array_equal(t.ct[:, 0], ct) and np.array_equal(t.cp[:, 0], cp), f
        assert np.array_equal(t.rpm, ref.rpm) and np.array_equal(t.ct, ref.ct), f
        assert prop.diameter_m == pytest.approx(D, rel=1e-15) and prop.blades == 2, f


def test_masses_and_hover_thrust_by_hand(case):
    f, v, ev = case
    e = VEHICLES[f]
    # parts sums above are exact in grams; 1e-12 covers the float sum of the parts
    assert v.mass_kg == pytest.approx(e["mass"], rel=1e-12)
    assert ev.hover.thrust_n == pytest.approx(e["mass"] * G / e["n"], rel=1e-12)


def test_hover_point_by_hand(case):
    # Same equations (docs/performance.md), solved independently: both iterate the table's c_T(w) to
    # <= 1e-12, so 1e-9 relative leaves only room for rounding in a different order of operations.
    f, v, ev = case
    h = _hover_by_hand(**VEHICLES[f])
    assert ev.hover.speed_rpm == pytest.approx(h["rpm"], rel=1e-9)
    assert ev.hover.throttle == pytest.approx(h["throttle"], rel=1e-9)
    assert ev.hover.battery_current_a == pytest.approx(h["battery_current"], rel=1e-9)
    assert ev.hover.endurance_min == pytest.approx(h["endurance_min"], rel=1e-9)


def test_hover_is_plausible(case):
    f, v, ev = case
    # ~2.1 N per rotor on a 10-inch slow flyer: the measured C_T (0.106-0.130) gives
    # n = sqrt(T/(rho C_T D^4)) = 3.5-3.9 krpm; the hover speed must lie inside the measured run
    # (2377-6528 rpm: no extrapolation) and between the test speeds 3494 and 3762 rpm that bracket it.
    assert 3494 < ev.hover.speed_rpm < 3762
    # Common multirotor sizing rule: hover at 0.3-0.7 throttle (below, the motor's Kv/voltage is too high
    # for the propeller and resolution is wasted; above, too little headroom is left for control and climb).
    assert 0.3 <= ev.hover.throttle <= 0.7
    # Endurance of MikroKopter-class multicopters on these packs: 10-20 min.
    assert 10.0 <= ev.hover.endurance_min <= 20.0
    # no overload; the only warning: the static-thrust max speed is beyond the propeller's pitch speed
    assert [w for w in ev.warnings if not (w.startswith("max speed") and "not reachable" in w)] == []


def test_quad_hover_speed_agrees_with_the_seed_constants():
    # Seed 000 §5 measured C_T = 0.0158 in T = C_T rho A (Omega R)^2 (eq. 1) on the real MikroKopter;
    # at Table 1's R = 0.126 m and T = 0.855 g / 4 that is Omega = sqrt(T / (C_T rho pi R^4)):
    r = 0.126
    t = 0.855 * G / 4
    rpm_seed = math.sqrt(t / (0.0158 * RHO * math.pi * r ** 4)) * 30 / math.pi
    assert rpm_seed == pytest.approx(3532, abs=1)                    # docs/model_seed000.md: 3532 rpm
    ev = evaluate(load_vehicle(EXAMPLES / "mikrokopter_quad_parts.toml"))
    # No EPP1045 was measured.  The two measured 10 x 4.7 in slow flyers of the UIUC data bracket the
    # seed's own measurement: the GWS (more C_T) hovers slower, the APC (the file's choice) faster.
    # GWS hover speed by hand: fixed point of n = sqrt(T / (rho C_T(n) D^4)) on its measured rows.
    a = np.loadtxt(UIUC.with_name("gwssf_10x4.7_static_jb0875.txt"), skiprows=1)
    n = 60.0
    for _ in range(200):
        n = math.sqrt(t / (RHO * np.interp(60 * n, a[:, 0], a[:, 1]) * D ** 4))
    assert 60 * n < rpm_seed < ev.hover.speed_rpm
    # and the file's hover speed is within 3 % of the seed's (it is 2.5 % above; the bracket is 6 % wide)
    assert ev.hover.speed_rpm / rpm_seed - 1 < 0.03


def test_full_throttle_by_hand_and_plausible(case):
    f, v, ev = case
    e = VEHICLES[f]
    ft = _full_throttle_by_hand(e["n"], e["r_b"])
    # brentq to 1e-14 on the same chain; the repo's fixed point converges to 1e-12
    assert ev.full_throttle.speed_rpm == pytest.approx(ft["rpm"], rel=1e-9)
    assert ev.full_throttle.thrust_n == pytest.approx(ft["thrust"], rel=1e-9)
    # still inside the measured run (no held end values) and a thrust/weight of at least 2, the usual
    # minimum for attitude authority at full load
    assert ev.full_throttle.speed_rpm < 6528
    tw = ev.full_throttle.total_thrust_n / (e["mass"] * G)
    assert 2.0 <= tw <= 4.0
    # the motor stays within its data-sheet current (AXI 2217/20: 18 A)
    assert ev.full_throttle.motor_current_a < 18.0


@pytest.mark.parametrize("f", sorted(VEHICLES))
def test_cli_evaluate_with_doc(f, capsys):
    # `nrotor evaluate FILE --doc-tr 0.1 --json` works on every file, with no warning and a positive DOC
    assert main(["evaluate", str(EXAMPLES / f), "--doc-tr", "0.1", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert [w for w in d["warnings"] if not (w.startswith("max speed") and "not reachable" in w)] == []
    doc = d["doc"]
    assert doc["t_r_s"] == 0.1 and math.isfinite(doc["value"]) and doc["value"] > 0.0
    # certified bounds bracket the value (continuous-time DOC, docs/controllability_continuous.md)
    assert doc["lower"] <= doc["value"] <= doc["upper"] * (1 + 1e-12)


def test_rotor_tables():
    # The parts file has no seed-000 [rotor] table; hexacopter/octocopter keep theirs (the simulation and
    # the existing tests use it).
    q = load_vehicle(EXAMPLES / "mikrokopter_quad_parts.toml")
    assert not q.has_section("rotor")
    for f in ("hexacopter.toml", "octocopter.toml"):
        r = load_vehicle(EXAMPLES / f).section("rotor").data
        assert r["thrust_coefficient"] == 0.0158 and r["torque_coefficient"] == 0.023
        assert r["pwm_gain_rad_per_s"] == 58.05 and r["radius_m"] == 0.126


def test_inline_table_errors(tmp_path):
    text = (EXAMPLES / "mikrokopter_quad_parts.toml").read_text()
    bad = tmp_path / "bad_row.toml"
    bad.write_text(text.replace("2377   0.1059   0.0431", "2377   0.1059"))
    with pytest.raises(InputError, match="expected 3 numbers") as err:
        components_from_vehicle(load_vehicle(bad))
    assert "bad_row.toml" in str(err.value) and "propeller.data" in str(err.value)
    both = tmp_path / "both.toml"
    both.write_text(text.replace('model = "table"', 'model = "table"\ndata_file = "x.txt"'))
    with pytest.raises(InputError, match="not both"):
        components_from_vehicle(load_vehicle(both))
