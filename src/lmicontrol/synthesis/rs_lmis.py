"""The (R, S) family of H-infinity LMIs shared by the LTI and the polytopic kernels.

Thesis section 3.5.3 (Gahinet & Apkarian 1994): a generalized plant admits a
controller of level gamma iff symmetric ``R, S`` satisfy (3.5.1), (3.5.2) and
the coupling (3.5.3); section 4.2 imposes (3.5.1), (3.5.2) at every vertex of a
polytopic plant with a common pair ``(R, S)``.  This module holds what both
kernels (:mod:`~lmicontrol.synthesis.hinf_lmi`,
:mod:`~lmicontrol.synthesis.polytopic`) need:

* plant data in scaled coordinates (:class:`ScaledPlant`) and the per-vertex
  LMI data (:class:`VertexData`, with (3.5.1), (3.5.2) as methods);
* :class:`RSLmis`: the LMIs over one or several vertices at a parametrized
  gamma -- certified feasibility, certified bisection, centering;
* :func:`two_stage_bisection` with the ``(R, S)``-balancing second stage;
* the controller reconstruction from the bounded-real LMI (3.5.4)-(3.5.8):
  :func:`solve_theta_congruence` (full order, congruence form) and
  :func:`solve_theta_direct` (the ``X_cl`` form, reduced order);
* :func:`check_stabilizable_detectable`, :func:`balance_states`,
  :func:`initial_state_scaling`.

Every SDP goes through :func:`lmicontrol.lmi.solve_sdp`; every accepted point
is certified by the eigenvalues of its LMIs in numpy.
"""
from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla
import cvxpy as cp

from ..errors import NotStabilizableError, SolverError, InfeasibleError
from ..lmi import (SolverPolicy, explicit_projection_solution, null_space, ruiz_symmetric_scaling, solve_sdp,
                   sym)

__all__ = [
    "check_stabilizable_detectable", "balance_states", "initial_state_scaling", "ScaledPlant", "VertexData",
    "RSLmis", "two_stage_bisection", "solve_theta_congruence", "solve_theta_direct", "controller_from_transformed",
]

_INFEASIBLE = (cp.INFEASIBLE, cp.INFEASIBLE_INACCURATE)


# ===================================================================================== plant checks
def _pbh_defects(A, B, tol_stab, rank_tol):
    """Modes with Re >= -tol_stab max(1, |lam|) of A that B cannot reach.

    The non-stable modes are first isolated by an ordered complex Schur form
    ``A = Z [[T_s, *], [0, T_u]] Z^*`` (stable block first), so the PBH test is
    done on the small quotient pair ``(T_u, (Z^* B)_u)``, whose scale is that of
    the critical modes only (a fast weight pole elsewhere does not hide them).
    """
    n = A.shape[0]
    if n == 0:
        return []
    T, Z, ns = sla.schur(A.astype(complex), output="complex",
                         sort=lambda lam: lam.real < -tol_stab * max(1.0, abs(lam)))
    if ns == n:
        return []
    Tu = T[ns:, ns:]
    Bu = (Z.conj().T @ B)[ns:]
    nu = Tu.shape[0]
    scale = max(1.0, np.linalg.norm(Tu, 2), np.linalg.norm(Bu, 2))
    # stabilizability does not depend on the input scaling: a mode also passes when the test holds with
    # Bu scaled to unit norm against the scale of the modes alone (a large ||B|| no longer inflates the
    # tolerance: the RTAC cart mode at p1 = 0.1 is weakly but truly controllable, ratio 1.6e-6)
    bn = np.linalg.norm(Bu, 2)
    Bn, scale_n = (Bu / bn if bn > 0 else Bu), max(1.0, np.linalg.norm(Tu, 2))
    bad = []
    for lam in np.diag(Tu):
        sv = np.linalg.svd(np.hstack([Tu - lam * np.eye(nu), Bu]), compute_uv=False)
        sv_n = np.linalg.svd(np.hstack([Tu - lam * np.eye(nu), Bn]), compute_uv=False)
        if sv[nu - 1] < rank_tol * scale and sv_n[nu - 1] < rank_tol * scale_n:
            bad.append(complex(lam))
    return bad


def check_stabilizable_detectable(A, B2, C2, *, tol_stab=1e-9, rank_tol=1e-7):
    """Raise :class:`NotStabilizableError` unless ``(A, B2)`` is stabilizable and ``(C2, A)`` detectable.

    PBH test: for each eigenvalue ``lam`` with ``Re lam >= -tol_stab max(1, |lam|)``,
    ``[A - lam I, B2]`` must have full row rank and ``[A - lam I; C2]`` full
    column rank (smallest singular value above ``rank_tol * max(1, ||A_u||, ||B_u||)``
    on the critical part ``(A_u, B_u)``, or, with ``B_u`` scaled to unit norm, above
    ``rank_tol * max(1, ||A_u||)``: the verdict does not depend on the input scaling).
    """
    bad_b = _pbh_defects(A, B2, tol_stab, rank_tol)
    if bad_b:
        raise NotStabilizableError(
            f"(A, B2) is not stabilizable: mode(s) {np.round(bad_b, 6).tolist()} cannot be moved by the "
            "control input u; no controller can stabilize this plant. Check the plant/weight "
            "interconnection (e.g. an unstable or integrating weight on an uncontrollable signal).")
    bad_c = _pbh_defects(A.T, C2.T, tol_stab, rank_tol)
    if bad_c:
        raise NotStabilizableError(
            f"(C2, A) is not detectable: mode(s) {np.round(bad_c, 6).tolist()} are not seen by the "
            "measurement y; no output-feedback controller can stabilize this plant. Check the "
            "interconnection (e.g. an unstable or integrating weight whose state is not measured).")


def balance_states(A, B, C):
    """Diagonal ``t`` (as a vector) such that ``T^-1 A T, T^-1 B, C T`` are balanced (SLICOT TB01ID)."""
    n = A.shape[0]
    try:
        from slycot import tb01id
        _, _, _, _, scale = tb01id(n, B.shape[1], C.shape[0], 0.0, A.copy(), B.copy(), C.copy(), job="A")
        t = np.asarray(scale, float)
    except Exception:  # pragma: no cover - slycot missing or failing: balance A only
        _, t = sla.matrix_balance(A, permute=False, separate=True)[1]
        t = np.asarray(t, float)
    return t


def initial_state_scaling(option, A, B, C, who: str, error=ValueError) -> np.ndarray:
    """The initial diagonal state similarity ``t`` (``x = diag(t) x~``) for ``state_scaling=option``:
    SLICOT TB01ID balancing of ``(A, B, C)`` (``"balance"``), none, or a given positive vector."""
    n = A.shape[0]
    if isinstance(option, str) and option == "balance" and n:
        return balance_states(A, B, C)
    if option is None or (isinstance(option, str) and option == "none") or not n:
        return np.ones(n)
    if not isinstance(option, str):
        t = np.asarray(option, float).ravel()
        if t.shape != (n,) or np.any(t <= 0) or not np.all(np.isfinite(t)):
            raise error(f"{who}: state_scaling vector must be positive, finite, of length n")
        return t
    raise error(f"{who}: unknown state_scaling {option!r}")


# ===================================================================================== data
class ScaledPlant:
    """Plant blocks in scaled coordinates: ``x = diag(t) x~``, ``u = diag(su) u~``, ``y = diag(sy) y~``.

    Parameters
    ----------
    parts : dict
        :func:`lmicontrol.analysis.verify.partition_plant` of the generalized plant.
    t : ndarray
        Diagonal state similarity.
    io_scaling : bool
        Unit-norm columns of ``[B2; D12]`` and rows of ``[C2, D21]`` (absorbed by
        the controller); False: ``su = sy = 1``.
    """

    def __init__(self, parts, t, io_scaling: bool):
        pp = parts
        self.t = t
        self.A = pp["A"] * t[None, :] / t[:, None]          # T^-1 A T
        self.B1, B2 = pp["B1"] / t[:, None], pp["B2"] / t[:, None]
        self.C1, C2 = pp["C1"] * t[None, :], pp["C2"] * t[None, :]
        D12, D21 = pp["D12"], pp["D21"]
        if io_scaling:
            cu = np.linalg.norm(np.vstack([B2, D12]), axis=0)
            self.su = 1.0 / np.where(cu > 0, cu, 1.0)
            ry = np.linalg.norm(np.hstack([C2, D21]), axis=1)
            self.sy = np.where(ry > 0, ry, 1.0)
        else:
            self.su, self.sy = np.ones(pp["m2"]), np.ones(pp["p2"])
        self.B2, self.D12 = B2 * self.su[None, :], D12 * self.su[None, :]
        self.C2, self.D21 = C2 / self.sy[:, None], D21 / self.sy[:, None]
        self.D11 = pp["D11"]

    def null_spaces(self):
        """``(N_R, N_S)``: bases of ``ker [B2^T D12^T]`` and ``ker [C2 D21]`` (the outer factors of (3.5.1), (3.5.2))."""
        NR = null_space(np.hstack([self.B2.T, self.D12.T]))     # (n+p1) x r1
        NS = null_space(np.hstack([self.C2, self.D21]))         # (n+m1) x r2
        return NR, NS

    def controller_to_original(self, Theta, k):
        """Split ``Theta = [[A_K, B_K], [C_K, D_K]]`` (order ``k``) and undo the ``u``, ``y`` scaling."""
        AK, BK, CK, DK = Theta[:k, :k], Theta[:k, k:], Theta[k:, :k], Theta[k:, k:]
        BK = BK / self.sy[None, :]
        CK = CK * self.su[:, None]
        DK = (DK * self.su[:, None]) / self.sy[None, :]
        return AK, BK, CK, DK


@dataclass
class VertexData:
    """The data of (3.5.1), (3.5.2) at one vertex: ``A, B1, C1, D11`` and the outer factors ``N_R, N_S``."""

    A: np.ndarray
    B1: np.ndarray
    C1: np.ndarray
    D11: np.ndarray
    NR: np.ndarray
    NS: np.ndarray

    @classmethod
    def from_scaled(cls, sc: ScaledPlant, NR, NS) -> "VertexData":
        return cls(sc.A, sc.B1, sc.C1, sc.D11, NR, NS)

    @property
    def n(self) -> int:
        return self.A.shape[0]

    @property
    def m1(self) -> int:
        return self.B1.shape[1]

    @property
    def p1(self) -> int:
        return self.C1.shape[0]

    def lmi_r(self, R, g):
        """Left side of (3.5.1) for a numpy ``R`` (numpy) or a cvxpy ``R`` (cvxpy expression)."""
        bm = cp.bmat if isinstance(R, cp.Expression) else np.block
        A, B1, C1, D11, NR, p1, m1 = self.A, self.B1, self.C1, self.D11, self.NR, self.p1, self.m1
        BD = np.vstack([B1, D11])
        if NR.shape[1] == 0:
            return -g * np.eye(m1)
        top = bm([[A @ R + R @ A.T, R @ C1.T], [C1 @ R, -g * np.eye(p1)]])
        return bm([[NR.T @ top @ NR, NR.T @ BD], [BD.T @ NR, -g * np.eye(m1)]])

    def lmi_s(self, S, g):
        """Left side of (3.5.2) for a numpy or a cvxpy ``S``."""
        bm = cp.bmat if isinstance(S, cp.Expression) else np.block
        A, B1, C1, D11, NS, p1, m1 = self.A, self.B1, self.C1, self.D11, self.NS, self.p1, self.m1
        CD = np.vstack([C1.T, D11.T])
        if NS.shape[1] == 0:
            return -g * np.eye(p1)
        top = bm([[A.T @ S + S @ A, S @ B1], [B1.T @ S, -g * np.eye(m1)]])
        return bm([[NS.T @ top @ NS, NS.T @ CD], [CD.T @ NS, -g * np.eye(p1)]])


# ===================================================================================== the LMIs
class RSLmis:
    """(3.5.1), (3.5.2) at every vertex with one common ``(R, S)``, (3.5.3), ``trace(R) + trace(S) <= rs_bound``.

    One vertex: the LTI problem of section 3.5.3; several: the polytopic
    problem of section 4.2.  gamma is a ``cvxpy.Parameter`` (compiled once).

    ``feasible(gamma)`` solves the pure feasibility problem (zero objective: the
    interior-point solver returns a central point) and *certifies* the returned
    point by evaluating the LMIs in numpy: a point is accepted only if (3.5.1),
    (3.5.2) are negative definite at every vertex and (3.5.3) positive definite.
    Solver statuses alone are not trusted -- on badly scaled plants the solvers
    report "optimal" for points that violate the constraints.

    Parameters
    ----------
    vertices : sequence of VertexData
    rs_bound : float or None
    margin : float
        Strict LMIs are imposed as ``<= -margin I`` in the solver.
    policy : SolverPolicy
        How every SDP of this object is solved (``fallbacks`` are used only by
        ``feasible(..., fallback=True)``).
    """

    def __init__(self, vertices, rs_bound, margin, policy: SolverPolicy):
        self.vertices = list(vertices)
        ref = self.vertices[0]
        n = ref.n
        self.n, self.m1, self.p1 = n, ref.m1, ref.p1
        self.NR, self.NS = ref.NR, ref.NS
        self.margin = margin
        self.policy = policy
        self.R = cp.Variable((n, n), symmetric=True, name="R")
        self.S = cp.Variable((n, n), symmetric=True, name="S")
        self.g = cp.Parameter(nonneg=True, name="gamma", value=1.0)
        In = np.eye(n)
        cons = self._vertex_constraints(margin) + [
            cp.bmat([[self.R, In], [In, self.S]]) >> margin * np.eye(2 * n)]            # (3.5.3)
        if rs_bound is not None and np.isfinite(rs_bound):
            cons.append(cp.trace(self.R) + cp.trace(self.S) <= rs_bound)
        self.prob = cp.Problem(cp.Minimize(0), cons)
        self.prob_c = None

    def _vertex_constraints(self, margin):
        cons = []
        for vd in self.vertices:
            LR, LS = vd.lmi_r(self.R, self.g), vd.lmi_s(self.S, self.g)          # (3.5.1), (3.5.2) at vertex i
            cons += [sym(LR) << -margin * np.eye(LR.shape[0]), sym(LS) << -margin * np.eye(LS.shape[0])]
        return cons

    def vertex_check(self, R, S, g):
        """Largest eigenvalue of (3.5.1) and (3.5.2) at every vertex (two arrays)."""
        R, S = sym(R), sym(S)
        eR = np.array([np.linalg.eigvalsh(sym(vd.lmi_r(R, g))).max() for vd in self.vertices])
        eS = np.array([np.linalg.eigvalsh(sym(vd.lmi_s(S, g))).max() for vd in self.vertices])
        return eR, eS

    def check(self, R, S, g):
        """Worst vertex of (3.5.1), (3.5.2), and minus the smallest eigenvalue of (3.5.3)."""
        eR, eS = self.vertex_check(R, S, g)
        n = self.n
        eC = float(-np.linalg.eigvalsh(np.block([[sym(R), np.eye(n)], [np.eye(n), sym(S)]])).min())
        return float(eR.max()), float(eS.max()), eC

    def feasible(self, gamma, fallback: bool = False):
        """Certified feasibility at ``gamma``: ``(ok, R, S, record)``."""
        self.g.value = float(gamma)
        t0 = time.perf_counter()
        status, used = "solver failed", None
        for s in (self.policy.solvers if fallback else [self.policy.solver]):
            rec = solve_sdp(self.prob, self.policy.only(s))
            status, used = rec.status, s
            if status == "solver failed":
                continue
            if status in _INFEASIBLE:
                break
            if self.R.value is not None:
                chk = self.check(self.R.value, self.S.value, gamma)
                if max(chk) < 0:
                    return True, self.R.value, self.S.value, dict(
                        step=f"feasibility gamma={gamma:.6g}", solver=s, status=status,
                        time=time.perf_counter() - t0, check=chk)
                status = f"{status} (point fails certificate)"
        return False, None, None, dict(step=f"feasibility gamma={gamma:.6g}", solver=used, status=status,
                                       time=time.perf_counter() - t0, check=None)

    def center(self, gamma, etas, info, margin=None):
        """Well-conditioned point at ``gamma``: ``min trace(R) + trace(S)`` with the coupling
        tightened to ``[[R, eta I], [eta I, S]] >= 0`` (first feasible, certified ``eta``
        of ``etas``), so that ``R S - I >= eta^2 - 1`` and ``X_cl`` stays well conditioned."""
        if self.prob_c is None:
            n = self.n
            self.eta = cp.Parameter(nonneg=True, name="eta", value=1.0)
            self.cmargin = cp.Parameter(nonneg=True, name="center_margin", value=self.margin)
            In = np.eye(n)
            cons = self._vertex_constraints(self.cmargin) + [
                cp.bmat([[self.R, self.eta * In], [self.eta * In, self.S]]) >> self.margin * np.eye(2 * n)]
            self.prob_c = cp.Problem(cp.Minimize(cp.trace(self.R) + cp.trace(self.S)), cons)
        self.g.value = float(gamma)
        self.cmargin.value = max(self.margin, margin or 0.0)
        for eta in etas:
            self.eta.value = float(eta)
            rec_s = solve_sdp(self.prob_c, self.policy.only())
            status = rec_s.status
            rec = dict(step=f"centering gamma={gamma:.6g} eta={eta:g}", solver=self.policy.solver, status=status,
                       time=rec_s.time, check=None)
            info["solver_steps"].append(rec)
            if status in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE) and self.R.value is not None:
                chk = self.check(self.R.value, self.S.value, gamma)
                rec["check"] = chk
                if max(chk) < 0:
                    return eta, self.R.value, self.S.value
        return None, None, None

    def bisect(self, rtol, info, gamma_hi=None, down=4.0, start=None, max_doublings=40):
        """Smallest certified-feasible gamma within relative tolerance ``rtol``.

        Bracketing: ``gamma_hi`` (default 1) is multiplied by 1.5, 1.5, then 4
        until feasible, or, if feasible, divided by ``down``, ``down^2``,
        ``down^4``, ... until infeasible.  Then geometric bisection.  ``start =
        (R, S)``: a point known to be feasible at ``gamma_hi`` (re-certified
        here, without a solve).  A gamma at which the solver fails or returns
        an uncertified point counts as infeasible, so the result is always
        backed by a certified (R, S).  Returns ``(gamma, R, S, lower)``.
        """
        hi = float(gamma_hi or 1.0)
        best = None
        first = True
        if start is not None and max(self.check(start[0], start[1], hi)) < 0:
            best = (hi, start[0], start[1])
        statuses = []
        for i in range(0 if best else max_doublings):
            step = 1.5 if i < 2 else 4.0
            ok, R, S, rec = self.feasible(hi)
            info["solver_steps"].append(rec)
            if ok:
                best = (hi, R, S)
                break
            statuses.append(rec["status"])
            first = False
            if hi > 1e12:
                break
            hi *= step
        if best is None:
            if not any(st in _INFEASIBLE for st in statuses):
                raise SolverError(
                    f"(R, S) LMIs (3.5.1)-(3.5.3): solver {self.policy.solver} returned no certified point "
                    f"for any gamma up to {hi:.3g} (statuses: {sorted(set(statuses))}); this is a numerical "
                    "failure, not a proof of infeasibility. Try solver='CLARABEL' or a smaller rs_bound.")
            raise InfeasibleError(
                f"(R, S) LMIs (3.5.1)-(3.5.3) are infeasible for every gamma up to {hi:.3g} "
                f"with trace(R) + trace(S) <= rs_bound (scaled coordinates). "
                "Try a larger rs_bound or check the plant scaling.")
        if first:
            # the first guess was feasible: look downwards with a growing step
            # (down, down^2, down^4, ...), so that a poor first guess costs few solves
            g, lo, step_down = hi, 0.0, down
            while g > 1e-8:
                g = g / step_down
                ok, R, S, rec = self.feasible(g)
                info["solver_steps"].append(rec)
                if not ok:
                    lo = g
                    break
                best = (g, R, S)
                step_down = min(step_down ** 2, 1e3)
        else:
            lo = hi / step
        hi = best[0]
        while hi - lo > rtol * hi:
            mid = np.sqrt(lo * hi) if lo > 0 else 0.5 * hi
            ok, R, S, rec = self.feasible(mid)
            info["solver_steps"].append(rec)
            if ok:
                hi, best = mid, (mid, R, S)
            else:
                lo = mid
        return best[0], best[1], best[2], lo


def two_stage_bisection(build, t, initial, gamma_rtol, rs_balancing, rs_balancing_rtol, info):
    """Certified gamma bisection, twice with ``rs_balancing``.

    ``build(t) -> (data, lmis)`` builds the scaled data and :class:`RSLmis` for
    the state scaling ``t``; ``initial`` is ``build(t)`` already done.  Stage 1
    bisects to ``rs_balancing_rtol``; the states are then rescaled so that
    ``R`` and ``S`` have equal diagonals and stage 2 bisects to
    ``gamma_rtol``, starting from the stage-1 point.  Returns ``(gamma_lmi, R,
    S, data, lmis)`` in the final coordinates; ``info`` gets ``gamma_stage1``
    and ``gamma_lower``.
    """
    data, lmis = initial
    hi0, down, start = None, 4.0, None
    if rs_balancing and len(t):
        gA, RA, SA, _ = lmis.bisect(rs_balancing_rtol, info)
        tb = (np.diag(RA) / np.diag(SA)) ** 0.25
        info["gamma_stage1"] = gA
        data, lmis = build(t * tb)
        hi0, down = gA, 1.05
        # the stage-1 point in the new coordinates (certified again inside bisect)
        start = (RA / tb[:, None] / tb[None, :], SA * tb[:, None] * tb[None, :])
    gamma_lmi, Rv, Sv, lo = lmis.bisect(gamma_rtol, info, gamma_hi=hi0, down=down, start=start)
    info["gamma_lower"] = lo
    return gamma_lmi, Rv, Sv, data, lmis


# ===================================================================================== reconstruction
def _solve_or_raise(prob, policy, what, gamma_txt):
    """``solve_sdp``; raise :class:`SolverError` when no solver returned a usable status."""
    rec = solve_sdp(prob, policy)
    if rec.failed or rec.status not in policy.usable_statuses:
        raise SolverError(f"{what} ({gamma_txt}): no solver returned a usable point ({rec.describe()}). "
                          "Try solver='SCS' or 'CLARABEL', a larger rs_bound, or a larger gamma.")
    return rec.status, rec.solver, rec.time


def controller_from_transformed(Ah, Bh, Ch, Dh, A, B2, C2, R, S, M, N):
    """Undo the change of controller variables of the congruence-form reconstruction.

    The transformed variables ``(Ah, Bh, Ch, Dh)`` (affine in the controller
    once ``R``, ``S``, ``M``, ``N`` with ``M N^T = I - R S`` are fixed) give
    ``D_K = Dh``, ``C_K = (Ch - D_K C2 R) M^-T``, ``B_K = N^-1 (Bh - S B2 D_K)``
    and ``A_K = N^-1 (Ah - N B_K C2 R - S B2 C_K M^T - S (A + B2 D_K C2) R) M^-T``.
    Returns ``(A_K, B_K, C_K, D_K)``.
    """
    DK = Dh
    Minv_T = np.linalg.inv(M.T)
    Ninv = np.linalg.inv(N)
    CK = (Ch - DK @ C2 @ R) @ Minv_T
    BK = Ninv @ (Bh - S @ B2 @ DK)
    AK = Ninv @ (Ah - N @ BK @ C2 @ R - S @ B2 @ CK @ M.T - S @ (A + B2 @ DK @ C2) @ R) @ Minv_T
    return AK, BK, CK, DK


def _explicit_theta_scaled(Psi, Gam, Lam, factors=(2.0, 10.0, 100.0, 1.2, 1e3, 1e4)):
    """:func:`~lmicontrol.lmi.explicit_projection_solution` on the diagonally equilibrated LMI.

    ``D L(Theta) D`` with ``D`` diagonal (congruence: same sign) and ``Theta =
    Dl Theta~ Dr`` (unit-norm columns of ``D Gam Dl`` and rows of ``Dr Lam D``);
    the returned max eigenvalue is that of the *unscaled* LMI.
    """
    d = ruiz_symmetric_scaling(Psi)
    Psi_s = Psi * d[:, None] * d[None, :]
    G = Gam * d[:, None]
    L = Lam * d[None, :]
    cl = np.linalg.norm(G, axis=0); cl = np.where(cl > 0, 1 / cl, 1.0)
    rl = np.linalg.norm(L, axis=1); rl = np.where(rl > 0, 1 / rl, 1.0)
    Th, lmax_s, rho = explicit_projection_solution(Psi_s, G * cl[None, :], L * rl[:, None], factors)
    if Th is None:
        return None, np.inf, None
    Theta = Th * cl[:, None] * rl[None, :]
    GTL = Gam @ Theta @ Lam
    lmax = float(np.linalg.eigvalsh(sym(Psi + GTL + GTL.T)).max())
    return Theta, lmax, rho


def solve_theta_direct(A, B1, B2, C1, C2, D11, D12, D21, Xcl, k, gamma_1, margin, policy: SolverPolicy, info):
    """Solve the bounded-real LMI (3.5.4)-(3.5.8) as written, for Theta at fixed X_cl and gamma_1.

    Explicit projection-lemma formula on the equilibrated LMI first (after the
    congruence ``diag(T, I, I)``, ``T^T X_cl T = I``), then the SDP in Theta.
    Used for reduced order and with ``reconstruction="direct"``.
    Returns ``(Theta, gamma_1, how)``.
    """
    n, m1, m2, p1, p2 = A.shape[0], B1.shape[1], B2.shape[1], C1.shape[0], C2.shape[0]
    nk = n + k
    A0 = np.block([[A, np.zeros((n, k))], [np.zeros((k, n)), np.zeros((k, k))]])
    B0 = np.vstack([B1, np.zeros((k, m1))])
    C0 = np.hstack([C1, np.zeros((p1, k))])
    beta = np.block([[np.zeros((n, k)), B2], [np.eye(k), np.zeros((k, m2))]])
    Cc = np.block([[np.zeros((k, n)), np.eye(k)], [C2, np.zeros((p2, k))]])
    D12c = np.hstack([np.zeros((p1, k)), D12])
    D21c = np.vstack([np.zeros((k, m1)), D21])
    Pm = np.hstack([beta.T @ Xcl, np.zeros((k + m2, m1)), D12c.T])
    Qm = np.hstack([Cc, D21c, np.zeros((k + p2, p1))])
    Psi_const = np.block([[A0.T @ Xcl + Xcl @ A0, Xcl @ B0, C0.T],
                          [B0.T @ Xcl, np.zeros((m1, m1)), D11.T],
                          [C0, D11, np.zeros((p1, p1))]])
    Gm = np.zeros_like(Psi_const)
    Gm[nk:, nk:] = -np.eye(m1 + p1)
    # Congruence diag(T, I, I) with T^T X_cl T = I: mathematically the same LMI, but
    # with unit-scale closed-loop Lyapunov matrix -- much better conditioned data.
    lam, V = np.linalg.eigh(Xcl)
    T = V / np.sqrt(lam)[None, :]
    Dc = sla.block_diag(T, np.eye(m1 + p1))
    Psi_const = sym(Dc.T @ Psi_const @ Dc)
    Pm, Qm = Pm @ Dc, Qm @ Dc
    Psi = Psi_const + gamma_1 * Gm
    Gam, Lam = Pm.T, Qm                      # L(Theta) = Psi + Gam Theta Lam + (Gam Theta Lam)^T
    t0 = time.perf_counter()
    Theta, lmax, rho = _explicit_theta_scaled(Psi, Gam, Lam)
    info["controller_lmi_explicit"] = dict(max_eig=lmax, rho=rho, time=time.perf_counter() - t0)
    if Theta is not None and lmax < -margin:
        info["solver_steps"].append(dict(step="controller (explicit projection-lemma formula)",
                                         solver="numpy", status="optimal",
                                         time=time.perf_counter() - t0, check=lmax))
        return Theta, gamma_1, "explicit"
    # fall back to the SDP in Theta
    g = cp.Parameter(nonneg=True, value=gamma_1)
    Theta = cp.Variable((k + m2, k + p2), name="Theta")
    PTQ = Pm.T @ Theta @ Qm
    L = Psi_const + g * Gm + PTQ + PTQ.T
    N = L.shape[0]
    prob = cp.Problem(cp.Minimize(0), [sym(L) << -margin * np.eye(N)])
    st, used, dt = _solve_or_raise(prob, policy, "controller LMI (3.5.4)", f"gamma = {gamma_1:.6g}")
    chk = None
    if Theta.value is not None:
        chk = float(np.linalg.eigvalsh(sym(Psi + Gam @ Theta.value @ Lam + (Gam @ Theta.value @ Lam).T)).max())
    info["solver_steps"].append(dict(step="controller (SDP)", solver=used, status=st, time=dt, check=chk))
    if st in _INFEASIBLE or Theta.value is None:
        raise SolverError(
            f"the controller LMI (3.5.4) is infeasible at gamma = {gamma_1:.6g} although "
            "(3.5.1)-(3.5.3) were feasible: numerical trouble (ill-conditioned X_cl, cond "
            f"{np.linalg.cond(Xcl):.3g}). Try a larger gamma_rtol or a smaller rs_bound.")
    return np.asarray(Theta.value), gamma_1, st


def solve_theta_congruence(A, B1, B2, C1, C2, D11, D12, D21, R, S, M, N, gamma_1, margin, policy: SolverPolicy,
                           info):
    """Full-order controller from the bounded-real LMI (3.5.4) in congruence-transformed form.

    With ``Pi = [[R, I], [M^T, 0]]`` (so that ``X_cl Pi = [[I, S], [0, N^T]]``),
    the congruence ``diag(Pi, I, I)`` turns (3.5.4) into

        Psi^ + Gam^ Theta^ Lam^ + (Gam^ Theta^ Lam^)^T < 0,

    affine in ``Theta^ = [[A^, B^], [C^, D^]]``, an invertible affine image of
    ``Theta`` (Scherer, Gahinet & Chilali 1997):
    ``A^ = N A_K M^T + N B_K C2 R + S B2 C_K M^T + S (A + B2 D_K C2) R``,
    ``B^ = N B_K + S B2 D_K``, ``C^ = C_K M^T + D_K C2 R``, ``D^ = D_K``.
    Its projections are exactly (3.5.1) and (3.5.2), so its feasibility margin is
    that of the (R, S) point, and ``X_cl`` (whose condition number grows with
    ``||R|| ||S||``) is never inverted.  Solved first by the explicit
    projection-lemma formula, then, if that fails its numerical check, as a
    max-margin SDP and finally a feasibility SDP.  Returns ``Theta``.
    """
    n, m1, m2, p1, p2 = A.shape[0], B1.shape[1], B2.shape[1], C1.shape[0], C2.shape[0]
    I, Z = np.eye, np.zeros
    g = gamma_1
    Psi = np.block([
        [A @ R + R @ A.T, A, B1, R @ C1.T],
        [A.T, A.T @ S + S @ A, S @ B1, C1.T],
        [B1.T, B1.T @ S, -g * I(m1), D11.T],
        [C1 @ R, C1, D11, -g * I(p1)]])
    Psi = sym(Psi)
    Gam = np.block([[Z((n, n)), B2], [I(n), Z((n, m2))], [Z((m1, n)), Z((m1, m2))], [Z((p1, n)), D12]])
    Lam = np.block([[I(n), Z((n, n)), Z((n, m1)), Z((n, p1))], [Z((p2, n)), C2, D21, Z((p2, p1))]])
    t0 = time.perf_counter()
    Th, lmax, rho = _explicit_theta_scaled(Psi, Gam, Lam)
    step = dict(step="controller (explicit, congruence form)", solver="numpy", status="optimal",
                time=time.perf_counter() - t0, check=lmax)
    if Th is None or not lmax < -margin:
        # SDP on the equilibrated LMI, maximizing its (relative) margin
        t0 = time.perf_counter()
        Th2, lmax2, st2 = _max_margin_theta(Psi, Gam, Lam, policy)
        step = dict(step="controller (max-margin SDP, congruence form)", solver=policy.solver, status=st2,
                    time=time.perf_counter() - t0, check=lmax2)
        if Th2 is not None and lmax2 < lmax:
            Th, lmax = Th2, lmax2
    if Th is None or not lmax < -margin:
        info["solver_steps"].append(step)
        Thv = cp.Variable((n + m2, n + p2), name="Theta_hat")
        GTL = Gam @ Thv @ Lam
        L = Psi + GTL + GTL.T
        prob = cp.Problem(cp.Minimize(0), [sym(L) << -margin * np.eye(L.shape[0])])
        st, used, dt = _solve_or_raise(prob, policy, "controller LMI (3.5.4), congruence form",
                                       f"gamma = {g:.6g}")
        if Thv.value is None or st in _INFEASIBLE:
            raise SolverError(
                f"the controller LMI (3.5.4) is infeasible at gamma = {g:.6g} although "
                "(3.5.1)-(3.5.3) were feasible (numerical trouble). Try a larger gamma_rtol or a "
                "smaller rs_bound.")
        Th = np.asarray(Thv.value)
        G2 = Gam @ Th @ Lam
        lmax = float(np.linalg.eigvalsh(sym(Psi + G2 + G2.T)).max())
        step = dict(step="controller (SDP, congruence form)", solver=used, status=st, time=dt, check=lmax)
    info["solver_steps"].append(step)
    info["controller_lmi_max_eig"] = lmax
    AK, BK, CK, DK = controller_from_transformed(Th[:n, :n], Th[:n, n:], Th[n:, :n], Th[n:, n:],
                                                 A, B2, C2, R, S, M, N)
    return np.block([[AK, BK], [CK, DK]])


def _max_margin_theta(Psi, Gam, Lam, policy, theta_bound=1e6):
    """``max t`` s.t. ``D L(Theta) D <= -t I`` on the Ruiz-equilibrated LMI (``||Theta~||_F <= theta_bound``).

    Returns ``(Theta, max eigenvalue of the unscaled LMI, status)``.  Maximizing
    the margin finds interior points where a zero-objective feasibility solve
    stalls on LMIs whose relative margin is ~1e-11 (badly scaled plants).
    """
    d = ruiz_symmetric_scaling(Psi)
    Ps = Psi * d[:, None] * d[None, :]
    G, L = Gam * d[:, None], Lam * d[None, :]
    cl = np.linalg.norm(G, axis=0); cl = np.where(cl > 0, 1 / cl, 1.0)
    rl = np.linalg.norm(L, axis=1); rl = np.where(rl > 0, 1 / rl, 1.0)
    G2, L2 = G * cl[None, :], L * rl[:, None]
    Th = cp.Variable((G2.shape[1], L2.shape[0]))
    t = cp.Variable()
    M = G2 @ Th @ L2
    LM = sym(Ps + M + M.T)
    prob = cp.Problem(cp.Maximize(t), [LM << -t * np.eye(LM.shape[0]), t <= 1.0,
                                       cp.norm(Th, "fro") <= theta_bound])
    rec = solve_sdp(prob, policy.only())
    if rec.status == "solver failed":
        return None, np.inf, "solver failed"
    if Th.value is None:
        return None, np.inf, prob.status
    Theta = Th.value * cl[:, None] * rl[None, :]
    GTL = Gam @ Theta @ Lam
    return Theta, float(np.linalg.eigvalsh(sym(Psi + GTL + GTL.T)).max()), prob.status
