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

from lmicontrol.errors import ConfigError, SynthesisError
from lmicontrol.analysis.mu import BlockStructure, frequency_response_matrices
from lmicontrol.analysis.verify import closed_loop, closed_loop_stability
from lmicontrol.synthesis.dk_iteration import (DFitOptions, DKOptions, dk_iteration, fit_dscale, lmi_kstep,
                                               scale_plant)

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
    return P, dk_iteration(P, BLOCKS, 1, 1, DKOptions(d_order=1, max_iter=3, rtol=0.01), omega=OMEGA)


def test_plant_has_four_states():
    assert plant().nstates == 4


def test_first_iteration_is_plain_hinf_design(dk):
    """Iteration 1 = the plain H-infinity design: Riccati (default K-step) level = SB10AD optimum."""
    P, res = dk
    h1 = res.history[0]
    _, _, gam_ref, _ = control.hinfsyn(P, 1, 1)
    assert h1.gamma == pytest.approx(gam_ref, rel=2e-3) and h1.gamma >= gam_ref * (1 - 1e-6)
    assert h1.hinf_info["verified_norm"] <= h1.gamma * (1 + 1e-6)
    assert h1.d_orders == [0, 0] and h1.plant_order == P.nstates
    assert h1.kstep_method.startswith("riccati")
    log = res.log()
    assert [r["iteration"] for r in log] == [h.iteration for h in res.history]
    assert log[0]["mu_peak"] == pytest.approx(h1.mu_peak_upper) and log[0]["kstep_method"] == h1.kstep_method
    assert all(r["time"] >= r["kstep_time"] > 0 for r in log[:-1])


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
        # exact identity; rtol 1e-6: two realizations of a Riccati controller evaluated in double precision
        np.testing.assert_allclose(Ns[k], D @ N[k] @ np.linalg.inv(D), rtol=1e-6, atol=1e-12)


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
        dk_iteration(P, BLOCKS, 1, 1, DKOptions(d_order=-1), omega=OMEGA)
    with pytest.raises(ConfigError):
        fit_dscale([1.0, 2.0], [1.0, -1.0], 1)
    with pytest.raises(ConfigError, match="kstep"):
        DKOptions(kstep="newton")
    with pytest.raises(ConfigError, match="dscale_range"):
        DKOptions(dscale_range=(10.0, 1.0))
    with pytest.raises(ConfigError, match="sections"):
        DFitOptions(sections="complex")


def test_fixed_iteration_count_keeps_best():
    P = plant()
    res = dk_iteration(P, BLOCKS, 1, 1, DKOptions(d_order=1, max_iter=4, rtol=None), omega=OMEGA)
    assert len(res.history) == 4 and res.termination.startswith("max_iter")
    peaks = [h.mu_peak_upper for h in res.history]
    assert res.mu_peak == min(peaks) and res.best_iteration == int(np.argmin(peaks)) + 1


def test_dscale_clip_bounds_the_fitted_scalings():
    P = plant()
    res = dk_iteration(P, BLOCKS, 1, 1, DKOptions(d_order=1, max_iter=2, rtol=None, dscale_range=(0.5, 2.0)),
                       omega=OMEGA)
    raw = res.history[0].mu.dscale_magnitudes()[:, 0]
    assert raw.max() / raw.min() > 4.0                   # the clip is active on this problem
    fit = res.history[1].d_fits[0]
    mag, e = fit.magnitude(OMEGA), fit.max_log10_error        # fit of the clipped data, up to its own error
    assert mag.min() >= 0.5 * 10 ** -e * (1 - 1e-9) and mag.max() <= 2.0 * 10 ** e * (1 + 1e-9)
    free = dk_iteration(P, BLOCKS, 1, 1, DKOptions(d_order=1, max_iter=2, rtol=None), omega=OMEGA)
    mag_free = free.history[1].d_fits[0].magnitude(OMEGA)
    assert mag_free.max() / mag_free.min() > 2 * mag.max() / mag.min()


def test_lmi_kstep_time_limit_and_custom_kstep():
    P = plant()
    with pytest.raises(SynthesisError, match="time limit"):
        dk_iteration(P, BLOCKS, 1, 1, DKOptions(max_iter=1, kstep="lmi", kstep_time_limit=1e-3), omega=OMEGA)
    calls = []

    def my_kstep(Pk, nmeas, ncon, *, gamma_hint=None, time_limit=None):
        calls.append((Pk.nstates, gamma_hint, time_limit))
        res = lmi_kstep(Pk, nmeas, ncon, time_limit=time_limit)
        res.info["method"] = "my LMI K-step"
        return res

    res = dk_iteration(P, BLOCKS, 1, 1, DKOptions(d_order=1, max_iter=2, rtol=None, kstep=my_kstep,
                                                  kstep_time_limit=120.0), omega=OMEGA)
    assert [h.kstep_method for h in res.history] == ["my LMI K-step"] * 2
    assert calls[0] == (P.nstates, None, 120.0)
    # the second K-step is handed the norm of the first controller on the new scaled plant (achievable)
    assert calls[1][0] == P.nstates + 2 and calls[1][1] >= res.history[1].hinf_info["verified_norm"] * (1 - 1e-3)


def test_fit_dscale_keeps_roots_in_the_grid_and_damped():
    """Data that keep falling/rising at both grid ends used to push real roots far off the grid."""
    w = np.logspace(-2, 2, 41)
    mag = 1e2 * w ** -1.5 + 1e-1 * w                      # slopes -1.5 and +1 decades/decade
    opt = DFitOptions(zeta_min=0.1, n_starts=3)
    for order in (1, 2, 3):
        fit = fit_dscale(w, mag, order, options=opt)
        r = fit.roots
        assert np.all(r.real < 0)
        assert np.all(np.abs(r) >= w[0] * (1 - 1e-9)) and np.all(np.abs(r) <= w[-1] * (1 + 1e-9))
        cplx = r[np.abs(r.imag) > 1e-9 * np.abs(r)]
        assert np.all(-cplx.real / np.abs(cplx) >= 0.1 - 1e-9)     # damping zeta >= zeta_min (and <= 1)
    assert fit.rms_log10_error < 0.2


def test_dk_options_from_project_config(config):
    opt = DKOptions.from_config(config["designs"]["manip_mu"]["dk"])
    sec = config["designs"]["manip_mu"]["dk"]
    assert opt.max_iter == sec["iterations"] and opt.rtol is None
    assert opt.d_order == sec["d_order"] and opt.dscale_range == tuple(sec["dscale_range"])
    assert opt.kstep == sec["kstep"] and opt.kstep_time_limit == sec["kstep_time_limit"]
    with pytest.raises(ConfigError, match="unknown"):
        DKOptions.from_config({"iteration": 3})


# ----------------------------------------------------------------------------- manipulator (5.4.2)
@pytest.fixture(scope="module")
def manip_dk(config):
    """Three D-K iterations of the 5.4.2 design (D order 2: 36-state controllers), project settings."""
    from dataclasses import replace
    from lmicontrol.cases.manipulator_mu import manip_mu_omega, manip_mu_problem
    _, _, P, info = manip_mu_problem(config, "before_delta")
    opt = replace(DKOptions.from_config(config["designs"]["manip_mu"]["dk"]), max_iter=3)
    return P, info, dk_iteration(P, info["rp_thesis"], info["nmeas"], info["ncon"], opt,
                                 omega=manip_mu_omega(config))


def test_manipulator_dk_riccati_ksteps(manip_dk):
    P, info, res = manip_dk
    assert [h.controller_order for h in res.history] == [12, 36, 36]
    assert all(h.kstep_method.startswith("riccati") for h in res.history)
    # iteration 1: gamma of the unscaled plant (LMI kernel measured 5.130, SB10FD bisection 5.1245)
    assert res.history[0].gamma == pytest.approx(5.1245, rel=2e-3)
    # mu <= verified scaled norm <= gamma every iteration; D-scaling pays off
    for h in res.history:
        assert np.all(h.mu.upper <= h.hinf_info["verified_norm"] * (1 + 1e-6))
        assert h.hinf_info["verified_norm"] <= h.gamma * (1 + 1e-6)
    assert res.history[0].mu_peak_upper > 4.0 and res.mu_peak < 1.5
    # D-scales: stable, minimum phase, roots inside the grid
    w = res.omega
    for f in res.history[1].d_fits[:3]:
        r = f.roots
        assert np.all(r.real < 0) and np.abs(r).min() >= w[0] * (1 - 1e-9) and np.abs(r).max() <= w[-1] * (1 + 1e-9)


def test_manipulator_controller_stability_verdict_is_coordinate_free(manip_dk):
    """The 36-state controller in coordinates spread over 6 decades: same verdict, same abscissa."""
    P, info, res = manip_dk
    K = res.controller
    st, alpha = closed_loop_stability(P, K, 2, 2)
    assert st and alpha < 0
    rng = np.random.default_rng(5)
    t = 10.0 ** rng.uniform(-3, 3, K.nstates)
    A, B, C, D = control.ssdata(K)
    Kbad = control.ss(A * t[None, :] / t[:, None], B / t[:, None], C * t[None, :], D)
    assert max(np.abs(np.asarray(M)).max() for M in (Kbad.A, Kbad.B, Kbad.C)) > 1e5
    st2, alpha2 = closed_loop_stability(P, Kbad, 2, 2)
    # rel 1e-5: the abscissa is set by a cluster of ~4 loop poles at the W1 pole -0.003, which moves by ~1e-8
    # under rounding (a multiple eigenvalue is sensitive as sqrt(eps))
    assert st2 is st and alpha2 == pytest.approx(alpha, rel=1e-5, abs=1e-9)


_FIT_IN_A_FRESH_PROCESS = """
import hashlib, sys, numpy as np
from lmicontrol.reproducibility import pin_threads
pin_threads(1)
from lmicontrol.synthesis.dk_iteration import DFitOptions, fit_dscale
case = np.load(sys.argv[1])
d = fit_dscale(case["omega"], case["magnitude"], 2, weight=case["weight"], options=DFitOptions(n_starts=3))
print(hashlib.sha256(np.concatenate([d.tf.num[0][0], d.tf.den[0][0]]).tobytes()).hexdigest())
"""


def test_fit_dscale_gives_the_same_bits_in_every_process():
    # The D-scale fit of the 5th fit of manip_mu_real's D-G-K run (tests/reference/dscale_fit_case.npz).
    # With the fit on the main thread, MINPACK's lmder (scipy 1.17) returned another fit, 2.3e-8 away, in
    # 24 of 60 fresh processes (benchmarks/reproducibility.md): six agreed by luck with a chance of about 5 %.
    import subprocess
    import sys
    from pathlib import Path
    case = Path(__file__).parents[1] / "reference" / "dscale_fit_case.npz"
    digests = {subprocess.run([sys.executable, "-c", _FIT_IN_A_FRESH_PROCESS, str(case)], check=True,
                              capture_output=True, text=True).stdout.strip() for _ in range(6)}
    assert len(digests) == 1, digests
