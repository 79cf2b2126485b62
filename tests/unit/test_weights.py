"""Weighting functions (3.4.1) and augmented plants."""
import numpy as np
import pytest
import control

from lmicontrol.errors import ConfigError
from lmicontrol.weights import (Weight, weight_from_spec, performance_weight, robustness_weight,
                                diagonal_weight)
from lmicontrol.interconnect import (mixed_sensitivity_plant, weighted_disturbance_plant,
                                     improper_weight_times_plant, feedback_loops)
from lmicontrol.models import TwoLinkManipulator, RTAC

W1_SPEC = {"given": "inverse", "gain": 1.25, "zeros": [-0.007, -0.007], "poles": [-0.7826, -0.7826]}
W2_SPEC = {"given": "inverse", "gain": 1e-4, "zeros": [-1e7], "poles": [-10.0]}
W3_SPEC = {"given": "inverse", "gain": 25.0, "zeros": [], "poles": [-0.5, -0.5]}


def test_performance_weight_limits():
    W = performance_weight(M_s=2.0, omega_b=1.0, epsilon=1e-3, k=2)
    assert 1 / abs(W(1e-8j)) == pytest.approx(1e-3, rel=1e-6)     # |S| <= epsilon at DC
    assert 1 / abs(W(1e8j)) == pytest.approx(2.0, rel=1e-6)       # |S| <= M_s at high frequency
    Wu = robustness_weight(M_u=2.0, omega_bc=10.0, epsilon1=1e-2, k=1)
    assert 1 / abs(Wu(1e-8j)) == pytest.approx(2.0, rel=1e-6)
    assert 1 / abs(Wu(1e8j)) == pytest.approx(1e-2, rel=1e-6)
    with pytest.raises(ConfigError):
        performance_weight(M_s=-1, omega_b=1, epsilon=0.1)


def test_weight_from_inverse_spec_section_5_4_1():
    W1 = weight_from_spec(W1_SPEC, "W1")
    s = 0.3j
    assert W1(s) == pytest.approx(((s + 0.7826) ** 2) / (1.25 * (s + 0.007) ** 2))
    W3 = weight_from_spec(W3_SPEC, "W3")
    assert not W3.is_proper and W3.relative_degree == -2
    assert W3(s) == pytest.approx((s + 0.5) ** 2 / 25)


def test_missile_highpass_weight_with_zeros_at_origin_is_accepted():
    W2 = weight_from_spec({"given": "direct", "num": [9.678, 0.029, 0, 0],
                           "den": [1, 1.206e4, 1.136e7, 1.066e10]}, "W2")
    assert W2.is_proper and W2.ss().nstates == 3


def test_unstable_weight_is_rejected():
    with pytest.raises(ConfigError, match="W1 is not stable"):
        weight_from_spec({"given": "direct", "gain": 1.0, "zeros": [], "poles": [0.5]}, "W1")
    # the inverse of a non-minimum-phase statement has an unstable pole
    with pytest.raises(ConfigError, match="not stable"):
        weight_from_spec({"given": "inverse", "gain": 1.0, "zeros": [2.0], "poles": [-1.0]}, "W3")


def test_non_minimum_phase_weight_is_rejected():
    with pytest.raises(ConfigError, match="non-minimum-phase"):
        weight_from_spec({"given": "direct", "gain": 1.0, "zeros": [3.0], "poles": [-1.0]}, "W2")


def test_improper_weight_times_strictly_proper_plant_is_exact():
    G = TwoLinkManipulator().linearize(0, np.pi)
    W3 = weight_from_spec(W3_SPEC, "W3")
    C_x, D_u, Ar, *_ = improper_weight_times_plant(W3, G)
    assert Ar.shape == (0, 0)  # no added states, no fast poles
    W3G = control.ss(G.A, G.B, C_x, D_u)
    for w in [1e-3, 0.5, 3.0, 1e3]:
        np.testing.assert_allclose(W3G(1j * w), W3(1j * w) * G(1j * w), rtol=1e-10)
    # a weight whose degree excess exceeds the plant's relative degree is refused
    with pytest.raises(ConfigError, match="not proper"):
        improper_weight_times_plant(Weight((1, 0, 0, 0), (1,), "W"), G)


def test_mixed_sensitivity_plant_frequency_response():
    G = TwoLinkManipulator().linearize(0, np.pi)
    W1, W2, W3 = (weight_from_spec(s, n) for s, n in [(W1_SPEC, "W1"), (W2_SPEC, "W2"), (W3_SPEC, "W3")])
    P, sizes = mixed_sensitivity_plant(G, W1, W2, W3)
    assert P.nstates == 10 and sizes == {"n_w": 2, "n_u": 2, "n_z": 6, "n_y": 2}
    for w in [0.01, 1.0, 100.0]:
        s = 1j * w
        Pw, Gw, I = P(s), G(s), np.eye(2)
        np.testing.assert_allclose(Pw[0:2, 0:2], W1(s) * I, rtol=1e-9)
        np.testing.assert_allclose(Pw[0:2, 2:4], -W1(s) * Gw, rtol=1e-9, atol=1e-14)
        np.testing.assert_allclose(Pw[2:4, 2:4], W2(s) * I, rtol=1e-9)
        np.testing.assert_allclose(Pw[4:6, 2:4], W3(s) * Gw, rtol=1e-9, atol=1e-14)
        np.testing.assert_allclose(Pw[6:8], np.hstack([I, -Gw]), rtol=1e-9, atol=1e-14)
    # with a controller, the closed loop equals [W1 S; W2 KS; W3 T] computed directly
    K = control.ss(control.tf([[[2.0, 1.0], [0.0]], [[0.0], [2.0, 1.0]]], [[[0.1, 1.0], [1.0]], [[1.0], [0.1, 1.0]]]))
    loops = feedback_loops(G, K)
    closed = P.lft(K, nu=2, ny=2)  # python-control: u = K y (positive feedback)
    s = 1j * 0.7
    np.testing.assert_allclose(closed(s)[0:2], W1(s) * loops["S"](s), rtol=1e-8)
    np.testing.assert_allclose(closed(s)[4:6], W3(s) * loops["T"](s), rtol=1e-8)


def test_weighted_disturbance_plant_rtac():
    G = RTAC().linearize(np.pi / 4)
    W2 = weight_from_spec({"given": "inverse", "gain": 0.2}, "W2")
    W3 = weight_from_spec({"given": "inverse", "gain": 10.0, "zeros": [-0.1], "poles": [-10.0]}, "W3")
    P, sizes = weighted_disturbance_plant(G, 1, W2, W3)
    assert sizes == {"n_w": 1, "n_u": 1, "n_z": 3, "n_y": 2} and P.nstates == 6
    s = 2.0j
    np.testing.assert_allclose(P(s)[0, 1], 5.0)
    np.testing.assert_allclose(P(s)[1:3, 0], W3(s) * G(s)[:, 0], rtol=1e-9)
    np.testing.assert_allclose(P(s)[3:5, :], G(s), rtol=1e-9)
    assert np.all(P.D[3:5, 0] == 0)  # noise-free measurement: singular D21


def test_diagonal_weight_shape():
    W = diagonal_weight(weight_from_spec(W1_SPEC, "W1"), 2)
    assert W.nstates == 4 and W.ninputs == 2
