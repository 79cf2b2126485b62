"""Tests of the LFT gain-scheduled H-infinity synthesis (thesis section 4.3, chapter 7)."""
import numpy as np
import control
import pytest

from lmicontrol.errors import InfeasibleError, VerificationError
from lmicontrol.lft import AffineParameterDependentSystem, ParameterBox, affine_to_lft
from lmicontrol.cases import missile as missile_case, rtac as rtac_case
from lmicontrol.synthesis import lft_gain_scheduling as gs
from lmicontrol.synthesis.lft_gain_scheduling import (LFTSynthesisOptions, lft_gain_scheduled_hinf,
                                                      verify_gain_scheduled)


def lft_options(n_random=200, seed=0, **fields):
    """LFTSynthesisOptions with ``n_random`` random frozen points and ``seed`` in the verification."""
    return LFTSynthesisOptions(**fields).with_verify(n_points=n_random, seed=seed)


# -- a small, well-conditioned LPV problem ------------------------------------------------
def _spring_lft():
    """Mass-spring-damper with stiffness k in [1, 4] (one scalar block).

    States [position, velocity]; inputs [force disturbance d, sensor noise n, control u];
    outputs [z1 = position, z2 = 0.1 u, y = position + 0.1 n].
    """
    A0 = np.array([[0.0, 1.0], [0.0, -0.4]])
    A_k = np.array([[0.0, 0.0], [-1.0, 0.0]])
    B = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 1.0]])
    C = np.array([[1.0, 0.0], [0.0, 0.0], [1.0, 0.0]])
    D = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 0.1], [0.0, 0.1, 0.0]])
    M0 = np.block([[A0, B], [C, D]])
    M_k = np.zeros_like(M0)
    M_k[:2, :2] = A_k
    box = ParameterBox(("k",), (1.0,), (4.0,))
    return affine_to_lft(AffineParameterDependentSystem(M0, [M_k], 2, box))


@pytest.fixture(scope="module")
def spring():
    return _spring_lft()


@pytest.fixture(scope="module")
def spring_unit(spring):
    return lft_gain_scheduled_hinf(spring.plant, spring.block_sizes, 1, 1, options=lft_options(scaling_form="unit"))


def test_spring_synthesis_verified(spring, spring_unit):
    res = spring_unit
    # measured: gamma_lmi = 0.2364 (unit form), controller order 2
    assert res.gamma_lmi == pytest.approx(0.2364, rel=0.01)
    assert res.gamma == pytest.approx(1.1 * res.gamma_lmi)
    assert res.order == 2
    assert res.block_sizes == [1]
    assert res.controller.ninputs == 1 + 1 and res.controller.noutputs == 1 + 1
    assert res.frozen_points == 2 + 200
    assert res.frozen_worst_norm <= res.gamma * (1 + 1e-6)
    assert res.info["certified_theta_radius"] == 1.0


def test_spring_gain_scheduled_gamma_bounded_below_by_frozen_lti(spring, spring_unit):
    """A gain-scheduled level can never beat the LTI optimum at a frozen parameter."""
    for k in (1.0, 2.5, 4.0):
        lti = lft_gain_scheduled_hinf(spring.frozen([k]), [], 1, 1, options=lft_options(n_random=0))
        assert spring_unit.gamma_lmi >= lti.gamma_lmi * (1 - 2e-3)
    # and the scheduled controller does better at k = 4 than the worst frozen level requires
    assert spring_unit.frozen_worst_norm >= lti.gamma_lmi * (1 - 1e-3)


def test_spring_thesis_form_is_more_conservative(spring, spring_unit):
    """(4.3.9)-(4.3.12) as printed certify ||Theta|| <= 1/gamma: larger set, larger gamma (< 1)."""
    res = lft_gain_scheduled_hinf(spring.plant, spring.block_sizes, 1, 1, options=lft_options(scaling_form="thesis", n_random=50))
    assert res.gamma_lmi == pytest.approx(0.3174, rel=0.01)       # measured
    assert res.gamma_lmi > spring_unit.gamma_lmi
    assert res.info["certified_theta_radius"] == pytest.approx(1 / res.gamma)
    assert res.frozen_worst_norm <= res.gamma * (1 + 1e-6)


def test_scheduled_controller_evaluation(spring, spring_unit):
    """F_l(K, Theta) at a frozen theta closes the loop like the verification does."""
    from lmicontrol.analysis.verify import closed_loop
    from lmicontrol.analysis.norms import hinf_norm

    Kf = spring_unit.scheduled([0.3])
    cl = closed_loop(spring.frozen_normalized([0.3]), Kf, 1, 1)
    assert hinf_norm(cl)[0] <= spring_unit.gamma


# -- r = 0: LTI H-infinity -----------------------------------------------------------------
def _regular_lti_plant():
    A = np.array([[0.0, 1.0], [-2.0, -0.5]])
    B1 = np.array([[1.0, 0.0], [0.5, 0.0]])
    B2 = np.array([[0.0], [1.0]])
    C1 = np.array([[1.0, 0.0], [0.0, 0.0]])
    D12 = np.array([[0.0], [1.0]])
    C2 = np.array([[1.0, 0.3]])
    D21 = np.array([[0.0, 1.0]])
    return control.ss(A, np.hstack([B1, B2]), np.vstack([C1, C2]),
                      np.block([[np.zeros((2, 2)), D12], [D21, np.zeros((1, 1))]]))


def test_no_scheduling_reduces_to_lti_hinf():
    P = _regular_lti_plant()
    res = lft_gain_scheduled_hinf(P, [], 1, 1)
    assert res.order == 2 and res.block_sizes == [] and res.frozen_points == 1
    assert res.frozen_worst_norm <= res.gamma * (1 + 1e-6)
    # measured: 1.4551 (bisection bracket 2e-3); LTI LMI synthesis (hinf_lmi) gives 1.4560
    assert res.gamma_lmi == pytest.approx(1.456, rel=3e-3)
    try:
        from lmicontrol.synthesis.hinf_lmi import hinfsyn_lmi
    except ImportError:  # pragma: no cover - the LTI kernel is written by another helper
        return
    ref = hinfsyn_lmi(P, 1, 1)
    assert res.gamma_lmi == pytest.approx(ref.gamma_lmi, rel=3e-3)


# -- failures are errors -------------------------------------------------------------------
def test_infeasible_gamma_raises(spring):
    with pytest.raises(InfeasibleError, match=r"infeasible at gamma = 0\.1"):
        lft_gain_scheduled_hinf(spring.plant, spring.block_sizes, 1, 1, gamma=0.1, options=lft_options(scaling_form="unit"))


def test_verification_rejects_bad_controller(spring):
    """A controller that does not stabilize every frozen plant is rejected."""
    P = spring.plant
    zero_controller = control.ss(np.zeros((1, 1)), np.zeros((1, 2)), np.zeros((2, 1)),
                                 np.array([[-50.0, 0.0], [0.0, 0.0]]))   # u = -50 y: unstable
    with pytest.raises(VerificationError, match="frozen theta"):
        verify_gain_scheduled(P, zero_controller, spring.block_sizes, 1, 1, gamma=10.0, n_random=5)


def test_verification_counts_corners_and_random_points(spring, spring_unit):
    out = verify_gain_scheduled(spring.plant, spring_unit.controller, [1], 1, 1, spring_unit.gamma,
                                n_random=7, seed=3)
    assert out["points"] == 2 + 7 and out["n_corners"] == 2
    assert out["worst_norm"] <= spring_unit.gamma * (1 + 1e-6)


def test_options_are_validated():
    from lmicontrol.errors import ConfigError
    with pytest.raises(ConfigError):
        LFTSynthesisOptions(scaling_form="bogus")
    with pytest.raises(ConfigError):
        LFTSynthesisOptions(gamma_backoff=0.9)
    assert LFTSynthesisOptions(gamma_ladder=[1.5, 2]).gamma_ladder == (1.5, 2.0)   # YAML list
    for bad in ([1.2, 0.9], 2.0, [float("nan")], ["x"]):
        with pytest.raises(ConfigError):
            LFTSynthesisOptions(gamma_ladder=bad)


# -- gamma ladder ----------------------------------------------------------------------------
def _failing_below(monkeypatch, name, gamma_min, exc_type):
    """Make ``gs.<name>`` (verification or reconstruction) raise for levels below gamma_min."""
    original = getattr(gs, name)
    calls = []

    def patched(*args, **kwargs):
        g = args[5] if name == "verify_gain_scheduled" else args[3]
        calls.append(g)
        if g < gamma_min:
            raise exc_type(f"forced failure at gamma {g:.4g}")
        return original(*args, **kwargs)

    monkeypatch.setattr(gs, name, patched)
    return calls


def test_gamma_ladder_skips_a_failing_rung(spring, spring_unit, monkeypatch):
    """First rung fails the frozen check -> skipped, recorded; second rung returned, third not tried."""
    g_lmi = spring_unit.gamma_lmi
    calls = _failing_below(monkeypatch, "verify_gain_scheduled", 1.2 * g_lmi, VerificationError)
    res = lft_gain_scheduled_hinf(spring.plant, spring.block_sizes, 1, 1, options=lft_options(scaling_form="unit", gamma_ladder=(1.1, 1.25, 2.0), n_random=20))
    assert res.gamma_lmi == pytest.approx(g_lmi, rel=1e-9)
    assert res.gamma == pytest.approx(1.25 * g_lmi, rel=1e-12)
    assert calls == pytest.approx([1.1 * g_lmi, 1.25 * g_lmi], rel=1e-12)
    ladder = res.info["gamma_ladder"]
    assert [a["factor"] for a in ladder] == [1.1, 1.25]
    assert [a["outcome"] for a in ladder] == ["verification_failed", "passed"]
    assert "forced failure" in ladder[0]["reason"] and ladder[1]["reason"] == ""
    assert ladder[1]["frozen_worst_norm"] == res.frozen_worst_norm <= res.gamma * (1 + 1e-6)
    assert res.info["gamma_ladder_factor"] == 1.25
    assert res.info["certified_theta_radius"] == 1.0


def test_gamma_ladder_reconstruction_failure_is_skipped(spring, spring_unit, monkeypatch):
    g_lmi = spring_unit.gamma_lmi
    _failing_below(monkeypatch, "_reconstruct", 1.2 * g_lmi, gs.SolverError)
    res = lft_gain_scheduled_hinf(spring.plant, spring.block_sizes, 1, 1, options=lft_options(scaling_form="unit", gamma_ladder=(1.1, 1.5), n_random=20))
    assert [a["outcome"] for a in res.info["gamma_ladder"]] == ["reconstruction_failed", "passed"]
    assert res.gamma == pytest.approx(1.5 * g_lmi, rel=1e-12)


def test_gamma_ladder_exhausted_raises_listing_every_attempt(spring, spring_unit, monkeypatch):
    from lmicontrol.errors import SolverError
    g_lmi = spring_unit.gamma_lmi
    _failing_below(monkeypatch, "verify_gain_scheduled", 10 * g_lmi, VerificationError)
    with pytest.raises(VerificationError, match=r"factor 1\.1 .*verification_failed.*factor 3 ") as exc:
        lft_gain_scheduled_hinf(spring.plant, spring.block_sizes, 1, 1, options=lft_options(scaling_form="unit", gamma_ladder=(1.1, 3.0), n_random=5))
    assert [a["outcome"] for a in exc.value.info["gamma_ladder"]] == ["verification_failed"] * 2
    monkeypatch.undo()
    _failing_below(monkeypatch, "_reconstruct", 10 * g_lmi, SolverError)
    with pytest.raises(SolverError, match=r"no rung of gamma_ladder \(1\.1,\)"):
        lft_gain_scheduled_hinf(spring.plant, spring.block_sizes, 1, 1, options=lft_options(scaling_form="unit", gamma_ladder=(1.1,), n_random=5))


def test_gamma_ladder_rung_equals_backoff(spring, spring_unit):
    """A ladder (1.1,) builds exactly the controller of gamma_backoff = 1.1 (default, no ladder)."""
    res = lft_gain_scheduled_hinf(spring.plant, spring.block_sizes, 1, 1, options=lft_options(scaling_form="unit", gamma_ladder=[1.1]))
    assert res.gamma == spring_unit.gamma
    assert res.frozen_worst_norm == pytest.approx(spring_unit.frozen_worst_norm, rel=1e-9)
    np.testing.assert_allclose(np.asarray(res.controller.D), np.asarray(spring_unit.controller.D),
                               rtol=1e-9, atol=1e-12)
    assert "gamma_ladder" not in spring_unit.info


def test_gamma_ladder_needs_free_gamma(spring):
    from lmicontrol.errors import ConfigError
    with pytest.raises(ConfigError, match="gamma_ladder"):
        lft_gain_scheduled_hinf(spring.plant, spring.block_sizes, 1, 1, gamma=1.0, options=lft_options(gamma_ladder=(1.5,)))


# -- missile (chapter 7) ---------------------------------------------------------------------
@pytest.fixture(scope="module")
def missile(config):
    return missile_case.lft_plant(config)


def _missile_gamma_lmi(dp, **options):
    return gs.lft_lmi_gamma(dp.plant, dp.block_sizes, dp.nmeas, dp.ncon, LFTSynthesisOptions(**options))


def test_missile_lmi_step_gamma(missile):
    """LMI step (4.3.9)-(4.3.12) of chapter 7: thesis 0.33 (6th order), prototype ~0.34.

    Measured here (thesis form, s -> s/100, R, S, L3, J3 <= 1e6): 0.303.  The
    infimum is only approached as R, S grow (the corner M_alpha = 0 has a pole
    at s = 0), so the value depends on the bound ``kappa_max``; with 1e6 it is
    the one quoted.
    """
    g = _missile_gamma_lmi(missile, frequency_scale=100.0, kappa_max=1e6, bisection_rtol=1e-3)
    assert g == pytest.approx(0.303, rel=0.02)
    assert abs(g - 0.33) / 0.33 < 0.15            # same ballpark as the thesis


@pytest.fixture(scope="module")
def missile_result(missile):
    return lft_gain_scheduled_hinf(missile.plant, missile.block_sizes, missile.nmeas, missile.ncon, options=lft_options(**missile.info["recommended_options"]))


def test_missile_full_synthesis(missile_result):
    """Chapter 7: thesis gamma = 0.33 with a 6th-order controller; prototype 0.34, worst 0.23.

    Measured here: gamma_lmi = 0.3091, gamma = 1.1 gamma_lmi = 0.3400, 6 states,
    worst frozen norm 0.1926 over 4 corners + 200 random Theta.
    """
    res = missile_result
    assert res.gamma_lmi == pytest.approx(0.3091, rel=0.03)
    assert res.gamma == pytest.approx(1.1 * res.gamma_lmi)
    assert abs(res.gamma - 0.33) / 0.33 < 0.1          # thesis value, compared, not tuned to
    assert res.order == 6
    assert res.block_sizes == [1, 1]
    assert res.frozen_points == 4 + 200
    assert res.frozen_worst_norm <= res.gamma * (1 + 1e-6)
    assert res.frozen_worst_norm == pytest.approx(0.1926, rel=0.1)
    assert res.info["certified_theta_radius"] > 1.0   # gamma < 1: thesis form covers the box
    K = res.controller
    assert (K.ninputs, K.noutputs) == (2 + 2, 1 + 2)   # [e, q, theta-channel], [delta_m, theta-channel]


def test_missile_controller_scheduled_in_physical_parameters(missile, missile_result):
    """u = F_l(K, Theta(p)) y at a physical (Z_alpha, M_alpha) inside the box closes a stable loop."""
    from lmicontrol.analysis.verify import closed_loop
    from lmicontrol.analysis.norms import hinf_norm

    p = (1.0, 80.0)
    theta = missile.lft.box.normalize(p)
    cl = closed_loop(missile.lft.frozen(p), missile_result.scheduled(theta), 2, 1)
    assert hinf_norm(cl)[0] <= missile_result.gamma


# -- RTAC (section 6.4) --------------------------------------------------------------------------
def test_rtac_thesis_form_certificate_does_not_cover_box(config):
    """Thesis form at gamma > 1 certifies only ||Theta|| <= 1/gamma; verification must catch it.

    Measured: gamma_lmi = 4.45 (thesis reports 2.9 with its own interconnection); at
    1.5 gamma_lmi the controller destabilizes the corner p1 = 0.1, p2 = -20.
    """
    dp = rtac_case.lft_plant(config)
    with pytest.raises(VerificationError, match=r"frozen theta = \[-1\.0, -1\.0\]"):
        lft_gain_scheduled_hinf(dp.plant, dp.block_sizes, dp.nmeas, dp.ncon, options=lft_options(scaling_form="thesis", gamma_backoff=1.5, n_random=20))


def test_io_scaling_leaves_the_problem_unchanged(spring, spring_unit):
    """Control/measurement/theta-channel scalings are undone on the controller."""
    res = lft_gain_scheduled_hinf(spring.plant, spring.block_sizes, 1, 1, options=lft_options(scaling_form="unit", io_scaling=True, n_random=50))
    assert res.gamma_lmi == pytest.approx(spring_unit.gamma_lmi, rel=5e-3)
    assert res.frozen_worst_norm <= res.gamma * (1 + 1e-6)
