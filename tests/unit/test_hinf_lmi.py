"""Tests of the H-infinity LMI kernel (lmicontrol.synthesis.hinf_lmi) and the Riccati backend.

Reference values:
* regular random plants: the Riccati optimum of control.hinfsyn (SLICOT SB10AD);
* RTAC (section 6.3): thesis gamma = 0.735;
* manipulator (section 5.4.1): Riccati reference 0.9838 on a regularized plant
  (thesis 0.9877).  The LMI infimum is not attained (double integrators); the
  kernel (bounded trace, (R, S)-balanced coordinates) lands at gamma = 0.9880,
  verified closed-loop norm 0.9864 (measured, 0.4 % above the reference).
"""
import numpy as np
import pytest
import control

from lmicontrol.errors import InfeasibleError, NotStabilizableError
from lmicontrol.analysis.verify import verify_controller
from lmicontrol.analysis.norms import hinf_norm
from lmicontrol.synthesis.hinf_lmi import HinfLmiOptions, hinfsyn_lmi, HinfSynthesisResult
from lmicontrol.synthesis.riccati import hinfsyn_riccati, shift_imaginary_axis_modes
from lmicontrol.models.manipulator import TwoLinkManipulator
from lmicontrol.models.rtac import RTAC
from lmicontrol.weights import Weight
from lmicontrol.interconnect import mixed_sensitivity_plant, weighted_disturbance_plant
from random_plants import regular_plant


# ----------------------------------------------------------------------------- plants
def manipulator_plant(q2=np.pi):
    """Mixed-sensitivity plant of section 5.4.1 at q2 (default 180 deg, the design point; 10 states)."""
    G = TwoLinkManipulator().linearize(0.0, q2)
    W1 = Weight(tuple(np.polymul([1, 0.7826], [1, 0.7826])),
                tuple(1.25 * np.polymul([1, 0.007], [1, 0.007])), "W1")
    W2 = Weight((1.0, 10.0), (1e-4, 1e-4 * 1e7), "W2")
    W3 = Weight((1.0, 1.0, 0.25), (25.0,), "W3")
    return mixed_sensitivity_plant(G, W1, W2, W3)


def rtac_plant():
    """Disturbance-rejection plant of section 6.3 at theta = pi/4 (6 states, D21 = 0)."""
    G = RTAC().linearize(np.pi / 4)
    W2 = Weight((5.0,), (1.0,), "W2")            # W2^-1 = 0.2
    W3 = Weight((0.1, 1.0), (1.0, 0.1), "W3")    # W3^-1 = 10 (s + 0.1)/(s + 10)
    return weighted_disturbance_plant(G, 1, W2, W3)


@pytest.fixture(scope="module")
def manip_result():
    P, s = manipulator_plant()
    return P, s, hinfsyn_lmi(P, s["n_y"], s["n_u"])


@pytest.fixture(scope="module")
def rtac_result():
    P, s = rtac_plant()
    return P, s, hinfsyn_lmi(P, s["n_y"], s["n_u"])


# ----------------------------------------------------------------------------- tests
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_lmi_matches_riccati_on_regular_plant(seed):
    P = regular_plant(seed)
    ric = hinfsyn_riccati(P, 1, 1)
    lmi = hinfsyn_lmi(P, 1, 1, options=HinfLmiOptions(gamma_rtol=1e-3))
    assert isinstance(lmi, HinfSynthesisResult)
    g_ric = ric.gamma_lmi
    # LMI optimum within the bisection tolerance of the Riccati optimum
    assert g_ric * (1 - 2e-3) <= lmi.gamma_lmi <= g_ric * (1 + 2e-3)
    # returned level gamma_lmi (1 + gamma_rtol); the verified norm respects it
    assert lmi.gamma == pytest.approx(lmi.gamma_lmi * (1 + 1e-3), rel=1e-12)
    assert lmi.verified_norm <= lmi.gamma * (1 + 1e-6)
    assert lmi.verified_norm >= g_ric * (1 - 1e-4)       # cannot beat the optimum
    assert lmi.order == 4
    # independent re-verification of the returned controller
    v = verify_controller(P, lmi.controller, 1, 1, lmi.gamma)
    assert v["stable"] and v["verified_norm"] == pytest.approx(lmi.verified_norm, rel=1e-6)
    assert hinf_norm(lmi.closed_loop)[0] == pytest.approx(lmi.verified_norm, rel=1e-5)


def test_rtac_gamma_matches_thesis(rtac_result):
    P, s, r = rtac_result
    assert r.order == 6
    assert r.info["verification"]["stable"]
    assert r.verified_norm <= r.gamma * (1 + 1e-6)
    # thesis: gamma = 0.735 (section 6.3); measured 0.7357 (LMI optimum 0.7349)
    assert r.gamma == pytest.approx(0.735, abs=2e-3)
    assert r.gamma_lmi == pytest.approx(0.7349, abs=1e-3)


def test_rtac_fixed_gamma_feasible(rtac_result):
    P, s, _ = rtac_result
    r = hinfsyn_lmi(P, s["n_y"], s["n_u"], gamma=0.8)
    assert r.gamma == 0.8 and r.gamma_lmi == 0.8
    assert r.verified_norm <= 0.8 * (1 + 1e-6)


def test_infeasible_gamma_raises_with_gamma_in_message(rtac_result):
    P, s, _ = rtac_result
    with pytest.raises(InfeasibleError, match=r"gamma = 0\.5\b"):
        hinfsyn_lmi(P, s["n_y"], s["n_u"], gamma=0.5)


def test_manipulator_problem(manip_result):
    P, s, r = manip_result
    assert P.nstates == 10
    v = r.info["verification"]
    assert v["stable"] and v["spectral_abscissa"] < 0
    assert r.order == 10
    assert r.verified_norm <= r.gamma * (1 + 1e-6)
    # Riccati reference (regularized plant) 0.9838; the kernel measured gamma = 0.9880,
    # verified norm 0.9864 (without rs_balancing: 1.0026).  Bounds catch a regression.
    assert 0.9838 * (1 - 1e-3) <= r.gamma <= 0.9838 * 1.01
    assert r.gamma == pytest.approx(0.9880, abs=4e-3)
    assert 0.9838 * (1 - 1e-3) <= r.verified_norm <= r.gamma
    # independent re-check of the returned controller on the unmodified plant
    v2 = verify_controller(P, r.controller, s["n_y"], s["n_u"], r.gamma)
    assert v2["verified_norm"] == pytest.approx(r.verified_norm, rel=1e-6)


def test_not_stabilizable_plant_raises():
    # unstable mode x1 (pole +1) is not reached by u
    A = np.diag([1.0, -1.0])
    B = np.array([[1.0, 0.0], [0.0, 1.0]])           # [w, u]
    C = np.array([[1.0, 1.0], [0.0, 0.0], [1.0, 1.0]])  # [z; u-penalty; y]
    D = np.array([[0.0, 0.0], [0.0, 1.0], [1.0, 0.0]])
    with pytest.raises(NotStabilizableError, match="not stabilizable"):
        hinfsyn_lmi(control.ss(A, B, C, D), 1, 1)


def test_not_detectable_plant_raises():
    # unstable mode x1 is controllable but not seen by y
    A = np.diag([1.0, -1.0])
    B = np.array([[1.0, 1.0], [0.0, 1.0]])
    C = np.array([[1.0, 0.0], [0.0, 0.0], [0.0, 1.0]])
    D = np.array([[0.0, 0.0], [0.0, 1.0], [1.0, 0.0]])
    with pytest.raises(NotStabilizableError, match="not detectable"):
        hinfsyn_lmi(control.ss(A, B, C, D), 1, 1)


def test_nonzero_d22_is_handled():
    P = regular_plant(0)
    D = np.array(P.D, float)
    D[-1, -1] = 0.4
    P22 = control.ss(P.A, P.B, P.C, D)
    r = hinfsyn_lmi(P22, 1, 1)
    # D22 does not change the achievable performance (loop transformation)
    r0 = hinfsyn_lmi(P, 1, 1)
    assert r.gamma_lmi == pytest.approx(r0.gamma_lmi, rel=1e-9)
    assert r.verified_norm <= r.gamma * (1 + 1e-6)


def test_shift_imaginary_axis_modes_moves_only_critical_eigenvalues():
    A = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, -3.0]])
    A2, k = shift_imaginary_axis_modes(A, 1e-2)
    assert k == 2
    np.testing.assert_allclose(np.sort(np.linalg.eigvals(A2).real), [-3.0, -1e-2, -1e-2], atol=1e-7)


def test_direct_reconstruction_matches_congruence_form(rtac_result):
    # (3.5.4) solved as written (X_cl form) gives an equally verified controller
    P, s, r = rtac_result
    rd = hinfsyn_lmi(P, s["n_y"], s["n_u"], options=HinfLmiOptions(reconstruction="direct"))
    assert rd.order == 6
    assert rd.gamma == pytest.approx(r.gamma, rel=1e-9)
    assert rd.verified_norm <= rd.gamma * (1 + 1e-6)
    Pr = regular_plant(0)
    rr = hinfsyn_lmi(Pr, 1, 1, options=HinfLmiOptions(reconstruction="direct"))
    assert rr.verified_norm <= rr.gamma * (1 + 1e-6)


def test_manipulator_other_configuration():
    # q2 = 0: harder conditioning of the controller LMI (relative margin ~1e-11 after
    # equilibration); measured gamma 1.1035, verified 1.1030, no verification back-off.
    P, s = manipulator_plant(0.0)
    r = hinfsyn_lmi(P, s["n_y"], s["n_u"])
    assert r.order == 10
    assert r.verified_norm <= r.gamma * (1 + 1e-6)
    assert r.gamma == pytest.approx(1.1035, abs=1e-2)
    assert r.info["verification_failures"] == []


def test_clarabel_without_faer_falls_back_to_default_linear_solver(monkeypatch):
    """A Clarabel build that rejects direct_solve_method='faer' is retried with QDLDL."""
    import cvxpy as cp
    from lmicontrol.lmi import DEFAULT_SOLVER_OPTIONS
    solver_options = {**DEFAULT_SOLVER_OPTIONS,
                      "CLARABEL": dict(DEFAULT_SOLVER_OPTIONS["CLARABEL"], direct_solve_method="no-such-linear-solver")}
    calls = []
    real_solve = cp.Problem.solve

    def recording_solve(self, *args, **kwargs):
        calls.append(kwargs.get("direct_solve_method"))
        return real_solve(self, *args, **kwargs)

    monkeypatch.setattr(cp.Problem, "solve", recording_solve)
    P = regular_plant(0)
    res = hinfsyn_lmi(P, 1, 1, options=HinfLmiOptions().with_solver(options=solver_options))
    assert res.gamma_lmi == pytest.approx(hinfsyn_riccati(P, 1, 1).gamma_lmi, rel=2e-3)
    # every solve was first tried with the rejected setting, then without it
    assert calls[0::2] == ["no-such-linear-solver"] * (len(calls) // 2)
    assert calls[1::2] == [None] * (len(calls) // 2)
