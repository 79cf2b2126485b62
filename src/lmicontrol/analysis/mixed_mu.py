"""Mixed real/complex structured singular value: D-G upper bound, certified lower bound, sweeps.

``lmicontrol.analysis.mu`` treats real parametric blocks as complex (what the
thesis's mu-Toolbox did in 5.4.2).  This module computes bounds of the *mixed*
mu, in which a block ``Block("repeated", r, r, real=True)`` is a real scalar
``delta I_r``.  Python has no mixed-mu package (MATLAB's ``mussv`` does it), so
the algorithms are hand-written on numpy/scipy/cvxpy.  The conventions
(``w = Delta z``, ``z = M w``, blocks ``n_w x n_z``, ``M`` of size
``sum n_z x sum n_w``) are those of :mod:`lmicontrol.analysis.mu`:

    mu(M) = 1 / min{ sigma_max(Delta) : Delta in the structure, det(I - M Delta) = 0 }.

Upper bound (Fan, Tits & Doyle 1991)
------------------------------------
``mu(M) <= beta`` if there are scalings ``D > 0`` in the commutant of the
structure (``d_i I`` for a full block, a Hermitian ``D_i`` for a repeated
scalar, real or complex) and ``G`` Hermitian, nonzero only on the real blocks
(a Hermitian ``G_i`` per real block ``delta_i I_r``), with::

    M^H D_L M + j (G M - M^H G^H) - beta^2 D_R  <=  0                    (FTD91, Thm. 3.3)

``D_L`` (``n_z x n_z``) and ``D_R`` (``n_w x n_w``) are the same block scalings
acting on the two sides of ``M``, ``G`` is ``n_w x n_z`` (block diagonal on the
square real blocks); for a square structure ``D_L = D_R = D``.  For fixed
``beta`` the inequality is an LMI in ``(D, G)``, so the smallest ``beta`` is a
generalized eigenvalue problem (GEVP).  It is solved with cvxpy/Clarabel on
the real form ``[[Re, -Im], [Im, Re]]`` of the Hermitian LMI (cvxpy's complex
support measured as fast, ``benchmarks/mixed_mu_results.md``) by the
normalized Dinkelbach iteration of Crouzeix, Ferland & Schaible (1986):
``beta_{k+1}`` is the bound of the minimizer of ``t`` subject to
``A(X) - beta_k^2 D_R(X) <= t D_R(X_k)``, superlinearly convergent (3-5 LMI
solves from the complex bound); bisection on ``beta`` is the fallback
(``MixedMuOptions.method``).  Every solver point is *certified* in numpy:
for the returned ``(D, G)`` the smallest valid ``beta`` is the largest
generalized eigenvalue of the pencil ``(M^H D_L M + j(G M - M^H G^H), D_R)``,
so the reported bound is evaluated, not trusted; it is accepted only after
the eigenvalues of the matrix above are checked to be ``<= tol`` relative to
its scale and ``D_R > 0`` (``beta`` is raised slightly until they are).  The
start is the complex D-scaling bound of :func:`mu.mu_upper_bound` (a valid
certificate with ``G = 0``) or the previous frequency's certificate.

Lower bound (Young & Doyle 1990)
--------------------------------
``mu(M) = max { rho_R(M Q) : Q in the structure, sigma_max(Q) <= 1 }``, with
``rho_R`` the largest magnitude of a *real* eigenvalue.  Every admissible
``Q`` with a real eigenvalue ``lambda`` of ``M Q`` gives the destabilizing
``Delta = Q / lambda`` (real blocks stay real), so every such ``Q`` is a
lower bound, certified by ``det(I - M Delta) = 0``.  The maximization is a
local one (the power iterations of Young & Doyle are known to stall on real
blocks): SLSQP over the block parameters (real scalars in ``[-1, 1]``,
complex scalars ``e^{j theta}``, full blocks as rank-one ``u v^H`` with unit
``u, v``; unit norm and rank one are enough, Young & Doyle 1990, Packard &
Doyle 1993), maximizing ``Re lambda`` subject to ``Im lambda = 0`` with the
analytic eigenvalue derivative ``d lambda = y^H M dQ x / (y^H x)``.
Starts: the neighbouring frequency's perturbation, the near-null vector of
the upper-bound certificate, the complex power iteration of
:func:`mu.mu_lower_bound` projected on the real blocks, the same with the
real scalars at the vertices ``+-1``, and seeded random points (the last two
only while a gap to the upper bound remains).  The final ``Im lambda`` is
driven to rounding level by minimum-norm Newton steps, ``Delta = Q / Re
lambda`` is checked (``sigma_min(I - M Delta)`` at rounding level, real
blocks real) and ``lower = 1 / sigma_max(Delta)``.

Public API
----------
``MixedMuOptions``, ``mixed_mu_bounds`` -> ``MixedMuBounds`` (constant
matrix), ``mixed_mu_upper_bound`` -> ``DGCertificate``, ``mixed_mu_lower_bound``,
``mixed_mu_frequency_response`` -> ``MixedMuFrequencyResponse``,
``mixed_robust_stability_performance`` (RS and RP sweeps in one call),
``dg_certificate_margin``/``check_dg_certificate`` (the LMI in numpy), ``dg_certified_bound``
(the bound given scalings prove),
``check_perturbation``, ``dg_scaled_matrix`` (the D-G scaled matrix of a
D-G-K step), ``structure_to_array``/``structure_from_array`` (``mussv`` block
arrays), ``write_certificate``/``read_certificate``/``check_certificate_file``
(plain ``.npz`` that can be checked without this package).

Every cvxpy solve goes through ``_solve_sdp`` (one place to swap the solver layer).
"""
from __future__ import annotations

import itertools
import warnings
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np
import scipy.linalg as sla
import scipy.optimize as sopt
import control
import cvxpy as cp

from ..errors import ConfigError, SolverError, VerificationError
from ..lmi import SolverPolicy, solve_sdp
from .mu import (BlockStructure, check_frequency_grid, check_system, frequency_response_matrices, hermitian_basis, mu_lower_bound,
                 mu_upper_bound, realify, robust_stability_channels)

__all__ = [
    "MixedMuOptions", "MixedMuBounds", "mixed_mu_bounds", "mixed_mu_upper_bound", "mixed_mu_lower_bound",
    "MixedMuFrequencyResponse", "mixed_mu_frequency_response", "DGCertificate",
    "dg_certificate_margin", "check_dg_certificate", "dg_certified_bound", "check_perturbation", "dg_scaled_matrix",
    "structure_to_array", "structure_from_array", "mixed_robust_stability_performance",
    "write_certificate", "read_certificate", "check_certificate_file",
]


# ===================================================================================== options
@dataclass(frozen=True)
class MixedMuOptions:
    """Options of the mixed-mu bounds.

    Attributes
    ----------
    rtol : float
        The LMI iteration stops when ``upper - lower <= rtol * upper``, when a
        Dinkelbach step gains less than ``rtol / 10`` (relative), or when the
        bisection bracket ``[beta_infeasible, upper]`` is narrower than ``rtol * upper``.
    method : {"dinkelbach", "bisection"}
        GEVP method of the upper bound (see ``_improve_upper``; Dinkelbach needs
        3-5 LMI solves where bisection needs 10-15).
    scalings : {"full", "diagonal"}
        Scaling set of a repeated block: a full Hermitian ``D_i`` and ``G_i``
        (the FTD91 set), or real diagonal ones (a subset: a valid, more
        conservative bound whose scalings are scalar functions of frequency,
        as a D-G-K fit needs).
    cap : float
        Bound on the condition of the scalings in the LMI: ``I <= D_i <= cap I``
        and ``|G| <= cap`` entrywise.
    cert_tol : float
        Certificate tolerance: the largest eigenvalue of the LMI matrix must be
        ``<= cert_tol`` times its scale ``|M|^2 |D_L| + beta^2 |D_R| + 2 |G| |M|``.
    max_solves : int
        Cap on the SDP solves per matrix.
    n_random : int
        Seeded random starts of the lower bound (besides the structured starts).
    n_vertex : int
        Lower-bound starts with the real scalars at the vertices ``+-1`` and the
        complex blocks of the complex power iteration: all ``2^m_r`` sign
        patterns if at most ``n_vertex``, else ``n_vertex`` seeded random ones.
    seed : int
        Seed of those starts.
    lower_iter : int
        Iteration cap of each local (SLSQP) lower-bound optimization.
    solver : str
        cvxpy solver of the LMI (``"CLARABEL"`` or ``"SCS"``).
    refine_lower : bool
        Step 4 of :func:`mixed_mu_bounds`: when a gap above ``rtol`` remains after the
        LMI iteration, try the final certificate's near-null vector, the vertex and the
        random lower-bound starts.  False skips it (the upper bound and its certificate
        are unchanged; the lower bound may be less tight): for a sweep whose scalings
        matter more than its lower bound, e.g. the analysis inside a D-G-K iteration.
    """

    rtol: float = 1e-4
    method: str = "dinkelbach"
    scalings: str = "full"
    cap: float = 1e6
    cert_tol: float = 1e-9
    max_solves: int = 40
    n_random: int = 4
    n_vertex: int = 8
    seed: int = 0
    lower_iter: int = 200
    solver: str = "CLARABEL"
    refine_lower: bool = True

    def __post_init__(self):
        if not (0 < self.rtol < 1):
            raise ConfigError(f"MixedMuOptions: rtol must be in (0, 1), got {self.rtol}")
        if not (self.cap > 1):
            raise ConfigError(f"MixedMuOptions: cap must be > 1, got {self.cap}")
        if not (0 < self.cert_tol < 1e-3):
            raise ConfigError(f"MixedMuOptions: cert_tol must be in (0, 1e-3), got {self.cert_tol}")
        if self.max_solves < 1 or self.n_random < 0 or self.n_vertex < 0 or self.lower_iter < 1:
            raise ConfigError("MixedMuOptions: max_solves and lower_iter must be >= 1, n_random and "
                              "n_vertex >= 0")
        if self.scalings not in ("full", "diagonal"):
            raise ConfigError(f"MixedMuOptions: scalings must be 'full' or 'diagonal', got {self.scalings!r}")
        if self.method not in ("dinkelbach", "bisection"):
            raise ConfigError(f"MixedMuOptions: method must be 'dinkelbach' or 'bisection', got {self.method!r}")
        if self.solver not in ("CLARABEL", "SCS"):
            raise ConfigError(f"MixedMuOptions: solver must be 'CLARABEL' or 'SCS', got {self.solver!r}")


_DEFAULT = MixedMuOptions()


# ===================================================================================== structure helpers
def _check_structure(blocks):
    if not isinstance(blocks, BlockStructure):
        raise ConfigError(f"blocks must be a BlockStructure, got {type(blocks).__name__}")
    return blocks


def structure_to_array(blocks: BlockStructure) -> np.ndarray:
    """The structure as a MATLAB ``mussv`` block array (``k x 2`` int).

    ``[m n]`` (``n > 0``): complex full ``m x n`` block (``Delta_i`` has ``m = n_w``
    rows); ``[r 0]``: complex repeated scalar ``delta I_r``; ``[-r 0]``: real
    repeated scalar.  Inverse of :meth:`BlockStructure.from_mussv` (a 1x1 full
    block is written ``[1 1]``).
    """
    rows = []
    for b in _check_structure(blocks):
        if b.kind == "full":
            rows.append([b.n_w, b.n_z])
        else:
            rows.append([-b.n_w if b.real else b.n_w, 0])
    return np.array(rows, dtype=np.int64)


def structure_from_array(blk) -> BlockStructure:
    """:meth:`BlockStructure.from_mussv` (``[-r 0]`` is a real repeated scalar)."""
    return BlockStructure.from_mussv(np.asarray(blk))


def _herm(A):
    return 0.5 * (A + A.conj().T)


class _Scalings:
    """Real parametrization of the D and G scalings of a structure.

    ``D``: per block one coefficient (full block, ``d_i I``) or ``r^2``
    (Hermitian ``D_i`` of a repeated scalar; ``r`` real diagonal entries if
    ``diagonal``); ``G``: ``r^2`` (``r``) per real block.  ``coefficients ->
    (D_L, D_R, G)`` is linear.
    """

    def __init__(self, bs: BlockStructure, diagonal: bool = False):
        self.bs = bs
        self.diagonal = diagonal
        self.d_terms, self.g_terms = [], []          # (block index, Hermitian r x r or None)
        for i, b in enumerate(bs.blocks):
            if b.kind == "full":
                self.d_terms.append((i, None))
            else:
                for H in self.block_basis(b.n_w):
                    self.d_terms.append((i, H))
                if b.real:
                    for H in self.block_basis(b.n_w):
                        self.g_terms.append((i, H))

    def block_basis(self, r):
        """Basis of one repeated block's ``D_i`` (or ``G_i``): Hermitian, or diagonal (first ``r`` elements)."""
        basis = hermitian_basis(r)
        return basis[:r] if self.diagonal else basis

    def matrices(self, y, g):
        bs = self.bs
        DL = np.zeros((bs.n_z, bs.n_z), complex)
        DR = np.zeros((bs.n_w, bs.n_w), complex)
        G = np.zeros((bs.n_w, bs.n_z), complex)
        for (i, H), c in zip(self.d_terms, y):
            b, zs, ws = bs.blocks[i], bs.z_slice(i), bs.w_slice(i)
            if H is None:
                DL[zs, zs] += c * np.eye(b.n_z); DR[ws, ws] += c * np.eye(b.n_w)
            else:
                DL[zs, zs] += c * H; DR[ws, ws] += c * H
        for (i, H), c in zip(self.g_terms, g):
            G[bs.w_slice(i), bs.z_slice(i)] += c * H
        return DL, DR, G

    def lmi_terms(self, M):
        """Hermitian ``n_w x n_w`` terms: ``M^H B_L M`` and ``B_R`` per D coefficient, ``j(B_G M - M^H B_G^H)``
        per G coefficient."""
        bs = self.bs
        FL, FR, FG = [], [], []
        for i, H in self.d_terms:
            b, zs, ws = bs.blocks[i], bs.z_slice(i), bs.w_slice(i)
            Mi = M[zs, :]
            BR = np.zeros((bs.n_w, bs.n_w), complex)
            if H is None:
                FL.append(Mi.conj().T @ Mi); BR[ws, ws] = np.eye(b.n_w)
            else:
                FL.append(Mi.conj().T @ H @ Mi); BR[ws, ws] = H
            FR.append(BR)
        for i, H in self.g_terms:
            zs, ws = bs.z_slice(i), bs.w_slice(i)
            GM = np.zeros((bs.n_w, bs.n_w), complex)
            GM[ws, :] = H @ M[zs, :]
            FG.append(1j * (GM - GM.conj().T))
        return FL, FR, FG


# ===================================================================================== certificates
@dataclass
class DGCertificate:
    """A D-G certificate ``M^H D_L M + j(G M - M^H G^H) - beta^2 D_R <= 0`` (FTD91).

    Attributes
    ----------
    beta : float
        The certified bound ``mu(M) <= beta``.
    D_left, D_right : ndarray
        ``n_z x n_z`` and ``n_w x n_w`` Hermitian positive definite, in the
        commutant of the structure (normalized to ``|D_R| = 1``).
    G : ndarray
        ``n_w x n_z``, Hermitian blocks on the real blocks, zero elsewhere.
    margin : float
        Largest eigenvalue of the LMI matrix divided by its scale (``<= cert_tol``).
    """

    beta: float
    D_left: np.ndarray
    D_right: np.ndarray
    G: np.ndarray
    margin: float


def _lmi_matrix(M, DL, DR, G, beta):
    GM = G @ M
    return _herm(M.conj().T @ DL @ M + 1j * (GM - GM.conj().T) - beta ** 2 * DR)


def _lmi_scale(M, DL, DR, G, beta):
    nM = np.linalg.norm(M, 2)
    return nM ** 2 * np.linalg.norm(DL, 2) + beta ** 2 * np.linalg.norm(DR, 2) + 2 * np.linalg.norm(G, 2) * nM


def dg_certificate_margin(M, D_left, D_right, G, beta) -> float:
    """Largest eigenvalue of ``M^H D_L M + j(G M - M^H G^H) - beta^2 D_R`` divided by its scale.

    Pure numpy (FTD91 Thm. 3.3).  The scale is ``|M|^2 |D_L| + beta^2 |D_R| + 2 |G| |M|``
    (spectral norms), so the value is a relative eigenvalue: ``<= ~1e-12`` means
    the inequality holds to rounding; ``+inf`` if ``D_R`` or ``D_L`` is not
    positive definite.
    """
    M = np.asarray(M, complex)
    DL, DR, G = (np.asarray(x, complex) for x in (D_left, D_right, G))
    for X in (DL, DR):
        if np.linalg.eigvalsh(_herm(X)).min() <= 0:
            return np.inf
    H = _lmi_matrix(M, DL, DR, G, float(beta))
    return float(np.linalg.eigvalsh(H).max() / max(_lmi_scale(M, DL, DR, G, float(beta)), 1e-300))


def _structure_errors(blocks, DL, DR, G, tol=1e-9):
    """Messages for scalings that are not in the D-G set of the structure (empty if they are)."""
    bs = blocks
    errs = []
    sc = max(np.abs(DR).max(), 1e-300)
    mask_l = np.zeros(DL.shape, bool); mask_r = np.zeros(DR.shape, bool); mask_g = np.zeros(G.shape, bool)
    for i, b in enumerate(bs.blocks):
        zs, ws = bs.z_slice(i), bs.w_slice(i)
        mask_l[zs, zs] = True; mask_r[ws, ws] = True
        if b.kind == "full":
            d = DR[ws, ws][0, 0]
            if (np.abs(DR[ws, ws] - d * np.eye(b.n_w)).max() > tol * sc
                    or np.abs(DL[zs, zs] - d * np.eye(b.n_z)).max() > tol * sc):
                errs.append(f"block {i} (full): D is not d I with the same d on both sides")
        else:
            if np.abs(DR[ws, ws] - DL[zs, zs]).max() > tol * sc:
                errs.append(f"block {i} (repeated): D_L and D_R blocks differ")
        if b.real:
            mask_g[ws, zs] = True
            Gi = G[ws, zs]
            if np.abs(Gi - Gi.conj().T).max() > tol * max(np.abs(G).max(), 1e-300):
                errs.append(f"block {i} (real): G_i is not Hermitian")
    if np.abs(DL[~mask_l]).max(initial=0.0) > tol * sc or np.abs(DR[~mask_r]).max(initial=0.0) > tol * sc:
        errs.append("D is not block diagonal")
    if np.abs(G[~mask_g]).max(initial=0.0) > tol * max(np.abs(G).max(), sc):
        errs.append("G is nonzero outside the real blocks")
    return errs


def check_dg_certificate(M, blocks: BlockStructure, D_left, D_right, G, beta, *,
                         tol: float = _DEFAULT.cert_tol) -> float:
    """Check a D-G certificate of ``mu(M) <= beta`` in numpy; return its relative margin.

    Checks: ``D_L, D_R`` positive definite and in the commutant of the
    structure, ``G`` Hermitian on the real blocks and zero elsewhere,
    :func:`dg_certificate_margin` ``<= tol``, and the exact bound of the
    scalings (square root of the top eigenvalue of the pencil
    ``(M^H D_L M + j(G M - M^H G^H), D_R)``, insensitive to how ``D`` is
    scaled) at most ``beta (1 + 1e-8)``.

    Raises
    ------
    VerificationError
        Naming the failed condition.
    """
    bs = _check_structure(blocks)
    M = bs.check_matrix(M)
    DL, DR, G = (np.asarray(x, complex) for x in (D_left, D_right, G))
    if DL.shape != (bs.n_z, bs.n_z) or DR.shape != (bs.n_w, bs.n_w) or G.shape != (bs.n_w, bs.n_z):
        raise VerificationError(f"check_dg_certificate: scalings of shapes {DL.shape}, {DR.shape}, {G.shape} "
                                f"do not fit {bs!r}")
    errs = _structure_errors(bs, DL, DR, G)
    if errs:
        raise VerificationError("check_dg_certificate: " + "; ".join(errs))
    m = dg_certificate_margin(M, DL, DR, G, beta)
    if not m <= tol:
        raise VerificationError(f"check_dg_certificate: the D-G LMI is violated at beta = {beta:.6g} "
                                f"(relative largest eigenvalue {m:.3g} > {tol:.1g}, or D not positive definite)")
    bp = _pencil_beta(M, DL, DR, G)
    if bp is None or bp > beta * (1 + 1e-8):
        raise VerificationError(f"check_dg_certificate: the scalings prove only mu <= {bp} (pencil eigenvalue), "
                                f"not {beta:.6g}")
    return m


def dg_certified_bound(M, D_left, D_right, G) -> float:
    """The smallest ``beta`` that the scalings ``(D, G)`` certify, ``mu(M) <= beta`` (FTD91 Thm. 3.3).

    Square root of the largest generalized eigenvalue of the pencil
    ``(M^H D_L M + j(G M - M^H G^H), D_R)``: pure numpy/scipy, independent of how
    ``D`` is scaled.  The structure of ``D`` and ``G`` is not checked here (use
    :func:`check_dg_certificate`); a D-G-K iteration evaluates the bound of its
    *fitted* scalings with it (:mod:`lmicontrol.synthesis.dg_scaling`).

    Raises
    ------
    VerificationError
        ``D_R`` is not positive definite.
    """
    M = np.asarray(M, complex)
    bp = _pencil_beta(M, *(np.asarray(x, complex) for x in (D_left, D_right, G)))
    if bp is None:
        raise VerificationError("dg_certified_bound: D_right is not positive definite")
    return bp


def _pencil_beta(M, DL, DR, G):
    """Smallest beta for which (D, G) is a certificate: sqrt of the top eigenvalue of
    ``D_R^-1/2 (M^H D_L M + j(G M - M^H G^H)) D_R^-1/2``; None if D_R is not positive definite."""
    GM = G @ M
    A = _herm(M.conj().T @ DL @ M + 1j * (GM - GM.conj().T))
    try:
        lam = sla.eigh(A, _herm(DR), eigvals_only=True)
    except (np.linalg.LinAlgError, ValueError):
        return None
    return float(np.sqrt(max(lam.max(), 0.0)))


def _certify(M, bs, DL, DR, G, opts):
    """Certified bound of the scalings (D, G): the pencil beta, raised until the numpy check passes.

    Returns a :class:`DGCertificate` or None (scalings unusable).  Never returns
    an unchecked bound.
    """
    if not (np.all(np.isfinite(DL)) and np.all(np.isfinite(DR)) and np.all(np.isfinite(G))):
        return None
    DL, DR, G = _herm(DL), _herm(DR), G.copy()
    for i in range(len(bs)):                       # exact Hermitian G_i on the real blocks
        if bs.blocks[i].real:
            ws, zs = bs.w_slice(i), bs.z_slice(i)
            G[ws, zs] = _herm(G[ws, zs])
    c = np.linalg.norm(DR, 2)
    if not c > 0:
        return None
    DL, DR, G = DL / c, DR / c, G / c
    if np.linalg.eigvalsh(DR).min() <= 0 or np.linalg.eigvalsh(DL).min() <= 0:
        return None
    beta = _pencil_beta(M, DL, DR, G)
    if beta is None:
        return None
    scale = np.linalg.norm(M, 2) + 1e-300
    beta = beta * (1 + 1e-10)
    for _ in range(30):
        m = dg_certificate_margin(M, DL, DR, G, beta)
        if m <= opts.cert_tol:
            return DGCertificate(beta=float(beta), D_left=DL, D_right=DR, G=G, margin=float(m))
        beta = beta * (1 + 1e-8) + 1e-12 * scale      # raise beta slightly and re-check
    return None


def check_perturbation(M, blocks: BlockStructure, Delta, *, tol: float = 1e-9) -> float:
    """Check a destabilizing perturbation in numpy; return ``sigma_max(Delta)``.

    ``Delta`` (``n_w x n_z``) must be in the structure with *real* scalars on
    the real blocks and ``sigma_min(I - M Delta) <= tol (1 + |M| |Delta|)``
    (``det(I - M Delta) = 0`` to rounding).  Then ``mu(M) >= 1 / sigma_max(Delta)``.

    Raises
    ------
    VerificationError
    """
    bs = _check_structure(blocks)
    M = bs.check_matrix(M)
    Delta = np.asarray(Delta, complex)
    if not bs.is_in_structure(Delta, tol=1e-12):
        raise VerificationError("check_perturbation: Delta is not block diagonal in the structure")
    for i, b in enumerate(bs.blocks):
        if b.real:
            blk = Delta[bs.w_slice(i), bs.z_slice(i)]
            if np.abs(blk.imag).max() > 0:
                raise VerificationError(f"check_perturbation: block {i} is real but Delta_i is complex")
    nD = float(np.linalg.norm(Delta, 2))
    smin = float(np.linalg.svd(np.eye(bs.n_z) - M @ Delta, compute_uv=False).min())
    if not smin <= tol * (1 + np.linalg.norm(M, 2) * nD):
        raise VerificationError(f"check_perturbation: I - M Delta is not singular "
                                f"(sigma_min = {smin:.3g})")
    return nD


def dg_scaled_matrix(M, D_left, D_right, G, beta) -> np.ndarray:
    """The D-G scaled matrix whose ``sigma_max <= 1`` iff ``(D, G)`` certifies ``mu(M) <= beta``.

    With ``A_L = D_L^(1/2)``, ``A_R = D_R^(1/2)``, ``Mt = A_L M A_R^-1 / beta`` and
    ``Gt = A_R^-1 G A_L^-1 / beta`` the LMI of FTD91 is equivalent to
    ``(Mt - j Gt^H)^H (Mt - j Gt^H) <= I + Gt Gt^H``, i.e.
    ``sigma_max((Mt - j Gt^H)(I + Gt Gt^H)^(-1/2)) <= 1`` (Young 1996, the
    scaled form used by a D-G-K iteration, where ``D`` and ``G`` are then
    fitted by rational functions).  Also an independent (singular-value)
    check of a certificate.
    """
    M = np.asarray(M, complex)
    AL = sla.sqrtm(_herm(np.asarray(D_left, complex)))
    AR = sla.sqrtm(_herm(np.asarray(D_right, complex)))
    Mt = AL @ M @ np.linalg.inv(AR) / beta
    Gt = np.linalg.solve(AR, np.asarray(G, complex)) @ np.linalg.inv(AL) / beta
    S = _herm(np.eye(Gt.shape[0]) + Gt @ Gt.conj().T)
    lam, V = np.linalg.eigh(S)
    S_mhalf = (V / np.sqrt(lam)) @ V.conj().T
    return (Mt - 1j * Gt.conj().T) @ S_mhalf


# ===================================================================================== SDP
#: Solver options of the D-G LMIs (tighter than the synthesis kernels': the bound is certified exactly).
DG_SOLVER_OPTIONS = {"CLARABEL": dict(tol_gap_abs=1e-9, tol_gap_rel=1e-9, tol_feas=1e-9, max_iter=100,
                                      direct_solve_method="faer", max_threads=1, accept_unknown=True,
                                      warm_start=False),
                     "SCS": dict(eps=1e-8, max_iters=20000, warm_start=False)}


def _solve_sdp(prob: cp.Problem, solver: str) -> bool:
    """Solve one D-G LMI through :func:`lmicontrol.lmi.solve_sdp`; False if the solver failed.

    ``accept_unknown``: Clarabel's last iterate is returned when it stops on
    insufficient progress (it is certified anyway).  ``warm_start=False``: cvxpy
    would otherwise re-use the cached Clarabel solver through its data-update
    path, whose result depends on the previous problem, so results would depend
    on the call history (benchmarks/mixed_mu_results.md).  The status is not
    trusted: callers certify the point in numpy.
    """
    rec = solve_sdp(prob, SolverPolicy(solver, options=DG_SOLVER_OPTIONS))
    return not rec.failed and rec.status in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE, cp.INFEASIBLE, cp.INFEASIBLE_INACCURATE,
                                             cp.UNBOUNDED, cp.UNBOUNDED_INACCURATE, cp.USER_LIMIT)


class _DGLmi:
    """``min t  s.t.  sum_k y_k F_k(M, beta) + sum_l g_l E_l(M) <= t R,  tr D_R = n_w, D_i >= I / cap, |g| <= cap``.

    ``F_k = M^H B_L,k M - beta^2 B_R,k`` and ``E_l = j(B_G,l M - M^H B_G,l^H)``
    (FTD91) in the real form, ``R`` positive definite (``I`` for bisection, the
    previous ``D_R`` for a Dinkelbach step); the matrices are cvxpy Parameters
    (DPP), so the problem of a structure is compiled once and re-solved for
    every ``beta`` and every frequency.  ``t <= 0`` at the optimum means
    ``beta`` is feasible (within the cap); the trace normalization keeps the
    solution of order one.
    """

    def __init__(self, bs, cap, diagonal=False):
        self.bs = bs
        self.sc = _Scalings(bs, diagonal)
        nd, ng = len(self.sc.d_terms), len(self.sc.g_terms)
        n2 = 2 * bs.n_w
        self.n2 = n2
        self.y = cp.Variable(nd)
        self.g = cp.Variable(ng) if ng else None
        self.t = cp.Variable()
        self.PD = cp.Parameter((nd, n2 * n2))
        self.PG = cp.Parameter((ng, n2 * n2)) if ng else None
        flat = self.y @ self.PD
        if ng:
            flat = flat + self.g @ self.PG
        L = cp.reshape(flat, (n2, n2), order="C")
        self.PB = cp.Parameter((n2, n2), symmetric=True, value=np.eye(n2))
        cons = [0.5 * (L + L.T) << self.t * self.PB]
        # normalization tr(D_R) = n_w and D_i >= I / cap per block (constant data, no parameter)
        k, trace = 0, 0
        for i, b in enumerate(bs.blocks):
            if b.kind == "full":
                cons += [self.y[k] >= 1.0 / cap]
                trace = trace + b.n_w * self.y[k]
                k += 1
            elif diagonal:
                r = b.n_w
                cons += [self.y[k:k + r] >= 1.0 / cap]
                trace = trace + cp.sum(self.y[k:k + r])
                k += r
            else:
                r = b.n_w
                basis = self.sc.block_basis(r)
                Bm = np.array([realify(H) for H in basis]).reshape(len(basis), -1)
                Di = cp.reshape(self.y[k:k + len(basis)] @ Bm, (2 * r, 2 * r), order="C")
                Di = 0.5 * (Di + Di.T)
                cons += [Di >> np.eye(2 * r) / cap]
                trace = trace + cp.sum(self.y[k:k + r])          # diagonal basis elements first
                k += len(basis)
        cons += [trace == bs.n_w]
        if ng:
            cons += [cp.abs(self.g) <= cap]
        self.prob = cp.Problem(cp.Minimize(self.t), cons)

    def set_matrix(self, M):
        FL, FR, FG = self.sc.lmi_terms(M)
        self._FL = np.array([realify(F).ravel() for F in FL])
        self._FR = np.array([realify(F).ravel() for F in FR])
        if FG:
            self.PG.value = np.array([realify(F).ravel() for F in FG])

    def solve(self, beta, solver, rhs=None):
        """Candidate scalings ``(D_L, D_R, G)`` at ``beta`` and the optimal ``t`` (None on failure).

        ``rhs`` (``n_w x n_w`` Hermitian positive definite, default ``I``) replaces
        ``I`` in ``... <= t rhs`` (the normalized Dinkelbach step uses the previous ``D_R``).
        """
        self.PD.value = self._FL - beta ** 2 * self._FR
        self.PB.value = np.eye(self.n2) if rhs is None else realify(_herm(rhs))
        ok = _solve_sdp(self.prob, solver)
        if not ok or self.y.value is None or self.t.value is None:
            return None, None
        g = self.g.value if self.g is not None else np.zeros(0)
        return self.sc.matrices(np.asarray(self.y.value), np.asarray(g)), float(self.t.value)


# ===================================================================================== lower bound
def _vnorm(x):
    """``np.linalg.norm(x)`` of a complex vector by numpy's own arithmetic (the fast path of
    ``norm``: ``sqrt(Re x . Re x + Im x . Im x)`` of the raveled ``x``), without its argument handling:
    the same value bit for bit at a fraction of the call cost (the lower bound's local
    optimization evaluates it a million times per sweep)."""
    x = x.ravel(order="K")
    xr, xi = x.real, x.imag
    return np.sqrt(xr.dot(xr) + xi.dot(xi))


class _QParams:
    """Real parameters ``p`` of an admissible ``Q`` (``sigma_max(Q) <= 1``) and the derivatives of an
    eigenvalue of ``M Q``.

    Real scalar block: ``q`` in ``[-1, 1]`` (``Q_i = q I``).  Complex scalar (a
    repeated complex block or a 1x1 full block): a phase ``theta``
    (``Q_i = e^{j theta} I``).  Full block: ``U`` (``n_w``) and ``V`` (``n_z``)
    complex, ``Q_i = u v^H`` with ``u = U / |U|``, ``v = V / |V|``.  The
    complex blocks are kept at unit norm: the maximum of a real eigenvalue is
    attained there (Young & Doyle 1990), and inside the ball a local
    maximization drifts to the trivial real eigenvalue 0 of a vanishing block.
    """

    def __init__(self, bs):
        self.bs = bs
        self.layout = []                     # (kind, block index, offset, size)
        n = 0
        for i, b in enumerate(bs.blocks):
            if b.real:
                self.layout.append(("real", i, n, 1)); n += 1
            elif b.kind == "repeated" or (b.n_w == 1 and b.n_z == 1):
                self.layout.append(("complex", i, n, 1)); n += 1
            else:
                self.layout.append(("full", i, n, 2 * (b.n_w + b.n_z))); n += 2 * (b.n_w + b.n_z)
        self.n = n
        lo, hi = np.full(n, -np.inf), np.full(n, np.inf)
        for kind, i, o, _ in self.layout:
            if kind == "real":
                lo[o], hi[o] = -1.0, 1.0
        self.lo, self.hi = lo, hi
        self.bounds = sopt.Bounds(lo, hi)
        self.slices = [(bs.w_slice(i), bs.z_slice(i)) for i in range(len(bs))]
        self.eyes = [np.eye(b.n_w) for b in bs.blocks]

    def _UV(self, p, i, o):
        b = self.bs.blocks[i]
        nw, nz = b.n_w, b.n_z
        U = p[o:o + nw] + 1j * p[o + nw:o + 2 * nw]
        V = p[o + 2 * nw:o + 2 * nw + nz] + 1j * p[o + 2 * nw + nz:o + 2 * (nw + nz)]
        return U, V

    def full_vectors(self, p):
        """Per full block ``i``: ``(U, V, |U|, |V|)`` of ``p`` (shared by :meth:`Q` and :meth:`dlambda`)."""
        out = {}
        for kind, i, o, _ in self.layout:
            if kind == "full":
                U, V = self._UV(p, i, o)
                out[i] = (U, V, _vnorm(U), _vnorm(V))
        return out

    def Q(self, p, full=None):
        """``Q(p)`` (``n_w x n_z``); ``full``: :meth:`full_vectors` of ``p`` if already computed."""
        bs = self.bs
        if full is None:
            full = self.full_vectors(p)
        Q = np.zeros((bs.n_w, bs.n_z), complex)
        for kind, i, o, _ in self.layout:
            ws, zs = self.slices[i]
            if kind == "real":
                Q[ws, zs] = p[o] * self.eyes[i]
            elif kind == "complex":
                Q[ws, zs] = np.exp(1j * p[o]) * self.eyes[i]
            else:
                U, V, nu, nv = full[i]
                if nu > 0 and nv > 0:
                    Q[ws, zs] = np.outer(U / nu, V.conj() / nv)
        return Q

    def params(self, Q):
        """Parameters of an admissible ``Q`` (real blocks: real part; complex scalars: phase;
        full blocks: top singular pair)."""
        bs = self.bs
        p = np.zeros(self.n)
        for kind, i, o, _ in self.layout:
            b = bs.blocks[i]
            ws, zs = self.slices[i]
            blk = np.asarray(Q[ws, zs], complex)
            if kind == "real":
                p[o] = np.clip(np.real(np.trace(blk)) / b.n_w, -1, 1)
            elif kind == "complex":
                p[o] = np.angle(np.trace(blk)) if abs(np.trace(blk)) > 0 else 0.0
            else:
                U, s, Vh = np.linalg.svd(blk)
                u, v = U[:, 0], Vh[0].conj()
                nw, nz = b.n_w, b.n_z
                p[o:o + nw], p[o + nw:o + 2 * nw] = u.real, u.imag
                p[o + 2 * nw:o + 2 * nw + nz], p[o + 2 * nw + nz:o + 2 * (nw + nz)] = v.real, v.imag
        return p

    def negate(self, p):
        """Parameters of ``-Q``."""
        q = p.copy()
        for kind, i, o, size in self.layout:
            if kind == "real":
                q[o] = -q[o]
            elif kind == "complex":
                q[o] = q[o] + np.pi
            else:
                nw = self.bs.blocks[i].n_w
                q[o:o + 2 * nw] *= -1          # U -> -U
        return q

    def random(self, rng):
        """Seeded random admissible parameters (real scalars uniform, phases uniform, Gaussian U, V)."""
        p = rng.standard_normal(self.n)
        for kind, i, o, _ in self.layout:
            if kind == "real":
                p[o] = rng.uniform(-1, 1)
            elif kind == "complex":
                p[o] = rng.uniform(-np.pi, np.pi)
        return p

    def dlambda(self, p, yhat, x, c, full=None):
        """Complex ``d lambda / d p`` for ``lambda`` with right vector ``x`` (``M Q x = lambda x``),
        ``yhat = M^H y`` (``y`` the left vector) and ``c = y^H x``:
        ``d lambda = y^H M dQ x / c``; ``full``: :meth:`full_vectors` of ``p`` if already computed."""
        bs = self.bs
        if full is None:
            full = self.full_vectors(p)
        out = np.zeros(self.n, complex)
        for kind, i, o, _ in self.layout:
            ws, zs = self.slices[i]
            yi, xi = yhat[ws], x[zs]
            if kind == "real":
                out[o] = np.vdot(yi, xi) / c
            elif kind == "complex":
                out[o] = 1j * np.exp(1j * p[o]) * np.vdot(yi, xi) / c
            else:
                b = bs.blocks[i]
                nw, nz = b.n_w, b.n_z
                U, V, ru, rv = full[i]
                if ru == 0 or rv == 0:
                    continue
                u, v = U / ru, V / rv
                gu = yi.conj() * np.vdot(v, xi) / c        # d lambda = gu^T du
                hv = np.vdot(yi, u) * xi / c               # d lambda = hv^T d conj(v)
                su, sv = gu @ u, hv @ v.conj()
                out[o:o + nw] = (gu - su * u.real) / ru
                out[o + nw:o + 2 * nw] = (1j * gu - su * u.imag) / ru
                out[o + 2 * nw:o + 2 * nw + nz] = (hv - sv * v.real) / rv
                out[o + 2 * nw + nz:o + 2 * (nw + nz)] = (-1j * hv - sv * v.imag) / rv
        return out

    def project(self, p):
        """Admissible parameters: real scalars clipped to ``[-1, 1]``."""
        return np.clip(p, self.lo, self.hi)


class _EigenTracker:
    """The eigenvalue of ``M Q(p)`` followed by the local optimizer (closest to a reference point)."""

    def __init__(self, M, qp, ref):
        self.M, self.qp, self.ref = M, qp, complex(ref)
        self._key, self._val = None, None

    def eval(self, p):
        key = p.tobytes()
        if key != self._key:
            full = self.qp.full_vectors(p)
            A = self.M @ self.qp.Q(p, full)
            lam, VR = np.linalg.eig(A)
            k = int(np.argmin(np.abs(lam - self.ref)))
            x = VR[:, k]
            grad = np.zeros(self.qp.n, complex)
            try:
                # left eigenvector y^H = row k of VR^-1 (then y^H x = 1); no derivative if defective
                Yh = np.linalg.inv(VR)
                if _vnorm(Yh[k]) * _vnorm(x) < 1e10:
                    grad = self.qp.dlambda(p, self.M.conj().T @ Yh[k].conj(), x, 1.0, full)
            except np.linalg.LinAlgError:
                pass
            self._key, self._val = key, (lam[k], grad)
        return self._val

    def f(self, p):
        lam, g = self.eval(p)
        return -lam.real, -g.real

    def h(self, p):
        lam, g = self.eval(p)
        return np.array([lam.imag]), g.imag[None, :]


def _best_real_candidate(M, qp, p):
    """(p, lambda) with lambda the eigenvalue of ``M Q(p)`` most likely to be made real and large:
    maximal ``|Re lambda| - |Im lambda|`` among the eigenvalues that are not negligible (a rank-one
    full block makes ``M Q`` singular, and its zero eigenvalue is real but useless), with ``p``
    negated if ``Re lambda < 0``."""
    lam = np.linalg.eigvals(M @ qp.Q(p))
    big = np.abs(lam) > 1e-6 * max(np.abs(lam).max(), 1e-300)
    k = int(np.argmax(np.where(big, np.abs(lam.real) - np.abs(lam.imag), -np.inf)))
    if lam[k].real < 0:
        return qp.negate(p), -lam[k]
    return p, lam[k]


def _make_real(M, qp, p, lam, iters=30):
    """Minimum-norm Newton steps on ``Im lambda(p) = 0`` (kept admissible); returns (p, lambda)."""
    tr = _EigenTracker(M, qp, lam)
    for _ in range(iters):
        lam, g = tr.eval(p)
        if abs(lam.imag) <= 1e-15 * max(abs(lam), 1e-300):
            break
        gi = g.imag
        nn = float(gi @ gi)
        if nn == 0:
            break
        p_new = qp.project(p - lam.imag * gi / nn)
        lam_new, _ = tr.eval(p_new)
        if abs(lam_new.imag) >= abs(lam.imag):
            break
        p, tr.ref = p_new, lam_new
    lam, _ = tr.eval(p)
    return p, lam


def _local_lower(M, qp, p0, opts):
    """One local maximization of a real eigenvalue of ``M Q(p)`` from ``p0``; returns (lower, Delta)
    with Delta certified, or (0, None)."""
    p0, lam0 = _best_real_candidate(M, qp, qp.project(p0))
    tr = _EigenTracker(M, qp, lam0)

    def cb(xk, *args):
        tr.ref = tr.eval(xk)[0]

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = sopt.minimize(tr.f, p0, jac=True, method="SLSQP", bounds=qp.bounds,
                            constraints=[dict(type="eq", fun=lambda p: tr.h(p)[0], jac=lambda p: tr.h(p)[1])],
                            callback=cb, options=dict(maxiter=opts.lower_iter, ftol=1e-12))
    cands = [(qp.project(res.x), tr.eval(res.x)[0] if res.x is not None else lam0), (p0, lam0)]
    best = (0.0, None)
    for p, lam in cands:
        p, lam = _make_real(M, qp, p, lam)
        got = _delta_of(M, qp, p, lam)
        if got[0] > best[0]:
            best = got
    return best


def _delta_of(M, qp, p, lam):
    """Certified ``Delta = Q(p) / Re lambda`` (lower bound ``1 / sigma_max(Delta)``) or (0, None)."""
    if not (lam.real > 0 and abs(lam.imag) <= 1e-12 * abs(lam)):
        return 0.0, None
    Delta = qp.Q(p) / lam.real
    try:
        nD = check_perturbation(M, qp.bs, Delta)
    except VerificationError:
        return 0.0, None
    if nD <= 0:
        return 0.0, None
    return 1.0 / nD, Delta


def _unit(bs, S):
    """``S`` scaled so its largest block has spectral norm 1 (unchanged if zero)."""
    m = max(np.linalg.norm(S[bs.w_slice(i), bs.z_slice(i)], 2) for i in range(len(bs)))
    return S / m if m > 0 else S


def _start_from_vectors(bs, z, w):
    """Admissible ``Q`` aligning ``Q z`` with ``w`` blockwise (real blocks: the real least-squares
    scalar, normalized so the largest block has norm 1)."""
    Q = np.zeros((bs.n_w, bs.n_z), complex)
    for i, b in enumerate(bs.blocks):
        zs, ws = bs.z_slice(i), bs.w_slice(i)
        zi, wi = z[zs], w[ws]
        nz, nw = np.linalg.norm(zi), np.linalg.norm(wi)
        if nz == 0 or nw == 0:
            continue
        if b.real:
            Q[ws, zs] = np.real(np.vdot(zi, wi)) / nz ** 2 * np.eye(b.n_w)
        elif b.kind == "repeated":
            c = np.vdot(zi, wi)
            Q[ws, zs] = (c / abs(c) if abs(c) > 0 else 1.0) * np.eye(b.n_w)
        else:
            Q[ws, zs] = np.outer(wi, zi.conj()) / (nz * nw)
    return _unit(bs, Q)


def mixed_mu_lower_bound(M, blocks: BlockStructure, *, options: MixedMuOptions | None = None,
                         starts=(), target: float | None = None, power_start: bool = True):
    """Certified lower bound of the mixed mu and its destabilizing perturbation.

    Maximizes a real eigenvalue of ``M Q`` over admissible ``Q``
    (``mu = max rho_R(M Q)``, Young & Doyle 1990) by local optimization from
    several starts (module docstring); every candidate is certified by
    :func:`check_perturbation`.

    Parameters
    ----------
    M : array_like
        ``blocks.n_z x blocks.n_w``.
    blocks : BlockStructure
    options : MixedMuOptions, optional
    starts : sequence of ndarray
        Initial ``Q`` (``n_w x n_z``, in the structure, e.g. the neighbouring
        frequency's perturbation), tried first; then the complex power-iteration
        start (if ``power_start``), the ``options.n_vertex`` vertex variants of
        each of these, and ``options.n_random`` seeded random starts.
    target : float, optional
        A known upper bound: remaining starts are skipped once the lower bound
        is within ``1e-6`` (relative) of it.
    power_start : bool
        Add the start from the complex power iteration of :func:`mu.mu_lower_bound`
        (real blocks treated as complex, then projected on the reals).

    Returns
    -------
    lower : float
        ``1 / sigma_max(Delta)`` (0 if no real eigenvalue was found).
    Delta : ndarray or None
        ``n_w x n_z``, real on the real blocks, ``det(I - M Delta) = 0``.
    info : dict
        ``starts`` tried.
    """
    opts = options or _DEFAULT
    bs = _check_structure(blocks)
    M = bs.check_matrix(M)
    return _lower_bound(M, bs, opts, starts, target, power_start, None)


class _LowerMemo:
    """Results of the pure steps of :func:`mixed_mu_lower_bound` for one matrix ``M``, shared by the
    calls of :func:`mixed_mu_bounds` (structured starts, then the gap-refining starts, which repeat
    the power-iteration start and often some local maximizations): the complex power iteration's
    perturbation and each local maximization by its start (``_local_lower`` depends only on ``M``,
    the structure, the start and ``lower_iter``)."""

    def __init__(self):
        self.power = None                    # (Dc,) once computed
        self.local = {}

    def power_start(self, M, bs, seed):
        if self.power is None:
            self.power = (mu_lower_bound(M, bs, n_random=1, seed=seed, max_iter=100)[1],)
        return self.power[0]

    def local_lower(self, M, qp, p0, opts):
        key = np.asarray(p0, float).tobytes()
        if key not in self.local:
            self.local[key] = _local_lower(M, qp, p0, opts)
        return self.local[key]


def _lower_bound(M, bs, opts, starts, target, power_start, memo):
    """:func:`mixed_mu_lower_bound` of the checked ``M``; ``memo``: a :class:`_LowerMemo` of this ``M``
    (and of options with the same ``lower_iter`` and ``seed``) or None."""
    if memo is None:
        memo = _LowerMemo()
    qp = _QParams(bs)
    rng = np.random.default_rng(opts.seed)
    todo = [qp.params(_unit(bs, np.asarray(S, complex))) for S in starts]
    if power_start:   # complex power iteration (real blocks treated as complex), projected on the reals
        Dc = memo.power_start(M, bs, opts.seed)
        if Dc is not None:
            todo.append(qp.params(_unit(bs, Dc)))
    # the complex blocks of the structured starts with the real scalars at vertices (worst cases often
    # sit there)
    ridx = [o for kind, i, o, _ in qp.layout if kind == "real"]
    if ridx and opts.n_vertex:
        if 2 ** len(ridx) <= opts.n_vertex:
            signs = list(itertools.product((1.0, -1.0), repeat=len(ridx)))
        else:
            signs = [rng.choice((1.0, -1.0), len(ridx)) for _ in range(opts.n_vertex)]
        for p0 in list(todo[::-1]):
            for sg in signs:
                p = p0.copy(); p[ridx] = sg
                todo.append(p)
    todo += [qp.random(rng) for _ in range(opts.n_random)]
    best = (0.0, None)
    tried = 0
    for p0 in todo:
        if target is not None and best[0] >= target * (1 - 1e-6):
            break
        tried += 1
        got = memo.local_lower(M, qp, p0, opts)
        if got[0] > best[0]:
            best = got
    return best[0], best[1], {"starts": tried}


# ===================================================================================== upper bound
_LMI_CACHE: dict = {}


def _lmi_for(bs, cap, diagonal):
    """The compiled D-G LMI of a structure (one per structure, cap and scaling set, reused across
    frequencies)."""
    key = (structure_to_array(bs).tobytes(), float(cap), bool(diagonal))
    if key not in _LMI_CACHE:
        if len(_LMI_CACHE) > 16:
            _LMI_CACHE.clear()
        _LMI_CACHE[key] = _DGLmi(bs, cap, diagonal)
    return _LMI_CACHE[key]


def _complex_start(M, bs, opts):
    """Certificate of the complex D-scaling bound (``mu.mu_upper_bound``, fast stages): ``X = D^H D``, ``G = 0``."""
    _, dscales, _ = mu_upper_bound(M, bs, lmi=False)
    SL, SR = bs.scaling_matrices(dscales)
    return _certify(M, bs, SL.conj().T @ SL, SR.conj().T @ SR, np.zeros((bs.n_w, bs.n_z), complex), opts)


def mixed_mu_upper_bound(M, blocks: BlockStructure, *, options: MixedMuOptions | None = None,
                         lower: float = 0.0, warm: DGCertificate | None = None):
    """D-G upper bound of the mixed mu (Fan, Tits & Doyle 1991), certified in numpy.

    The GEVP of the FTD91 LMI ``M^H D_L M + j(G M - M^H G^H) - beta^2 D_R <= 0``
    solved by ``options.method`` (normalized Dinkelbach iteration, or
    bisection on ``beta`` between ``lower`` and the start), started from the
    best of the complex D-scaling bound and ``warm``; every candidate
    ``(D, G)`` is certified in numpy (pencil eigenvalue, then
    :func:`dg_certificate_margin`) before it can become the bound.

    Parameters
    ----------
    M : array_like
        ``blocks.n_z x blocks.n_w``.
    blocks : BlockStructure
    options : MixedMuOptions, optional
    lower : float
        A known lower bound of mu (stopping test, bisection floor, and the
        first Dinkelbach trial ``lower (1 + rtol / 2)``).
    warm : DGCertificate, optional
        Scalings of a neighbouring problem (re-certified for this ``M``).

    Returns
    -------
    DGCertificate
        ``beta`` is the bound; ``margin <= options.cert_tol``.
    info : dict
        ``lmi_solves``, ``start`` (which start gave the bracket top).

    Raises
    ------
    SolverError
        If no certificate could be produced at all (should not happen: the
        complex bound always gives one).
    """
    opts = options or _DEFAULT
    bs = _check_structure(blocks)
    M = bs.check_matrix(M)
    best, start = _start_certificate(M, bs, opts, warm)
    return _improve_upper(M, bs, opts, lower, best, start)


def _start_certificate(M, bs, opts, warm):
    """Best of the complex-bound certificate and ``warm`` re-certified at ``M``; (certificate, name)."""
    best, start = _complex_start(M, bs, opts), "complex"
    if warm is not None:
        cw = _certify(M, bs, np.asarray(warm.D_left, complex), np.asarray(warm.D_right, complex),
                      np.asarray(warm.G, complex), opts)
        if cw is not None and (best is None or cw.beta < best.beta):
            best, start = cw, "warm"
    if best is None:
        raise SolverError("mixed_mu_upper_bound: the complex D-scaling start gave no certifiable scaling "
                          "(M badly scaled?); check M for huge or tiny entries")
    return best, start


def _improve_upper(M, bs, opts, lower, best, start):
    """Improve the certificate ``best`` by the GEVP iteration of ``options.method``; (certificate, info).

    ``"dinkelbach"``: the normalized Dinkelbach iteration for generalized
    fractional programs (Crouzeix, Ferland & Schaible 1986): at ``beta_k`` (the
    certified bound of the last scalings ``X_k``) minimize ``t`` subject to
    ``A(X) - beta_k^2 D_R(X) <= t D_R(X_k)``; the new scalings' pencil value
    ``beta_{k+1} <= beta_k`` converges superlinearly to the optimal ``beta``.
    The first step is tried at ``lower (1 + rtol / 2)`` when the lower bound is
    close (it is often tight).  ``"bisection"``: bisection on ``beta`` in
    ``[lower, best.beta]`` with ``... <= t I``.  Both stop when
    ``upper - lower <= rtol upper`` or a step gains less than ``rtol / 10``.
    """
    info = {"lmi_solves": 0, "start": start}
    lo, hi = max(float(lower), 0.0), best.beta
    if hi <= 1e-14 * np.linalg.norm(M, 2) or hi - lo <= opts.rtol * hi:
        return best, info
    lmi = _lmi_for(bs, opts.cap, opts.scalings == "diagonal")
    lmi.set_matrix(M)

    def step(beta, rhs):
        cand, _ = lmi.solve(beta, opts.solver, rhs=rhs)
        info["lmi_solves"] += 1
        return _certify(M, bs, *cand, opts) if cand is not None else None

    if opts.method == "dinkelbach":
        beta = lo * (1 + 0.5 * opts.rtol) if lo > 0.5 * hi else hi
        while info["lmi_solves"] < opts.max_solves:
            cert = step(beta, best.D_right)
            gained = cert is not None and cert.beta < best.beta * (1 - 0.1 * opts.rtol)
            if cert is not None and cert.beta < best.beta:
                best, info["start"] = cert, "lmi"
            if best.beta - lo <= opts.rtol * best.beta or best.beta <= 1e-14 * np.linalg.norm(M, 2):
                return best, info
            if not gained and beta >= best.beta * (1 - 1e-12):
                if cert is not None:
                    return best, info
                break                     # the solver failed at the current bound: bisect instead
            beta = best.beta
        info["method"] = "bisection (Dinkelbach step failed)"
    hi = best.beta
    first = True
    while hi - lo > opts.rtol * hi and info["lmi_solves"] < opts.max_solves:
        if first and lo > 0.5 * hi:
            beta = lo * (1 + 0.5 * opts.rtol)       # the lower bound is often tight: try it first
        elif lo > 0.5 * hi:
            beta = 0.5 * (lo + hi)
        else:
            beta = np.sqrt(max(lo, 1e-3 * hi) * hi)
        first = False
        cert = step(beta, None)
        if cert is not None and cert.beta < hi:
            best, hi = cert, cert.beta
            info["start"] = "lmi"
        if hi <= 1e-14 * np.linalg.norm(M, 2):
            break
        if cert is None or cert.beta > beta * (1 + 1e-7):
            lo = beta
    return best, info


# ===================================================================================== both bounds
@dataclass
class MixedMuBounds:
    """Bounds of the mixed mu of one constant matrix, both certified in numpy.

    Attributes
    ----------
    upper : float
        ``mu(M) <= upper``, certified by ``certificate`` (FTD91 LMI).
    lower : float
        ``mu(M) >= lower = 1 / sigma_max(perturbation)`` (0 if none was found).
    certificate : DGCertificate
        ``D_left``, ``D_right``, ``G`` and ``beta = upper``.
    perturbation : ndarray or None
        ``Delta`` (``n_w x n_z``), real on the real blocks, ``det(I - M Delta) = 0``.
    info : dict
        ``lmi_solves``, ``lower_starts``, ``start``.
    """

    upper: float
    lower: float
    certificate: DGCertificate
    perturbation: np.ndarray | None
    info: dict = field(default_factory=dict)

    @property
    def D_left(self):
        """``D_L`` (``n_z x n_z``) of the certificate."""
        return self.certificate.D_left

    @property
    def D_right(self):
        """``D_R`` (``n_w x n_w``) of the certificate."""
        return self.certificate.D_right

    @property
    def G(self):
        """``G`` (``n_w x n_z``) of the certificate."""
        return self.certificate.G


def _null_vector_start(M, bs, cert):
    """Admissible ``Q`` from the top eigenvector ``w`` of the certificate's LMI matrix (``z = M w``):
    at a tight bound ``w = Delta z`` for the worst ``Delta``."""
    H = _lmi_matrix(M, cert.D_left, cert.D_right, cert.G, cert.beta)
    lam, V = np.linalg.eigh(H)
    w = V[:, -1]
    return _start_from_vectors(bs, M @ w, w)


def mixed_mu_bounds(M, blocks: BlockStructure, *, options: MixedMuOptions | None = None,
                    warm: MixedMuBounds | None = None) -> MixedMuBounds:
    """Upper and lower bounds of the mixed real/complex mu of a constant matrix.

    1. start certificate: the complex D-scaling bound (or ``warm``'s scalings,
       re-certified, if better);
    2. lower bound (:func:`mixed_mu_lower_bound`) from the structured starts only:
       ``warm``'s perturbation, the start certificate's near-null vector, the
       complex power iteration;
    3. the D-G LMI iteration (``options.method``) down to the lower bound;
    4. if a gap above ``options.rtol`` remains (and ``options.refine_lower``), more lower-bound starts: the
       final certificate's near-null vector, the vertex variants of the power
       iteration and ``options.n_random`` seeded random points.

    Parameters
    ----------
    M : array_like
        ``blocks.n_z x blocks.n_w`` complex matrix.
    blocks : BlockStructure
        Real blocks: ``Block("repeated", r, r, real=True)``.
    options : MixedMuOptions, optional
    warm : MixedMuBounds, optional
        Result at a neighbouring matrix (frequency sweep warm start).

    Returns
    -------
    MixedMuBounds
    """
    opts = options or _DEFAULT
    bs = _check_structure(blocks)
    M = bs.check_matrix(M)
    if not np.any(M):
        z = np.zeros((bs.n_w, bs.n_z), complex)
        cert = DGCertificate(0.0, np.eye(bs.n_z, dtype=complex), np.eye(bs.n_w, dtype=complex), z, 0.0)
        return MixedMuBounds(0.0, 0.0, cert, None, {"lmi_solves": 0, "lower_starts": 0, "start": "zero"})
    wc = warm.certificate if warm is not None else None
    cert0, start = _start_certificate(M, bs, opts, wc)
    # 1. structured starts only: the neighbouring perturbation, the certificate's near-null vector,
    #    the complex power iteration
    starts = [warm.perturbation] if warm is not None and warm.perturbation is not None else []
    starts.append(_null_vector_start(M, bs, cert0))
    memo = _LowerMemo()
    lower, Delta, linfo = _lower_bound(M, bs, replace(opts, n_random=0, n_vertex=0), starts, cert0.beta, True, memo)
    info = {"lower_starts": linfo["starts"]}
    # 2. D-G LMI iteration
    cert, uinfo = _improve_upper(M, bs, opts, lower, cert0, start)
    info.update(uinfo)
    # 3. a gap remains: the final certificate's near-null vector, vertex and random starts
    if opts.refine_lower and cert.beta - lower > opts.rtol * cert.beta:
        l2, D2, i2 = _lower_bound(M, bs, opts, [_null_vector_start(M, bs, cert)], cert.beta, True, memo)
        info["lower_starts"] += i2["starts"]
        if l2 > lower:
            lower, Delta = l2, D2
    if lower > cert.beta * (1 + 1e-6):
        raise VerificationError(f"mixed_mu_bounds: certified lower bound {lower:.8g} exceeds the certified "
                                f"upper bound {cert.beta:.8g}; report this matrix")
    return MixedMuBounds(upper=float(cert.beta), lower=float(lower), certificate=cert, perturbation=Delta,
                         info=info)


# ===================================================================================== frequency sweep
@dataclass
class MixedMuFrequencyResponse:
    """Mixed-mu bounds of ``N(j w)`` over a frequency grid, with their certificates.

    Attributes
    ----------
    omega : ndarray
        Frequencies (rad/s), ``k`` of them.
    upper, lower : ndarray
        Certified bounds at each frequency.
    D_left, D_right, G : ndarray
        ``k x n_z x n_z``, ``k x n_w x n_w`` and ``k x n_w x n_z`` (complex): the
        D-G certificate of ``upper`` at each frequency (FTD91 LMI).
    perturbations : list
        Per frequency, the certified destabilizing ``Delta`` (or None).
    M : ndarray
        ``k x n_z x n_w``: ``N(j w)``.
    peak_upper, peak_frequency : float
        Largest upper bound and its frequency.
    peak_lower, omega_lower : float
        Largest lower bound and its frequency.
    Delta_lower : ndarray or None
        The worst perturbation at ``omega_lower``: ``det(I - N(j omega_lower) Delta) = 0``,
        ``sigma_max(Delta) = 1 / peak_lower``.
    blocks : BlockStructure
    info : dict
        ``lmi_solves`` (total), ``lower_starts`` (total).
    """

    omega: np.ndarray
    upper: np.ndarray
    lower: np.ndarray
    D_left: np.ndarray
    D_right: np.ndarray
    G: np.ndarray
    perturbations: list
    M: np.ndarray
    peak_upper: float
    peak_frequency: float
    peak_lower: float
    omega_lower: float
    Delta_lower: np.ndarray | None
    blocks: BlockStructure
    info: dict = field(default_factory=dict)


def mixed_mu_frequency_response(sys, omega, blocks: BlockStructure, *, options: MixedMuOptions | None = None,
                                warm_start: bool = True) -> MixedMuFrequencyResponse:
    """Mixed-mu bounds of a system over a frequency grid.

    At each frequency :func:`mixed_mu_bounds` of ``N(j w)``; with ``warm_start``
    the previous frequency's D-G scalings (re-certified) and perturbation are
    the first starts of the next one.

    Parameters
    ----------
    sys : control.StateSpace
        ``N(s)`` with inputs ``[w_1, ..., w_k]`` and outputs ``[z_1, ..., z_k]``
        in block order (e.g. the robust-stability loop ``z_Delta <- w_Delta``).
        Its stability is not checked here (mu is only meaningful for a stable ``N``).
    omega : array_like
        Frequencies (rad/s, >= 0); peaks are grid peaks.
    blocks : BlockStructure
    options : MixedMuOptions, optional
    warm_start : bool

    Returns
    -------
    MixedMuFrequencyResponse
    """
    bs = _check_structure(blocks)
    sys = check_system(sys, bs)
    omega = check_frequency_grid(omega, "mixed_mu_frequency_response")
    Ms = frequency_response_matrices(sys, omega)
    res, prev = [], None
    for M in Ms:
        r = mixed_mu_bounds(M, bs, options=options, warm=prev if warm_start else None)
        res.append(r)
        prev = r
    up = np.array([r.upper for r in res]); lo = np.array([r.lower for r in res])
    iu, il = int(np.argmax(up)), int(np.argmax(lo))
    return MixedMuFrequencyResponse(
        omega=omega, upper=up, lower=lo,
        D_left=np.array([r.D_left for r in res]), D_right=np.array([r.D_right for r in res]),
        G=np.array([r.G for r in res]), perturbations=[r.perturbation for r in res], M=Ms,
        peak_upper=float(up[iu]), peak_frequency=float(omega[iu]), peak_lower=float(lo[il]),
        omega_lower=float(omega[il]), Delta_lower=res[il].perturbation, blocks=bs,
        info={"lmi_solves": int(sum(r.info.get("lmi_solves", 0) for r in res)),
              "lower_starts": int(sum(r.info.get("lower_starts", 0) for r in res))})


# ===================================================================================== certificate files
def write_certificate(path, response: MixedMuFrequencyResponse, sys=None) -> Path:
    """Write the certificates of a sweep as a plain ``.npz`` (no pickles), checkable with numpy alone.

    Keys (issue 11, "Certificates on disk"): ``omega`` (k), ``upper`` (k),
    ``lower`` (k), ``D`` (k x r x r complex, when the structure is square so
    ``D_L = D_R``; otherwise ``D_left`` and ``D_right``), ``G`` (k x n_w x n_z
    complex), ``omega_lower`` and ``Delta_lower`` (n_w x n_z complex; an
    all-zero matrix with ``lower = 0`` when no perturbation was found), plus
    ``M`` (k x n_z x n_w: ``N(j w)``, so the LMIs can be evaluated without the
    system), ``blk`` (the structure as a ``mussv`` block array,
    :func:`structure_to_array`), ``cert_tol`` and, if ``sys`` is given, its
    ``A``, ``B``, ``C``, ``Dss`` (to recompute ``M``).  Every stored bound
    satisfies ``M^H D_L M + j(G M - M^H G^H) - upper^2 D_R <= 0`` (relative
    eigenvalue ``<= cert_tol``); :func:`check_certificate_file` checks it.
    """
    r = response
    bs = r.blocks
    data = dict(omega=r.omega, upper=r.upper, lower=r.lower, G=r.G, M=r.M,
                omega_lower=np.float64(r.omega_lower), blk=structure_to_array(bs),
                cert_tol=np.float64(_DEFAULT.cert_tol))
    if bs.n_z == bs.n_w and all(b.n_w == b.n_z for b in bs) and np.array_equal(r.D_left, r.D_right):
        data["D"] = r.D_right
    else:
        data["D_left"], data["D_right"] = r.D_left, r.D_right
    data["Delta_lower"] = (r.Delta_lower if r.Delta_lower is not None
                           else np.zeros((bs.n_w, bs.n_z), complex))
    if sys is not None:
        A, B, C, D = control.ssdata(check_system(sys, bs))
        data.update(A=A, B=B, C=C, Dss=D)
    from ..files import write_npz
    path = Path(path)
    write_npz(path, **data)            # atomic, deterministic bytes
    return path


def read_certificate(path) -> dict:
    """The arrays of a certificate file (``np.load`` without pickles), ``D_left``/``D_right`` filled
    from ``D`` for square structures."""
    with np.load(Path(path), allow_pickle=False) as f:
        d = {k: f[k] for k in f.files}
    if "D" in d:
        d.setdefault("D_left", d["D"]); d.setdefault("D_right", d["D"])
    return d


def _certificate_report(d, tol):
    """Pure-numpy check of certificate arrays (no lmicontrol names: can be copied out and run alone).

    Returns a dict: ``max_margin`` (largest relative LMI eigenvalue over the
    grid), ``pencil_excess`` (largest ``beta_D,G / upper - 1``, with
    ``beta_D,G^2`` the top eigenvalue of the pencil ``(M^H D_L M + j(G M - M^H G^H), D_R)``:
    the exact bound the stored scalings prove, independent of the scaling of
    ``D``; must be ``<= 1e-8``), ``min_eig_D``, ``structure_ok``, ``delta_sigma_min`` (smallest
    singular value of ``I - M Delta_lower`` relative to ``1 + |M| |Delta|``),
    ``delta_norm_times_lower`` (should be 1), ``M_mismatch`` (if ``A, B, C,
    Dss`` are stored: the largest relative difference, accepted up to
    ``1e3 eps cond(j w I - A) |C| |B| / |M|``, the rounding level of an
    ill-conditioned realization), ``failures`` (list of messages) and ``ok``.
    """
    fails = []
    omega, up, lo = (np.asarray(d[k], float) for k in ("omega", "upper", "lower"))
    Ms, G = np.asarray(d["M"], complex), np.asarray(d["G"], complex)
    DL = np.asarray(d["D_left"] if "D_left" in d else d["D"], complex)
    DR = np.asarray(d["D_right"] if "D_right" in d else d["D"], complex)
    blk = np.asarray(d["blk"], int)
    k = omega.size
    if not (up.shape == lo.shape == (k,) and Ms.shape[0] == DL.shape[0] == DR.shape[0] == G.shape[0] == k):
        return dict(ok=False, failures=["array lengths differ from len(omega)"])
    # block offsets: [m n] full m x n (Delta rows m = n_w, columns n = n_z); [r 0] complex, [-r 0] real scalar
    z0 = w0 = 0
    blocks = []
    for m, n in blk:
        if n == 0:
            r = abs(int(m)); blocks.append(("rep", m < 0, slice(w0, w0 + r), slice(z0, z0 + r))); w0 += r; z0 += r
        else:
            blocks.append(("full", False, slice(w0, w0 + int(m)), slice(z0, z0 + int(n)))); w0 += int(m); z0 += int(n)
    nw, nz = w0, z0
    if Ms.shape[1:] != (nz, nw) or DL.shape[1:] != (nz, nz) or DR.shape[1:] != (nw, nw) or G.shape[1:] != (nw, nz):
        return dict(ok=False, failures=["array shapes do not fit the block structure 'blk'"])
    herm = lambda X: 0.5 * (X + X.conj().T)
    margins, mineig, struct_ok, excess = np.empty(k), np.inf, True, -np.inf
    for i in range(k):
        M, L, R, Gi, b = Ms[i], DL[i], DR[i], G[i], up[i]
        # structure of D and G
        mL = np.zeros(L.shape, bool); mR = np.zeros(R.shape, bool); mG = np.zeros(Gi.shape, bool)
        sc = np.abs(R).max()
        for kind, real, ws, zs in blocks:
            mL[zs, zs] = True; mR[ws, ws] = True
            if kind == "full":
                d0 = R[ws, ws][0, 0]
                n1, n2 = ws.stop - ws.start, zs.stop - zs.start
                if (np.abs(R[ws, ws] - d0 * np.eye(n1)).max() > 1e-9 * sc
                        or np.abs(L[zs, zs] - d0 * np.eye(n2)).max() > 1e-9 * sc):
                    struct_ok = False
            elif np.abs(R[ws, ws] - L[zs, zs]).max() > 1e-9 * sc:
                struct_ok = False
            if real:
                mG[ws, zs] = True
                if np.abs(Gi[ws, zs] - Gi[ws, zs].conj().T).max() > 1e-9 * max(np.abs(Gi).max(), 1e-300):
                    struct_ok = False
        if (np.abs(L[~mL]).max(initial=0) > 1e-9 * sc or np.abs(R[~mR]).max(initial=0) > 1e-9 * sc
                or np.abs(Gi[~mG]).max(initial=0) > 1e-9 * max(sc, np.abs(Gi).max())):
            struct_ok = False
        e = min(np.linalg.eigvalsh(herm(L)).min(), np.linalg.eigvalsh(herm(R)).min())
        mineig = min(mineig, e / sc)
        GM = Gi @ M
        Amat = herm(M.conj().T @ L @ M + 1j * (GM - GM.conj().T))
        H = herm(Amat - b ** 2 * R)
        nM = np.linalg.norm(M, 2)
        scale = nM ** 2 * np.linalg.norm(L, 2) + b ** 2 * np.linalg.norm(R, 2) + 2 * np.linalg.norm(Gi, 2) * nM
        margins[i] = np.linalg.eigvalsh(H).max() / max(scale, 1e-300)
        if e > 0:
            # the smallest beta these scalings certify: top eigenvalue of the pencil (Amat, R)
            Li = np.linalg.inv(np.linalg.cholesky(herm(R)))
            bp = np.sqrt(max(np.linalg.eigvalsh(herm(Li @ Amat @ Li.conj().T)).max(), 0.0))
            excess = max(excess, bp / b - 1 if b > 0 else (np.inf if bp > 0 else 0.0))
    if not struct_ok:
        fails.append("D or G is not in the scaling set of the structure")
    if not mineig > 0:
        fails.append("D is not positive definite at some frequency")
    if not margins.max() <= tol:
        i = int(np.argmax(margins))
        fails.append(f"the D-G LMI fails at omega = {omega[i]:.6g} (relative eigenvalue {margins[i]:.3g} > {tol:.1g})")
    if excess > 1e-8:
        fails.append(f"the stored scalings certify only a bound {excess:.3g} (relative) above 'upper'")
    if np.any(lo > up * (1 + 1e-6)):
        fails.append("lower > upper at some frequency")
    out = dict(max_margin=float(margins.max()), pencil_excess=float(excess), min_eig_D=float(mineig),
               structure_ok=bool(struct_ok))
    # the worst perturbation
    Dl, wl = np.asarray(d["Delta_lower"], complex), float(d["omega_lower"])
    il = int(np.argmin(np.abs(omega - wl)))
    if np.any(Dl):
        M = Ms[il]
        nD = np.linalg.norm(Dl, 2)
        smin = np.linalg.svd(np.eye(nz) - M @ Dl, compute_uv=False).min() / (1 + np.linalg.norm(M, 2) * nD)
        mask = np.zeros(Dl.shape, bool)
        ok_delta = True
        for kind, real, ws, zs in blocks:
            mask[ws, zs] = True
            blkD = Dl[ws, zs]
            if kind == "rep":
                if np.abs(blkD - blkD[0, 0] * np.eye(blkD.shape[0])).max() > 1e-12 * nD:
                    ok_delta = False
                if real and np.abs(blkD.imag).max() > 0:
                    ok_delta = False
        if np.abs(Dl[~mask]).max(initial=0) > 0:
            ok_delta = False
        out.update(delta_sigma_min=float(smin), delta_norm_times_lower=float(nD * lo[il]))
        if not ok_delta:
            fails.append("Delta_lower is not in the structure (or complex on a real block)")
        if not smin <= 1e-9:
            fails.append(f"I - M(j omega_lower) Delta_lower is not singular (relative sigma_min {smin:.3g})")
        if abs(nD * lo[il] - 1) > 1e-8 or abs(omega[il] - wl) > 1e-12 * max(1.0, wl):
            fails.append("sigma_max(Delta_lower) != 1 / lower at omega_lower")
        if abs(lo[il] - lo.max()) > 1e-12 * lo.max():
            fails.append("omega_lower is not the peak of the lower bound")
    elif lo.max() > 0:
        fails.append("Delta_lower is zero but the lower bound is positive")
    if all(key in d for key in ("A", "B", "C", "Dss")):
        A, B, C, Dss = (np.asarray(d[key], float) for key in ("A", "B", "C", "Dss"))
        n = A.shape[0]
        mis, worst = 0.0, 0.0
        for i in range(k):
            X = 1j * omega[i] * np.eye(n) - A
            Mi = Dss + (C @ np.linalg.solve(X, B) if n else 0)
            ref = max(np.abs(Ms[i]).max(), 1e-300)
            e = np.abs(Mi - Ms[i]).max() / ref
            # rounding error of either evaluation: eps cond(jwI - A) |C| |B| / |M|
            allowed = 1e-9 + 1e3 * np.finfo(float).eps * (np.linalg.cond(X) if n else 1.0) * (
                np.linalg.norm(C, 2) * np.linalg.norm(B, 2) / ref if n else 0.0)
            mis, worst = max(mis, e), max(worst, e / allowed)
        out["M_mismatch"] = float(mis)
        if worst > 1:
            fails.append(f"stored M differs from C (j w I - A)^-1 B + D beyond rounding (relative {mis:.3g})")
    out["failures"] = fails
    out["ok"] = not fails
    return out


def check_certificate_file(path, *, tol: float | None = None) -> dict:
    """Check a certificate file written by :func:`write_certificate` with numpy alone.

    At every stored frequency: ``D`` positive definite and in the commutant,
    ``G`` Hermitian on the real blocks and zero elsewhere, and the largest
    eigenvalue of ``M^H D_L M + j(G M - M^H G^H) - upper^2 D_R`` at most ``tol``
    (default: the file's ``cert_tol``) relative to its scale; at
    ``omega_lower``: ``Delta_lower`` in the structure (real on real blocks),
    ``det(I - M Delta_lower) = 0`` to rounding and ``sigma_max(Delta_lower) =
    1 / lower``; ``M = C (j w I - A)^-1 B + Dss`` when the system is stored.
    The checking code (``_certificate_report``) uses only numpy.

    Returns
    -------
    dict
        The report (``max_margin``, ``min_eig_D``, ``delta_sigma_min``, ...).

    Raises
    ------
    VerificationError
        Listing every failed check.
    """
    d = read_certificate(path)
    tol = float(d.get("cert_tol", _DEFAULT.cert_tol)) if tol is None else float(tol)
    rep = _certificate_report(d, tol)
    if not rep["ok"]:
        raise VerificationError(f"check_certificate_file({path}): " + "; ".join(rep["failures"]))
    return rep


def mixed_robust_stability_performance(N, omega, uncertainty: BlockStructure, n_perf_w: int, n_perf_z: int, *,
                                       options: MixedMuOptions | None = None):
    """Mixed-mu robust stability and robust performance of a closed loop in one call.

    ``N`` has inputs ``[w_Delta, w_perf]`` and outputs ``[z_Delta, z_perf]``
    (``uncertainty.n_w`` / ``uncertainty.n_z`` uncertainty channels first).
    RS: mixed mu of ``N11`` for ``uncertainty``; RP: mixed mu of ``N`` for
    ``uncertainty`` plus a full complex ``n_perf_w x n_perf_z`` performance
    block (main loop theorem; the performance block is complex whatever the
    uncertainty).

    Returns
    -------
    (MixedMuFrequencyResponse, MixedMuFrequencyResponse)
        Robust stability, robust performance.
    """
    N, N11, rp_blocks = robust_stability_channels(N, uncertainty, n_perf_w, n_perf_z)
    rs = mixed_mu_frequency_response(N11, omega, uncertainty, options=options)
    rp = mixed_mu_frequency_response(N, omega, rp_blocks, options=options)
    return rs, rp
