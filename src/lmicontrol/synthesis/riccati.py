"""Riccati (Glover-Doyle / SLICOT SB10AD) H-infinity backend, used as a cross-check of the LMI kernel.

:func:`hinfsyn_riccati` wraps :func:`control.hinfsyn`.  The Riccati method
requires ``D12`` full column rank, ``D21`` full row rank and no plant poles or
``P12``/``P21`` zeros on the imaginary axis.  For plants that violate the last
condition (integrators, undamped oscillators) two documented, optional
modifications are offered:

* ``shift``: the spectral subspace of ``A`` belonging to eigenvalues with
  ``|Re| <= imag_tol`` is shifted by ``-shift`` (ordered Schur form
  ``A Z1 = Z1 T11``, ``A' = A - shift Z1 Z1^T``: only those eigenvalues move,
  by exactly ``-shift``);
* ``state_scaling``: a diagonal state similarity ``x = diag(t) x~`` (improves
  the conditioning of the Riccati equations; does not change the problem).

The controller is then **verified on the original, unmodified plant** with
:func:`lmicontrol.analysis.verify.verify_controller`: a shifted design is only
returned if it stabilizes the true plant, and the reported ``gamma`` is the
verified closed-loop norm, never the Riccati value of the modified problem.

Convention: python-control ``hinfsyn`` (last ``ncon`` inputs are ``u``, last
``nmeas`` outputs are ``y``, ``u = K y``).
"""
from __future__ import annotations

import time

import numpy as np
import scipy.linalg as sla
import control

from ..errors import SolverError
from ..analysis.verify import closed_loop, verify_controller
from .hinf_lmi import HinfSynthesisResult

__all__ = ["hinfsyn_riccati", "shift_imaginary_axis_modes"]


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
