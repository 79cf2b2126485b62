"""System norms and stability checks used to verify every synthesized controller.

Two independent H-infinity norm computations are offered:

* :func:`hinf_norm` -- python-control's ``linfnorm`` (SLICOT AB13DD via slycot),
  the primary method;
* :func:`hinf_norm_hamiltonian` -- a bisection on the imaginary-axis eigenvalues
  of the Hamiltonian matrix (Boyd, Balakrishnan & Kabamba 1989).  Hand-written
  because no maintained Python package exposes it; it is the cross-check.
"""
from __future__ import annotations

import numpy as np
import control


def spectral_abscissa(A) -> float:
    """Largest real part of the eigenvalues of ``A`` (``-inf`` for an empty matrix)."""
    A = np.asarray(A, float)
    if A.size == 0:
        return -np.inf
    return float(np.max(np.linalg.eigvals(A).real))


def is_stable(sys_or_A, margin: float = 0.0) -> bool:
    """True when every eigenvalue of the state matrix has real part below ``-margin``."""
    A = sys_or_A.A if hasattr(sys_or_A, "A") else sys_or_A
    return spectral_abscissa(A) < -margin


def hinf_norm(sys, tol: float = 1e-10) -> tuple[float, float]:
    """H-infinity norm of a stable system and the frequency (rad/s) of the peak.

    Uses :func:`control.linfnorm` (SLICOT AB13DD).

    Raises
    ------
    ValueError
        If the system is not asymptotically stable (its H-infinity norm is then
        infinite; the L-infinity norm would be misleading).
    """
    A, B, C, D = control.ssdata(sys)
    if A.shape[0] and not is_stable(A):
        raise ValueError(
            f"hinf_norm: system is not stable (spectral abscissa {spectral_abscissa(A):.3g}); "
            "its H-infinity norm is infinite")
    if A.shape[0] == 0:
        return float(np.linalg.norm(D, 2)) if D.size else 0.0, 0.0
    gpeak, fpeak = control.linfnorm(control.ss(A, B, C, D), tol=tol)
    return float(gpeak), float(fpeak)


def hamiltonian_matrix(A, B, C, D, gamma: float) -> np.ndarray:
    """Hamiltonian of the bounded-real test at ``gamma > sigma_max(D)``; it has an
    eigenvalue on the imaginary axis exactly when ``gamma`` is at most the H-infinity norm."""
    R = gamma ** 2 * np.eye(D.shape[1]) - D.T @ D
    Rinv = np.linalg.inv(R)
    Ah = A + B @ Rinv @ D.T @ C
    return np.block([[Ah, B @ Rinv @ B.T],
                     [-C.T @ (np.eye(D.shape[0]) + D @ Rinv @ D.T) @ C, -Ah.T]])


def hinf_norm_hamiltonian(sys, rtol: float = 1e-6, omega_grid: np.ndarray | None = None,
                          max_iter: int = 200) -> float:
    """H-infinity norm of a stable system by Hamiltonian bisection.

    For ``gamma`` larger than ``sigma_max(D)``, ``gamma`` exceeds the norm if and
    only if the Hamiltonian matrix

        H = [[A + B R^-1 D^T C,  B R^-1 B^T], [-C^T (I + D R^-1 D^T) C,  -(A + B R^-1 D^T C)^T]]

    with ``R = gamma^2 I - D^T D`` has no purely imaginary eigenvalue.  The lower
    bound starts from the peak of a frequency sweep, so the bisection brackets
    the true norm.
    """
    A, B, C, D = control.ssdata(sys)
    n = A.shape[0]
    if n == 0:
        return float(np.linalg.norm(D, 2)) if D.size else 0.0
    if not is_stable(A):
        raise ValueError("hinf_norm_hamiltonian: system is not stable")
    if omega_grid is None:
        poles = np.abs(np.linalg.eigvals(A))
        lo = max(min(poles[poles > 0], default=1.0) / 100, 1e-8)
        hi = max(max(poles, default=1.0) * 100, 1.0)
        omega_grid = np.concatenate([[0.0], np.logspace(np.log10(lo), np.log10(hi), 400)])
    eye_n = np.eye(n)
    # stacked solves and SVDs over the grid (at most 2^22 matrix entries, 64 MB, per stack): the same LAPACK
    # calls per frequency as a loop over the grid (bit-identical values), without the Python overhead per point
    omega_grid = np.asarray(omega_grid, float).ravel()
    per_stack = max(1, 2 ** 22 // (n * n))
    sweep = np.concatenate([
        np.linalg.norm(D + C @ np.linalg.solve(1j * w[:, None, None] * eye_n - A, B), 2, axis=(1, 2))
        for w in np.array_split(omega_grid, -(-omega_grid.size // per_stack))])
    lower = max(float(sweep.max()), float(np.linalg.norm(D, 2)))
    upper = max(2.0 * lower, 1e-12)

    def has_imaginary_eig(gamma):
        eig = np.linalg.eigvals(hamiltonian_matrix(A, B, C, D, gamma))
        # relative to each eigenvalue's own size: a global scale would flag the slow
        # modes of a stiff system (poles from -1e-3 to -1e7) as imaginary
        return bool(np.any(np.abs(eig.real) < 1e-9 * np.maximum(1.0, np.abs(eig))))

    for _ in range(max_iter):
        if not has_imaginary_eig(upper):
            break
        upper *= 2.0
    else:
        raise ValueError("hinf_norm_hamiltonian: no upper bound found (ill-conditioned system)")
    for _ in range(max_iter):
        if (upper - lower) <= rtol * upper:
            break
        mid = 0.5 * (lower + upper)
        if has_imaginary_eig(mid):
            lower = mid
        else:
            upper = mid
    return 0.5 * (lower + upper)
