"""Designed default gains, `nrotor tune`, and every bundled vehicle through every command."""
import json
import math
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

from nrotor import load_vehicle, simulate, tune
from nrotor.analysis.tuning import has_gains, write_vehicle_with_gains
from nrotor.cli import main
from nrotor.control.cascade import LOOPS
from nrotor.control.plant import loop_tfs
from nrotor.model.propulsion import rotor_model_for

EX = Path(__file__).resolve().parents[1] / "examples"
VEHICLES = sorted(p for p in EX.glob("*.toml") if "study" not in p.name)


def test_every_example_vehicle_is_listed():
    names = {p.name for p in VEHICLES}
    assert {"mikrokopter_quad.toml", "mikrokopter_quad_parts.toml", "reference_quad.toml", "hexacopter.toml",
            "octocopter.toml"} <= names


@pytest.mark.parametrize("path", VEHICLES, ids=lambda p: p.stem)
def test_designed_gains_meet_the_spec_and_fly(path):
    # the default spec: PM >= 60 deg in every loop, every crossover <= 2/tau, closed loops stable; the
    # nonlinear 487 Hz seed-steps response is then non-oscillating: every loop rises within 1 s, overshoots
    # less than 20 % (a PM-60 loop overshoots ~10 %; the yaw loop's rotor-inertia zero adds a few %) and
    # settles within 3 s.
    v = load_vehicle(path)
    t = tune(v)
    for name in LOOPS:
        d = t.loops[name]
        assert d.stable, name
        assert d.phase_margin_deg >= 59.5, (name, d.phase_margin_deg)
        assert d.crossover_rad_per_s <= t.max_crossover_rad_per_s * 1.02, name
    assert t.max_crossover_rad_per_s == pytest.approx(2.0 / rotor_model_for(v).time_constant_s)
    r = simulate(v, "seed-steps", controller=t.config)
    for name, m in r.metrics.items():
        assert 0.0 < m.rise_time_s < 1.0, (name, m)
        assert m.overshoot_pct < 20.0, (name, m)
        assert m.settling_time_s < 3.0, (name, m)


def test_designed_gains_are_symmetric_on_a_symmetric_quad():
    # roll and pitch see the same plant on a square quad (Ixx = Iyy): the design must agree
    v = load_vehicle(EX / "reference_quad.toml")
    t = tune(v)
    assert t.config.loop("roll_rate").p == pytest.approx(t.config.loop("pitch_rate").p, rel=1e-12)
    assert t.config.loop("roll_angle").p == pytest.approx(t.config.loop("pitch_angle").p, rel=1e-12)


def test_file_without_gains_flies_on_designed_gains():
    v = load_vehicle(EX / "reference_quad.toml")
    assert not has_gains(v)
    a = simulate(v, "seed-steps", loops=("roll_angle",))
    b = simulate(v, "seed-steps", loops=("roll_angle",), controller=tune(v).config)
    assert a.metrics["roll_angle"].rise_time_s == b.metrics["roll_angle"].rise_time_s


def test_tune_cli_prints_a_control_table_and_writes_a_vehicle(tmp_path, capsys):
    src = EX / "reference_quad.toml"
    out = tmp_path / "tuned.toml"
    assert main(["tune", str(src), "--write", str(out)]) == 0
    text = capsys.readouterr().out
    table = tomllib.loads("\n".join(l for l in text.splitlines() if not l.startswith("# written")))
    v2 = load_vehicle(out)
    assert has_gains(v2)
    t = tune(load_vehicle(src))
    for name in LOOPS:
        assert table["control"][name]["p"] == pytest.approx(t.config.loop(name).p, rel=1e-5)
        assert v2.section("control").sub(name).number("p") == pytest.approx(t.config.loop(name).p, rel=1e-5)
    # the written file keeps every other table of the source
    assert tomllib.loads(out.read_text())["battery"] == tomllib.loads(src.read_text())["battery"]


def test_tune_cli_json_and_errors(tmp_path, capsys):
    assert main(["tune", str(EX / "hexacopter.toml"), "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["rotor"] == "seed000" and "[control]" in d["control_toml"]
    assert main(["tune", str(EX / "hexacopter.toml"), "--pm", "95"]) == 2
    assert "--pm" in capsys.readouterr().err
    src = tmp_path / "v.toml"
    src.write_text((EX / "reference_quad.toml").read_text())
    assert main(["tune", str(src), "--write", str(src)]) == 2
    assert "new file" in capsys.readouterr().err


@pytest.mark.parametrize("path", VEHICLES, ids=lambda p: p.stem)
def test_every_vehicle_runs_every_command(path, capsys):
    # every bundled vehicle: evaluate, evaluate --doc-tr 0.1, simulate seed-steps, tune.  The seed-000
    # constants file has no electrical parts: evaluate must say so in one line and point to the parts file.
    for cmd in (["evaluate"], ["evaluate", "--doc-tr", "0.1"], ["simulate", "--scenario", "seed-steps"], ["tune"]):
        code = main(cmd[:1] + [str(path)] + cmd[1:])
        err = capsys.readouterr().err
        if path.name == "mikrokopter_quad.toml" and cmd[0] == "evaluate":
            assert code == 2
            assert "propeller" in err and "required table is missing" in err
            assert "mikrokopter_quad_parts.toml" in err       # what would supply the missing tables
            assert err.count("\n") == 1 and "Traceback" not in err
            continue
        assert code == 0, (cmd, err)


def test_mikrokopter_from_parts_predicts_the_seed():
    # seed 000 §5 simulated figures: angle rise 0.196 s, overshoot 9.2 %, roll/pitch rate rise 0.26 s, yaw
    # rate rise 0.042 s.  Issue tolerances: angle rise 15 %, overshoot 35 %, rate rises 30 %.  Nothing is
    # fitted on the parts file (docs/control_seed000.md).
    v = load_vehicle(EX / "mikrokopter_quad_parts.toml")
    assert not v.has_section("rotor")
    r = simulate(v, "seed-steps")
    m = r.metrics
    for ax in ("roll_angle", "pitch_angle"):
        assert m[ax].rise_time_s == pytest.approx(0.196, rel=0.15)
        assert m[ax].overshoot_pct == pytest.approx(9.2, rel=0.35)
    for ax in ("roll_rate", "pitch_rate"):
        assert m[ax].rise_time_s == pytest.approx(0.26, rel=0.30)
    assert m["yaw_rate"].rise_time_s == pytest.approx(0.042, rel=0.30)


def test_control_table_with_only_a_rate_is_tuned_at_that_rate(tmp_path):
    # a [control] table may set the controller rate without any gains: the vehicle then flies on tuned
    # gains at that rate (it used to fail: "control.roll_rate.p: required field is missing")
    f = tmp_path / "rate_only.toml"
    f.write_text((EX / "reference_quad.toml").read_text() + "\n[control]\nsample_rate_hz = 400\n")
    v = load_vehicle(f)
    assert not has_gains(v)
    t = tune(v)
    assert t.config.sample_rate_hz == 400.0
    assert tomllib.loads(t.to_toml())["control"]["sample_rate_hz"] == 400
    r = simulate(v, "seed-steps", loops=("roll_angle",))
    assert 0.0 < r.metrics["roll_angle"].rise_time_s < 1.0
