"""Tests of the SB10FD K-step (lmicontrol.synthesis.riccati.hinfsyn_riccati_bisection).

References: the optimal gamma of control.hinfsyn (SLICOT SB10AD, its own gamma iteration)
and of the LMI kernel hinfsyn_lmi (an independent method); the closed-loop norm by
Hamiltonian bisection.
"""
import numpy as np
import pytest
import control

from lmicontrol.errors import SolverError
from lmicontrol.analysis.norms import hinf_norm_hamiltonian
from lmicontrol.analysis.verify import closed_loop, closed_loop_stability
from lmicontrol.synthesis import riccati
from lmicontrol.synthesis.hinf_lmi import hinfsyn_lmi
from lmicontrol.synthesis.riccati import (RiccatiAssumptionError, RiccatiOptions, hinfsyn_riccati_bisection,
                                          sb10fd_controller)
from random_plants import regular_plant


def unstable_plant():
    # x' = x + 2w + u ; z = [x; u] ; y = x + w   (unstable plant, Riccati-regular)
    return control.ss([[1.0]], [[2.0, 1.0]], [[1.0], [0.0], [1.0]], [[0.0, 0.0], [0.0, 1.0], [1.0, 0.0]])


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_bisection_matches_sb10ad_optimum(seed):
    P = regular_plant(seed)
    _, _, gam_ref, _ = control.hinfsyn(P, 1, 1)
    res = hinfsyn_riccati_bisection(P, 1, 1, RiccatiOptions(gamma_rtol=1e-4))
    assert res.gamma == pytest.approx(gam_ref, rel=2e-4)
    assert res.gamma >= gam_ref * (1 - 1e-5)
    # independent norm of the returned loop: below the level, above the optimum
    g_ham = hinf_norm_hamiltonian(closed_loop(P, res.controller, 1, 1), rtol=1e-8)
    assert gam_ref * (1 - 1e-4) <= g_ham <= res.gamma * (1 + 1e-6)
    assert res.verified_norm == pytest.approx(g_ham, rel=1e-5)
    assert closed_loop_stability(P, res.controller, 1, 1)[0]
    assert res.info["method"].startswith("riccati")


# hinfsyn_lmi's certificate check builds an np.bmat (hinf_lmi.py, lmi_r): not this module's warning
@pytest.mark.filterwarnings("ignore:the matrix subclass:PendingDeprecationWarning")
def test_unstable_plant_matches_lmi_kernel():
    P = unstable_plant()
    ric = hinfsyn_riccati_bisection(P, 1, 1, RiccatiOptions(gamma_rtol=1e-4))
    lmi = hinfsyn_lmi(P, 1, 1)
    assert ric.gamma == pytest.approx(lmi.gamma_lmi, rel=2e-3)
    assert np.max(np.linalg.eigvals(ric.closed_loop.A).real) < 0


def test_no_level_below_optimum_is_accepted():
    """SB10FD may return (unstable) controllers below the optimum without error: none may count."""
    P = regular_plant(0)
    _, _, gam_ref, _ = control.hinfsyn(P, 1, 1)
    res = hinfsyn_riccati_bisection(P, 1, 1, RiccatiOptions(gamma_rtol=1e-4))
    statuses = {t["status"] for t in res.info["trials"]}
    assert "achieved" in statuses and len(statuses) >= 2
    for t in res.info["trials"]:
        if t["status"] == "achieved":
            assert t["gamma"] >= gam_ref * (1 - 1e-5)
            assert t["norm"] <= t["gamma"] * (1 + 1e-6)
    # a direct call 10 % below the optimum: SB10FD fails or its controller misses the level
    try:
        K = sb10fd_controller(P, 1, 1, 0.9 * gam_ref)
    except SolverError:
        return
    stable, _ = closed_loop_stability(P, K, 1, 1)
    assert not stable or hinf_norm_hamiltonian(closed_loop(P, K, 1, 1)) > 0.9 * gam_ref


def test_numerical_failure_is_not_taken_as_infeasibility(monkeypatch):
    """Every first SB10FD call at a level fails 'numerically': the retries must still find the optimum."""
    P = regular_plant(1)
    _, _, gam_ref, _ = control.hinfsyn(P, 1, 1)
    real = riccati.sb10fd_controller
    seen = set()

    def flaky(P_, nmeas, ncon, gamma):
        key = round(float(gamma), 12)
        if key not in seen:
            seen.add(key)
            err = SolverError("simulated: X-Riccati equation not solved")
            err.info = 7
            raise err
        return real(P_, nmeas, ncon, gamma)

    monkeypatch.setattr(riccati, "sb10fd_controller", flaky)
    res = hinfsyn_riccati_bisection(P, 1, 1, RiccatiOptions(gamma_rtol=1e-3, retry=(1.0,)))
    assert res.info["n_numerical_failures"] > 5
    assert res.gamma == pytest.approx(gam_ref, rel=2e-3)


def test_rank_assumptions_and_time_limit():
    P = regular_plant(0)
    A, B, C, D = control.ssdata(P)
    D0 = D.copy()
    D0[:2, 2:] = 0.0                     # D12 = 0: no control penalty
    with pytest.raises(RiccatiAssumptionError, match="D12"):
        hinfsyn_riccati_bisection(control.ss(A, B, C, D0), 1, 1)
    D1 = D.copy()
    D1[2:, :2] = 0.0                     # D21 = 0: noise-free measurement
    with pytest.raises(RiccatiAssumptionError, match="D21"):
        hinfsyn_riccati_bisection(control.ss(A, B, C, D1), 1, 1)
    with pytest.raises(SolverError, match="time limit"):
        hinfsyn_riccati_bisection(P, 1, 1, RiccatiOptions(time_limit=1e-9))


def test_imaginary_axis_zero_raises_assumption_error():
    # P12 = (s)/(s+1)-like: z = x' ... here C1 = [1], D12 = [1], A = 1, B2 = 1: [A - jw, B2; C1, D12] singular at w = 0
    P = control.ss([[1.0]], [[1.0, 1.0]], [[1.0], [1.0]], [[0.0, 1.0], [1.0, 0.0]])
    with pytest.raises(RiccatiAssumptionError, match="imaginary axis"):
        hinfsyn_riccati_bisection(P, 1, 1)
