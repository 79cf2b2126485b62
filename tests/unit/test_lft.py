"""Tests of the LFT utilities (lmicontrol.lft) and of the LFT plants of the missile and RTAC cases."""
import numpy as np
import control
import pytest

from lmicontrol.errors import ConfigError
from lmicontrol.lft import (AffineParameterDependentSystem, ParameterBox, affine_to_lft,
                            lower_lft, scheduled_controller_matrices, theta_matrix, upper_lft)
from lmicontrol.cases import missile, rtac


def _assert_same_realization(G, H, atol=1e-9):
    for a, b in zip(control.ssdata(G), control.ssdata(H)):
        np.testing.assert_allclose(a, b, atol=atol, rtol=1e-9)


def _random_affine(seed, n=3, m=2, p=2, K=2, descriptor=False):
    rng = np.random.default_rng(seed)
    M0 = rng.normal(size=(n + p, n + m))
    terms = [rng.normal(size=(n + p, n + m)) * (rng.random((n + p, n + m)) < 0.4) for _ in range(K)]
    box = ParameterBox(tuple(f"p{i}" for i in range(K)), tuple(rng.uniform(-3, 0, K)),
                       tuple(rng.uniform(0.5, 4, K)))
    if descriptor:
        E0 = np.eye(n) * 5 + 0.1 * rng.normal(size=(n, n))
        Et = [0.3 * rng.normal(size=(n, n)) for _ in range(K)]
        return AffineParameterDependentSystem(M0, terms, n, box, E0, Et)
    return AffineParameterDependentSystem(M0, terms, n, box)


# -- normalization -----------------------------------------------------------------------
def test_parameter_box_normalization_round_trip():
    box = ParameterBox(("Z", "M"), (0.5, 0.0), (4.0, 106.0))
    np.testing.assert_allclose(box.normalize([0.5, 0.0]), [-1, -1])
    np.testing.assert_allclose(box.normalize([4.0, 106.0]), [1, 1])
    np.testing.assert_allclose(box.normalize([2.25, 53.0]), [0, 0])
    p = np.array([1.3, 77.0])
    np.testing.assert_allclose(box.denormalize(box.normalize(p)), p)
    assert box.contains([4.0, 0.0]) and not box.contains([4.1, 0.0])
    assert box.normalized_corners().shape == (4, 2)


def test_parameter_box_rejects_inverted_range():
    with pytest.raises(ConfigError):
        ParameterBox(("a",), (1.0,), (0.0,))


def test_theta_matrix_repeats_blocks():
    T = theta_matrix([0.5, -0.25], [2, 1])
    np.testing.assert_allclose(T, np.diag([0.5, 0.5, -0.25]))


# -- affine -> LFT round trip ------------------------------------------------------------
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_affine_to_lft_round_trip(seed):
    sys = _random_affine(seed)
    lft = affine_to_lft(sys)
    rng = np.random.default_rng(100 + seed)
    for theta in np.vstack([sys.box.normalized_corners(), rng.uniform(-1, 1, (10, 2))]):
        p = sys.box.denormalize(theta)
        _assert_same_realization(lft.frozen(p), sys.state_space(p))
    # r_i = rank of each term (no redundant channels)
    assert lft.block_sizes == [np.linalg.matrix_rank(h * M) for h, M in
                               zip(sys.box.half_width, sys.system_terms)]


@pytest.mark.parametrize("seed", [3, 4])
def test_descriptor_lft_represents_inverse_exactly(seed):
    """E(p) enters as E(p)^-1 (rational in p): the LFT must still be exact."""
    sys = _random_affine(seed, descriptor=True)
    lft = affine_to_lft(sys)
    assert np.any(lft.plant.D[:lft.r, :lft.r])          # D_theta_theta != 0: rational dependence
    rng = np.random.default_rng(seed)
    for theta in rng.uniform(-1, 1, (10, 2)):
        p = sys.box.denormalize(theta)
        _assert_same_realization(lft.frozen(p), sys.state_space(p), atol=1e-8)


def test_upper_lft_detects_wrong_parameter():
    """The round-trip check can fail: a wrong Theta gives a different plant."""
    sys = _random_affine(0)
    lft = affine_to_lft(sys)
    p = sys.box.denormalize([0.3, -0.2])
    q = sys.box.denormalize([0.31, -0.2])
    assert np.max(np.abs(lft.frozen(q).A - sys.state_space(p).A)) > 1e-4


def test_lower_lft_matches_explicit_formula():
    rng = np.random.default_rng(7)
    k, p2, m2, r = 3, 2, 1, 2
    K = control.ss(rng.normal(size=(k, k)), rng.normal(size=(k, p2 + r)),
                   rng.normal(size=(m2 + r, k)), 0.2 * rng.normal(size=(m2 + r, p2 + r)))
    Theta = np.diag([0.4, -0.7])
    Kf = lower_lft(K, Theta, r)
    # frequency-domain check: F_l(K, Theta) = K11 + K12 Theta (I - K22 Theta)^-1 K21
    for s in (0.3j, 2.0 + 1j):
        G = np.asarray(K(s))
        K11, K12, K21, K22 = G[:m2, :p2], G[:m2, p2:], G[m2:, :p2], G[m2:, p2:]
        expected = K11 + K12 @ Theta @ np.linalg.solve(np.eye(r) - K22 @ Theta, K21)
        np.testing.assert_allclose(np.asarray(Kf(s)).reshape(m2, p2), expected, rtol=1e-9, atol=1e-12)
    A, B, C, D = scheduled_controller_matrices(K, Theta, r)
    assert A.shape == (k, k) and B.shape == (k, p2) and C.shape == (m2, k) and D.shape == (m2, p2)


# -- missile LFT plant --------------------------------------------------------------------
def test_missile_lft_plant_matches_frozen_model(config):
    from lmicontrol.models.missile import MissileModel

    dp = missile.lft_plant(config)
    P = dp.plant
    assert dp.block_sizes == [1, 1] and dp.nmeas == 2 and dp.ncon == 1
    assert (P.nstates, P.ninputs, P.noutputs) == (6, 4, 6)     # 2 plant + 1 W1 + 3 W2 states
    model = MissileModel()
    rng = np.random.default_rng(0)
    W1 = control.tf([2.01], [1, 0.201])
    W2 = control.tf([9.678, 0.029, 0, 0], [1, 1.206e4, 1.136e7, 1.066e10])
    for theta in np.vstack([dp.lft.box.normalized_corners(), rng.uniform(-1, 1, (3, 2))]):
        z, m = dp.lft.box.denormalize(theta)
        Pf = upper_lft(P, theta_matrix(theta, dp.block_sizes), dp.lft.r)   # inputs [r, dm]
        G = model.state_space(z, m)
        for s in (0.05j, 1j, 30j, 3e3j):
            Gs = np.asarray(G(s)).reshape(2, 1)
            Ps = np.asarray(Pf(s)).reshape(4, 2)
            e_r, e_u = 1.0, -Gs[0, 0]                  # e = r - a_zv
            expected = np.array([[W1(s) * e_r, W1(s) * e_u],
                                 [0.0, W2(s)],
                                 [e_r, e_u],
                                 [0.0, Gs[1, 0]]])
            np.testing.assert_allclose(Ps, expected, rtol=1e-7, atol=1e-9)


# -- RTAC LFT plant (section 6.4): E(p1)^-1 represented exactly ------------------------------
def test_rtac_lft_plant_matches_descriptor_model(config):
    from lmicontrol.models.rtac import RTAC

    dp = rtac.lft_plant(config)
    assert dp.block_sizes == [2, 1]                  # p1 repeated (E is rank-2 in p1), p2 scalar
    P = dp.plant
    assert (P.nstates, P.ninputs, P.noutputs) == (6, 3 + 4, 3 + 4)
    model = RTAC()
    W3 = control.tf([1.0, 10.0], [8.0, 0.8])         # W3 = ((8 (s + 0.1)) / (s + 10))^-1
    rng = np.random.default_rng(1)
    for theta in np.vstack([dp.lft.box.normalized_corners(), rng.uniform(-1, 1, (3, 2))]):
        p1, p2 = dp.lft.box.denormalize(theta)
        E, A, B = model.descriptor_matrices(p1, p2)
        G = control.ss(np.linalg.solve(E, A), np.linalg.solve(E, B),
                       np.hstack([np.eye(2), np.zeros((2, 2))]), np.zeros((2, 2)))   # [F, N] -> [theta, z]
        Pf = upper_lft(P, theta_matrix(theta, dp.block_sizes), dp.lft.r)         # [d, n1, n2, N]
        for s in (0.2j, 3j, 11j, 40j):
            Gs = np.asarray(G(s)).reshape(2, 2)
            Ps = np.asarray(Pf(s)).reshape(4, 4)
            w3 = W3(s)
            expected = np.zeros((4, 4), complex)
            expected[0:2, 0] = w3 * Gs[:, 0]
            expected[0:2, 3] = w3 * Gs[:, 1]
            expected[2:4, 0] = Gs[:, 0]
            expected[2:4, 3] = Gs[:, 1]
            expected[2, 1] = expected[3, 2] = 1e-3       # Wn = 1 / 1000
            np.testing.assert_allclose(Ps, expected, rtol=1e-6, atol=1e-9)
