"""Cascade structure (seed 000 eqs. (26)-(28)), the [control] table, and jitted == reference code."""

import numpy as np
import pytest

from nrotor import InputError
from nrotor.control.cascade import LOOPS, CascadeConfig, CascadeController, LoopGains, cascade_step
from nrotor.io.fields import Section


def test_table2_preset_is_printed_table():
    c = CascadeConfig.seed000_table2()
    assert c.sample_rate_hz == 487.0
    assert c.loop("roll_rate") == LoopGains(0.447, 1.0, (10.0, 9.72, 0.72))
    assert c.loop("pitch_angle") == LoopGains(2.114, 0.9979, (10.0, 9.777, 0.777))
    assert c.loop("yaw_rate") == LoopGains(4.467, 0.846, (10.0, 9.02, 0.02))


def test_jitted_cascade_equals_python_reference_on_random_signals():
    # The jitted kernel and the DiscreteTF-based class implement the same equations independently.
    cfg = CascadeConfig.seed000_table2(angle_output_scale=3.0)
    rng = np.random.default_rng(7)
    for closed in [(True, True), (False, True)]:
        ref_ctl = CascadeController(cfg, closed)
        gains, coef, scale = cfg.packed()
        state = np.zeros((5, 2))
        for _ in range(200):
            ref = rng.normal(size=5)
            meas = rng.normal(size=5)
            a = cascade_step(gains, coef, scale, state, ref, meas, np.array(closed))
            b = ref_ctl.update(ref, meas)
            assert a == pytest.approx(b, abs=1e-9)  # float rounding only


def test_rate_loop_first_tick_by_hand():
    # Eq. (26): U = P (w_sp - D(w~)).  Open roll angle loop, set-point 0.4, measured rate 0.1:
    # D gives 10 * 0.1 = 1.0 on the first sample, so U_phi = 0.447 * (0.4 - 1.0) = -0.2682.
    # Yaw, eq. (28): U_psi = 4.467 * I(0.2 - D(0)) = 4.467 * 0.2 = 0.8934 (I(z) passes x[0] on tick 0).
    cfg = CascadeConfig.seed000_table2()
    ctl = CascadeController(cfg, (False, True))
    out = ctl.update([0.4, 0.0, 0.2, 0.0, 0.0], [0.1, 0.0, 0.0, 0.0, 0.0])
    assert out[0] == pytest.approx(-0.2682, abs=1e-12)
    assert out[2] == pytest.approx(0.8934, abs=1e-12)


def test_angle_loop_output_is_scaled_pid_of_error():
    # Eq. (27): w_sp = s * P * I(ref - D(angle)).  Zero measurement, ref 0.4, s = 2:
    # tick 0: I passes 0.4 -> w_sp = 2 * 2.114 * 0.4 = 1.6912; tick 1: I = 0.4 + 0.4 - 0.9979*0.4 = 0.40084.
    cfg = CascadeConfig.seed000_table2(angle_output_scale=2.0)
    ctl = CascadeController(cfg)
    w0 = ctl.update([0, 0, 0, 0.4, 0], np.zeros(5))[3]
    w1 = ctl.update([0, 0, 0, 0.4, 0], np.zeros(5))[3]
    assert w0 == pytest.approx(1.6912, abs=1e-12)
    assert w1 == pytest.approx(2 * 2.114 * 0.40084, abs=1e-12)


def test_control_table_overrides_preset_and_validates():
    s = Section({"preset": "seed000_table2", "angle_output_scale": 4.0, "roll_rate": {"p": 0.5}}, "v.toml",
                "control")
    c = CascadeConfig.from_section(s)
    assert c.loop("roll_rate").p == 0.5 and c.loop("roll_rate").d == (10.0, 9.72, 0.72)
    assert c.angle_output_scale == 4.0
    with pytest.raises(InputError, match=r"v.toml: control.roll_rate.p.*required"):
        CascadeConfig.from_section(Section({"roll_rate": {"i": 0.9}}, "v.toml", "control"))
    with pytest.raises(InputError, match=r"control.yaw_rate.d.*\|c\| < 1"):
        CascadeConfig.from_section(Section({"preset": "seed000_table2", "yaw_rate": {"d": [1, 0, 1.5]}},
                                           "v.toml", "control"))
    with pytest.raises(InputError, match="unknown field"):
        CascadeConfig.from_section(Section({"preset": "seed000_table2", "rol_rate": {}}, "v.toml", "control"))
    with pytest.raises(InputError, match="must be one of"):
        CascadeConfig.from_section(Section({"preset": "table3"}, "v.toml", "control"))
    assert set(c.to_dict()["loops"]) == set(LOOPS)
