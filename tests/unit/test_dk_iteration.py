"""D-K iteration (thesis 3.6.1) on a tiny SISO robust-performance problem.

Plant: G = 3 / (s^2 + 0.4 s + 1) with input multiplicative uncertainty
(weight W_u) and weighted output sensitivity (W_p), 4 states.  With
``u = K y`` the closed loop is rank one,
``N = [W_u K S; W_p S] [G, 1]``, ``S = 1 / (1 - G K)``, so for the two 1x1
blocks mu_RP = |W_u K S G| + |W_p S| exactly -- an independent reference for
the final mu curves.
"""
import numpy as np
import pytest
import control

from lmicontrol.errors import ConfigError
from lmicontrol.analysis.mu import BlockStructure, frequency_response_matrices
from lmicontrol.analysis.verify import closed_loop
from lmicontrol.synthesis.hinf_lmi import hinfsyn_lmi
from lmicontrol.synthesis.dk_iteration import dk_iteration, fit_dscale, scale_plant

s = control.tf("s")
G = 3 / (s ** 2 + 0.4 * s + 1)
WU = 0.2 * (s / 0.5 + 1) / (s / 20 + 1)
WP = 0.4 * (s / 2 + 1) / (s + 0.02)
BLOCKS = BlockStructure.from_mussv([[1, 1], [1, 1]])      # uncertainty, performance
OMEGA = np.logspace(-2, 3, 30)


def tf_matrix(rows):
    return control.tf([[np.atleast_1d(e.num[0][0]) for e in r] for r in rows],
                      [[np.atleast_1d(e.den[0][0]) for e in r] for r in rows])


def plant():
    one, zero = control.tf([1], [1]), control.tf([0], [1])
    # inputs [w_Delta, d, u], outputs [z_Delta, e, y]
    P = control.ss(tf_matrix([[zero, zero, WU], [WP * G, WP, WP * G], [G, one, G]]))
    return control.minreal(P, verbose=False)


@pytest.fixture(scope="module")
def dk():
    P = plant()
    return P, dk_iteration(P, BLOCKS, 1, 1, omega=OMEGA, d_order=1, max_iter=3, rtol=0.01)


def test_plant_has_four_states():
    assert plant().nstates == 4


def test_first_iteration_is_plain_hinf_design(dk):
    P, res = dk
    h1 = res.history[0]
    ref = hinfsyn_lmi(P, 1, 1)
    assert h1.gamma == pytest.approx(ref.gamma, rel=1e-9)
    assert h1.hinf_info["verified_norm"] == pytest.approx(ref.verified_norm, rel=1e-6)
    assert h1.d_orders == [0, 0] and h1.plant_order == P.nstates


def test_history_best_and_improvement(dk):
    P, res = dk
    peaks = [h.mu_peak_upper for h in res.history]
    assert res.mu_peak == min(peaks)
    assert res.history[res.best_iteration - 1].mu_peak_upper == res.mu_peak
    assert res.controller is res.history[res.best_iteration - 1].controller
    assert np.all(np.diff(np.minimum.accumulate(peaks)) <= 0)
    # D-scaling must pay off on this problem: the plain H-infinity design has peak ~1.48
    assert len(res.history) >= 2 and res.mu_peak < 0.95 * peaks[0]
    print("D-K peaks:", [round(p, 4) for p in peaks], res.termination)


def test_mu_below_kstep_level_every_iteration(dk):
    """mu_upper(w) <= sigma_max(D(jw) N D(jw)^-1) <= ||D N D^-1||_inf = verified norm <= gamma.

    Exact (no fitting tolerance): the fitted D(jw) is an admissible constant scaling at
    every w, and F_l(D_L P D_R^-1, K) = D_L F_l(P, K) D_R^-1; fitting errors only make
    gamma larger than the previous mu peak.
    """
    P, res = dk
    for h in res.history:
        assert np.all(h.mu.upper <= h.hinf_info["verified_norm"] * (1 + 1e-6))
        assert h.hinf_info["verified_norm"] <= h.gamma * (1 + 1e-6)


def test_orders_add_up(dk):
    P, res = dk
    for h in res.history:
        # each d_i(s) appears n_z,i times in D_L and n_w,i times in D_R^-1
        extra = sum(o * (b.n_z + b.n_w) for o, b in zip(h.d_orders, BLOCKS))
        assert h.plant_order == P.nstates + extra
        assert h.controller_order <= h.plant_order           # full order unless hinfsyn_lmi reduces it
        assert h.controller.nstates == h.controller_order
    h2 = res.history[1]
    assert h2.d_orders == [1, 0] and h2.controller_order == P.nstates + 2


def test_closed_loop_stable_and_final_mu_matches_analytic(dk):
    P, res = dk
    assert np.all(np.linalg.eigvals(res.closed_loop.A).real < 0)
    K = res.controller
    Gv = frequency_response_matrices(control.ss(G), OMEGA)[:, 0, 0]
    Kv = frequency_response_matrices(K, OMEGA)[:, 0, 0]
    Wu = frequency_response_matrices(control.ss(WU), OMEGA)[:, 0, 0]
    Wp = frequency_response_matrices(control.ss(WP), OMEGA)[:, 0, 0]
    S = 1 / (1 - Gv * Kv)
    ref = np.abs(Wu * Kv * S * Gv) + np.abs(Wp * S)
    np.testing.assert_allclose(res.mu.upper, ref, rtol=1e-4)
    np.testing.assert_allclose(res.mu.lower, ref, rtol=1e-6)


def test_fitted_dscales_stable_minimum_phase_and_scaled_plant_identity(dk):
    P, res = dk
    h2 = res.history[1]
    fit = h2.d_fits[0]
    assert np.all(np.roots(fit.tf.den[0][0]).real < 0) and np.all(np.roots(fit.tf.num[0][0]).real < 0)
    Pk = scale_plant(P, BLOCKS, h2.d_fits, 1, 1)
    w = np.array([0.1, 1.0, 10.0])
    Ns = frequency_response_matrices(closed_loop(Pk, h2.controller, 1, 1), w)
    N = frequency_response_matrices(closed_loop(P, h2.controller, 1, 1), w)
    d = np.asarray(fit.tf(1j * w)).ravel()
    for k in range(w.size):
        D = np.diag([d[k], 1.0])
        np.testing.assert_allclose(Ns[k], D @ N[k] @ np.linalg.inv(D), rtol=1e-8, atol=1e-12)


@pytest.mark.parametrize("order, true_tf", [
    (1, control.tf([3.0, 6.0], [1.0, 0.5])),
    (2, control.tf([0.5, 0.3, 2.0], [1.0, 1.2, 0.25])),
])
def test_fit_dscale_recovers_exact_data(order, true_tf):
    w = np.logspace(-2, 2, 40)
    mag = np.abs(np.asarray(true_tf(1j * w)).ravel())
    fit = fit_dscale(w, mag, order)
    assert fit.max_log10_error < 1e-6
    np.testing.assert_allclose(fit.magnitude(w), mag, rtol=1e-5)
    z = np.roots(fit.tf.num[0][0]); p = np.roots(fit.tf.den[0][0])
    assert np.all(z.real < 0) and np.all(p.real < 0)


def test_fit_dscale_order_zero_is_weighted_geometric_mean():
    w = np.array([1.0, 2.0, 3.0])
    fit = fit_dscale(w, [1.0, 4.0, 16.0], 0, weight=[1.0, 1.0, 2.0])
    assert float(fit.tf.num[0][0][0]) == pytest.approx(np.exp((0 + np.log(4) + 2 * np.log(16)) / 4))


def test_bad_inputs():
    P = plant()
    with pytest.raises(ConfigError):
        dk_iteration(P, BlockStructure.from_mussv([[1, 1]]), 1, 1, omega=OMEGA)       # sizes
    with pytest.raises(ConfigError):
        dk_iteration(P, BLOCKS, 1, 1, omega=OMEGA, d_order=-1)
    with pytest.raises(ConfigError):
        fit_dscale([1.0, 2.0], [1.0, -1.0], 1)
