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

Convention: python-control ``hinfsyn`` -- the last ``ncon`` inputs of ``P`` are
``u``, the last ``nmeas`` outputs are ``y`` and the controller is
``u = K y`` (positive feedback).
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
import control
import cvxpy as cp

from ..errors import InfeasibleError, SolverError, VerificationError
from ..lmi import SolverPolicy, sym
from ..options import KernelOptionsMixin, options_from_mapping
from ..analysis.verify import VerifyOptions, closed_loop, partition_plant, verify_controller
from .rs_lmis import (RSLmis, ScaledPlant, VertexData, check_stabilizable_detectable, initial_state_scaling,
                      solve_theta_congruence, solve_theta_direct, two_stage_bisection)

__all__ = ["hinfsyn_lmi", "HinfLmiOptions", "HinfSynthesisResult", "check_stabilizable_detectable"]


@dataclass(frozen=True)
class HinfLmiOptions(KernelOptionsMixin):
    """Options of :func:`hinfsyn_lmi` (and, extended, of the polytopic kernel).

    Attributes
    ----------
    gamma_rtol : float
        Relative tolerance of the gamma bisection: on return ``gamma_lmi`` is
        the smallest *certified* feasible level found and the bracket
        ``[gamma_lower, gamma_lmi]`` (in ``info``) is narrower than
        ``gamma_rtol * gamma_lmi``.  The controller is built at
        ``gamma = gamma_lmi (1 + b gamma_rtol)`` for the first ``b`` of
        ``gamma_backoff`` that yields a verified controller.
    state_scaling : {"balance", "none"} or tuple of float
        Initial diagonal state similarity ``x = diag(t) x~``: SLICOT TB01ID
        balancing, none, or a given positive vector ``t``.
    rs_balancing : bool
        Two-stage bisection: a coarse bisection (to ``rs_balancing_rtol``) in
        the initial coordinates, then the states are rescaled by
        ``t_i = (R_ii / S_ii)^(1/4)`` so that ``R`` and ``S`` have equal
        diagonals, and the fine bisection is done in these coordinates.  Where
        the LMI infimum is not attained, the bound ``rs_bound`` then restricts
        the invariant size of ``(R, S)`` rather than an accident of the
        realization.
    rs_balancing_rtol : float
    io_scaling : bool
        Normalize the control and measurement channels (unit-norm columns of
        ``[B2; D12]`` and rows of ``[C2, D21]``); the controller absorbs it.
    rs_bound : float
        Bound ``trace(R) + trace(S) <= rs_bound`` in scaled coordinates.  Needed
        when the LMI infimum is not attained (plant poles or ``P12``/``P21``
        zeros on the imaginary axis): there the optimum is only approached as
        ``R`` or ``S`` grow without bound.
    lmi_margin : float
        Strict LMIs are imposed as ``<= -lmi_margin I`` in the solver; every
        accepted point is in addition certified by an eigenvalue check.
    center_etas : tuple of float
        Centering: at the controller level, ``min trace(R) + trace(S)`` with the
        coupling tightened to ``[[R, eta I], [eta I, S]] >= 0`` (``R S - I >=
        eta^2 - 1``, a well-conditioned ``X_cl``) for the first certified
        ``eta``; if none is, the bisection point is used.
    gamma_backoff : tuple of float
        Multiples ``b`` of ``gamma_rtol`` tried in turn if the controller built
        at ``gamma_lmi (1 + b gamma_rtol)`` fails verification.
    reconstruction : {"congruence", "direct"}
        Full-order controller from (3.5.4) in the congruence-transformed form
        (well conditioned) or directly in the ``X_cl`` form (3.5.4)-(3.5.8)
        (always used for reduced order).
    order_tol : float
        Singular values of ``I - R S`` below ``max(order_tol, 100 eps ||R|| ||S||)``
        are dropped: reduced-order controller of order ``k = rank(I - R S)``.
    solver : SolverPolicy
        SDP solver; its ``fallbacks`` are tried when a non-bisection step fails.
    verify : VerifyOptions
        Passed to :func:`~lmicontrol.analysis.verify.verify_controller`.
    """

    gamma_rtol: float = 1e-3
    state_scaling: str | tuple = "balance"
    rs_balancing: bool = True
    rs_balancing_rtol: float = 1e-2
    io_scaling: bool = True
    rs_bound: float = 1e7
    lmi_margin: float = 1e-8
    center_etas: tuple = (1.5,)
    gamma_backoff: tuple = (1, 3, 10, 30, 100)
    reconstruction: str = "congruence"
    order_tol: float = 1e-6
    solver: SolverPolicy = SolverPolicy(fallbacks=("CLARABEL", "SCS"))
    verify: VerifyOptions = VerifyOptions()

    def __post_init__(self):
        if not self.gamma_rtol > 0:
            raise ValueError(f"gamma_rtol must be > 0, got {self.gamma_rtol}")
        if self.reconstruction not in ("congruence", "direct"):
            raise ValueError(f"unknown reconstruction {self.reconstruction!r} (congruence or direct)")
        if not isinstance(self.solver, SolverPolicy):
            raise ValueError("solver must be a SolverPolicy")
        if not isinstance(self.verify, VerifyOptions):
            raise ValueError("verify must be a VerifyOptions")

    @classmethod
    def from_config(cls, spec) -> "HinfLmiOptions":
        """Options from a config mapping (``designs/<id>/synthesis``); unknown keys are a ConfigError."""
        return options_from_mapping(cls, spec)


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



# --------------------------------------------------------------------------- main entry
def hinfsyn_lmi(P, nmeas: int, ncon: int, gamma: float | None = None,
                options: HinfLmiOptions | None = None) -> HinfSynthesisResult:
    """gamma-suboptimal H-infinity output-feedback synthesis by LMIs (Gahinet & Apkarian), section 3.5.3.

    Parameters
    ----------
    P : control.StateSpace
        Generalized plant, inputs ``[w, u]``, outputs ``[z, y]``
        (python-control ``hinfsyn`` convention, controller ``u = K y``).
    nmeas, ncon : int
        Number of measurements (last outputs) and controls (last inputs).
    gamma : float, optional
        Fixed performance level.  ``None`` (default) minimizes gamma.
    options : HinfLmiOptions, optional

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
    opt = options or HinfLmiOptions()
    t_start = time.perf_counter()
    pp = partition_plant(P, nmeas, ncon)
    A, B1, B2, C1, C2 = pp["A"], pp["B1"], pp["B2"], pp["C1"], pp["C2"]
    if gamma is not None and not gamma > 0:
        raise ValueError(f"hinfsyn_lmi: gamma must be positive, got {gamma}")
    check_stabilizable_detectable(A, B2, C2)
    rs_bound, lmi_margin, policy = opt.rs_bound, opt.lmi_margin, opt.solver
    info: dict = {"solver_steps": [], "rs_bound": rs_bound, "lmi_margin": lmi_margin}

    # ---------------------------------------------------------------- initial scaling
    t = initial_state_scaling(opt.state_scaling, A, np.hstack([B1, B2]), np.vstack([C1, C2]), "hinfsyn_lmi")

    def build(tvec):
        sc_ = ScaledPlant(pp, tvec, opt.io_scaling)
        return sc_, RSLmis([VertexData.from_scaled(sc_, *sc_.null_spaces())], rs_bound, lmi_margin, policy)

    sc, lmis = build(t)

    # ---------------------------------------------------------------- step 1: (R, S)
    if gamma is not None:
        ok, Rv, Sv, rec = lmis.feasible(gamma, fallback=True)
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
        try:
            gamma_lmi, Rv, Sv, sc, lmis = two_stage_bisection(build, t, (sc, lmis), opt.gamma_rtol, opt.rs_balancing,
                                                              opt.rs_balancing_rtol, info)
        except (InfeasibleError, SolverError) as exc:
            raise type(exc)(f"hinfsyn_lmi: {exc}") from exc
        levels = [gamma_lmi * (1 + b * opt.gamma_rtol) for b in opt.gamma_backoff]
    info["state_scaling"], info["u_scaling"], info["y_scaling"] = sc.t, sc.su, sc.sy
    info["gamma_step1"] = gamma_lmi
    R0, S0 = sym(Rv), sym(Sv)
    chk = lmis.check(R0, S0, gamma_lmi)
    cmargin = 0.5 * min(-chk[0], -chk[1])      # the step-1 point keeps this margin at any gamma >= gamma_lmi
    info["center_margin"] = cmargin

    # ---------------------------------------------------------------- steps 2-4, with back-off
    failures = []
    for gamma_1 in levels:
        eta, Rc, Sc_ = lmis.center(gamma_1, opt.center_etas, info, margin=cmargin)
        Rv, Sv = (R0, S0) if eta is None else (sym(Rc), sym(Sc_))
        try:
            K, k = _reconstruct(sc, pp, Rv, Sv, gamma_1, opt, info)
        except SolverError as exc:
            failures.append(f"gamma = {gamma_1:.6g}: {exc}")
            continue
        ver = verify_controller(P, K, nmeas, ncon, gamma_1, rtol=opt.verify.rtol, crosscheck=opt.verify.crosscheck,
                                raise_on_failure=False)
        if ver["ok"]:
            break
        failures.append(f"gamma = {gamma_1:.6g}: {ver['message']}")
    else:
        raise VerificationError(
            "hinfsyn_lmi: no reconstructed controller passed verification; attempts: "
            + " | ".join(failures) + ". Try a larger gamma_rtol, a smaller rs_bound or rs_balancing="
            + str(not opt.rs_balancing) + ".")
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


def _reconstruct(sc, pp, Rv, Sv, gamma_1, opt: HinfLmiOptions, info):
    """Controller (original coordinates) from a certified (R, S) at level gamma_1; returns (K, order)."""
    n = pp["n"]
    In = np.eye(n)
    lmi_margin, order_tol, reconstruction, policy = opt.lmi_margin, opt.order_tol, opt.reconstruction, opt.solver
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
        Theta = solve_theta_congruence(Ab, sc.B1 / tb[:, None], sc.B2 / tb[:, None], sc.C1 * tb[None, :],
                                       sc.C2 * tb[None, :], sc.D11, sc.D12, sc.D21, Rb, Sb, Mb, Nb,
                                       gamma_1, lmi_margin, policy, info)
    else:
        M = U[:, :k] * np.sqrt(sig[:k])[None, :]
        N = Vt[:k].T * np.sqrt(sig[:k])[None, :]
        # X_cl [[I, R], [0, M^T]] = [[S, I], [N^T, 0]]   (least squares if k < n)
        lhs = np.block([[In, Rv], [np.zeros((k, n)), M.T]])
        rhs = np.block([[Sv, In], [N.T, np.zeros((k, n))]])
        Xcl = sym(np.linalg.lstsq(lhs.T, rhs.T, rcond=None)[0].T)
        ev = np.linalg.eigvalsh(Xcl)
        info["Xcl_eig"] = (float(ev.min()), float(ev.max()))
        if ev.min() <= 0:
            raise SolverError(f"hinfsyn_lmi: reconstructed X_cl is not positive definite (min eig "
                              f"{ev.min():.3g}) at gamma = {gamma_1:.6g}; the (R, S) point is too close to "
                              "the boundary of (3.5.3). Try a smaller rs_bound or a larger gamma_rtol.")
        Theta, _, _ = solve_theta_direct(sc.A, sc.B1, sc.B2, sc.C1, sc.C2, sc.D11, sc.D12, sc.D21, Xcl, k,
                                         gamma_1, lmi_margin, policy, info)
    if not np.all(np.isfinite(Theta)):
        raise SolverError(f"hinfsyn_lmi: the reconstructed controller has non-finite entries at "
                          f"gamma = {gamma_1:.6g} (singular M or N); try a larger gamma_rtol")
    AK, BK, CK, DK = sc.controller_to_original(Theta, k)       # back to original u, y: u = Su u~, y~ = Sy^-1 y
    K = control.ss(AK, BK, CK, DK) if k else control.ss([], [], [], DK)
    D22 = pp["D22"]
    if np.any(D22 != 0):
        # synthesized for y0 = y - D22 u: u = K0 (y - D22 u)  ->  K = (I + K0 D22)^-1 K0
        K = control.feedback(K, control.ss([], [], [], D22), sign=-1)
    return K, k
