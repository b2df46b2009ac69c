"""Sensor block: gyro low-pass H_vel and complementary filter H_ang, against closed forms."""

import math

import control
import numpy as np
import pytest

from nrotor import InputError
from nrotor.model.dynamics import quat_from_euler, quat_to_rotation
from nrotor.io.fields import Section
from nrotor.model.sensors import (ComplementaryFilter, GyroFilter, SensorConfig, accel_angles, angle_estimate_tf,
                            complementary_gain, complementary_step, complementary_tf, gyro_lpf_step, gyro_tf,
                            lpf_alpha)

DT = 1 / 487


def mag(sys, f_hz, dt=None):
    s = 2j * math.pi * f_hz
    return abs(complex(sys(np.exp(s * dt) if dt else s)))


@pytest.mark.parametrize("fc", [10.0, 40.0, 100.0])
def test_gyro_lpf_dc_gain_one_and_minus_3db_at_cutoff(fc):
    hc, hd = gyro_tf(fc), gyro_tf(fc, DT)
    assert control.dcgain(hc) == pytest.approx(1.0, rel=1e-14)
    assert control.dcgain(hd) == pytest.approx(1.0, rel=1e-14)
    # continuous: |1 / (j w_c / w_c + 1)| = 1 / sqrt(2); discrete: alpha chosen for exactly the same
    assert mag(hc, fc) == pytest.approx(1 / math.sqrt(2), rel=1e-13)
    assert mag(hd, fc, DT) == pytest.approx(1 / math.sqrt(2), rel=1e-12)
    # and it is a low-pass: gain falls monotonically above the cutoff
    assert mag(hd, 2 * fc, DT) < mag(hd, fc, DT) < mag(hd, fc / 2, DT)


def test_discrete_step_response_is_the_difference_equation():
    a = lpf_alpha(40.0, DT)
    # hand: y_k = y_{k-1} + a (1 - y_{k-1}), y_{-1} = 0  =>  y_k = 1 - (1 - a)^(k+1)
    k = np.arange(50)
    closed = 1 - (1 - a) ** (k + 1)
    y, out = 0.0, []
    for _ in k:
        y = gyro_lpf_step(y, 1.0, a)
        out.append(y)
    assert out == pytest.approx(closed, abs=1e-14)
    resp = control.forced_response(gyro_tf(40.0, DT), T=k * DT, U=np.ones(50))
    assert np.ravel(resp.outputs) == pytest.approx(closed, abs=1e-12)
    assert GyroFilter(40.0).filter(np.ones(50)) == pytest.approx(closed, abs=1e-14)


def test_filtered_white_noise_variance_matches_closed_form():
    # White noise of variance s^2 through y_k = (1-a) y_{k-1} + a x_k has variance s^2 a / (2 - a).
    f = GyroFilter(40.0, noise_std=0.1, seed=7)
    y = f.filter(np.zeros(60000))[200:]
    a = f.alpha
    expected = 0.01 * a / (2 - a)
    # The samples are correlated (pole 1 - a = 0.60): effective sample size ~ N (1 - p^2)/(1 + p^2) ~ 27000,
    # so the relative standard error of the variance is ~ sqrt(2 / 27000) = 0.9 %; allow 4 %.
    assert y.var() == pytest.approx(expected, rel=0.04)


def test_noise_is_reproducible_with_a_seed():
    a = GyroFilter(noise_std=0.05, bias=0.01, seed=42).filter(np.zeros(100))
    b = GyroFilter(noise_std=0.05, bias=0.01, seed=42).filter(np.zeros(100))
    c = GyroFilter(noise_std=0.05, bias=0.01, seed=43).filter(np.zeros(100))
    assert np.array_equal(a, b)
    assert not np.allclose(a, c)
    n1 = ComplementaryFilter(accel_noise_std=0.01, seed=5).run(np.zeros(50), np.zeros(50))
    n2 = ComplementaryFilter(accel_noise_std=0.01, seed=5).run(np.zeros(50), np.zeros(50))
    assert np.array_equal(n1, n2) and np.any(n1 != 0)
    # the draw helper for jitted loops returns the same numbers as the class uses
    g = GyroFilter(noise_std=0.05, seed=42)
    assert g.noise(3) == pytest.approx(0.05 * np.random.default_rng(42).standard_normal(3))


def test_complementary_filter_passes_a_static_tilt():
    # gyro reads 0, accelerometer angle 0.3 rad, estimate from 0: a_N = 0.3 (1 - k^N) (hand, geometric sum)
    k = complementary_gain(0.5, DT)
    f = ComplementaryFilter(0.5)
    est = f.run(np.zeros(2000), np.full(2000, 0.3))
    n = np.arange(1, 2001)
    assert est == pytest.approx(0.3 * (1 - k ** n), abs=1e-13)
    # continuous limit: residual 0.3 exp(-t / tau); k^N = exp(-N ln(1 + dt/tau)) differs from it by
    # exp(N dt^2 / (2 tau^2)) = 1.017 over these 2000 steps, hence 2 %
    assert 0.3 - est[-1] == pytest.approx(0.3 * math.exp(-2000 * DT / 0.5), rel=0.02)


def test_complementary_filter_reproduces_a_moving_angle_exactly():
    # Complementary property: with r_k = (theta_k - theta_{k-1}) / dt and a_acc = theta_k, the estimate
    # started at theta_0 stays theta_k (k (a + theta_k - theta_{k-1}) + (1 - k) theta_k = theta_k).
    t = np.arange(1, 1000) * DT
    theta = 0.4 * np.sin(3 * t) + 0.1 * t
    prev = np.r_[0.0, theta[:-1]]
    f = ComplementaryFilter(0.3)
    est = f.run((theta - prev) / DT, theta)
    assert est == pytest.approx(theta, abs=1e-12)


def test_complementary_filter_rejects_gyro_bias_drift():
    # Constant gyro bias b, true angle 0: steady error k dt b / (1 - k) = tau b exactly with k = tau/(tau+dt);
    # pure integration would drift b t.
    b, tau = 0.02, 0.5
    k = complementary_gain(tau, DT)
    a, hist = 0.0, []
    for _ in range(5000):
        a = complementary_step(a, b, 0.0, DT, k)
        hist.append(a)
    assert hist[-1] == pytest.approx(tau * b, rel=1e-6)       # remaining transient k^5000 ~ 1e-9
    assert b * 5000 * DT > 10 * hist[-1]
    # same from the continuous transfer function: the rate path has DC gain tau
    assert control.dcgain(complementary_tf(tau)[0, 0]) == pytest.approx(tau)
    assert control.dcgain(complementary_tf(tau, DT)[0, 0]) == pytest.approx(tau, rel=1e-12)
    assert control.dcgain(complementary_tf(tau, DT)[0, 1]) == pytest.approx(1.0, rel=1e-12)


def test_angle_estimate_tf():
    # ideal gyro: rate path tau s/(tau s + 1) plus accel path 1/(tau s + 1) = 1 at every frequency
    h = angle_estimate_tf(0.5, None)
    for f in (0.01, 1.0, 30.0):
        assert mag(h, f) == pytest.approx(1.0, rel=1e-9)
    hd = angle_estimate_tf(0.5, None, DT)
    assert mag(hd, 5.0, DT) == pytest.approx(1.0, rel=1e-9)
    # with the 40 Hz gyro low-pass: DC 1, and at high frequency it follows H_vel (rolls off)
    h40 = angle_estimate_tf(0.5, 40.0)
    assert control.dcgain(h40) == pytest.approx(1.0)
    assert mag(h40, 200.0) == pytest.approx(mag(gyro_tf(40.0), 200.0), rel=0.02)   # accel path ~1/(tau w)


def test_accel_angles_recover_tilt_at_rest():
    g = 9.81
    for phi, th in [(0.2, -0.1), (-0.7, 0.4), (1.2, 0.0)]:
        R = quat_to_rotation(quat_from_euler(phi, th, 0.9))
        f_b = R.T @ np.array([0.0, 0.0, -g])          # specific force at rest, body frame
        assert accel_angles(f_b) == pytest.approx([phi, th], abs=1e-12)


def test_sensor_config_from_section():
    c = SensorConfig.from_section(Section({}, "q.toml", "sensors"))
    assert (c.sample_rate_hz, c.gyro_cutoff_hz, c.complementary_time_constant_s) == (487.0, 40.0, 0.5)
    assert c.gyro_alpha == pytest.approx(lpf_alpha(40.0, DT))
    c = SensorConfig.from_section(Section({"gyro_cutoff_hz": 25, "gyro_noise_std_rpm": 1.0, "seed": 3},
                                          "q.toml", "sensors"))
    assert c.gyro_noise_std_rad_per_s == pytest.approx(2 * math.pi / 60) and c.seed == 3
    with pytest.raises(InputError, match="Nyquist"):
        SensorConfig.from_section(Section({"gyro_cutoff_hz": 300}, "q.toml", "sensors"))
    with pytest.raises(InputError, match="unknown field"):
        SensorConfig.from_section(Section({"gyro_cuttoff_hz": 30}, "q.toml", "sensors"))
    with pytest.raises(InputError, match="Nyquist"):
        lpf_alpha(250.0, DT)
    with pytest.raises(InputError, match="time constant"):
        complementary_gain(-1.0, DT)
    with pytest.raises(InputError, match="noise_std"):
        GyroFilter(noise_std=-1.0)


def test_three_axis_filtering_equals_per_axis_and_config_builds_filters():
    sig = np.column_stack([np.ones(20), np.linspace(0, 1, 20), np.sin(np.arange(20.0))])
    multi = GyroFilter(30.0).filter(sig)
    for k in range(3):
        assert multi[:, k] == pytest.approx(GyroFilter(30.0).filter(sig[:, k]), abs=1e-15)
    c = SensorConfig(gyro_cutoff_hz=30.0, gyro_bias_rad_per_s=0.01, complementary_time_constant_s=0.2, seed=9)
    g = c.gyro_filter()
    assert g.alpha == pytest.approx(lpf_alpha(30.0, DT)) and g.bias == 0.01 and g.seed == 9
    assert c.complementary_filter().k == pytest.approx(0.2 / (0.2 + DT))
