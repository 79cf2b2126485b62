"""Pieces shared by the LMI synthesis kernels (H-infinity, LFT gain scheduling)."""
from __future__ import annotations

import numpy as np


def sym(M):
    """Symmetric part ``(M + M^T) / 2``."""
    return 0.5 * (M + M.T)


def explicit_projection_solution(Psi, Gam, Lam, factors=(1.5, 2.0, 5.0, 10.0, 100.0, 1e3)):
    """Explicit solution of ``Psi + Gam Theta Lam + (Gam Theta Lam)^T < 0`` (projection lemma).

    Skelton, Iwasaki & Grigoriadis (1998, Thm 2.3.12) with ``R = rho I`` and
    ``L = 0``: ``Theta = -rho Gam^T Phi Lam^T (Lam Phi Lam^T)^-1`` with
    ``Phi = (rho Gam Gam^T - Psi)^-1 > 0``.  ``rho`` is tried at the given
    multiples of its smallest admissible value; the candidate with the most
    negative largest eigenvalue is returned as ``(Theta, max_eig, rho)``
    (``Theta`` None when ``Gam_perp^T Psi Gam_perp`` is not negative definite).
    Hand-written: no maintained library implements it.
    """
    U, sg, _ = np.linalg.svd(Gam, full_matrices=True)
    rk = int(np.sum(sg > 1e-12 * sg[0]))
    U2, sg = U[:, rk:], sg[:rk]
    Ph = U.T @ Psi @ U
    P11, P12, P22 = Ph[:rk, :rk], Ph[:rk, rk:], Ph[rk:, rk:]
    if U2.shape[1]:
        if np.linalg.eigvalsh(sym(P22)).max() >= 0:
            return None, np.inf, None
        W = P11 + P12 @ np.linalg.solve(-P22, P12.T)
    else:
        W = P11
    W = sym(W / sg[:, None] / sg[None, :])
    rho_min = max(float(np.linalg.eigvalsh(W).max()), 1e-12 * max(1.0, np.abs(W).max()))
    best = (None, np.inf, None)
    for f in factors:
        rho = f * rho_min
        try:
            Phi = sym(np.linalg.inv(rho * Gam @ Gam.T - Psi))
            Theta = -rho * Gam.T @ Phi @ Lam.T @ np.linalg.inv(Lam @ Phi @ Lam.T)
        except np.linalg.LinAlgError:
            continue
        G = Gam @ Theta @ Lam
        lmax = float(np.linalg.eigvalsh(sym(Psi + G + G.T)).max())
        if lmax < best[1]:
            best = (Theta, lmax, rho)
    return best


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
