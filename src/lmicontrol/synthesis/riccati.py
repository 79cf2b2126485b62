"""Riccati (Glover-Doyle) H-infinity synthesis: SLICOT SB10FD in a verified gamma bisection, SB10AD wrapper.

Two entry points:

* :func:`hinfsyn_riccati_bisection` -- the K-step of the D-K iteration
  (thesis 3.6.1): SLICOT ``SB10FD`` (two-Riccati central controller at a
  *given* gamma, Glover & Doyle 1988) inside a bisection on gamma.  SB10FD
  returns controllers without error at many gamma below the optimum whose
  loops are unstable, and reports "Riccati not solved" at some feasible gamma,
  so a gamma counts as **achieved only if** the closed loop of the balanced
  controller is internally stable and its H-infinity norm computed by a second
  method (SLICOT AB13DD, :func:`~lmicontrol.analysis.norms.hinf_norm`) is at
  most gamma.  A numerical failure is retried at neighbouring levels and never
  taken as a proof of infeasibility (the returned lower bracket is not a
  certificate).  Each call has a wall-clock time limit (checked between SB10FD
  calls, which take well under a second at the sizes of this project).
* :func:`hinfsyn_riccati` -- :func:`control.hinfsyn` (SLICOT SB10AD, optimal gamma
  by its own iteration), used as a cross-check of the LMI kernel.  SB10AD can run
  for many minutes on D-scaled plants, so give it a ``timeout`` (forked process).

The Riccati method requires ``D12`` full column rank, ``D21`` full row rank and
no ``P12``/``P21`` zeros on the imaginary axis; :class:`RiccatiAssumptionError`
says when one of them fails (the caller may then fall back to
:func:`~lmicontrol.synthesis.hinf_lmi.hinfsyn_lmi`).  For plants with
imaginary-axis *poles* where SB10AD fails, :func:`hinfsyn_riccati` offers two
documented, optional modifications:

* ``shift``: the spectral subspace of ``A`` belonging to eigenvalues with
  ``|Re| <= imag_tol`` is shifted by ``-shift`` (ordered Schur form
  ``A Z1 = Z1 T11``, ``A' = A - shift Z1 Z1^T``: only those eigenvalues move,
  by exactly ``-shift``);
* ``state_scaling``: a diagonal state similarity ``x = diag(t) x~`` (improves
  the conditioning of the Riccati equations; does not change the problem).

Every controller is **verified on the original, unmodified plant** with
:func:`lmicontrol.analysis.verify.verify_controller`: a shifted design is only
returned if it stabilizes the true plant, and the reported ``gamma`` is the
verified closed-loop norm, never the Riccati value of a modified problem.

Convention: python-control ``hinfsyn`` (last ``ncon`` inputs are ``u``, last
``nmeas`` outputs are ``y``, ``u = K y``).
"""
from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla
import control

from ..errors import SolverError, VerificationError
from ..analysis.norms import hinf_norm
from ..analysis.verify import (balance_realization, closed_loop, closed_loop_stability, partition_plant,
                               verify_controller)
from .hinf_lmi import HinfSynthesisResult

__all__ = ["hinfsyn_riccati", "shift_imaginary_axis_modes", "hinfsyn_riccati_bisection", "RiccatiOptions",
           "RiccatiAssumptionError", "sb10fd_controller"]


def shift_imaginary_axis_modes(A, shift: float, imag_tol: float = 1e-9):
    """Move the eigenvalues of ``A`` with ``|Re| <= imag_tol * max(1, |lam|)`` by ``-shift``.

    Returns ``(A_shifted, n_shifted)``.  The other eigenvalues are unchanged
    (the shift acts on the invariant subspace of the critical eigenvalues only).
    """
    A = np.asarray(A, float)
    if shift == 0 or A.size == 0:
        return A.copy(), 0
    T, Z, k = sla.schur(A, output="real",
                        sort=lambda x, y: abs(x) <= imag_tol * max(1.0, np.hypot(x, y)))
    if k == 0:
        return A.copy(), 0
    Z1 = Z[:, :k]
    return A - shift * Z1 @ Z1.T, int(k)


def _call_hinfsyn(P, nmeas, ncon, timeout):
    if timeout is None:
        K, _, gam, _ = control.hinfsyn(P, nmeas, ncon)
        return K, float(gam)
    import multiprocessing as mp
    ctx = mp.get_context("fork")
    q = ctx.Queue()

    def work(q):
        try:
            K, _, gam, _ = control.hinfsyn(P, nmeas, ncon)
            q.put(("ok", (np.asarray(K.A), np.asarray(K.B), np.asarray(K.C), np.asarray(K.D), float(gam))))
        except Exception as exc:  # noqa: BLE001 - reported to the parent
            q.put(("err", f"{type(exc).__name__}: {exc}"))

    proc = ctx.Process(target=work, args=(q,), daemon=True)
    proc.start()
    proc.join(timeout)
    if proc.is_alive():
        proc.terminate()
        proc.join(1.0)
        raise SolverError(f"hinfsyn_riccati: control.hinfsyn (SLICOT SB10AD) did not return within "
                          f"{timeout:g} s; the Riccati method is not applicable to this plant "
                          "(imaginary-axis poles/zeros, singular D12/D21). Use hinfsyn_lmi.")
    kind, payload = q.get(timeout=1.0)
    if kind == "err":
        raise SolverError(f"hinfsyn_riccati: control.hinfsyn failed: {payload}")
    a, b, c, d, gam = payload
    return control.ss(a, b, c, d), gam


def hinfsyn_riccati(P, nmeas: int, ncon: int, *, shift: float = 0.0, imag_tol: float = 1e-9,
                    state_scaling=None, timeout: float | None = None, verify_rtol: float = 1e-4,
                    modified_rtol: float = 1e-2, verify_crosscheck: bool = True) -> HinfSynthesisResult:
    """H-infinity synthesis by the Riccati method (``control.hinfsyn``), verified on the true plant.

    Parameters
    ----------
    P : control.StateSpace
        Generalized plant, inputs ``[w, u]``, outputs ``[z, y]``.
    nmeas, ncon : int
        Number of measurements and controls.
    shift : float
        If positive, eigenvalues of ``A`` on the imaginary axis (``|Re| <=
        imag_tol max(1, |lam|)``) are moved by ``-shift`` before synthesis.
    state_scaling : array_like, optional
        Diagonal ``t``: synthesis on ``x~ = diag(t)^-1 x`` (``A~ = T^-1 A T``,
        ``B~ = T^-1 B``, ``C~ = C T``); the controller is unchanged by it.
    timeout : float, optional
        Run SB10AD in a forked process and give up after ``timeout`` seconds
        (it can hang on plants it does not support).
    verify_rtol : float
        Allowed relative excess of the verified norm over the Riccati gamma for
        an unmodified plant (SB10AD's gamma is itself only accurate to ~1e-5).
    modified_rtol : float
        Same, when ``shift > 0`` (the Riccati gamma is then that of a different
        plant; the verified norm is reported as ``gamma``).

    Returns
    -------
    HinfSynthesisResult
        ``gamma`` is the verified closed-loop norm on the original plant;
        ``gamma_lmi`` holds the Riccati gamma of the (possibly modified) plant.

    Raises
    ------
    SolverError
        ``control.hinfsyn`` failed or timed out.
    VerificationError
        The controller does not stabilize the original plant, or its norm
        exceeds the Riccati gamma by more than the tolerance.
    """
    t0 = time.perf_counter()
    Pss = control.ss(P)
    A, B, C, D = (np.asarray(M, float) for M in (Pss.A, Pss.B, Pss.C, Pss.D))
    n_shifted = 0
    if shift:
        if shift < 0:
            raise ValueError("hinfsyn_riccati: shift must be >= 0 (poles are moved to the left)")
        A, n_shifted = shift_imaginary_axis_modes(A, shift, imag_tol)
    if state_scaling is not None:
        t = np.asarray(state_scaling, float).ravel()
        if t.shape != (A.shape[0],) or np.any(t <= 0):
            raise ValueError("hinfsyn_riccati: state_scaling must be a positive vector of length n")
        A = A * t[None, :] / t[:, None]
        B = B / t[:, None]
        C = C * t[None, :]
    Pm = control.ss(A, B, C, D)
    try:
        K, gam = _call_hinfsyn(Pm, nmeas, ncon, timeout)
    except SolverError:
        raise
    except Exception as exc:  # slycot arithmetic errors, ValueError from python-control
        raise SolverError(f"hinfsyn_riccati: control.hinfsyn failed on this plant ({type(exc).__name__}: "
                          f"{str(exc).strip()}). The Riccati method needs D12/D21 of full rank and no "
                          "imaginary-axis poles/zeros; try shift > 0 or use hinfsyn_lmi.") from exc
    t_syn = time.perf_counter() - t0
    rtol = modified_rtol if shift else verify_rtol
    ver = verify_controller(P, K, nmeas, ncon, gam, rtol=rtol, crosscheck=verify_crosscheck)
    info = dict(backend="control.hinfsyn (SLICOT SB10AD)", gamma_riccati=gam, shift=shift,
                n_shifted=n_shifted, state_scaling=state_scaling, verification=ver,
                time_synthesis=t_syn, time_total=time.perf_counter() - t0)
    return HinfSynthesisResult(controller=K, gamma=ver["verified_norm"], gamma_lmi=gam,
                               order=int(K.nstates), verified_norm=ver["verified_norm"],
                               closed_loop=closed_loop(P, K, nmeas, ncon), info=info)


# ===================================================================================== SB10FD bisection
class RiccatiAssumptionError(SolverError):
    """The plant violates an assumption of the two-Riccati formulas (``D12``/``D21`` rank,
    ``P12``/``P21`` zeros on the imaginary axis): use an LMI K-step instead."""


@dataclass
class RiccatiOptions:
    """Options of :func:`hinfsyn_riccati_bisection`.

    Attributes
    ----------
    gamma_rtol : float
        Stop the bisection when ``gamma_hi / gamma_lo - 1 < gamma_rtol``.
    gamma_max : float
        Largest level tried when searching an achieved upper bracket.
    time_limit : float or None
        Wall-clock limit (s) of one call, checked before every SB10FD call; on
        expiry the best achieved controller so far is returned (or SolverError).
    verify_rtol : float
        A level ``gamma`` is achieved when the AB13DD norm is ``<= gamma (1 + verify_rtol)``.
    stability_tol : float
        Internal stability: spectral abscissa of the balanced closed loop ``< -stability_tol``.
    retry : tuple of float
        Factors of the neighbouring levels tried after a *numerical* SB10FD failure
        (Riccati equation not solved, singular matrix) before a level is declared not achieved.
    backoff : float
        Return the controller designed at ``gamma_best (1 + backoff)`` when it is
        achieved (a slightly suboptimal central controller is usually better conditioned).
    balance_plant : bool
        Balance the plant realization (TB01ID) before SB10FD (a state similarity:
        the problem and its controllers are unchanged).
    crosscheck : bool
        Final verification of the returned controller also by a second norm
        computation (Hamiltonian bisection or refined sweep, :func:`verify_controller`).
    rank_tol : float
        Relative singular-value tolerance of the ``D12``/``D21`` rank checks.
    """

    gamma_rtol: float = 1e-3
    gamma_max: float = 1e9
    time_limit: float | None = None
    verify_rtol: float = 1e-6
    stability_tol: float = 1e-9
    retry: tuple = (1.0005, 1.002)
    backoff: float = 0.0
    balance_plant: bool = True
    crosscheck: bool = True
    rank_tol: float = 1e-10


_ASSUMPTION_INFO = {1: "P12 has a zero on the imaginary axis ([A - jwI, B2; C1, D12] loses column rank)",
                    2: "P21 has a zero on the imaginary axis ([A - jwI, B1; C2, D21] loses row rank)",
                    3: "D12 does not have full column rank", 4: "D21 does not have full row rank",
                    5: "an SVD did not converge"}


def sb10fd_controller(P, nmeas: int, ncon: int, gamma: float) -> control.StateSpace:
    """Central H-infinity controller of ``P`` at the level ``gamma`` (SLICOT SB10FD, Glover-Doyle 1988).

    No admissibility check beyond SB10FD's own: the controller may be
    destabilizing or miss ``gamma`` (verify it).

    Raises
    ------
    RiccatiAssumptionError
        A gamma-independent assumption fails (SB10FD INFO 1-5).
    SolverError
        SB10FD failed at this gamma (INFO 6: not admissible; 7/8: a Riccati
        equation not solved; 9: singular loop); ``exc.info`` holds INFO.
    """
    import slycot
    from slycot.exceptions import SlycotArithmeticError
    A, B, C, D = control.ssdata(P)
    n, m, p = A.shape[0], B.shape[1], C.shape[0]
    try:
        ak, bk, ck, dk, _ = slycot.sb10fd(n, m, p, ncon, nmeas, float(gamma), A, B, C, D)
    except SlycotArithmeticError as exc:
        info = int(getattr(exc, "info", 0))
        if info in _ASSUMPTION_INFO:
            raise RiccatiAssumptionError(f"sb10fd_controller: {_ASSUMPTION_INFO[info]} (SB10FD INFO = {info}); "
                                         "the Riccati K-step is not applicable, use hinfsyn_lmi") from exc
        err = SolverError(f"sb10fd_controller: SB10FD failed at gamma = {gamma:.6g} (INFO = {info}: "
                          f"{' '.join(str(exc).split())[:120]})")
        err.info = info
        raise err from exc
    return control.ss(ak, bk, ck, dk)


def _check_rank_assumptions(P, nmeas, ncon, rank_tol):
    pp = partition_plant(P, nmeas, ncon)
    for name, M, need in (("D12", pp["D12"], ncon), ("D21", pp["D21"], nmeas)):
        sv = np.linalg.svd(M, compute_uv=False) if M.size else np.zeros(0)
        rank = int(np.sum(sv > rank_tol * max(1.0, sv.max(initial=0.0))))
        if rank < need:
            raise RiccatiAssumptionError(
                f"hinfsyn_riccati_bisection: {name} has rank {rank} < {need} (singular values {sv}); "
                "the two-Riccati formulas need D12 full column rank and D21 full row rank. "
                "Add a control/measurement weight or use hinfsyn_lmi.")


def hinfsyn_riccati_bisection(P, nmeas: int, ncon: int, options: RiccatiOptions | None = None, *,
                              gamma_hint: float | None = None) -> HinfSynthesisResult:
    """Suboptimal H-infinity synthesis: SB10FD central controllers in a verified gamma bisection.

    Implements the two-Riccati formulas of Glover & Doyle (1988) through SLICOT
    SB10FD (the K-step of the mu-Toolbox's ``dkit``, thesis 3.6.1 step 2/6).
    Each trial level ``gamma`` is *achieved* only when the controller, after
    TB01ID balancing, gives an internally stable closed loop (eigenvalues of
    the balanced closed loop) whose AB13DD norm is at most ``gamma``; the
    returned controller is the achieved one of smallest norm, finally checked
    by :func:`~lmicontrol.analysis.verify.verify_controller` (with a second
    norm computation when ``options.crosscheck``).

    Bracketing: starting at ``gamma_hint`` (e.g. the norm of the previous
    controller on this plant, which is achievable) or 1, the level is raised by
    4x until achieved (up to ``gamma_max``) and lowered by 4x until not
    achieved; the bracket is then bisected on a log scale.  After a numerical
    failure at a level, the levels ``gamma * retry`` are tried before the
    level counts as not achieved.

    Parameters
    ----------
    P : control.StateSpace
        Generalized plant, inputs ``[w, u]``, outputs ``[z, y]``.
    nmeas, ncon : int
    options : RiccatiOptions, optional
    gamma_hint : float, optional
        A level expected to be achievable (start of the bracket search).

    Returns
    -------
    HinfSynthesisResult
        ``controller`` (balanced realization, ``u = K y``), ``gamma`` (the level
        of its SB10FD call), ``gamma_lmi`` (same: the Riccati level),
        ``verified_norm``; ``info`` has ``method``, ``trials`` (per SB10FD call:
        gamma, status, norm), ``gamma_lower`` (largest level not achieved --
        not a certificate), ``n_numerical_failures``, ``time_total``,
        ``time_limit_hit``, ``verification``.

    Raises
    ------
    RiccatiAssumptionError
        Rank or imaginary-axis-zero assumption violated.
    SolverError
        No level up to ``gamma_max`` achieved, or the time limit expired first.
    """
    opt = options or RiccatiOptions()
    t0 = time.perf_counter()
    P = control.ss(P)
    _check_rank_assumptions(P, nmeas, ncon, opt.rank_tol)
    Pb = balance_realization(P) if opt.balance_plant and P.nstates else P
    trials: list[dict] = []
    achieved: list[tuple[float, float, control.StateSpace]] = []      # (norm, gamma, K)
    state = {"time_limit_hit": False}

    def out_of_time():
        if opt.time_limit is not None and time.perf_counter() - t0 > opt.time_limit:
            state["time_limit_hit"] = True
            return True
        return False

    def attempt(g):
        """'achieved' | 'unstable' | 'norm' | 'not admissible' | 'numerical'."""
        rec = dict(gamma=float(g), status="", norm=float("nan"))
        trials.append(rec)
        try:
            K = sb10fd_controller(Pb, nmeas, ncon, g)
        except RiccatiAssumptionError:
            raise
        except SolverError as exc:
            rec["status"] = "not admissible" if getattr(exc, "info", 0) == 6 else "numerical"
            rec["message"] = str(exc)
            return rec["status"]
        if not all(np.all(np.isfinite(M)) for M in control.ssdata(K)):
            rec["status"] = "numerical"
            return rec["status"]
        K = balance_realization(K)
        stable, alpha = closed_loop_stability(Pb, K, nmeas, ncon, stability_tol=opt.stability_tol)
        rec["spectral_abscissa"] = alpha
        if not stable:
            rec["status"] = "unstable"
            return rec["status"]
        try:
            norm = hinf_norm(closed_loop(Pb, K, nmeas, ncon))[0]
        except ValueError:          # AB13DD's own stability test disagrees: not trusted
            rec["status"] = "unstable"
            return rec["status"]
        rec["norm"] = float(norm)
        if norm > g * (1 + opt.verify_rtol):
            rec["status"] = "norm"
            return rec["status"]
        rec["status"] = "achieved"
        achieved.append((float(norm), float(g), K))
        return rec["status"]

    def achieved_at(g, cap=np.inf):
        """Try g, and its neighbours below ``cap`` after a numerical failure; the achieved level or None."""
        st = attempt(g)
        if st == "achieved":
            return g
        if st == "numerical":
            for f in opt.retry:
                if g * f >= cap or out_of_time():
                    return None
                if attempt(g * f) == "achieved":
                    return g * f
        return None

    # --- bracket: hi achieved, lo not achieved
    g = float(gamma_hint) if gamma_hint is not None and np.isfinite(gamma_hint) and gamma_hint > 0 else 1.0
    hi = lo = None
    while hi is None and g <= opt.gamma_max and not out_of_time():
        r = achieved_at(g)
        if r is not None:
            hi = r
        else:
            lo = g
            g *= 4.0
    if hi is None:
        if state["time_limit_hit"]:
            raise SolverError(f"hinfsyn_riccati_bisection: no achieved level within the time limit of "
                              f"{opt.time_limit:g} s ({len(trials)} SB10FD calls, up to gamma = {g:.4g}); "
                              "raise the time limit or use hinfsyn_lmi")
        raise SolverError(f"hinfsyn_riccati_bisection: no level up to gamma_max = {opt.gamma_max:g} achieved "
                          f"(stable and norm <= gamma) in {len(trials)} SB10FD calls; statuses "
                          f"{sorted({t['status'] for t in trials})}. Use hinfsyn_lmi or check the plant.")
    while lo is None and not out_of_time():
        g = hi / 4.0
        r = achieved_at(g, cap=hi)
        if r is not None:
            hi = r
            if hi < 1e-12:
                lo = 0.0
        else:
            lo = g
    # --- bisection on log(gamma)
    while lo is not None and lo > 0 and hi / lo - 1 > opt.gamma_rtol and not out_of_time():
        g = np.sqrt(lo * hi)
        r = achieved_at(g, cap=hi)
        if r is not None:
            hi = r
        else:
            lo = g
    if opt.backoff > 0 and not out_of_time():
        attempt(min(achieved, key=lambda a: a[1])[1] * (1 + opt.backoff))
    # --- final choice: with backoff the controller of the backed-off level, else the smallest norm
    if opt.backoff > 0:
        g_best = min(a[1] for a in achieved)
        pool = [a for a in achieved if a[1] >= g_best * (1 + opt.backoff) * (1 - 1e-12)] or achieved
        order = sorted(pool, key=lambda a: a[1])
    else:
        order = sorted(achieved, key=lambda a: a[0])
    last_exc = None
    for norm, g, K in order:
        ver = verify_controller(P, K, nmeas, ncon, g, rtol=max(opt.verify_rtol, 1e-6),
                                crosscheck=opt.crosscheck, stability_tol=opt.stability_tol,
                                raise_on_failure=False)
        if ver["ok"]:
            n_num = sum(1 for t in trials if t["status"] == "numerical")
            info = dict(method="riccati (SLICOT SB10FD, verified bisection)", trials=trials,
                        gamma_lower=lo, gamma_best=min(a[1] for a in achieved), n_trials=len(trials),
                        n_numerical_failures=n_num, time_limit_hit=state["time_limit_hit"],
                        verification=ver, time_total=time.perf_counter() - t0)
            return HinfSynthesisResult(controller=K, gamma=float(g), gamma_lmi=float(g), order=int(K.nstates),
                                       verified_norm=float(ver["verified_norm"]),
                                       closed_loop=closed_loop(P, K, nmeas, ncon), info=info)
        last_exc = ver["message"]
    raise VerificationError(f"hinfsyn_riccati_bisection: none of the {len(achieved)} achieved controllers "
                            f"passed the final verification on the original plant; last: {last_exc}")
