"""RTAC LFT gain-scheduled design (thesis section 6.4, design id ``rtac_gs``).

What is asserted (all numbers measured here, see ``benchmarks/lft_results.md``):

* no LFT certificate -- (4.3.9)-(4.3.12) in any scaling form, any gamma, any
  reading of the noise channels -- can cover the box of Table 6.2: at p1 = 0.1 the
  complex value p2 = j omega0 p1 (|theta_2| = 0.057) makes the cart mode
  s = j omega0 uncontrollable from N, so every closed loop has a pole there, and
  the scaled small-gain certificate covers complex Theta;
* the same argument bounds the thesis form from below (gamma_lmi > 4.03); the
  bisection gives 4.45;
* the controller of the pipeline (config ``designs/rtac_gs/synthesis``: thesis
  form, s -> s/10, gamma chosen by the a-priori ``gamma_ladder`` (1.1, 1.25, 1.5,
  2, 2.5, 3, 4) x gamma_lmi): the rungs 1.1 and 1.25 fail the frozen check
  (unstable at p1 = 0.1), 1.5 (gamma = 6.68) passes on the whole box (corners +
  200 random points, seed 20021); 6th order, worst frozen norm 5.48 at the corner
  (p1, p2) = (0.1, 20).
"""
from pathlib import Path

import numpy as np
import pytest
import yaml

from lmicontrol.errors import InfeasibleError, SolverError, VerificationError
from lmicontrol.lft import theta_matrix, upper_lft, lower_lft
from lmicontrol.cases import rtac as rtac_case
from lmicontrol.models.rtac import RTACParameters
from lmicontrol.synthesis import lft_gain_scheduling as gs
from lmicontrol.synthesis.lft_gain_scheduling import LFTSynthesisOptions, lft_gain_scheduled_hinf


def lft_options(n_random=200, seed=0, **fields):
    """LFTSynthesisOptions with ``n_random`` random frozen points and ``seed`` in the verification."""
    return LFTSynthesisOptions(**fields).with_verify(n_points=n_random, seed=seed)

CONFIG = Path(__file__).resolve().parents[2] / "config" / "config.yaml"
# The options of config/config.yaml designs/rtac_gs/synthesis (checked below) + the pipeline seed.
RTAC_GS_OPTIONS = dict(scaling_form="thesis", gamma_ladder=[1.1, 1.25, 1.5, 2.0, 2.5, 3.0, 4.0],
                       frequency_scale=10.0)
SEED = 20021


@pytest.fixture(scope="module")
def rtac(config):
    return rtac_case.lft_plant(config, noise="both")


@pytest.fixture(scope="module")
def rtac_result(rtac):
    return lft_gain_scheduled_hinf(rtac.plant, rtac.block_sizes, rtac.nmeas, rtac.ncon, options=lft_options(seed=SEED, **RTAC_GS_OPTIONS))


def _omega0():
    p = RTACParameters()
    return float(np.sqrt(p.k / (p.M + p.m)))          # cart natural frequency, 11.31 rad/s


def _frozen_complex(dp, p1, p2):
    """(A, B) of F_u(P, Theta) at a complex parameter value (the LMI certificate covers it)."""
    P = dp.plant
    r = dp.lft.r
    A, B, C, D = (np.asarray(M, float) for M in (P.A, P.B, P.C, P.D))
    theta = (np.array([p1, p2], complex) - dp.lft.box.centre) / dp.lft.box.half_width
    Th = np.diag(np.repeat(theta, dp.block_sizes))
    F = np.linalg.solve(np.eye(r) - Th @ D[:r, :r], Th)
    return A + B[:, :r] @ F @ C[:r], B[:, r:] + B[:, :r] @ F @ D[:r, r:]


def test_config_holds_the_tested_options():
    cfg = yaml.safe_load(CONFIG.read_text())
    assert cfg["designs"]["rtac_gs"]["synthesis"] == RTAC_GS_OPTIONS
    assert cfg["designs"]["rtac_gs"].get("noise", "both") == "both"      # the plant of the fixture
    assert cfg["numerics"]["random_seed"] == SEED
    assert cfg["rtac"]["gs_parameter_bounds"] == {"p1": [0.1, 1.0], "p2": [-20.0, 20.0]}


@pytest.mark.parametrize("p1", [0.1, 0.55, 1.0])
def test_complex_p2_makes_cart_mode_uncontrollable(rtac, p1):
    """PBH: at p2 = j omega0 p1 the mode s = j omega0 is uncontrollable from N (any controller).

    The cart row of (6.2.3) at s = j omega0 reads me (j omega0 p1 - p2) theta_dot = F; it
    vanishes identically and contains no control.  For p1 = 0.1 this needs only
    |theta_2| = 0.057, so no certificate covering ||Theta|| <= 1 (unit form) exists.
    """
    w0 = _omega0()
    A, B = _frozen_complex(rtac, p1, 1j * w0 * p1)
    B_N = B[:, -1:]
    sv = np.linalg.svd(np.hstack([1j * w0 * np.eye(A.shape[0]) - A, B_N]), compute_uv=False)
    assert sv[-1] < 1e-13 * sv[0]                      # measured <= 7e-18 relative
    # a real p2 of the same size does not: the frozen (real) plant stays controllable
    A_r, B_r = _frozen_complex(rtac, p1, w0 * p1)
    sv_r = np.linalg.svd(np.hstack([1j * w0 * np.eye(6) - A_r, B_r[:, -1:]]), compute_uv=False)
    assert sv_r[-1] > 1e-9 * sv_r[0]                   # measured >= 3e-7 relative


def test_radius_bound_and_thesis_form_gamma(rtac):
    """Thesis form certifies ||Theta|| <= 1/gamma: a ball containing p2 = j omega0 p1 is impossible.

    In the ball of radius rho: p1 >= 0.55 - 0.45 rho, |p2| <= 20 rho, so rho < rho* =
    0.55 w0 / (20 + 0.45 w0) = 0.248, i.e. gamma_lmi > 4.03.  Measured bisection: 4.45
    (thesis: 2.9, which is therefore infeasible for these LMIs in normalized parameters).
    """
    w0 = _omega0()
    rho_star = 0.55 * w0 / (20 + 0.45 * w0)
    assert rho_star == pytest.approx(0.2479, abs=1e-3)
    opt = LFTSynthesisOptions(scaling_form="thesis")
    g = gs.lft_lmi_gamma(rtac.plant, rtac.block_sizes, rtac.nmeas, rtac.ncon, opt)
    assert g > 1.0 / rho_star
    assert g == pytest.approx(4.45, rel=0.01)
    ok = gs.lft_lmis_feasible(rtac.plant, rtac.block_sizes, rtac.nmeas, rtac.ncon, 2.9, opt)
    assert not ok                                                   # the thesis's level


def test_unit_form_reports_infeasible(rtac):
    with pytest.raises(InfeasibleError):
        lft_gain_scheduled_hinf(rtac.plant, rtac.block_sizes, rtac.nmeas, rtac.ncon, options=lft_options(scaling_form="unit", n_random=0))


def test_pipeline_controller_chosen_by_the_gamma_ladder(rtac, rtac_result):
    """The first rung of the ladder whose controller passes the frozen check is returned."""
    res = rtac_result
    assert res.gamma_lmi == pytest.approx(4.45, rel=0.01)                 # bisection
    ladder = res.info["gamma_ladder"]
    assert [a["factor"] for a in ladder] == [1.1, 1.25, 1.5]               # 2.0, ... not tried
    assert [a["outcome"] for a in ladder] == ["verification_failed", "verification_failed", "passed"]
    # measured: 1.1 unstable at (p1, p2) = (0.1, -20) (abscissa 9.0), 1.25 at (0.1, 20) (0.0085)
    assert "theta = [-1.0, -1.0]" in ladder[0]["reason"] and "not internally stable" in ladder[0]["reason"]
    assert "theta = [-1.0, 1.0]" in ladder[1]["reason"] and "not internally stable" in ladder[1]["reason"]
    assert res.info["gamma_ladder_factor"] == 1.5
    assert res.gamma == pytest.approx(1.5 * res.gamma_lmi, rel=1e-12)
    assert res.gamma == pytest.approx(6.68, rel=0.01)


def test_pipeline_controller_verified_on_the_full_box(rtac, rtac_result):
    res = rtac_result
    assert res.order == 6
    assert res.block_sizes == [2, 1]
    assert res.frozen_points == 4 + 200
    assert res.frozen_worst_norm <= res.gamma
    assert res.frozen_worst_norm == pytest.approx(5.479, rel=0.03)         # measured 5.4787
    assert res.info["worst_theta"] == [-1.0, 1.0]                          # corner (0.1, 20)
    assert res.info["certified_theta_radius"] == pytest.approx(1 / res.gamma)   # 0.150: not the box
    K = res.controller
    assert (K.ninputs, K.noutputs) == (2 + 3, 1 + 3)


def test_pipeline_controller_on_a_grid(rtac, rtac_result):
    """Beyond the verification sample: 9 x 9 grid (the 31 x 31 grid gives the same extremes)."""
    from lmicontrol.analysis.verify import closed_loop
    from lmicontrol.analysis.norms import hinf_norm

    K, r = rtac_result.controller, rtac.lft.r
    worst_abscissa, worst_norm = -np.inf, 0.0
    for t1 in np.linspace(-1, 1, 9):
        for t2 in np.linspace(-1, 1, 9):
            Th = theta_matrix([t1, t2], rtac.block_sizes)
            cl = closed_loop(upper_lft(rtac.plant, Th, r), lower_lft(K, Th, r), rtac.nmeas, rtac.ncon)
            worst_abscissa = max(worst_abscissa, float(np.linalg.eigvals(np.asarray(cl.A)).real.max()))
            worst_norm = max(worst_norm, hinf_norm(cl)[0])
    assert worst_abscissa < -0.01                  # measured -0.0173 at (p1, p2) = (0.1, 20)
    assert worst_abscissa == pytest.approx(-0.0173, rel=0.1)
    assert worst_norm <= rtac_result.gamma
    assert worst_norm == pytest.approx(5.479, rel=0.03)    # at the corner (0.1, 20)


def test_passing_levels_are_not_a_band(rtac):
    """Prescribed gamma = 7 (just above the rung 6.68 that passes) is unstable at p1 = 0.1.

    What passes the frozen check is not monotone in gamma, which is why the level is chosen by
    a rule fixed in advance (the ladder) and not by scanning gamma against the check.
    """
    opts = {k: v for k, v in RTAC_GS_OPTIONS.items() if k != "gamma_ladder"}
    with pytest.raises(VerificationError, match=r"theta = \[-1\.0, 1\.0\].*not internally stable"):
        lft_gain_scheduled_hinf(rtac.plant, rtac.block_sizes, rtac.nmeas, rtac.ncon, gamma=7.0, options=lft_options(seed=SEED, **opts))


def test_exhausted_ladder_reports_every_rung(rtac):
    """A ladder of the two failing rungs only: VerificationError naming both attempts."""
    opts = {**RTAC_GS_OPTIONS, "gamma_ladder": (1.1, 1.25)}
    with pytest.raises(VerificationError, match=r"factor 1\.1 \(gamma 4\.89.*factor 1\.25 \(gamma 5\.56") as exc:
        lft_gain_scheduled_hinf(rtac.plant, rtac.block_sizes, rtac.nmeas, rtac.ncon, options=lft_options(seed=SEED, **opts))
    assert len(exc.value.info["gamma_ladder"]) == 2


@pytest.mark.parametrize("noise, m1", [("both", 3), ("theta", 2), ("z", 2), ("common", 2)])
def test_noise_readings(config, noise, m1):
    """Readings of the missing Figures 6.8-6.9: the thesis states m1 = p1 (= 2) -> one noise channel."""
    dp = rtac_case.lft_plant(config, noise=noise)
    parts = gs.partition_lft_plant(dp.plant, dp.block_sizes, dp.nmeas, dp.ncon)
    assert (parts["m1"], parts["p1"], parts["p2"], parts["m2"]) == (m1, 2, 2, 1)
    assert np.linalg.matrix_rank(parts["D21"]) == (2 if noise == "both" else 1)
    assert dp.info["noise"] == noise


def test_single_noise_on_theta_also_verified(config):
    """m1 = p1 = 2 with the noise on theta only: the same ladder ends on a verified controller.

    Measured: rungs 1.1-3 fail (unstable at p1 = 0.1, or norm > gamma at 1.5), 4 passes.
    """
    dp = rtac_case.lft_plant(config, noise="theta")
    res = lft_gain_scheduled_hinf(dp.plant, dp.block_sizes, dp.nmeas, dp.ncon,
                                  options=lft_options(seed=SEED, **RTAC_GS_OPTIONS))
    assert res.gamma_lmi == pytest.approx(4.45, rel=0.01)
    assert res.info["gamma_ladder_factor"] == 4.0
    assert [a["outcome"] for a in res.info["gamma_ladder"]] == ["verification_failed"] * 6 + ["passed"]
    assert res.order == 6
    assert res.frozen_worst_norm <= res.gamma
    assert res.frozen_worst_norm == pytest.approx(5.421, rel=0.03)
