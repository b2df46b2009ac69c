"""Gain design from the linearised model for n = 4, 6, 8."""

from pathlib import Path

import control
import numpy as np
import pytest

from nrotor import InputError
from nrotor.control.cascade import CascadeConfig
from nrotor.control.gains import select_gains, scale_gains
from nrotor.control.plant import loop_tfs
from nrotor.model.rotor import RotorModel
from nrotor.analysis.simulation import simulate
from nrotor.model.vehicle import load_vehicle

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
FILES = {4: "mikrokopter_quad.toml", 6: "hexacopter.toml", 8: "octocopter.toml"}


@pytest.mark.parametrize("n", [4, 6, 8])
def test_designed_gains_meet_phase_margin_and_fly(n):
    v = load_vehicle(EXAMPLES / FILES[n])
    d = select_gains(v, pm_deg=60.0, gm_db=6.0)
    for name, lp in d.loops.items():
        # margins re-measured by python-control on the final loops; the design's own grid search is
        # 6000 log-spaced frequencies, so allow 0.5 deg of grid error.
        assert lp.phase_margin_deg >= 59.5, name
        assert lp.gain_margin_db is None or lp.gain_margin_db >= 5.9, name
        assert lp.stable, name
    # the margin is active: 5 % more gain on the roll rate loop breaks the spec
    rm = RotorModel.from_vehicle(v)
    c = d.config
    rr = c.loop("roll_rate")
    more = c.with_loop("roll_rate", type(rr)(rr.p * 1.05, rr.i, rr.d))
    if d.loops["roll_rate"].limited_by == "phase_margin":
        assert loop_tfs(v, rm, more)["roll_rate"].margins()["phase_margin_deg"] < 60.0
    # closed-loop nonlinear steps with the designed gains: stable, bounded overshoot
    r = simulate(v, "seed-steps", controller=d.config)
    for loop, m in r.metrics.items():
        assert m.overshoot_pct < 30.0 and 0 < m.rise_time_s < 0.5, (loop, m)


def test_scaled_gains_reproduce_reference_loop_gains_and_example_files():
    # Closed form: L = P b/I x (same lag, filters), so keeping P b / I makes the open loops equal at every
    # frequency; and the example files store these gains (4 decimals).
    q = load_vehicle(EXAMPLES / FILES[4])
    rq, cq = RotorModel.from_vehicle(q), CascadeConfig.from_vehicle(q)
    Lq = loop_tfs(q, rq, cq)
    w = np.logspace(-1, 3, 50)
    for n in (6, 8):
        v = load_vehicle(EXAMPLES / FILES[n])
        rv = RotorModel.from_vehicle(v)
        c = scale_gains(q, rq, cq, v, rv)
        Lv = loop_tfs(v, rv, c)
        for name in ("roll_rate", "yaw_rate", "roll_angle"):
            a = np.squeeze(control.frequency_response(Lq[name].open_loop, w).complex)
            b = np.squeeze(control.frequency_response(Lv[name].open_loop, w).complex)
            # roll and angle loops: identical up to rounding.  Yaw: its zero j/b = J_r / (2 c_Q Omega_h)
            # moves with the hover speed, which differs by <= 0.18 % between the frames (hover thrust per
            # rotor 2.096-2.104 N), so allow 0.3 %.
            assert b == pytest.approx(a, rel=3e-3 if name == "yaw_rate" else 1e-9)
        file_cfg = CascadeConfig.from_vehicle(v)
        for name in ("roll_rate", "pitch_rate", "yaw_rate"):
            assert file_cfg.loop(name).p == pytest.approx(c.loop(name).p, abs=5e-5)


def test_design_rejects_bad_specs():
    v = load_vehicle(EXAMPLES / FILES[4])
    with pytest.raises(InputError, match="between 0 and 90"):
        select_gains(v, pm_deg=95)
    with pytest.raises(InputError, match="no gain"):
        select_gains(v, pm_deg=89.0, gain_range=(0.5, 2.0), n_grid=5)


def test_coaxial_layout_uses_general_distributor_and_designed_gains_fly():
    # A non-star layout (4 coaxial pairs) goes through the pseudo-inverse distributor; the design must
    # still meet the spec and the nonlinear steps must be stable.
    import tomllib
    from nrotor.model.vehicle import Vehicle
    data = tomllib.loads((EXAMPLES / FILES[8]).read_text())
    data["frame"] = {"layout": "coaxial_star", "n_arms": 4, "arm_length_m": 0.3, "coaxial_spacing_m": 0.08}
    for k in ("roll_rate", "pitch_rate", "yaw_rate"):
        data["control"].pop(k)
    v = Vehicle.from_dict(data, source="coax.toml")
    d = select_gains(v)
    assert all(lp.phase_margin_deg >= 59.5 and lp.stable for lp in d.loops.values())
    r = simulate(v, "seed-steps", controller=d.config)
    for loop, m in r.metrics.items():
        assert m.overshoot_pct < 30.0 and 0 < m.rise_time_s < 0.5, (loop, m)
