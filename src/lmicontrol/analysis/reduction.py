"""Controller order reduction by balanced truncation (thesis section 5.5).

Thesis section 5.5 reduces the 36th-order mu-controller of section 5.4.2 to
15th and 10th order by "Balanced Model Reduction via truncated and Schur
Methods [61]" and checks closed-loop stability with the reduced controllers.
This module provides both methods for any continuous-time controller:

* ``method="balance"`` -- square-root balanced truncation
  (SLICOT AB09AD / AB09MD, ``JOB = 'B'``): the reduced model is the truncation
  of a balanced realization;
* ``method="schur"`` -- balancing-free square-root method
  (SLICOT AB09AD / AB09MD, ``JOB = 'N'``), Varga's numerically robust form of
  the Safonov--Chiang Schur method.  Its reduced model has the *same transfer
  function* as balanced truncation, in a better-conditioned (not balanced)
  state basis.

What is wrapped
---------------
The reduction itself is :func:`slycot.ab09ad` (controller with no
alpha-unstable mode) or :func:`slycot.ab09md` (otherwise), exactly the two
routines :func:`control.balred` calls (for ``JOB = 'N'`` with ``B`` padded by
zero input columns, to work around an IWORK-size bug of the slycot wrapper; see
the comment in :func:`reduce_controller`).  ``control.balred`` is not called
directly because it hard-codes ``JOB = 'B'`` (no Schur method), does not
return the Hankel singular values, and classifies modes as unstable with the
exact test ``Re(lambda) >= 0`` while passing ``alpha = 0`` to AB09MD, so a
numerically computed integrator at ``-1e-14`` ends up in the "stable" part,
where it has an (almost) infinite Hankel singular value.

Unstable and imaginary-axis modes
---------------------------------
mu and H-infinity controllers often have integrator-like or imaginary-axis
poles.  Such modes have no finite Gramians, so only the *alpha-stable* part
(eigenvalues with ``Re(lambda) < alpha``, ``alpha <= 0``) is reduced; the
modes with ``Re(lambda) >= alpha`` are kept exactly (AB09MD separates them
by an ordered real Schur form and a Sylvester equation, Hsu & Hou 1991).
The default ``alpha = -1e-10 * max(1, ||A_b||_1)`` (:func:`default_alpha`,
``A_b`` the balanced-scaled ``A``) sits just left of the imaginary axis, a
safe multiple of the rounding error of the eigenvalues of ``A``: a pole at
``0`` or ``+-j w0`` computed as ``-1e-14`` or ``+1e-14`` is treated as
marginal and kept, while every pole that is stable by more than this margin
is reduced.  The margin is relative: a stiff controller (a pole at ``-5e7``,
as produced by near-singular H-infinity problems) gets ``alpha ~ -5e-3``, so
its slow weight poles are then kept, not reduced; pass ``alpha`` explicitly
to reduce them.  A more negative ``alpha`` also keeps slow
stable modes (e.g. the approximate integrators ``1/(s + eps)`` of
sensitivity weights) exactly.

Error bound and actual error
----------------------------
For the stable part ``K_s`` with Hankel singular values
``sigma_1 >= ... >= sigma_ns`` reduced to order ``r_s``,

    sigma_{r_s+1} <= ||K_s - K_{s,r}||_inf <= 2 (sigma_{r_s+1} + ... + sigma_ns),

(Glover 1984; Enns 1984).  Since the unstable part is kept exactly,
``K - K_r = K_s - K_{s,r}`` and the actual error is finite.  It is computed
*independently* of SLICOT's stable/unstable separation: both ``K`` and ``K_r``
are split into stable and unstable parts by :func:`stable_unstable_decomposition`
(hand-written from :func:`scipy.linalg.schur` and
:func:`scipy.linalg.solve_sylvester`; slycot does not expose SLICOT TB01KD),
the H-infinity norm of the difference of the stable parts is taken with
:func:`lmicontrol.analysis.norms.hinf_norm`, and the unstable parts are
compared on a frequency grid (``unstable_part_mismatch``).
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass, field
from numbers import Integral

import numpy as np
import scipy.linalg as sla
import control

from ..errors import ConfigError, VerificationError
from .norms import hinf_norm
from .verify import verify_controller

__all__ = ["ControllerReductionResult", "reduce_controller", "stable_unstable_decomposition",
           "default_alpha", "reduced_closed_loop_check"]

_SLYCOT_JOB = {"balance": "B", "schur": "N"}


@dataclass(frozen=True)
class ControllerReductionResult:
    """Result of :func:`reduce_controller`.

    Attributes
    ----------
    controller : control.StateSpace
        Reduced controller ``K_r`` (same inputs, outputs and feedthrough as
        ``K``).  With unstable modes its state is ``[x_unstable; x_stable]``.
    order, original_order : int
        State dimensions of ``K_r`` and ``K``.  ``order`` is smaller than the
        requested order only when the stable part of ``K`` is not minimal
        (SLICOT then truncates at its minimal order; see ``notes``).
    method : str
        ``"balance"`` or ``"schur"``.
    alpha : float
        Stability boundary used: modes with ``Re(lambda) >= alpha`` were kept.
    n_unstable : int
        Number of kept (alpha-unstable) modes.
    hankel_singular_values : numpy.ndarray
        Hankel singular values of the alpha-stable part of ``K``, decreasing.
    error_bound : float
        A-priori upper bound ``2 sum_{i > r_s} sigma_i`` on ``||K - K_r||_inf``.
    error_lower_bound : float
        ``sigma_{r_s + 1}`` (0 if nothing of the stable part was truncated).
    error_hinf : float
        Actual ``||K - K_r||_inf``, computed independently (see module docstring).
    error_peak_frequency : float
        Frequency (rad/s) of that peak.
    unstable_part_mismatch : float
        Largest relative difference of the frequency responses of the unstable
        parts of ``K`` and ``K_r`` on a grid (round-off size when kept exactly).
    notes : tuple of str
        Warnings issued by SLICOT (e.g. order set to the minimal order).
    """

    controller: control.StateSpace
    order: int
    original_order: int
    method: str
    alpha: float
    n_unstable: int
    hankel_singular_values: np.ndarray
    error_bound: float
    error_lower_bound: float
    error_hinf: float
    error_peak_frequency: float
    unstable_part_mismatch: float
    notes: tuple = field(default_factory=tuple)


def default_alpha(A) -> float:
    """Default stability boundary ``-1e-10 * max(1, ||A_b||_1)`` (see module docstring).

    ``A_b`` is ``A`` after the diagonal similarity scaling of LAPACK's eigenvalue
    balancing (:func:`scipy.linalg.matrix_balance`), so that a badly scaled but
    harmless realization does not inflate the margin.  ``1e-10`` is about
    ``4.5e5 eps``: the rounding error of an eigenvalue at the imaginary axis is
    about ``eps ||A_b|| cond(lambda)``, so this margin covers eigenvalue condition
    numbers up to ~1e5.
    """
    A = np.asarray(A, float)
    if A.size == 0:
        return -1e-10
    A_b = sla.matrix_balance(A, permute=False)[0]
    return -1e-10 * max(1.0, float(np.linalg.norm(A_b, 1)))


def stable_unstable_decomposition(sys, alpha: float):
    """Additive decomposition ``G = G_s + G_u`` with ``G_s`` alpha-stable.

    ``G_s`` collects the eigenvalues with ``Re(lambda) < alpha`` and carries no
    feedthrough; ``G_u`` the others plus the feedthrough ``D``.  Computed by an
    ordered real Schur form ``Z^T A Z = [[T11, T12], [0, T22]]`` (stable block
    first) and the Sylvester equation ``T11 X - X T22 + T12 = 0``, whose solution
    block-diagonalizes ``A`` by the similarity ``[[I, X], [0, I]]``.  Hand-written
    from scipy routines (slycot does not wrap SLICOT TB01KD); used to check the
    reduction independently of AB09MD.

    Returns
    -------
    (control.StateSpace, control.StateSpace)
        ``(G_s, G_u)``.

    Raises
    ------
    VerificationError
        If the stable and unstable eigenvalues are too close to be separated
        (ill-conditioned Sylvester equation).
    """
    A, B, C, D = control.ssdata(sys)
    n = A.shape[0]
    T, Z, ns = sla.schur(A, output="real", sort=lambda re, im: re < alpha)
    Bt, Ct = Z.T @ B, C @ Z
    T11, T12, T22 = T[:ns, :ns], T[:ns, ns:], T[ns:, ns:]
    X = sla.solve_sylvester(T11, -T22, -T12) if 0 < ns < n else np.zeros((ns, n - ns))
    if not np.all(np.isfinite(X)) or (X.size and np.linalg.norm(X, 2) > 1e10):
        raise VerificationError("stable_unstable_decomposition: stable and unstable eigenvalues "
                                f"are too close to separate (|X| = {np.linalg.norm(X, 2):.3g}); "
                                "try a different alpha")
    # [[I, -X], [0, I]] (T, Bt) and Ct [[I, X], [0, I]]
    Bs = Bt[:ns] - X @ Bt[ns:]
    Cu = Ct[:, ns:] + Ct[:, :ns] @ X
    G_s = control.ss(T11, Bs, Ct[:, :ns], np.zeros_like(D))
    G_u = control.ss(T22, Bt[ns:], Cu, D)
    return G_s, G_u


def _check_order(order, n: int, n_unstable: int, alpha: float) -> int:
    if isinstance(order, bool) or not isinstance(order, Integral):
        raise ConfigError(f"reduce_controller: order must be an integer, got {order!r}")
    order = int(order)
    if order >= n:
        raise ConfigError(f"reduce_controller: order {order} must be smaller than the controller "
                          f"order {n}; nothing to reduce")
    if order < n_unstable:
        raise ConfigError(f"reduce_controller: order {order} is smaller than the number of "
                          f"modes with Re(lambda) >= alpha = {alpha:.3g} ({n_unstable}), which "
                          "are kept exactly; choose order >= "
                          f"{n_unstable} or a less negative alpha")
    return order


def _frequency_grid(*systems, n_points: int = 200) -> np.ndarray:
    """Log grid two decades beyond the pole magnitudes of the given systems, plus 0."""
    mags = np.concatenate([np.abs(np.linalg.eigvals(control.ssdata(s)[0])) for s in systems
                           if s.nstates] or [np.ones(1)])
    mags = mags[mags > 0]
    lo = max(mags.min() / 100, 1e-8) if mags.size else 1e-3
    hi = max(mags.max() * 100, 1.0) if mags.size else 1e3
    return np.concatenate([[0.0], np.logspace(np.log10(lo), np.log10(hi), n_points)])


def _relative_mismatch(G1, G2, grid) -> float:
    """max over the grid of ||G1 - G2|| / max(1, ||G1||) (spectral norms); poles on the
    grid (e.g. an integrator at w = 0) are skipped."""
    worst = 0.0
    for w in grid:
        with np.errstate(all="ignore"):
            g1 = np.atleast_2d(G1(1j * w)); g2 = np.atleast_2d(G2(1j * w))
        if not (np.all(np.isfinite(g1)) and np.all(np.isfinite(g2))) or np.abs(g1).max() > 1e12:
            continue
        worst = max(worst, float(np.linalg.norm(g1 - g2, 2) / max(1.0, np.linalg.norm(g1, 2))))
    return worst


def reduce_controller(K, order: int, method: str = "balance", *, alpha: float | None = None,
                      scale: bool = False) -> ControllerReductionResult:
    """Reduce the order of a continuous-time controller (thesis section 5.5).

    Parameters
    ----------
    K : control.StateSpace or control.TransferFunction
        Continuous-time controller (any number of inputs/outputs; proper).
    order : int
        Desired order of the reduced controller, ``n_unstable <= order < K.nstates``.
    method : {"balance", "schur"}
        Square-root balanced truncation (SLICOT ``JOB = 'B'``) or the
        balancing-free square-root (Schur) method (``JOB = 'N'``).  Both give
        the same transfer function.
    alpha : float, optional
        Stability boundary (``alpha <= 0``): modes with ``Re(lambda) >= alpha``
        are kept exactly, the others reduced.  Default
        :func:`default_alpha` ``= -1e-10 max(1, ||A_b||_1)``, which keeps poles on
        the imaginary axis (and their round-off) and reduces everything else.
    scale : bool
        Equilibrate ``(A, B, C)`` first (SLICOT ``EQUIL = 'S'``).

    Returns
    -------
    ControllerReductionResult

    Raises
    ------
    ConfigError
        On a non-integer order, an order not below the controller order or
        below the number of kept unstable modes, an unknown method, a
        positive ``alpha`` or a discrete-time controller.
    VerificationError
        If the independent check of the reduced controller fails (its stable
        part is not stable, e.g. when ``sigma_r == sigma_{r+1}``).
    """
    import slycot

    if method not in _SLYCOT_JOB:
        raise ConfigError(f"reduce_controller: method must be one of {sorted(_SLYCOT_JOB)}, "
                          f"got {method!r}")
    K = control.ss(K)
    if K.dt not in (0, None):
        raise ConfigError(f"reduce_controller: only continuous-time controllers are supported "
                          f"(got dt = {K.dt})")
    A, B, C, D = control.ssdata(K)
    n, m, p = A.shape[0], B.shape[1], C.shape[0]
    if alpha is None:
        alpha = default_alpha(A)
    alpha = float(alpha)
    if not alpha <= 0.0:
        raise ConfigError(f"reduce_controller: alpha must be <= 0 (continuous-time stability "
                          f"boundary), got {alpha}")
    # modes kept exactly: Re(lambda) >= alpha (AB09MD: the alpha-stable domain excludes alpha)
    n_unstable = int(np.sum(np.linalg.eigvals(A).real >= alpha)) if n else 0
    order = _check_order(order, n, n_unstable, alpha)

    job, equil = _SLYCOT_JOB[method], ("S" if scale else "N")
    # Work-around for a slycot 0.6-0.7 wrapper bug: the f2py signatures of ab09ad/ab09md
    # allocate IWORK with max(m, p) entries, but SLICOT needs N of them for JOB = 'N'
    # (balancing-free method); with n > max(m, p) the routine writes past the buffer and
    # corrupts the heap (observed: "malloc(): unaligned tcache chunk" aborts).  Padding B
    # with zero input columns up to n inputs gives IWORK enough room without changing the
    # Gramians (B B^T is unchanged), hence neither the Hankel singular values nor the
    # reduced model; the padded columns of B_r are zero and are dropped.
    m_call = max(m, n) if job == "N" else m
    B_call = np.hstack([B, np.zeros((n, m_call - m))])
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        if n_unstable == 0:
            nr, Ar, Br, Cr, hsv = slycot.ab09ad("C", job, equil, n, m_call, p, A.copy(),
                                                B_call, C.copy(), nr=order, tol=0.0)
            ns = n
        else:
            nr, Ar, Br, Cr, ns, hsv = slycot.ab09md("C", job, equil, n, m_call, p, A.copy(),
                                                    B_call, C.copy(), alpha=alpha, nr=order,
                                                    tol=0.0)
    Br = Br[:, :m]
    notes = tuple(str(w.message) for w in caught)
    if ns + n_unstable != n:
        raise VerificationError(f"reduce_controller: SLICOT found {n - ns} alpha-unstable modes, "
                                f"numpy {n_unstable}; eigenvalues lie too close to alpha = "
                                f"{alpha:.3g}; choose a different alpha")
    Kr = control.ss(Ar[:nr, :nr], Br[:nr], Cr[:, :nr], D)

    # Independent actual error: K - K_r = K_s - K_{s,r} when the unstable parts agree.
    Ks, Ku = stable_unstable_decomposition(K, alpha)
    r_s = nr - n_unstable                          # order of the reduced stable part
    if r_s == 0:
        # SLICOT AB09AD/AB09MD return early without computing the Hankel singular values
        # when the stable part is reduced to order 0 (hsv is all zeros then); compute them
        # from the Gramians of the stable part instead (python-control hsvd).
        hsv = np.sort(np.asarray(control.hsvd(Ks), float))[::-1]
        notes = notes + ("stable part reduced to order 0: Hankel singular values from "
                         "control.hsvd (SLICOT skips them in this case)",)
    hsv = np.asarray(hsv[:ns], float)
    tail = hsv[r_s:]
    error_bound = 2.0 * float(np.sum(tail))        # 2 sum_{i > r_s} sigma_i
    error_lower = float(tail[0]) if tail.size else 0.0

    Krs, Kru = stable_unstable_decomposition(Kr, alpha)
    if Kru.nstates != n_unstable:
        raise VerificationError(f"reduce_controller: the reduced controller has {Kru.nstates} "
                                f"modes with Re >= alpha, expected the {n_unstable} kept ones")
    try:
        err, w_peak = hinf_norm(Ks - Krs)
    except ValueError as exc:
        raise VerificationError(f"reduce_controller: the reduced stable part is not stable ({exc}); "
                                "choose an order r with sigma_r > sigma_{r+1}") from exc
    mismatch = _relative_mismatch(Ku, Kru, _frequency_grid(Ku)) if n_unstable else 0.0

    return ControllerReductionResult(
        controller=Kr, order=int(nr), original_order=n, method=method, alpha=alpha,
        n_unstable=n_unstable, hankel_singular_values=hsv, error_bound=error_bound,
        error_lower_bound=error_lower, error_hinf=float(err), error_peak_frequency=float(w_peak),
        unstable_part_mismatch=float(mismatch), notes=notes)


def reduced_closed_loop_check(P, K_r, nmeas: int, ncon: int, *, K_full=None) -> dict:
    """Closed-loop stability and H-infinity norm with a reduced controller.

    An analysis, not a synthesis: a grown norm or an unstable loop is reported,
    never raised.  Uses :func:`lmicontrol.analysis.verify.verify_controller`
    (full closed-loop state matrix, two independent norm computations) with
    ``gamma=None`` and ``raise_on_failure=False``.

    Parameters
    ----------
    P : control.StateSpace
        Generalized plant, inputs ``[w, u]``, outputs ``[z, y]``.
    K_r : control.StateSpace
        (Reduced) controller, positive feedback ``u = K_r y``.
    nmeas, ncon : int
        Number of measurements and controls.
    K_full : control.StateSpace, optional
        Full-order controller; if given, its closed loop is analysed too and
        ``norm_full`` and ``norm_ratio = norm / norm_full`` are reported.

    Returns
    -------
    dict
        ``stable`` (bool), ``spectral_abscissa``, ``norm`` (``inf`` if
        unstable), ``closed_loop_order``, ``controller_order``, ``message``
        (why the norm is not trusted, or empty), and with ``K_full`` also
        ``stable_full``, ``norm_full``, ``norm_ratio``.

    Raises
    ------
    ConfigError
        On dimension mismatch between ``P`` and the controller.
    """
    def analyse(K):
        try:
            v = verify_controller(P, K, nmeas, ncon, None, raise_on_failure=False)
        except ValueError as exc:        # dimension mismatch / ill-posed loop from closed_loop
            raise ConfigError(f"reduced_closed_loop_check: {exc}") from exc
        return v

    v = analyse(K_r)
    out = dict(stable=bool(v["stable"]), spectral_abscissa=float(v["spectral_abscissa"]),
               norm=float(v["verified_norm"]) if v["stable"] else float("inf"),
               closed_loop_order=int(v["closed_loop_order"]),
               controller_order=int(control.ss(K_r).nstates),
               message="" if v["ok"] else v["message"])
    if K_full is not None:
        vf = analyse(K_full)
        out["stable_full"] = bool(vf["stable"])
        out["norm_full"] = float(vf["verified_norm"]) if vf["stable"] else float("inf")
        out["norm_ratio"] = (out["norm"] / out["norm_full"]
                             if np.isfinite(out["norm_full"]) and out["norm_full"] > 0 else float("nan"))
    return out
