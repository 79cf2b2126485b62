"""H-infinity synthesis by linear matrix inequalities (Gahinet & Apkarian 1994), thesis section 3.5.3.

Algorithm of :func:`hinfsyn_lmi`
--------------------------------
1. **Checks.**  ``(A, B2)`` stabilizable and ``(C2, A)`` detectable (PBH test on
   an ordered Schur form, so a fast weight pole does not hide a critical mode),
   else :class:`~lmicontrol.errors.NotStabilizableError`.  ``D22 != 0`` is
   removed by the usual loop transformation and restored at the end.
2. **Scaling** (none of it changes the closed-loop H-infinity norm): diagonal
   state similarity ``x = diag(t) x~`` (SLICOT TB01ID balancing, or given);
   unit-norm control and measurement channels ``u = Su u~``, ``y = Sy y~``
   (absorbed by the controller).
3. **gamma, certified bisection.**  The LMIs (3.5.1)-(3.5.3) with the bound
   ``trace(R) + trace(S) <= rs_bound`` are solved as *feasibility* problems at
   fixed gamma (a ``cvxpy.Parameter``, compiled once), and every point the solver
   returns is **certified** by computing the eigenvalues of the three LMIs in
   numpy; a failed solve or an uncertified point counts as infeasible.  (On the
   manipulator problem, direct ``min gamma`` SDPs return "optimal" points that
   violate the constraints -- gamma = 17.5 or 1287 depending on the bound -- so
   solver statuses are never trusted.)  With ``rs_balancing`` the bisection is
   done twice: to 1 % in the initial coordinates, then, after rescaling the
   states so that ``R`` and ``S`` have equal diagonals, to ``gamma_rtol``.
4. **Centering** at ``gamma_1 = gamma_lmi (1 + b gamma_rtol)``:
   ``min trace(R) + trace(S)`` with the coupling tightened to
   ``[[R, eta I], [eta I, S]] >= 0`` and the LMIs held at half the margin of the
   bisection point (keeps ``I - R S`` away from singular); if no ``eta`` gives a
   certified point, the bisection point is used.
5. **Reconstruction.**  ``M N^T = I - R S`` (SVD; singular values below
   ``max(order_tol, 100 eps ||R|| ||S||)`` dropped -> reduced order ``k < n``),
   then ``Theta = [[A_K, B_K], [C_K, D_K]]`` from the bounded-real inequality
   (3.5.4)-(3.5.8) at ``X_cl`` defined by
   ``[[S, I], [N^T, 0]] = X_cl [[I, R], [0, M^T]]``.  Full order: (3.5.4) is used
   after the congruence ``diag(Pi, I, I)``, ``Pi = [[R, I], [M^T, 0]]``, in which
   it is affine in an invertible affine image of ``Theta`` and its projections
   are exactly (3.5.1)-(3.5.2) (``X_cl``, whose condition number grows like
   ``||R|| ||S||``, is never inverted); solved by the explicit projection-lemma
   formula (Skelton-Iwasaki-Grigoriadis) or, if that fails its numerical check,
   as an SDP in ``Theta``.  Reduced order: (3.5.4) as written, with ``X_cl``.
6. **Verification.**  The controller, mapped back to the original
   coordinates, is verified on the *original* plant by
   :func:`lmicontrol.analysis.verify.verify_controller` (stability, norm <=
   ``gamma_1 (1 + verify_rtol)``, two norm computations).  If it fails, steps 4-6
   are repeated at the next back-off level (``gamma_backoff``); if all fail,
   :class:`~lmicontrol.errors.VerificationError` -- a silently wrong controller
   is never returned.

Measured (this machine, see ``benchmarks/hinf_results.md``): manipulator of
section 5.4.1 gamma = 0.988 (Riccati reference on a regularized plant 0.9838,
thesis 0.9877), 10 states; RTAC of section 6.3 gamma = 0.7358 (thesis 0.735).

Convention: python-control ``hinfsyn`` -- the last ``ncon`` inputs of ``P`` are
``u``, the last ``nmeas`` outputs are ``y`` and the controller is
``u = K y`` (positive feedback).
"""
from __future__ import annotations

import time
import warnings
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg as sla
import control
import cvxpy as cp

from ..errors import InfeasibleError, NotStabilizableError, SolverError, VerificationError
from ..analysis.verify import closed_loop, frequency_sweep_norm, partition_plant, verify_controller
from .lmi_tools import controller_from_transformed, explicit_projection_solution

__all__ = ["hinfsyn_lmi", "HinfSynthesisResult", "check_stabilizable_detectable"]


@dataclass
class HinfSynthesisResult:
    """Result of :func:`hinfsyn_lmi`.

    Attributes
    ----------
    controller : control.StateSpace
        Controller ``K`` (``nmeas`` inputs, ``ncon`` outputs), ``u = K y``.
    gamma : float
        Performance level certified for this controller by the bounded-real LMI
        and checked by :func:`~lmicontrol.analysis.verify.verify_controller`
        (``verified_norm <= gamma (1 + verify_rtol)``).
    gamma_lmi : float
        Smallest certified-feasible level of the bisection on (3.5.1)-(3.5.3)
        (with the ``rs_bound`` bound), or the fixed ``gamma`` requested.
        ``info["gamma_lower"]`` is the largest level found infeasible.
    order : int
        Controller order ``k``.
    verified_norm : float
        Closed-loop H-infinity norm computed independently on the original plant.
    closed_loop : control.StateSpace
        ``F_l(P, K)`` on the original plant, state ``[x_P; x_K]``.
    info : dict
        ``solver_steps`` (one record per SDP solve: step, solver, status, time,
        certificate), ``state_scaling``/``u_scaling``/``y_scaling``,
        ``rs_bound``, ``gamma_stage1``, ``gamma_lower``, ``R``/``S`` (scaled
        coordinates) and their eigenvalue ranges, ``trace_RS``,
        ``I_minus_RS_singular_values``, ``coupling_eta_used``,
        ``verification_failures`` (back-off history), ``verification`` (the
        :func:`~lmicontrol.analysis.verify.verify_controller` dict) and
        ``time_total``.
    """

    controller: control.StateSpace
    gamma: float
    gamma_lmi: float
    order: int
    verified_norm: float
    closed_loop: control.StateSpace
    info: dict = field(default_factory=dict)


# --------------------------------------------------------------------------- helpers
def _sym(X):
    return 0.5 * (X + X.T)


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
    bad = []
    for lam in np.diag(Tu):
        sv = np.linalg.svd(np.hstack([Tu - lam * np.eye(nu), Bu]), compute_uv=False)
        if sv[nu - 1] < rank_tol * scale:
            bad.append(complex(lam))
    return bad


def check_stabilizable_detectable(A, B2, C2, *, tol_stab=1e-9, rank_tol=1e-7):
    """Raise :class:`NotStabilizableError` unless ``(A, B2)`` is stabilizable and ``(C2, A)`` detectable.

    PBH test: for each eigenvalue ``lam`` with ``Re lam >= -tol_stab max(1, |lam|)``,
    ``[A - lam I, B2]`` must have full row rank and ``[A - lam I; C2]`` full
    column rank (smallest singular value above ``rank_tol * max(1, ||A||_1, ||B||_1)``).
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


def _balance_states(A, B, C):
    """Diagonal T (as a vector) such that T^-1 A T, T^-1 B, C T are balanced (SLICOT TB01ID)."""
    n = A.shape[0]
    try:
        from slycot import tb01id
        _, _, _, _, scale = tb01id(n, B.shape[1], C.shape[0], 0.0, A.copy(), B.copy(), C.copy(), job="A")
        t = np.asarray(scale, float)
    except Exception:  # pragma: no cover - slycot missing: balance A only
        _, t = sla.matrix_balance(A, permute=False, separate=True)[1]
        t = np.asarray(t, float)
    return t


def _null(M, tol=1e-10):
    """Orthonormal basis of the null space of M (relative rank tolerance)."""
    if M.size == 0:
        return np.eye(M.shape[1])
    return sla.null_space(M, rcond=tol)


_ACCEPT_UNKNOWN = True
_SOLVER_OPTS = {
    # faer (supernodal dense-block LDL) on one thread: the KKT systems of these small
    # SDPs have dense PSD-cone blocks, on which it is 2.3x faster than the default
    # QDLDL (same iterates to printed precision; benchmarks/hinf_results.md).  Several
    # faer threads are slower on this 2-core machine than one.
    "CLARABEL": dict(tol_gap_abs=1e-8, tol_gap_rel=1e-8, tol_feas=1e-8, max_iter=100,
                     direct_solve_method="faer", max_threads=1, accept_unknown=_ACCEPT_UNKNOWN),
    "SCS": dict(eps=1e-7, max_iters=20000),
}


def _run_solver(prob, solver, extra_options=None):
    """``prob.solve`` with this module's options for ``solver`` (updated by ``extra_options``), warnings silenced.

    A Clarabel build without the faer linear solver ("Bad settings") is retried
    with its default QDLDL solver, so older wheels still work (only slower).
    """
    opts = dict(_SOLVER_OPTS.get(solver, {}), **(extra_options or {}))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        try:
            prob.solve(solver=solver, **opts)
        except Exception as exc:  # clarabel raises a bare Exception for bad settings
            if "direct_solve_method" not in str(exc):
                raise
            opts.pop("direct_solve_method")
            opts.pop("max_threads", None)
            prob.solve(solver=solver, **opts)


def _solve(prob, solver, fallback, what, gamma_txt):
    """Solve a cvxpy problem; return (status, solver_used, time). Raise SolverError if unusable."""
    solvers = [solver] + ([s for s in ("CLARABEL", "SCS") if s != solver] if fallback else [])
    last = None
    for s in solvers:
        t0 = time.perf_counter()
        try:
            _run_solver(prob, s)
        except cp.error.SolverError as exc:
            last = f"{s}: {exc}"
            continue
        dt = time.perf_counter() - t0
        if prob.status in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE, cp.INFEASIBLE, cp.INFEASIBLE_INACCURATE):
            return prob.status, s, dt
        last = f"{s}: status {prob.status}"
    raise SolverError(f"{what} ({gamma_txt}): no solver returned a usable point ({last}). "
                      "Try solver='SCS' or 'CLARABEL', a larger rs_bound, or a larger gamma.")



class _RSLmis:
    """The LMIs (3.5.1)-(3.5.3) at a parametrized gamma, with ``trace(R) + trace(S) <= rs_bound``.

    ``feasible(gamma)`` solves the pure feasibility problem (zero objective: the
    interior-point solver returns a central point) and *certifies* the returned
    point by evaluating the LMIs in numpy: a point is accepted only if (3.5.1),
    (3.5.2) are negative definite and (3.5.3) positive definite.  Solver
    statuses alone are not trusted -- on badly scaled plants the solvers report
    "optimal" for points that violate the constraints.
    """

    # how every SDP of this class is solved; subclasses may substitute a retry policy
    _solve = staticmethod(_run_solver)

    def __init__(self, A, B1, C1, D11, NR, NS, rs_bound, margin):
        self.A, self.B1, self.C1, self.D11, self.NR, self.NS = A, B1, C1, D11, NR, NS
        n, m1, p1 = A.shape[0], B1.shape[1], C1.shape[0]
        self.n, self.m1, self.p1 = n, m1, p1
        self.margin = margin
        self.R = cp.Variable((n, n), symmetric=True, name="R")
        self.S = cp.Variable((n, n), symmetric=True, name="S")
        self.g = cp.Parameter(nonneg=True, name="gamma", value=1.0)
        LR, LS = self.lmi_r(self.R, self.g, cp), self.lmi_s(self.S, self.g, cp)
        In = np.eye(n)
        cons = [_sym(LR) << -margin * np.eye(LR.shape[0]), _sym(LS) << -margin * np.eye(LS.shape[0]),
                cp.bmat([[self.R, In], [In, self.S]]) >> margin * np.eye(2 * n)]
        if rs_bound is not None and np.isfinite(rs_bound):
            cons.append(cp.trace(self.R) + cp.trace(self.S) <= rs_bound)
        self.prob = cp.Problem(cp.Minimize(0), cons)

    def lmi_r(self, R, g, lib):
        A, B1, C1, D11, NR = self.A, self.B1, self.C1, self.D11, self.NR
        p1, m1 = self.p1, self.m1
        BD = np.vstack([B1, D11])
        if NR.shape[1] == 0:
            return -g * np.eye(m1) if lib is np else -g * np.eye(m1)
        top = lib.bmat([[A @ R + R @ A.T, R @ C1.T], [C1 @ R, -g * np.eye(p1)]])
        return lib.bmat([[NR.T @ top @ NR, NR.T @ BD], [BD.T @ NR, -g * np.eye(m1)]])

    def lmi_s(self, S, g, lib):
        A, B1, C1, D11, NS = self.A, self.B1, self.C1, self.D11, self.NS
        p1, m1 = self.p1, self.m1
        CD = np.vstack([C1.T, D11.T])
        if NS.shape[1] == 0:
            return -g * np.eye(p1)
        top = lib.bmat([[A.T @ S + S @ A, S @ B1], [B1.T @ S, -g * np.eye(m1)]])
        return lib.bmat([[NS.T @ top @ NS, NS.T @ CD], [CD.T @ NS, -g * np.eye(p1)]])

    def check(self, R, S, g):
        """Largest eigenvalues of (3.5.1), (3.5.2) and minus the smallest of (3.5.3)."""
        R, S = _sym(R), _sym(S)
        n = self.n
        eR = float(np.linalg.eigvalsh(_sym(self.lmi_r(R, g, np))).max())
        eS = float(np.linalg.eigvalsh(_sym(self.lmi_s(S, g, np))).max())
        eC = float(-np.linalg.eigvalsh(np.block([[R, np.eye(n)], [np.eye(n), S]])).min())
        return eR, eS, eC

    def feasible(self, gamma, solver, fallback=False):
        self.g.value = float(gamma)
        t0 = time.perf_counter()
        status, used = "solver failed", None
        for s in [solver] + ([x for x in ("CLARABEL", "SCS") if x != solver] if fallback else []):
            try:
                self._solve(self.prob, s)
                status, used = self.prob.status, s
            except cp.error.SolverError:
                status, used = "solver failed", s
                continue
            if status in (cp.INFEASIBLE, cp.INFEASIBLE_INACCURATE):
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

    def center(self, gamma, etas, solver, fallback, info, margin=None):
        """Well-conditioned point at ``gamma``: ``min trace(R) + trace(S)`` with the coupling
        tightened to ``[[R, eta I], [eta I, S]] >= 0`` (first feasible, certified ``eta``
        of ``etas``), so that ``R S - I >= eta^2 - 1`` and ``X_cl`` stays well conditioned."""
        if not hasattr(self, "prob_c"):
            n = self.n
            self.eta = cp.Parameter(nonneg=True, name="eta", value=1.0)
            self.cmargin = cp.Parameter(nonneg=True, name="center_margin", value=self.margin)
            LR, LS = self.lmi_r(self.R, self.g, cp), self.lmi_s(self.S, self.g, cp)
            In = np.eye(n)
            cons = [_sym(LR) << -self.cmargin * np.eye(LR.shape[0]),
                    _sym(LS) << -self.cmargin * np.eye(LS.shape[0]),
                    cp.bmat([[self.R, self.eta * In], [self.eta * In, self.S]]) >> self.margin * np.eye(2 * n)]
            self.prob_c = cp.Problem(cp.Minimize(cp.trace(self.R) + cp.trace(self.S)), cons)
        self.g.value = float(gamma)
        self.cmargin.value = max(self.margin, margin or 0.0)
        for eta in etas:
            self.eta.value = float(eta)
            t0 = time.perf_counter()
            try:
                self._solve(self.prob_c, solver)
                status = self.prob_c.status
            except cp.error.SolverError:
                status = "solver failed"
            rec = dict(step=f"centering gamma={gamma:.6g} eta={eta:g}", solver=solver, status=status,
                       time=time.perf_counter() - t0, check=None)
            info["solver_steps"].append(rec)
            if status in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE) and self.R.value is not None:
                chk = self.check(self.R.value, self.S.value, gamma)
                rec["check"] = chk
                if max(chk) < 0:
                    return eta, self.R.value, self.S.value
        return None, None, None

    def bisect(self, rtol, solver, fallback, info, gamma_hi=None, down=4.0, start=None, max_doublings=40):
        """Smallest certified-feasible gamma within relative tolerance ``rtol``.

        Bracketing: ``gamma_hi`` (default 1) is multiplied by 1.5, 1.5, then 4
        until feasible,
        or, if feasible, divided by ``down``, ``down^2``, ``down^4``, ... until
        infeasible.  Then geometric
        bisection.  ``start = (R, S)``: a point known to be feasible at
        ``gamma_hi`` (re-certified here, without a solve).  A gamma at which the solver fails
        or returns an uncertified point counts as infeasible, so the result is
        always backed by a certified (R, S).  Returns ``(gamma, R, S, lower)``.
        """
        hi = float(gamma_hi or 1.0)
        best = None
        first = True
        if start is not None and max(self.check(start[0], start[1], hi)) < 0:
            best = (hi, start[0], start[1])
        statuses = []
        for i in range(0 if best else max_doublings):
            step = 1.5 if i < 2 else 4.0
            ok, R, S, rec = self.feasible(hi, solver, False)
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
            if not any(st in (cp.INFEASIBLE, cp.INFEASIBLE_INACCURATE) for st in statuses):
                raise SolverError(
                    f"hinfsyn_lmi: solver {solver} returned no certified point of (3.5.1)-(3.5.3) for any "
                    f"gamma up to {hi:.3g} (statuses: {sorted(set(statuses))}); this is a numerical failure, "
                    "not a proof of infeasibility. Try solver='CLARABEL' or a smaller rs_bound.")
            raise InfeasibleError(
                f"hinfsyn_lmi: the LMIs (3.5.1)-(3.5.3) are infeasible for every gamma up to {hi:.3g} "
                f"with trace(R) + trace(S) <= rs_bound (scaled coordinates). "
                "Try a larger rs_bound or check the plant scaling.")
        if first:
            # the first guess was feasible: look downwards with a growing step
            # (down, down^2, down^4, ...), so that a poor first guess costs few solves
            g, lo, step_down = hi, 0.0, down
            while g > 1e-8:
                g = g / step_down
                ok, R, S, rec = self.feasible(g, solver, False)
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
            ok, R, S, rec = self.feasible(mid, solver, False)
            info["solver_steps"].append(rec)
            if ok:
                hi, best = mid, (mid, R, S)
            else:
                lo = mid
        return best[0], best[1], best[2], lo

def _initial_state_scaling(option, A, B, C, who: str, error=ValueError) -> np.ndarray:
    """The initial diagonal state similarity ``t`` (``x = diag(t) x~``) for ``state_scaling=option``:
    SLICOT TB01ID balancing of ``(A, B, C)`` (``"balance"``), none, or a given positive vector."""
    n = A.shape[0]
    if isinstance(option, str) and option == "balance" and n:
        return _balance_states(A, B, C)
    if option is None or (isinstance(option, str) and option == "none") or not n:
        return np.ones(n)
    if not isinstance(option, str):
        t = np.asarray(option, float).ravel()
        if t.shape != (n,) or np.any(t <= 0) or not np.all(np.isfinite(t)):
            raise error(f"{who}: state_scaling vector must be positive, finite, of length n")
        return t
    raise error(f"{who}: unknown state_scaling {option!r}")


def _two_stage_bisection(build, t, initial, gamma_rtol, rs_balancing, rs_balancing_rtol, solver, fallback,
                         info):
    """Certified gamma bisection, twice with ``rs_balancing`` (step 3 of the module docstring).

    ``build(t) -> (data, lmis)`` builds the scaled data and LMIs for the state
    scaling ``t``; ``initial`` is ``build(t)`` already done.  Stage 1 bisects to
    ``rs_balancing_rtol``; the states are then rescaled so that ``R`` and ``S``
    have equal diagonals and stage 2 bisects to ``gamma_rtol``, starting from
    the stage-1 point.  Returns ``(gamma_lmi, R, S, data, lmis)`` in the final
    coordinates; ``info`` gets ``gamma_stage1`` and ``gamma_lower``.
    """
    data, lmis = initial
    hi0, down, start = None, 4.0, None
    if rs_balancing and len(t):
        gA, RA, SA, _ = lmis.bisect(rs_balancing_rtol, solver, fallback, info)
        tb = (np.diag(RA) / np.diag(SA)) ** 0.25
        info["gamma_stage1"] = gA
        data, lmis = build(t * tb)
        hi0, down = gA, 1.05
        # the stage-1 point in the new coordinates (certified again inside bisect)
        start = (RA / tb[:, None] / tb[None, :], SA * tb[:, None] * tb[None, :])
    gamma_lmi, Rv, Sv, lo = lmis.bisect(gamma_rtol, solver, fallback, info, gamma_hi=hi0, down=down, start=start)
    info["gamma_lower"] = lo
    return gamma_lmi, Rv, Sv, data, lmis


# --------------------------------------------------------------------------- main entry
class _Scaled:
    """Plant data in scaled coordinates: ``x = diag(t) x~``, ``u = diag(su) u~``, ``y = diag(sy) y~``."""

    def __init__(self, pp, t, io_scaling):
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

    def lmis(self, rs_bound, margin):
        NR = _null(np.hstack([self.B2.T, self.D12.T]))     # (n+p1) x r1, basis of ker [B2^T D12^T]
        NS = _null(np.hstack([self.C2, self.D21]))         # (n+m1) x r2, basis of ker [C2 D21]
        return _RSLmis(self.A, self.B1, self.C1, self.D11, NR, NS, rs_bound, margin)


def hinfsyn_lmi(P, nmeas: int, ncon: int, *, gamma: float | None = None, gamma_rtol: float = 1e-3,
                solver: str = "CLARABEL", solver_fallback: bool = True,
                state_scaling="balance", rs_balancing: bool = True, rs_balancing_rtol: float = 1e-2,
                io_scaling: bool = True,
                rs_bound: float = 1e7, lmi_margin: float = 1e-8,
                center_etas=(1.5,), gamma_backoff=(1, 3, 10, 30, 100),
                reconstruction: str = "congruence", order_tol: float = 1e-6,
                verify_rtol: float = 1e-6, verify_crosscheck: bool = True) -> HinfSynthesisResult:
    """gamma-suboptimal H-infinity output-feedback synthesis by LMIs (Gahinet & Apkarian).

    Parameters
    ----------
    P : control.StateSpace
        Generalized plant, inputs ``[w, u]``, outputs ``[z, y]``
        (python-control ``hinfsyn`` convention, controller ``u = K y``).
    nmeas, ncon : int
        Number of measurements (last outputs) and controls (last inputs).
    gamma : float, optional
        Fixed performance level.  ``None`` (default) minimizes gamma.
    gamma_rtol : float
        Relative tolerance of the gamma bisection (default ``1e-3``): on return
        ``gamma_lmi`` is the smallest *certified* feasible level found and the
        bisection bracket ``[gamma_lower, gamma_lmi]`` (in ``info``) is narrower
        than ``gamma_rtol * gamma_lmi``.  The controller is built at
        ``gamma = gamma_lmi (1 + b gamma_rtol)`` for the first ``b`` of
        ``gamma_backoff`` that yields a verified controller.
    solver : {"CLARABEL", "SCS"}
        SDP solver; with ``solver_fallback`` the other one is tried when a
        non-bisection step fails.
    state_scaling : {"balance", "none"} or array_like
        Initial diagonal state similarity ``x = diag(t) x~``: SLICOT TB01ID
        balancing, none, or a given positive vector ``t``.
    rs_balancing : bool
        Two-stage bisection (default True): a coarse bisection (5 %) in the
        initial coordinates, then the states are rescaled by
        ``t_i = (R_ii / S_ii)^(1/4)`` so that ``R`` and ``S`` have equal
        diagonals, and the fine bisection is done in these coordinates.  On
        problems whose infimum is not attained this matters a lot: the bound
        ``rs_bound`` then restricts the invariant size of ``(R, S)`` rather than
        an accident of the realization (manipulator of section 5.4.1: 1.0071
        without, 0.986 with).
    io_scaling : bool
        Normalize the control and measurement channels (unit-norm columns of
        ``[B2; D12]`` and rows of ``[C2, D21]``); the controller absorbs it.
    rs_bound : float
        Bound ``trace(R) + trace(S) <= rs_bound`` in scaled coordinates (default
        ``1e7``).  Needed when the LMI infimum is not attained (plant poles or
        ``P12``/``P21`` zeros on the imaginary axis): there the optimum is only
        approached as ``R`` or ``S`` grow without bound.  Larger values get
        closer to the infimum at the price of conditioning.
    lmi_margin : float
        Strict LMIs are imposed as ``<= -lmi_margin I`` in the solver; every
        accepted point is in addition certified by an eigenvalue check.
    center_etas : sequence of float
        Centering: at the controller level, ``min trace(R) + trace(S)`` with the
        coupling tightened to ``[[R, eta I], [eta I, S]] >= 0`` (``R S - I >=
        eta^2 - 1``, a well-conditioned ``X_cl``) for the first certified
        ``eta`` of the list; if none is, the bisection point is used.
    gamma_backoff : sequence of float
        Multiples ``b`` of ``gamma_rtol`` tried in turn if the controller built
        at ``gamma_lmi (1 + b gamma_rtol)`` fails verification.
    reconstruction : {"congruence", "direct"}
        Full-order controller from the bounded-real LMI (3.5.4) in the
        congruence-transformed form (default, well conditioned) or directly in
        the ``X_cl`` form (3.5.4)-(3.5.8) (always used for reduced order).
    order_tol : float
        Singular values of ``I - R S`` below ``max(order_tol, 100 eps ||R|| ||S||)``
        (``I - R S`` is compared with ``I``) are dropped: reduced-order
        controller of order ``k = rank(I - R S) < n``.
    verify_rtol, verify_crosscheck
        Passed to :func:`~lmicontrol.analysis.verify.verify_controller`.

    Returns
    -------
    HinfSynthesisResult

    Raises
    ------
    NotStabilizableError
        ``(A, B2)`` not stabilizable or ``(C2, A)`` not detectable.
    InfeasibleError
        The LMIs are infeasible at the requested ``gamma`` (or for every gamma
        within ``rs_bound``).
    SolverError
        The SDP solvers failed.
    VerificationError
        No reconstructed controller passed the independent check.
    """
    t_start = time.perf_counter()
    pp = partition_plant(P, nmeas, ncon)
    n = pp["n"]
    A, B1, B2, C1, C2, D22 = pp["A"], pp["B1"], pp["B2"], pp["C1"], pp["C2"], pp["D22"]
    if gamma is not None and not gamma > 0:
        raise ValueError(f"hinfsyn_lmi: gamma must be positive, got {gamma}")
    if reconstruction not in ("congruence", "direct"):
        raise ValueError(f"hinfsyn_lmi: unknown reconstruction {reconstruction!r}")
    check_stabilizable_detectable(A, B2, C2)
    info: dict = {"solver_steps": [], "rs_bound": rs_bound, "lmi_margin": lmi_margin}

    # ---------------------------------------------------------------- initial scaling
    t = _initial_state_scaling(state_scaling, A, np.hstack([B1, B2]), np.vstack([C1, C2]), "hinfsyn_lmi")
    def build(tvec):
        sc_ = _Scaled(pp, tvec, io_scaling)
        return sc_, sc_.lmis(rs_bound, lmi_margin)

    sc, lmis = build(t)

    # ---------------------------------------------------------------- step 1: (R, S)
    if gamma is not None:
        ok, Rv, Sv, rec = lmis.feasible(gamma, solver, solver_fallback)
        info["solver_steps"].append(rec)
        if not ok:
            if rec["status"] in (cp.INFEASIBLE, cp.INFEASIBLE_INACCURATE, "solver failed"):
                raise InfeasibleError(
                    f"hinfsyn_lmi: the LMIs (3.5.1)-(3.5.3) are infeasible at gamma = {gamma:.6g} "
                    f"(solver status: {rec['status']}; bound trace(R) + trace(S) <= {rs_bound:g} in scaled "
                    "coordinates): no controller achieves this performance level. Try a larger gamma, "
                    "gamma=None to minimize it, or a larger rs_bound.")
            raise SolverError(
                f"hinfsyn_lmi: at gamma = {gamma:.6g} the solver returned a point (status {rec['status']}) "
                f"that does not satisfy the LMIs (3.5.1)-(3.5.3). "
                "Try the other solver, a larger gamma, or a smaller rs_bound.")
        gamma_lmi = float(gamma)
        levels = [gamma_lmi]
    else:
        gamma_lmi, Rv, Sv, sc, lmis = _two_stage_bisection(build, t, (sc, lmis), gamma_rtol, rs_balancing,
                                                           rs_balancing_rtol, solver, solver_fallback, info)
        levels = [gamma_lmi * (1 + b * gamma_rtol) for b in gamma_backoff]
    info["state_scaling"], info["u_scaling"], info["y_scaling"] = sc.t, sc.su, sc.sy
    info["gamma_step1"] = gamma_lmi
    R0, S0 = _sym(Rv), _sym(Sv)
    chk = lmis.check(R0, S0, gamma_lmi)
    cmargin = 0.5 * min(-chk[0], -chk[1])      # the step-1 point keeps this margin at any gamma >= gamma_lmi
    info["center_margin"] = cmargin

    # ---------------------------------------------------------------- steps 2-4, with back-off
    failures = []
    for gamma_1 in levels:
        eta, Rc, Sc_ = lmis.center(gamma_1, center_etas, solver, solver_fallback, info, margin=cmargin)
        Rv, Sv = (R0, S0) if eta is None else (_sym(Rc), _sym(Sc_))
        try:
            K, k = _reconstruct(sc, pp, Rv, Sv, gamma_1, lmi_margin, order_tol, reconstruction,
                                solver, solver_fallback, info)
        except SolverError as exc:
            failures.append(f"gamma = {gamma_1:.6g}: {exc}")
            continue
        ver = verify_controller(P, K, nmeas, ncon, gamma_1, rtol=verify_rtol, crosscheck=verify_crosscheck,
                                raise_on_failure=False)
        ver = _recheck_stiff(P, K, nmeas, ncon, gamma_1, verify_rtol, ver)
        if ver["ok"]:
            break
        failures.append(f"gamma = {gamma_1:.6g}: {ver['message']}")
    else:
        raise VerificationError(
            "hinfsyn_lmi: no reconstructed controller passed verification; attempts: "
            + " | ".join(failures) + ". Try a larger gamma_rtol, a smaller rs_bound or rs_balancing="
            + str(not rs_balancing) + ".")
    info["coupling_eta_used"] = eta
    info["verification_failures"] = failures
    info["R_eig"] = (float(np.linalg.eigvalsh(Rv).min()), float(np.linalg.eigvalsh(Rv).max()))
    info["S_eig"] = (float(np.linalg.eigvalsh(Sv).min()), float(np.linalg.eigvalsh(Sv).max()))
    info["trace_RS"] = float(np.trace(Rv) + np.trace(Sv))
    info["R"], info["S"] = Rv, Sv      # scaled coordinates (x = diag(state_scaling) x~)
    info["verification"] = ver
    info["time_total"] = time.perf_counter() - t_start
    return HinfSynthesisResult(controller=K, gamma=gamma_1, gamma_lmi=gamma_lmi, order=k,
                               verified_norm=ver["verified_norm"],
                               closed_loop=closed_loop(P, K, nmeas, ncon), info=info)


def _recheck_stiff(P, K, nmeas, ncon, gamma_1, verify_rtol, ver, crosscheck_rtol=1e-3):
    """Second norm computation by the refined frequency sweep when the Hamiltonian bisection fell below AB13DD.

    With ``D12 = 0`` (no control penalty, e.g. the RTAC of section 6.4) the
    controller has poles ~1e5 times faster than the closed-loop peak; rounding
    (``eps ||H||``) then moves the imaginary-axis eigenvalues of the Hamiltonian
    off the axis by more than its test threshold, the bisection stops below the
    norm and :func:`verify_controller` rejects a valid controller.  A sweep can
    only under-estimate the norm, so agreement with AB13DD within
    ``crosscheck_rtol`` and both ``<= gamma_1 (1 + verify_rtol)`` is accepted.
    """
    ham, lin = ver.get("norm_hamiltonian"), ver.get("norm_linfnorm")
    if ver["ok"] or not ver["stable"] or ham is None or lin is None or not ham < lin:
        return ver
    g_x = frequency_sweep_norm(closed_loop(P, K, nmeas, ncon), extra_frequencies=[ver["peak_frequency"]])
    norm = max(lin, g_x)
    if abs(lin - g_x) > crosscheck_rtol * norm or norm > gamma_1 * (1 + verify_rtol):
        return ver
    return dict(ver, ok=True, message="", norm_sweep=g_x, verified_norm=norm,
                norm_method="max(linfnorm, refined frequency sweep) (Hamiltonian bisection "
                            f"{ham:.6g} below both: stiff closed loop)")


def _reconstruct(sc, pp, Rv, Sv, gamma_1, lmi_margin, order_tol, reconstruction, solver, fallback, info):
    """Controller (original coordinates) from a certified (R, S) at level gamma_1; returns (K, order)."""
    n = pp["n"]
    In = np.eye(n)
    U, sig, Vt = np.linalg.svd(In - Rv @ Sv)
    # I - R S is compared with I (unit scale); the floor accounts for the rounding of R S
    drop = max(order_tol, 100 * np.finfo(float).eps * np.linalg.norm(Rv, 2) * np.linalg.norm(Sv, 2))
    k = int(np.sum(sig > drop)) if n else 0
    info["order_drop_threshold"] = drop
    info["I_minus_RS_singular_values"] = sig
    if k == n and reconstruction == "congruence":
        # diagonal (R, S)-balancing of the state coordinates: R~ = T^-1 R T^-1, S~ = T S T with
        # R~_ii = S~_ii, which balances the magnitudes of the two halves of the controller LMI
        # (an exact change of coordinates: the same (R, S) point, the same controller).
        tb = (np.diag(Rv) / np.diag(Sv)) ** 0.25
        Rb, Sb = Rv / tb[:, None] / tb[None, :], Sv * tb[:, None] * tb[None, :]
        Ab = sc.A * tb[None, :] / tb[:, None]
        Ub, sigb, Vbt = np.linalg.svd(In - Rb @ Sb)
        Mb = Ub * np.sqrt(sigb)[None, :]
        Nb = Vbt.T * np.sqrt(sigb)[None, :]
        Theta = _solve_theta_congruence(Ab, sc.B1 / tb[:, None], sc.B2 / tb[:, None], sc.C1 * tb[None, :],
                                        sc.C2 * tb[None, :], sc.D11, sc.D12, sc.D21, Rb, Sb, Mb, Nb,
                                        gamma_1, lmi_margin, solver, fallback, info)
    else:
        M = U[:, :k] * np.sqrt(sig[:k])[None, :]
        N = Vt[:k].T * np.sqrt(sig[:k])[None, :]
        # X_cl [[I, R], [0, M^T]] = [[S, I], [N^T, 0]]   (least squares if k < n)
        lhs = np.block([[In, Rv], [np.zeros((k, n)), M.T]])
        rhs = np.block([[Sv, In], [N.T, np.zeros((k, n))]])
        Xcl = _sym(np.linalg.lstsq(lhs.T, rhs.T, rcond=None)[0].T)
        ev = np.linalg.eigvalsh(Xcl)
        info["Xcl_eig"] = (float(ev.min()), float(ev.max()))
        if ev.min() <= 0:
            raise SolverError(f"hinfsyn_lmi: reconstructed X_cl is not positive definite (min eig "
                              f"{ev.min():.3g}) at gamma = {gamma_1:.6g}; the (R, S) point is too close to "
                              "the boundary of (3.5.3). Try a smaller rs_bound or a larger gamma_rtol.")
        Theta, _, _ = _solve_theta(sc.A, sc.B1, sc.B2, sc.C1, sc.C2, sc.D11, sc.D12, sc.D21, Xcl, k,
                                   gamma_1, lmi_margin, solver, fallback, info)
    if not np.all(np.isfinite(Theta)):
        raise SolverError(f"hinfsyn_lmi: the reconstructed controller has non-finite entries at "
                          f"gamma = {gamma_1:.6g} (singular M or N); try a larger gamma_rtol")
    AK, BK, CK, DK = Theta[:k, :k], Theta[:k, k:], Theta[k:, :k], Theta[k:, k:]
    # back to original u, y: u = Su u~, y~ = Sy^-1 y
    BK = BK / sc.sy[None, :]
    CK = CK * sc.su[:, None]
    DK = (DK * sc.su[:, None]) / sc.sy[None, :]
    K = control.ss(AK, BK, CK, DK) if k else control.ss([], [], [], DK)
    D22 = pp["D22"]
    if np.any(D22 != 0):
        # synthesized for y0 = y - D22 u: u = K0 (y - D22 u)  ->  K = (I + K0 D22)^-1 K0
        K = control.feedback(K, control.ss([], [], [], D22), sign=-1)
    return K, k


def _solve_theta(A, B1, B2, C1, C2, D11, D12, D21, Xcl, k, gamma_1, margin, solver, fallback, info):
    """Solve the bounded-real LMI (3.5.4)-(3.5.8) as written, for Theta at fixed X_cl and gamma_1.

    Explicit projection-lemma formula on the equilibrated LMI first (after the
    congruence ``diag(T, I, I)``, ``T^T X_cl T = I``), then the SDP in Theta.
    Used for reduced order and with ``reconstruction="direct"``.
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
    g = cp.Parameter(nonneg=True, value=gamma_1)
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
    Psi_const = _sym(Dc.T @ Psi_const @ Dc)
    Pm, Qm = Pm @ Dc, Qm @ Dc
    Psi = Psi_const + gamma_1 * Gm
    Gam, Lam = Pm.T, Qm                      # L(Theta) = Psi + Gam Theta Lam + (Gam Theta Lam)^T
    t0 = time.perf_counter()
    Theta, lmax, rho = _explicit_theta_scaled(Psi, Gam, Lam)
    scale = max(1.0, np.abs(Psi).max())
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
    prob = cp.Problem(cp.Minimize(0), [_sym(L) << -margin * np.eye(N)])
    st, used, dt = _solve(prob, solver, fallback, "controller LMI (3.5.4)", f"gamma = {gamma_1:.6g}")
    chk = None
    if Theta.value is not None:
        chk = float(np.linalg.eigvalsh(_sym(Psi + Gam @ Theta.value @ Lam + (Gam @ Theta.value @ Lam).T)).max())
    info["solver_steps"].append(dict(step="controller (SDP)", solver=used, status=st, time=dt, check=chk))
    if st in (cp.INFEASIBLE, cp.INFEASIBLE_INACCURATE) or Theta.value is None:
        raise SolverError(
            f"hinfsyn_lmi: the controller LMI (3.5.4) is infeasible at gamma = {gamma_1:.6g} although "
            "(3.5.1)-(3.5.3) were feasible: numerical trouble (ill-conditioned X_cl, cond "
            f"{np.linalg.cond(Xcl):.3g}). Try a larger gamma_rtol or a smaller rs_bound.")
    return np.asarray(Theta.value), gamma_1, st


def _explicit_theta(Psi, Gam, Lam, factors=(2.0, 10.0, 100.0, 1.2, 1e3, 1e4)):
    """:func:`~lmicontrol.synthesis.lmi_tools.explicit_projection_solution` with this kernel's ``rho`` factors."""
    return explicit_projection_solution(Psi, Gam, Lam, factors)


def _ruiz_sym(M, iters=20):
    """Diagonal d > 0 with max_j |d_i M_ij d_j| close to 1 for every row (symmetric Ruiz)."""
    d = np.ones(M.shape[0])
    for _ in range(iters):
        r = np.abs(M * d[:, None] * d[None, :]).max(axis=1)
        r = np.where(r > 0, r, 1.0)
        d = d / np.sqrt(r)
        if np.all(np.abs(r - 1) < 1e-3):
            break
    return d


def _explicit_theta_scaled(Psi, Gam, Lam):
    """:func:`_explicit_theta` on the diagonally equilibrated LMI.

    ``D L(Theta) D`` with ``D`` diagonal (congruence: same sign) and ``Theta =
    Dl Theta~ Dr`` (unit-norm columns of ``D Gam Dl`` and rows of ``Dr Lam D``);
    the returned max eigenvalue is that of the *unscaled* LMI.
    """
    d = _ruiz_sym(Psi)
    Psi_s = Psi * d[:, None] * d[None, :]
    G = Gam * d[:, None]
    L = Lam * d[None, :]
    cl = np.linalg.norm(G, axis=0); cl = np.where(cl > 0, 1 / cl, 1.0)
    rl = np.linalg.norm(L, axis=1); rl = np.where(rl > 0, 1 / rl, 1.0)
    Th, lmax_s, rho = _explicit_theta(Psi_s, G * cl[None, :], L * rl[:, None])
    if Th is None:
        return None, np.inf, None
    Theta = Th * cl[:, None] * rl[None, :]
    GTL = Gam @ Theta @ Lam
    lmax = float(np.linalg.eigvalsh(_sym(Psi + GTL + GTL.T)).max())
    return Theta, lmax, rho


def _solve_theta_congruence(A, B1, B2, C1, C2, D11, D12, D21, R, S, M, N, gamma_1, margin, solver,
                            fallback, info):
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
    projection-lemma formula, then, if that fails its numerical check, as an SDP.
    """
    n, m1, m2, p1, p2 = A.shape[0], B1.shape[1], B2.shape[1], C1.shape[0], C2.shape[0]
    I, Z = np.eye, np.zeros
    g = gamma_1
    Psi = np.block([
        [A @ R + R @ A.T, A, B1, R @ C1.T],
        [A.T, A.T @ S + S @ A, S @ B1, C1.T],
        [B1.T, B1.T @ S, -g * I(m1), D11.T],
        [C1 @ R, C1, D11, -g * I(p1)]])
    Psi = _sym(Psi)
    Gam = np.block([[Z((n, n)), B2], [I(n), Z((n, m2))], [Z((m1, n)), Z((m1, m2))], [Z((p1, n)), D12]])
    Lam = np.block([[I(n), Z((n, n)), Z((n, m1)), Z((n, p1))], [Z((p2, n)), C2, D21, Z((p2, p1))]])
    t0 = time.perf_counter()
    Th, lmax, rho = _explicit_theta_scaled(Psi, Gam, Lam)
    step = dict(step="controller (explicit, congruence form)", solver="numpy", status="optimal",
                time=time.perf_counter() - t0, check=lmax)
    if Th is None or not lmax < -margin:
        # SDP on the equilibrated LMI, maximizing its (relative) margin
        t0 = time.perf_counter()
        Th2, lmax2, st2 = _max_margin_theta(Psi, Gam, Lam, solver)
        step = dict(step="controller (max-margin SDP, congruence form)", solver=solver, status=st2,
                    time=time.perf_counter() - t0, check=lmax2)
        if Th2 is not None and lmax2 < lmax:
            Th, lmax = Th2, lmax2
    if Th is None or not lmax < -margin:
        info["solver_steps"].append(step)
        Thv = cp.Variable((n + m2, n + p2), name="Theta_hat")
        GTL = Gam @ Thv @ Lam
        L = Psi + GTL + GTL.T
        prob = cp.Problem(cp.Minimize(0), [_sym(L) << -margin * np.eye(L.shape[0])])
        st, used, dt = _solve(prob, solver, fallback, "controller LMI (3.5.4), congruence form",
                              f"gamma = {g:.6g}")
        if Thv.value is None or st in (cp.INFEASIBLE, cp.INFEASIBLE_INACCURATE):
            raise SolverError(
                f"hinfsyn_lmi: the controller LMI (3.5.4) is infeasible at gamma = {g:.6g} although "
                "(3.5.1)-(3.5.3) were feasible (numerical trouble). Try a larger gamma_rtol or a "
                "smaller rs_bound.")
        Th = np.asarray(Thv.value)
        G2 = Gam @ Th @ Lam
        lmax = float(np.linalg.eigvalsh(_sym(Psi + G2 + G2.T)).max())
        step = dict(step="controller (SDP, congruence form)", solver=used, status=st, time=dt, check=lmax)
    info["solver_steps"].append(step)
    info["controller_lmi_max_eig"] = lmax
    AK, BK, CK, DK = controller_from_transformed(Th[:n, :n], Th[:n, n:], Th[n:, :n], Th[n:, n:],
                                                 A, B2, C2, R, S, M, N)
    return np.block([[AK, BK], [CK, DK]])


def _max_margin_theta(Psi, Gam, Lam, solver, theta_bound=1e6):
    """``max t`` s.t. ``D L(Theta) D <= -t I`` on the Ruiz-equilibrated LMI (``||Theta~||_F <= theta_bound``).

    Returns ``(Theta, max eigenvalue of the unscaled LMI, status)``.  Maximizing
    the margin finds interior points where a zero-objective feasibility solve
    stalls on LMIs whose relative margin is ~1e-11 (badly scaled plants).
    """
    d = _ruiz_sym(Psi)
    Ps = Psi * d[:, None] * d[None, :]
    G, L = Gam * d[:, None], Lam * d[None, :]
    cl = np.linalg.norm(G, axis=0); cl = np.where(cl > 0, 1 / cl, 1.0)
    rl = np.linalg.norm(L, axis=1); rl = np.where(rl > 0, 1 / rl, 1.0)
    G2, L2 = G * cl[None, :], L * rl[:, None]
    Th = cp.Variable((G2.shape[1], L2.shape[0]))
    t = cp.Variable()
    M = G2 @ Th @ L2
    LM = _sym(Ps + M + M.T)
    prob = cp.Problem(cp.Maximize(t), [LM << -t * np.eye(LM.shape[0]), t <= 1.0,
                                       cp.norm(Th, "fro") <= theta_bound])
    try:
        _run_solver(prob, solver)
    except cp.error.SolverError:
        return None, np.inf, "solver failed"
    if Th.value is None:
        return None, np.inf, prob.status
    Theta = Th.value * cl[:, None] * rl[None, :]
    GTL = Gam @ Theta @ Lam
    return Theta, float(np.linalg.eigvalsh(_sym(Psi + GTL + GTL.T)).max()), prob.status
