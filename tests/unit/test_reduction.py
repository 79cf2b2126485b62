"""Controller order reduction (thesis section 5.5: balanced truncation and Schur methods).

References used by the tests are independent of SLICOT:

* a system built *balanced* with prescribed Hankel singular values
  (``A_ij = -b_i.b_j / (sigma_i + sigma_j)``, ``C = B^T`` solves both Lyapunov
  equations with ``P = Q = diag(sigma)``), hidden by a random similarity; its
  balanced truncation is then the plain truncation of the balanced realization;
* the Glover/Enns bounds ``sigma_{r+1} <= ||K - K_r||_inf <= 2 sum_{i>r} sigma_i``;
* python-control's own LFT (``StateSpace.lft``) for the closed-loop check.
"""
import warnings

import numpy as np
import pytest
import control

from lmicontrol.analysis.norms import hinf_norm
from lmicontrol.analysis.reduction import (default_alpha, reduce_controller,
                                           reduced_closed_loop_check,
                                           stable_unstable_decomposition)
from lmicontrol.errors import ConfigError

SIGMA = np.array([3.0, 1.5, 0.8, 0.4, 0.2, 0.1, 0.05, 0.02])


def _balanced_system(sigma, m, p_equals_m=True, seed=0):
    """Balanced realization with Gramians diag(sigma) (state-space symmetric, C = B^T)."""
    rng = np.random.default_rng(seed)
    B = rng.standard_normal((sigma.size, m))
    A = -(B @ B.T) / (sigma[:, None] + sigma[None, :])
    C = B.T
    return A, B, C


def _hidden(A, B, C, D, seed=1):
    """Same transfer function in a random, non-orthogonal state basis."""
    rng = np.random.default_rng(seed)
    n = A.shape[0]
    T = rng.standard_normal((n, n)) + 3 * np.eye(n)
    return control.ss(np.linalg.solve(T, A @ T), np.linalg.solve(T, B), C @ T, D)


def _random_stable(n, p, m, rng):
    """Random stable (p x m) system of order n with spectral abscissa -0.1 (seeded)."""
    M = rng.standard_normal((n, n))
    A = M - (np.max(np.linalg.eigvals(M).real) + 0.1) * np.eye(n)
    return control.ss(A, rng.standard_normal((n, m)), rng.standard_normal((p, n)),
                      rng.standard_normal((p, m)))


def _max_rel_freq_diff(G1, G2, grid=np.concatenate([[0.0], np.logspace(-3, 3, 60)])):
    return max(np.linalg.norm(G1(1j * w) - G2(1j * w), 2) / max(1.0, np.linalg.norm(G1(1j * w), 2))
               for w in grid)


@pytest.fixture(scope="module")
def known_hsv():
    A, B, C = _balanced_system(SIGMA, m=2)
    D = np.random.default_rng(2).standard_normal((2, 2))
    # sanity of the construction itself: both Lyapunov equations hold with diag(SIGMA)
    S = np.diag(SIGMA)
    np.testing.assert_allclose(A @ S + S @ A.T + B @ B.T, 0, atol=1e-12)
    np.testing.assert_allclose(A.T @ S + S @ A + C.T @ C, 0, atol=1e-12)
    return (A, B, C, D), _hidden(A, B, C, D)


@pytest.mark.parametrize("order", [1, 3, 5])
def test_known_hankel_values_bounds_and_reference_truncation(known_hsv, order):
    (A, B, C, D), K = known_hsv
    res = reduce_controller(K, order, "balance")
    assert res.order == order and res.n_unstable == 0 and res.original_order == 8
    np.testing.assert_allclose(res.hankel_singular_values, SIGMA, rtol=1e-9)
    assert res.error_bound == pytest.approx(2 * SIGMA[order:].sum(), rel=1e-9)
    assert res.error_lower_bound == pytest.approx(SIGMA[order], rel=1e-9)
    # actual error, recomputed here directly on K - K_r (no unstable part)
    err = hinf_norm(K - res.controller)[0]
    assert res.error_hinf == pytest.approx(err, rel=1e-8)
    assert SIGMA[order] * (1 - 1e-8) <= err <= 2 * SIGMA[order:].sum() * (1 + 1e-8)
    # balanced truncation of a balanced realization = keep its first `order` states
    ref = control.ss(A[:order, :order], B[:order], C[:, :order], D)
    assert _max_rel_freq_diff(ref, res.controller) < 1e-8
    np.testing.assert_allclose(res.controller.D, D)


@pytest.mark.parametrize("order", [2, 4])
def test_balance_and_schur_give_same_transfer_function(order):
    K = _random_stable(10, 2, 3, np.random.default_rng(7))
    bal = reduce_controller(K, order, "balance")
    sch = reduce_controller(K, order, "schur")
    assert bal.order == sch.order == order
    np.testing.assert_allclose(bal.hankel_singular_values, sch.hankel_singular_values, rtol=1e-10)
    assert _max_rel_freq_diff(bal.controller, sch.controller) < 1e-8
    # different state coordinates: the Schur (balancing-free) realization is not balanced
    assert not np.allclose(bal.controller.A, sch.controller.A, atol=1e-6)
    assert bal.error_lower_bound <= bal.error_hinf <= bal.error_bound


def _with_modes(extra_A, extra_B, extra_C, seed=3):
    """Stable 8-state part with known HSVs plus the given (marginal) modes, hidden."""
    A, B, C = _balanced_system(SIGMA, m=2)
    q = extra_A.shape[0]
    Af = np.block([[A, np.zeros((8, q))], [np.zeros((q, 8)), extra_A]])
    return (A, B, C), _hidden(Af, np.vstack([B, extra_B]), np.hstack([C, extra_C]),
                              np.zeros((2, 2)), seed=seed)


def test_integrator_is_kept_and_stable_part_reduced():
    (A, B, C), K = _with_modes(np.zeros((1, 1)), np.array([[1.0, -0.5]]), np.array([[2.0], [1.0]]))
    res = reduce_controller(K, 4)
    assert res.n_unstable == 1 and res.order == 4
    np.testing.assert_allclose(res.hankel_singular_values, SIGMA, rtol=1e-8)
    poles = np.linalg.eigvals(res.controller.A)
    assert np.min(np.abs(poles)) < 1e-10               # the integrator survived
    # residue of the integrator unchanged: lim s K(s) at s -> 0
    s = 1e-7j
    np.testing.assert_allclose(s * res.controller(s), s * K(s), rtol=1e-5, atol=1e-9)
    # error = that of reducing the stable part alone to order 3 (bounds of the stable part)
    stable_only = reduce_controller(control.ss(A, B, C, 0), 3)
    assert res.error_hinf == pytest.approx(stable_only.error_hinf, rel=1e-7)
    assert SIGMA[3] <= res.error_hinf * (1 + 1e-8) and res.error_hinf <= 2 * SIGMA[3:].sum()
    assert res.unstable_part_mismatch < 1e-9
    for method in ("balance", "schur"):
        assert _max_rel_freq_diff(stable_only.controller + control.ss(
            [[0.0]], [[1.0, -0.5]], [[2.0], [1.0]], 0), reduce_controller(K, 4, method).controller,
            grid=np.logspace(-2, 3, 50)) < 1e-7


def test_imaginary_axis_pair_is_kept():
    w0 = 2.0
    (A, B, C), K = _with_modes(np.array([[0.0, w0], [-w0, 0.0]]), np.array([[1.0, 0.0], [0.0, 1.0]]),
                               np.array([[1.0, 0.0], [0.0, 1.0]]))
    res = reduce_controller(K, 4, "schur")
    assert res.n_unstable == 2
    poles = np.linalg.eigvals(res.controller.A)
    assert np.min(np.abs(poles - 1j * w0)) < 1e-9 and np.min(np.abs(poles + 1j * w0)) < 1e-9
    assert SIGMA[2] * (1 - 1e-8) <= res.error_hinf <= 2 * SIGMA[2:].sum()


def test_alpha_separates_marginal_from_slow_stable_modes():
    # integrator computed as +1e-13 or -1e-13: both kept with the default alpha
    for eps in (1e-13, -1e-13):
        _, K = _with_modes(np.array([[eps]]), np.array([[1.0, 1.0]]), np.array([[1.0], [1.0]]))
        assert default_alpha(K.A) < -1e-12       # beyond the +-1e-13 round-off
        assert reduce_controller(K, 3).n_unstable == 1
    # a slow *stable* pole at -1e-4 is reduced with the default alpha ...
    (A, _, _), K = _with_modes(np.array([[-1e-4]]), np.array([[1e-2, 0.0]]),
                               np.array([[1e-2], [0.0]]))
    res = reduce_controller(K, 3)
    assert res.n_unstable == 0 and res.hankel_singular_values.size == 9
    # ... but kept exactly when alpha is placed left of it
    assert np.max(np.linalg.eigvals(A).real) < -1e-3   # slowest mode of the balanced part
    res = reduce_controller(K, 3, alpha=-5e-4)
    assert res.n_unstable == 1 and res.hankel_singular_values.size == 8
    assert np.min(np.abs(np.linalg.eigvals(res.controller.A) + 1e-4)) < 1e-12
    np.testing.assert_allclose(res.hankel_singular_values, SIGMA, rtol=1e-8)


def test_stable_unstable_decomposition_sums_to_original():
    _, K = _with_modes(np.array([[0.0, 2.0], [-2.0, 0.0]]), np.ones((2, 2)), np.eye(2))
    Ks, Ku = stable_unstable_decomposition(K, -1e-6)
    assert (Ks.nstates, Ku.nstates) == (8, 2)
    assert np.max(np.linalg.eigvals(Ks.A).real) < -1e-6
    assert _max_rel_freq_diff(K, Ks + Ku, grid=[0.1, 1.0, 3.0, 30.0]) < 1e-10


def test_bad_orders_and_options_raise_config_error():
    _, K = _with_modes(np.array([[0.0, 1.0], [-1.0, 0.0]]), np.ones((2, 2)), np.eye(2))
    with pytest.raises(ConfigError, match="smaller than the number of modes"):
        reduce_controller(K, 1)
    with pytest.raises(ConfigError, match="must be an integer"):
        reduce_controller(K, 4.0)
    with pytest.raises(ConfigError, match="must be an integer"):
        reduce_controller(K, True)
    with pytest.raises(ConfigError, match="must be smaller than the controller order 10"):
        reduce_controller(K, 10)
    with pytest.raises(ConfigError, match="must be smaller"):
        reduce_controller(K, 12)
    with pytest.raises(ConfigError, match="method"):
        reduce_controller(K, 4, method="hankel")
    with pytest.raises(ConfigError, match="alpha must be <= 0"):
        reduce_controller(K, 4, alpha=0.5)
    with pytest.raises(ConfigError, match="continuous-time"):
        reduce_controller(control.ss(0.5 * np.eye(2), np.eye(2), np.eye(2), 0, dt=0.1), 1)
    assert reduce_controller(K, 2).order == 2          # order == n_unstable is allowed


def test_order_zero_of_stable_part_still_reports_hankel_values(known_hsv):
    # SLICOT skips the Hankel singular values when the stable part is reduced to order 0
    (A, B, C, D), K = known_hsv
    res = reduce_controller(K, 0)
    np.testing.assert_allclose(res.hankel_singular_values, SIGMA, rtol=1e-8)
    assert res.error_bound == pytest.approx(2 * SIGMA.sum(), rel=1e-8)
    assert res.error_hinf == pytest.approx(hinf_norm(control.ss(A, B, C, 0))[0], rel=1e-8)
    (_, _, _), Ki = _with_modes(np.zeros((1, 1)), np.ones((1, 2)), np.ones((2, 1)))
    res = reduce_controller(Ki, 1)
    assert res.n_unstable == 1
    np.testing.assert_allclose(res.hankel_singular_values, SIGMA, rtol=1e-8)
    assert SIGMA[0] <= res.error_hinf * (1 + 1e-8) <= 2 * SIGMA.sum()


@pytest.fixture(scope="module")
def mixed_sensitivity_case():
    """Generalized plant (python-control augw) and its 5th-order hinfsyn controller.

    python-control's hinfsyn returns K for positive feedback u = K y, as lmicontrol."""
    G = control.ss(control.tf([1.0, 0.5], [1.0, 0.4, 4.0]) * control.tf([3.0], [1.0, 3.0]))
    W1 = control.ss(control.tf([0.5, 0.5], [1.0, 0.005]))
    W2 = control.ss([], [], [], [[0.1]])
    W3 = control.ss(control.tf([1.0, 1.0], [1.0, 20.0]))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FutureWarning)   # augw uses the deprecated connect()
        P = control.augw(G, W1, W2, W3)
    K, _, _, _ = control.hinfsyn(P, 1, 1)
    return P, K


def _reference_loop(P, K):
    """Closed loop by python-control's LFT (positive feedback): (stable, spectral abscissa)."""
    ref = P.lft(K, nu=1, ny=1)
    alpha = float(np.max(np.linalg.eigvals(ref.A).real))
    return ref, alpha < 0, alpha


def test_reduced_closed_loop_check_against_python_control_lft(mixed_sensitivity_case):
    P, K = mixed_sensitivity_case
    assert K.nstates == 5
    res = reduce_controller(K, 3)
    chk = reduced_closed_loop_check(P, res.controller, 1, 1, K_full=K)
    ref, ref_stable, _ = _reference_loop(P, res.controller)
    assert chk["stable"] and ref_stable
    assert chk["norm"] == pytest.approx(hinf_norm(ref)[0], rel=1e-6)
    ref_full, _, _ = _reference_loop(P, K)
    assert chk["stable_full"] and chk["norm_full"] == pytest.approx(hinf_norm(ref_full)[0], rel=1e-6)
    assert chk["norm_ratio"] == pytest.approx(chk["norm"] / chk["norm_full"])
    assert chk["controller_order"] == 3 and chk["closed_loop_order"] == P.nstates + 3


def test_reduced_closed_loop_check_reports_instability_without_raising(mixed_sensitivity_case):
    P, K = mixed_sensitivity_case
    K2 = reduce_controller(K, 2).controller          # too low: this loop is unstable
    _, ref_stable, ref_alpha = _reference_loop(P, K2)
    assert not ref_stable
    chk = reduced_closed_loop_check(P, K2, 1, 1)
    assert chk["stable"] is False and chk["norm"] == float("inf") and "not internally stable" in chk["message"]
    assert chk["spectral_abscissa"] == pytest.approx(ref_alpha, rel=1e-8)
    with pytest.raises(ConfigError, match="inputs"):
        reduced_closed_loop_check(P, control.ss([[-1.0]], [[1.0, 1.0]], [[1.0]], [[0.0, 0.0]]), 1, 1)


_SCHUR_STRESS = """
import gc, numpy as np, control
from lmicontrol.analysis.reduction import reduce_controller
rng = np.random.default_rng(5)
for trial in range(6):
    M = rng.standard_normal((12, 12))
    A = M - (np.max(np.linalg.eigvals(M).real) + 0.1) * np.eye(12)
    K = control.ss(A, rng.standard_normal((12, 2)), rng.standard_normal((2, 12)), 0)
    for r in range(1, 12):
        reduce_controller(K, r, "schur")
    gc.collect()
print("ok")
"""


def test_schur_method_does_not_corrupt_the_heap():
    # slycot's ab09ad/ab09md wrappers give IWORK max(m, p) entries while SLICOT needs n for
    # JOB = 'N'; without the zero-column padding this process aborts (heap corruption).
    import os
    import subprocess
    import sys
    env = dict(os.environ, MALLOC_CHECK_="3", MALLOC_PERTURB_="165")
    out = subprocess.run([sys.executable, "-c", _SCHUR_STRESS], capture_output=True, text=True,
                         env=env, timeout=60)
    assert out.returncode == 0 and out.stdout.strip() == "ok", out.stderr[-500:]
