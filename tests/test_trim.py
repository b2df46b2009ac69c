"""Hover trim for redundant layouts (seed 002 eq. (6) with eq. (17) B_f)."""

import numpy as np
import pytest

from nrotor import InputError
from nrotor.model.allocation import effectiveness_matrix
from nrotor.model.trim import hover_trim, nonnegative_trim_exists
from nrotor.model.vehicle import Vehicle, coaxial_star_rotors, star_rotors, star_with_centre_pair_rotors

G = 9.80665
INERTIA = [0.1, 0.1, 0.2]


def _hexa_centre_pair(eff=None):
    v = Vehicle.from_rotors(star_with_centre_pair_rotors(4, 0.6, spacing_m=0.1), 12.0, INERTIA)
    if eff is not None:
        v = v.with_failures(eff)
    return v


def _linear_thrust_maps(gains):
    """Rotor i gives gains[i] * sigma^2 newton at throttle sigma (a monotone map)."""
    return [lambda s, k=k: k * s * s for k in gains]


def _balanced(B, f, w):
    # 1e-12 relative: the trims are direct linear solves (or rescaled exactly onto the lift
    # row), so only a few ulps of rounding in B @ f remain.
    target = np.array([w, 0, 0, 0])
    return np.linalg.norm(B @ f - target) <= 1e-12 * w


@pytest.mark.parametrize("method", ["least_squares", "equal_thrust", "equal_throttle"])
def test_every_method_balances_the_coaxial_hexacopter(method):
    v = _hexa_centre_pair()
    B = effectiveness_matrix(v, 0.025)
    w = v.mass_kg * G
    maps = _linear_thrust_maps([80.0] * 6)
    t = hover_trim(B, w, method, thrust_at_throttle=maps)
    assert _balanced(B, t.thrusts_n, w)
    assert t.residual <= 1e-12
    assert np.all(t.thrusts_n >= 0)


def test_least_squares_is_lstsq_minimum_norm_with_a_failed_rotor():
    # rotor 1 at half efficiency: equal thrusts no longer balance, the minimum-norm
    # solution must be exactly numpy's lstsq answer (an independent SVD-based solve)
    v = _hexa_centre_pair([0.5, 1, 1, 1, 1, 1])
    B = effectiveness_matrix(v, 0.025)
    w = v.mass_kg * G
    t = hover_trim(B, w)
    ref = np.linalg.lstsq(B, np.array([w, 0, 0, 0]), rcond=None)[0]
    # 1e-12 relative: two SVD solves of the same 4 x 6 system agree to rounding
    assert np.allclose(t.thrusts_n, ref, rtol=1e-12, atol=1e-12 * w)
    assert _balanced(B, t.thrusts_n, w)
    # and it is the *minimum* norm: adding any null-space direction makes it longer
    null = np.linalg.svd(B)[2][4:]
    for z in null:
        assert np.linalg.norm(t.thrusts_n + 0.1 * z) > np.linalg.norm(t.thrusts_n)
    with pytest.raises(InputError, match="do not balance"):
        hover_trim(B, w, "equal_thrust")


@pytest.mark.parametrize("rotors", [star_rotors(4, 0.3), star_rotors(6, 0.4), star_rotors(8, 0.5),
                                    coaxial_star_rotors(4, 0.4, 0.1), coaxial_star_rotors(3, 0.4, 0.1)])
@pytest.mark.parametrize("method", ["least_squares", "equal_thrust", "equal_throttle"])
def test_star_layouts_give_equal_thrusts_for_all_methods(rotors, method):
    v = Vehicle.from_rotors(rotors, 2.0, INERTIA)
    B = effectiveness_matrix(v, 0.02)
    w = 2.0 * G
    n = len(rotors)
    t = hover_trim(B, w, method, thrust_at_throttle=lambda s: np.full(n, 30.0 * s))
    # equal thrust W / n: closed form
    assert np.allclose(t.thrusts_n, w / n, rtol=1e-12)


def test_equal_throttle_with_different_centre_propulsors():
    # outer rotors give 60 s^2 N, centre pair 120 s^2 N (bigger propellers). Lift balance:
    # 4*60 s^2 + 2*120 s^2 = 480 s^2 = W  ->  s = sqrt(W / 480); thrusts 60 s^2 and 120 s^2.
    v = _hexa_centre_pair()
    B = effectiveness_matrix(v, 0.025)
    w = v.mass_kg * G
    t = hover_trim(B, w, "equal_throttle", thrust_at_throttle=_linear_thrust_maps([60.0] * 4 + [120.0] * 2))
    s = np.sqrt(w / 480.0)
    # brentq to xtol 1e-15 on sigma, then exact rescale onto the lift row: 1e-12 relative
    assert t.throttle == pytest.approx(s, rel=1e-12)
    assert np.allclose(t.thrusts_n, [60 * s * s] * 4 + [120 * s * s] * 2, rtol=1e-12)
    assert _balanced(B, t.thrusts_n, w)


def test_equal_throttle_errors():
    v = _hexa_centre_pair()
    B = effectiveness_matrix(v, 0.025)
    w = v.mass_kg * G
    with pytest.raises(InputError, match="needs thrust_at_throttle"):
        hover_trim(B, w, "equal_throttle")
    with pytest.raises(InputError, match="cannot hover"):
        hover_trim(B, w, "equal_throttle", thrust_at_throttle=lambda s: np.full(6, 1.0 * s))
    # unequal outer rotors leave a roll/pitch moment
    with pytest.raises(InputError, match="do not balance"):
        hover_trim(B, w, "equal_throttle", thrust_at_throttle=_linear_thrust_maps([50, 60, 60, 60, 90, 90]))


def test_no_nonnegative_trim_raises():
    # quad with rotor 1 failed: with 3 rotors the yaw moment of a flat quad cannot be
    # balanced with pure lift (Du et al. 2015: a quad is uncontrollable after one failure)
    v = Vehicle.star(4, 0.3, 1.0, INERTIA).with_failures([0, 1, 1, 1])
    B = effectiveness_matrix(v, 0.02)
    assert not nonnegative_trim_exists(B, G)
    for method in ("least_squares", "equal_thrust"):
        with pytest.raises(InputError):
            hover_trim(B, G, method)
    # a hexacopter survives one failure: by symmetry the minimum-norm trim puts the rotor
    # opposite the failed one to zero and the other four at W / 4 (closed form)
    h = Vehicle.star(6, 0.3, 1.0, INERTIA).with_failures([0, 1, 1, 1, 1, 1])
    th = hover_trim(effectiveness_matrix(h, 0.02), G).thrusts_n
    assert np.allclose(th, [0, G / 4, G / 4, 0, G / 4, G / 4], atol=1e-12 * G)


def test_negative_minimum_norm_with_a_feasible_trim_says_so():
    # four rotors on the x axis at x = -0.1, 0.1, 0.2, 1.5 m (pitch row = x, seed 002 eq. (17)
    # with r cos(phi) = x); the far rotor must push "down" in the minimum-norm solution
    # (-0.0378 W, from B^T (B B^T)^-1 e_1 by hand), while e.g. f = W (0.9375, 0, 0, 0.0625) is: a non-negative trim exists.
    B = np.array([[1, 1, 1, 1.0], [0, 0, 0, 0], [-0.1, 0.1, 0.2, 1.5], [0, 0, 0, 0]])
    assert np.allclose(B @ np.array([0.9375, 0, 0, 0.0625]), [1, 0, 0, 0])
    assert nonnegative_trim_exists(B, 1.0)
    assert np.linalg.lstsq(B, [1, 0, 0, 0], rcond=None)[0][3] < 0
    with pytest.raises(InputError, match="negative thrust on rotor 4"):
        hover_trim(B, 1.0)


@pytest.mark.parametrize("bad", [dict(B_f=np.ones((3, 4))), dict(weight_n=-1.0), dict(method="median"),
                                 dict(B_f=np.full((4, 4), np.nan))])
def test_bad_input(bad):
    args = dict(B_f=effectiveness_matrix(Vehicle.star(4, 0.3, 1.0, INERTIA), 0.02), weight_n=G,
                method="least_squares")
    args.update(bad)
    with pytest.raises(InputError):
        hover_trim(args["B_f"], args["weight_n"], args["method"])


def test_to_dict_is_json_safe():
    import json
    t = hover_trim(effectiveness_matrix(Vehicle.star(4, 0.3, 1.0, INERTIA), 0.02), G)
    d = json.loads(json.dumps(t.to_dict()))
    assert d["method"] == "least_squares" and len(d["thrusts_n"]) == 4
