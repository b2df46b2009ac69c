"""Identification of the MikroKopter unknowns against seed 000's simulated angle step."""

from pathlib import Path

import pytest

from nrotor import InputError
from nrotor.analysis.identify import identify, step_response_metrics
from nrotor.analysis.simulation import simulate
from nrotor.model.vehicle import load_vehicle

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


@pytest.fixture(scope="module")
def quad():
    return load_vehicle(EXAMPLES / "mikrokopter_quad.toml")


def test_example_reproduces_seed_angle_step(quad):
    # Seed 000 §5 simulated 0.4 rad step: rise 0.196 s, overshoot 9.2 %.  The example file holds the
    # identified values rounded to 4 digits; the sample-based rise time is quantised to 1/487 s, so
    # allow two samples (4.1 ms) and 0.3 overshoot points (rounding of the stored values).
    r = simulate(quad, "seed-steps", loops=("roll_angle", "pitch_angle"))
    for loop in ("roll_angle", "pitch_angle"):
        m = r.metrics[loop]
        assert abs(m.rise_time_s - 0.196) <= 2 / 487
        assert m.overshoot_pct == pytest.approx(9.2, abs=0.3) if loop == "roll_angle" else \
            m.overshoot_pct == pytest.approx(9.2, abs=0.6)   # pitch: I_y 1.8 % above I_x (battery box)


def test_identification_recovers_known_parameters_from_synthetic_target(quad):
    # Independent check of the routine: make a target with known (gain 40 rad/s, scale 3.0), then
    # identify from the example's values (58.05, 4.87).  Two targets, two unknowns: the solution is
    # locally unique (sensitivity matrix below is well conditioned), so it must come back to < 1 %.
    truth = {"pwm_gain": 40.0, "angle_output_scale": 3.0}
    m = step_response_metrics(quad, truth, interpolate=True)
    r = identify(quad, {"rise_time_s": m.rise_time_s, "overshoot_pct": m.overshoot_pct})
    assert r.success
    for k, v in truth.items():
        assert r.values[k] == pytest.approx(v, rel=0.01)
    # the rotor time constant barely moves the angle-step overshoot: it is not identifiable from it
    s = r.sensitivity
    assert abs(s["time_constant"]["overshoot_pct"]) < 0.3 * abs(s["pwm_gain"]["overshoot_pct"])


def test_identify_rejects_underdetermined_or_bad_requests(quad):
    with pytest.raises(InputError, match="cannot be identified from 1"):
        identify(quad, {"rise_time_s": 0.2})
    with pytest.raises(InputError, match="distinct names"):
        identify(quad, {"rise_time_s": 0.2, "overshoot_pct": 9}, unknowns=("pwm_gain", "mass"))
    with pytest.raises(InputError, match="> 0"):
        identify(quad, {"rise_time_s": -0.2, "overshoot_pct": 9})
