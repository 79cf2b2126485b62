"""Structured singular value (mu) analysis: bounds, frequency sweeps, worst cases (thesis 3.6, 5.4.2).

Python has no maintained mu toolbox, so the algorithms below are hand-written
(numpy/scipy for the linear algebra and the optimization, cvxpy/Clarabel for
the LMI form of the upper bound).  The conventions follow MATLAB's ``mussv``.

Conventions
-----------
* A constant matrix ``M`` is closed by a block-diagonal perturbation ``Delta``
  through ``w = Delta z``, ``z = M w``; ``Delta`` destabilizes the loop when
  ``det(I - M Delta) = 0`` and

      mu(M) = 1 / min{ sigma_max(Delta) : Delta in the structure, det(I - M Delta) = 0 }.

* Block ``i`` of the structure is ``n_w[i] x n_z[i]`` (rows x columns of
  ``Delta_i``): it maps the ``n_z[i]`` outputs ``z_i`` of ``M`` to its
  ``n_w[i]`` inputs ``w_i``.  ``M`` therefore has ``sum(n_z)`` rows and
  ``sum(n_w)`` columns, ordered as the blocks.  For a system ``N(s)``
  (a :class:`control.StateSpace`), the inputs are ``[w_1, ..., w_k]`` and the
  outputs ``[z_1, ..., z_k]`` in block order.
* Block kinds: a complex **full** block (e.g. a 2x2 unmodelled-dynamics
  ``Delta`` or the fictitious performance block) or a **repeated** complex
  scalar ``delta I_r``.  Real parametric blocks are *accepted but treated as
  complex* (what the thesis did with the mu-Toolbox, section 5.4.2): the
  returned upper bound is the complex-mu upper bound, which is still a valid
  (conservative) upper bound of the mixed real/complex mu; the returned lower
  bound is a *complex*-mu lower bound and is **not** a lower bound of the
  mixed mu.

Upper bound (thesis 3.6.1, ``mu(N) <= min_D sigma_max(D N D^-1)``)
-----------------------------------------------------------------
The scalings commute with the structure: ``d_i I`` for a full block (acting as
``d_i I_{n_z}`` on the left and ``d_i I_{n_w}`` on the right) and a full
Hermitian positive definite ``D_i`` for a repeated scalar block.  Computed in
three stages; every returned bound is ``sigma_max(D_L M D_R^-1)`` *evaluated*
at the returned ``D`` (so it is a valid upper bound whatever the optimizer did):

1. Osborne balancing of the block Frobenius norms (scalar ``d_i``), the
   classical starting point;
2. quasi-Newton (BFGS) minimization of ``log sigma_max`` over ``log d_i``
   with the analytic gradient ``||u_i||^2 - ||v_i||^2`` (``u, v`` the top
   singular vectors) -- fast, enough for structures of full blocks;
3. LMI polish (always for repeated scalar blocks, and for full blocks when the
   gap to the lower bound exceeds ``gap_rtol``): bisection on ``beta`` of the
   generalized-eigenvalue problem ``M^H X_L M <= beta^2 X_R``, ``X`` in the
   commuting set, solved by cvxpy/Clarabel in the real representation
   ``[[Re, -Im], [Im, Re]]`` of the Hermitian LMI.

The returned scalings are normalized so that the last block's ``d = 1``
(if the last block is a repeated scalar, its ``D`` has unit spectral norm).

Lower bound (power iteration of Packard, Fan & Doyle 1988)
----------------------------------------------------------
The iteration ``a = M b``, ``z = Delta^H w``, ``w = M^H z``, ``b = Delta a``
with ``Delta(a, w)`` the unit-norm structured perturbation aligning ``Delta a``
with ``w`` (full block: ``w_i a_i^H / (||w_i|| ||a_i||)``; repeated scalar:
``delta_i I`` with ``delta_i = a_i^H w_i / |a_i^H w_i|``).  It is started from the
singular vectors of the optimally scaled matrix and from seeded random vectors;
every iterate is *certified* by the eigenvalues of ``M Delta``: the lower
bound is ``max |lambda(M Delta)|`` over the tried ``Delta``, and the returned
critical perturbation ``Delta_c = Delta / lambda`` satisfies
``det(I - M Delta_c) = 0`` with ``sigma_max(Delta_c) = 1 / mu_lower``.

Public API
----------
``Block``, ``BlockStructure`` (structure; ``BlockStructure.from_mussv``),
``mu_bounds`` -> ``MuBounds`` (constant matrix), ``mu_frequency_response`` ->
``MuFrequencyResponse`` (frequency sweep of a state-space system),
``robust_stability_performance`` (RS sub-structure and RP structure in one
call), ``upper_lft_frequency``/``upper_lft_system`` (``F_U`` at one frequency /
with a dynamic ``Delta``), ``worst_case_gain`` -> ``WorstCaseGain`` (the
"wcperf" construction), ``destabilizing_perturbation`` and
``rational_perturbation`` (stable real-rational ``Delta(s)`` interpolating a
constant complex ``Delta`` at one frequency, like the mu-Toolbox's ``dypert``).
"""
from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field
from typing import Sequence

import numpy as np
import scipy.linalg as sla
import scipy.optimize as sopt
import control
import cvxpy as cp

from ..errors import ConfigError
from ..lmi import SolverPolicy, solve_sdp

__all__ = [
    "Block", "BlockStructure", "MuBounds", "mu_bounds", "mu_upper_bound", "mu_lower_bound",
    "MuFrequencyResponse", "mu_frequency_response", "robust_stability_performance",
    "frequency_response_matrices", "scaled_matrix", "upper_lft_frequency", "upper_lft_system",
    "WorstCaseGain", "worst_case_gain", "destabilizing_perturbation", "rational_perturbation",
    "hermitian_basis", "realify", "check_system", "check_frequency_grid", "robust_stability_channels",
]


# ===================================================================================== structure
@dataclass(frozen=True)
class Block:
    """One block of an uncertainty structure.

    Parameters
    ----------
    kind : {"full", "repeated"}
        Complex full block ``Delta_i`` (``n_w x n_z``) or repeated scalar
        ``delta_i I_r`` (``n_w = n_z = r``).
    n_w, n_z : int
        Rows and columns of ``Delta_i``: ``Delta_i`` maps ``n_z`` outputs of
        ``M`` to ``n_w`` inputs of ``M``.
    real : bool
        The block is a real parameter (only meaningful for ``kind="repeated"``).
        Real blocks are treated as complex (see the module docstring).
    name : str
        Optional label (e.g. ``"performance"``).
    """

    kind: str
    n_w: int
    n_z: int
    real: bool = False
    name: str = ""

    def __post_init__(self):
        if self.kind not in ("full", "repeated"):
            raise ConfigError(f"Block: kind must be 'full' or 'repeated', got {self.kind!r}")
        for v in (self.n_w, self.n_z):
            if int(v) != v or v < 1:
                raise ConfigError(f"Block: sizes must be positive integers, got n_w={self.n_w}, "
                                  f"n_z={self.n_z}")
        object.__setattr__(self, "n_w", int(self.n_w))
        object.__setattr__(self, "n_z", int(self.n_z))
        if self.kind == "repeated" and self.n_w != self.n_z:
            raise ConfigError(f"Block: a repeated scalar block delta I_r is square, got "
                              f"{self.n_w} x {self.n_z}")
        if self.real and self.kind == "full":
            raise ConfigError("Block: a real block must be a (repeated) scalar; real full blocks "
                              "are not a standard mu structure")

    @property
    def size(self) -> int:
        """``r`` of a repeated block; ``n_w`` for a full block."""
        return self.n_w

    @property
    def n_scaling_states(self) -> int:
        """Number of copies of a scalar D-scale ``d_i(s)`` in ``D_L`` and ``D_R^-1`` (``n_z + n_w``)."""
        return self.n_w + self.n_z


class BlockStructure:
    """Ordered block-diagonal uncertainty structure ``Delta = diag(Delta_1, ..., Delta_k)``.

    Parameters
    ----------
    blocks : sequence of Block

    Examples
    --------
    Two repeated real parameters ``delta_1 I_2, delta_2 I_2`` (treated as complex),
    a 2x2 unmodelled-dynamics block and a 2x4 performance block::

        BlockStructure([Block("repeated", 2, 2, real=True), Block("repeated", 2, 2, real=True),
                        Block("full", 2, 2), Block("full", 2, 4, name="performance")])
        BlockStructure.from_mussv([[-2, 0], [-2, 0], [2, 2], [2, 4]])   # the same
    """

    def __init__(self, blocks: Sequence[Block]):
        blocks = tuple(blocks)
        if not blocks:
            raise ConfigError("BlockStructure: at least one block is needed")
        for b in blocks:
            if not isinstance(b, Block):
                raise ConfigError(f"BlockStructure: expected Block instances, got {type(b).__name__}")
        self.blocks = blocks
        nz = np.array([b.n_z for b in blocks])
        nw = np.array([b.n_w for b in blocks])
        self._z_off = np.concatenate([[0], np.cumsum(nz)])
        self._w_off = np.concatenate([[0], np.cumsum(nw)])

    # ---------------------------------------------------------------- constructors
    @classmethod
    def from_mussv(cls, blk) -> "BlockStructure":
        """Structure from a MATLAB ``mussv`` block matrix (one row per block).

        ``[m n]`` (``n > 0``): complex full ``m x n`` block; ``[r 0]``: complex
        repeated scalar ``delta I_r``; ``[-r 0]``: real repeated scalar
        (treated as complex).  ``[1 1]`` and ``[1 0]`` describe the same
        complex scalar.
        """
        arr = np.atleast_2d(np.asarray(blk))
        if arr.ndim != 2 or arr.shape[1] != 2:
            raise ConfigError(f"BlockStructure.from_mussv: expected a k x 2 array, got shape {arr.shape}")
        blocks = []
        for m, n in arr:
            if int(m) != m or int(n) != n:
                raise ConfigError(f"BlockStructure.from_mussv: non-integer row [{m}, {n}]")
            m, n = int(m), int(n)
            if n == 0 and m != 0:
                blocks.append(Block("repeated", abs(m), abs(m), real=m < 0))
            elif m > 0 and n > 0:
                blocks.append(Block("full", m, n))
            else:
                raise ConfigError(f"BlockStructure.from_mussv: invalid row [{m}, {n}] (use [m n] with "
                                  "m, n > 0 for full blocks, [r 0] / [-r 0] for repeated scalars)")
        return cls(blocks)

    @classmethod
    def full(cls, n_w: int, n_z: int | None = None) -> "BlockStructure":
        """A single complex full block (``mu = sigma_max``)."""
        return cls([Block("full", n_w, n_w if n_z is None else n_z)])

    def append(self, block: Block) -> "BlockStructure":
        """New structure with ``block`` added at the end (e.g. a performance block)."""
        return BlockStructure(self.blocks + (block,))

    def with_performance_block(self, n_w: int, n_z: int) -> "BlockStructure":
        """Robust-performance structure: a fictitious full ``n_w x n_z`` block appended
        (``n_w`` = number of exogenous inputs, ``n_z`` = number of performance outputs)."""
        return self.append(Block("full", n_w, n_z, name="performance"))

    def independent_scalars(self) -> "BlockStructure":
        """Each repeated scalar ``delta I_r`` replaced by ``r`` independent 1x1 complex blocks.

        The thesis approximation of section 3.6.1 ("considering them as
        uncorrelated"): its D-set (diagonal) is a subset of the full Hermitian
        D-set of ``delta I_r``, so its mu upper bound is a valid, more
        conservative, upper bound for the original structure.
        """
        out = []
        for b in self.blocks:
            if b.kind == "repeated" and b.n_w > 1:
                out += [Block("full", 1, 1, name=b.name) for _ in range(b.n_w)]
            elif b.kind == "repeated":
                out.append(Block("full", 1, 1, name=b.name))
            else:
                out.append(b)
        return BlockStructure(out)

    # ---------------------------------------------------------------- sizes
    def __len__(self):
        return len(self.blocks)

    def __iter__(self):
        return iter(self.blocks)

    def __getitem__(self, i):
        return self.blocks[i]

    def __repr__(self):
        txt = ", ".join(f"{b.kind}{'(real)' if b.real else ''} {b.n_w}x{b.n_z}" for b in self.blocks)
        return f"BlockStructure([{txt}])"

    def __eq__(self, other):
        return isinstance(other, BlockStructure) and self.blocks == other.blocks

    @property
    def n_z(self) -> int:
        """Rows of ``M`` (``sum n_z``, the inputs of ``Delta``)."""
        return int(self._z_off[-1])

    @property
    def n_w(self) -> int:
        """Columns of ``M`` (``sum n_w``, the outputs of ``Delta``)."""
        return int(self._w_off[-1])

    @property
    def all_full(self) -> bool:
        return all(b.kind == "full" for b in self.blocks)

    @property
    def has_real(self) -> bool:
        return any(b.real for b in self.blocks)

    def z_slice(self, i) -> slice:
        return slice(int(self._z_off[i]), int(self._z_off[i + 1]))

    def w_slice(self, i) -> slice:
        return slice(int(self._w_off[i]), int(self._w_off[i + 1]))

    def check_matrix(self, M, what="M"):
        M = np.asarray(M)
        if M.ndim != 2 or M.shape != (self.n_z, self.n_w):
            raise ConfigError(f"{what} must be {self.n_z} x {self.n_w} (sum of block columns x sum of "
                              f"block rows) for {self!r}, got shape {M.shape}")
        if not np.all(np.isfinite(M)):
            raise ConfigError(f"{what} has non-finite entries")
        return M.astype(complex)

    # ---------------------------------------------------------------- scalings
    def scaling_matrices(self, dscales):
        """``(D_L, D_R)`` from per-block scalings (float ``d_i`` for full blocks, matrix ``D_i`` for
        repeated blocks): ``D_L = diag(d_i I_{n_z})``, ``D_R = diag(d_i I_{n_w})``."""
        DL = np.zeros((self.n_z, self.n_z), complex)
        DR = np.zeros((self.n_w, self.n_w), complex)
        for i, (b, d) in enumerate(zip(self.blocks, dscales)):
            zs, ws = self.z_slice(i), self.w_slice(i)
            if b.kind == "full":
                DL[zs, zs] = float(np.real(d)) * np.eye(b.n_z)
                DR[ws, ws] = float(np.real(d)) * np.eye(b.n_w)
            else:
                Dm = np.atleast_2d(np.asarray(d, complex))
                DL[zs, zs] = Dm
                DR[ws, ws] = Dm
        return DL, DR

    def block_diagonal(self, deltas):
        """Assemble ``Delta = diag(Delta_i)`` (``n_w x n_z``) from per-block matrices/scalars."""
        D = np.zeros((self.n_w, self.n_z), complex)
        for i, (b, d) in enumerate(zip(self.blocks, deltas)):
            ws, zs = self.w_slice(i), self.z_slice(i)
            if b.kind == "full":
                D[ws, zs] = np.asarray(d, complex).reshape(b.n_w, b.n_z)
            else:
                D[ws, zs] = complex(np.asarray(d).ravel()[0]) * np.eye(b.n_w)
        return D

    def is_in_structure(self, Delta, tol=1e-9) -> bool:
        """True when ``Delta`` (``n_w x n_z``) is block diagonal with the right repeated scalars."""
        Delta = np.asarray(Delta, complex)
        if Delta.shape != (self.n_w, self.n_z):
            return False
        scale = max(1.0, np.abs(Delta).max())
        mask = np.zeros(Delta.shape, bool)
        for i, b in enumerate(self.blocks):
            ws, zs = self.w_slice(i), self.z_slice(i)
            mask[ws, zs] = True
            if b.kind == "repeated":
                blk = Delta[ws, zs]
                if np.abs(blk - blk[0, 0] * np.eye(b.n_w)).max() > tol * scale:
                    return False
        return bool(np.abs(Delta[~mask]).max(initial=0.0) <= tol * scale)


# ===================================================================================== results
@dataclass
class MuBounds:
    """Bounds of ``mu(M)`` for one constant matrix.

    Attributes
    ----------
    upper : float
        ``sigma_max(D_L M D_R^-1)`` at the returned scalings (a valid upper bound).
    lower : float
        ``max |lambda(M Delta)|`` over the certified unit-norm structured ``Delta``.
    dscales : list
        Per block: float ``d_i`` (full blocks) or Hermitian positive definite
        ``D_i`` (repeated blocks); last block normalized to 1.
    D_left, D_right : ndarray
        ``D_L = diag(d_i I_{n_z})`` and ``D_R = diag(d_i I_{n_w})``.
    perturbation : ndarray or None
        Critical ``Delta_c`` (``n_w x n_z``) in the structure with
        ``det(I - M Delta_c) = 0`` and ``sigma_max(Delta_c) = 1 / lower``
        (None when ``lower == 0``).
    info : dict
        ``method`` (stages used), ``bfgs_iterations``, ``lmi_solves``, ...
    """

    upper: float
    lower: float
    dscales: list
    D_left: np.ndarray
    D_right: np.ndarray
    perturbation: np.ndarray | None
    info: dict = field(default_factory=dict)


# ===================================================================================== upper bound
def _sv_top(A):
    U, s, Vh = np.linalg.svd(A)
    return s[0], U[:, 0], Vh[0].conj()


def _expand(bs, logd):
    """Diagonal of D_L and D_R for scalar scalings exp(logd) (one per block)."""
    dl = np.concatenate([np.full(b.n_z, np.exp(x)) for b, x in zip(bs.blocks, logd)])
    dr = np.concatenate([np.full(b.n_w, np.exp(x)) for b, x in zip(bs.blocks, logd)])
    return dl, dr


def _osborne(M, bs, sweeps=30):
    """Osborne balancing: scalar d_i minimizing ||D_L M D_R^-1||_F (block-coordinate exact steps)."""
    k = len(bs)
    B = np.array([[np.linalg.norm(M[bs.z_slice(i), bs.w_slice(j)]) for j in range(k)] for i in range(k)])
    d = np.ones(k)
    for _ in range(sweeps):
        changed = 0.0
        for i in range(k - 1):                      # the last block stays at d = 1
            # ||.||_F^2 = sum_j (d_i/d_j B_ij)^2 + sum_j (d_j/d_i B_ji)^2 + const, j != i
            r = sum((B[i, j] / d[j]) ** 2 for j in range(k) if j != i)
            c = sum((d[j] * B[j, i]) ** 2 for j in range(k) if j != i)
            if r > 0 and c > 0:
                new = (c / r) ** 0.25
                changed = max(changed, abs(np.log(new / d[i])))
                d[i] = new
        if changed < 1e-6:
            break
    return np.log(np.clip(d, 1e-12, 1e12))


def _upper_scalar(M, bs, logd0=None, maxiter=200):
    """Minimize log sigma_max(D_L M D_R^-1) over log d (last block fixed at 0) by BFGS.

    Returns (upper, logd, nit).  The function is convex in log d but not smooth
    where the top singular value is multiple; BFGS is used as the practical
    nonsmooth method (Lewis & Overton) and the best point seen is kept.
    """
    k = len(bs)
    best = [np.inf, None]
    zidx = np.repeat(np.arange(k), [b.n_z for b in bs.blocks])     # block of each row / column of M
    widx = np.repeat(np.arange(k), [b.n_w for b in bs.blocks])

    def f(x):
        logd = np.append(x, 0.0)
        d = np.exp(logd)
        A = (d[zidx, None] / d[None, widx]) * M
        U, sv, Vh = np.linalg.svd(A)
        s = sv[0]
        if s < best[0]:
            best[0], best[1] = s, logd.copy()
        if s <= 0:
            return -np.inf, np.zeros(k - 1)
        g = (np.bincount(zidx, np.abs(U[:, 0]) ** 2, minlength=k)
             - np.bincount(widx, np.abs(Vh[0]) ** 2, minlength=k))[:k - 1]
        return np.log(s), g

    if logd0 is None:
        logd0 = np.zeros(k)
    logd0 = np.asarray(logd0, float) - float(logd0[-1])
    f(logd0[:-1])
    if k == 1:
        return best[0], best[1], 0
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = sopt.minimize(f, logd0[:-1], jac=True, method="BFGS",
                            options=dict(maxiter=maxiter, gtol=1e-9))
    return best[0], best[1], int(res.nit)


def _refine_general(M, bs, dscales, maxiter=300):
    """Local BFGS polish of ``sigma_max(D_L M D_R^-1)`` over general invertible block scalings.

    Variables: ``log d_i`` for full blocks, the real and imaginary parts of a
    general invertible ``D_i`` for repeated blocks (any invertible ``D_i``
    commutes with ``delta I``; only ``D_i^H D_i`` matters).  Gradient: with
    ``u, v`` the top singular vectors of ``A = D_L M D_R^-1``,
    ``d sigma = sigma Re tr(dD_i D_i^-1 (u_i u_i^H - v_i v_i^H))``.  Used after
    the LMI bisection, whose interior-point solutions are accurate only to the
    solver tolerance on ill-conditioned scalings.  Returns ``(upper, dscales)``.
    """
    k = len(bs)
    zsl = [bs.z_slice(i) for i in range(k)]
    wsl = [bs.w_slice(i) for i in range(k)]
    layout, x0 = [], []
    for b, d in zip(bs.blocks, dscales):
        if b.kind == "full":
            layout.append(("full", len(x0), 1)); x0.append(np.log(float(np.real(d))))
        else:
            Dm = np.atleast_2d(np.asarray(d, complex))
            r = b.n_w
            layout.append(("rep", len(x0), r)); x0 += list(Dm.real.ravel()) + list(Dm.imag.ravel())
    x0 = np.asarray(x0, float)
    best = [np.inf, None]

    def unpack(x):
        out = []
        for kind, o, r in layout:
            if kind == "full":
                out.append(float(np.exp(x[o])))
            else:
                out.append((x[o:o + r * r] + 1j * x[o + r * r:o + 2 * r * r]).reshape(r, r))
        return out

    def f(x):
        ds = unpack(x)
        try:
            DL, DR = bs.scaling_matrices(ds)
            A = DL @ M @ np.linalg.inv(DR)
        except np.linalg.LinAlgError:
            return np.inf, np.zeros_like(x)
        s, u, v = _sv_top(A)
        if not np.isfinite(s):
            return np.inf, np.zeros_like(x)
        if s < best[0]:
            best[0], best[1] = s, ds
        g = np.zeros_like(x)
        for i, (kind, o, r) in enumerate(layout):
            ui, vi = u[zsl[i]], v[wsl[i]]
            if kind == "full":
                g[o] = np.sum(np.abs(ui) ** 2) - np.sum(np.abs(vi) ** 2)
            else:
                C = np.linalg.solve(ds[i], np.outer(ui, ui.conj()) - np.outer(vi, vi.conj()))
                g[o:o + r * r] = C.T.real.ravel()
                g[o + r * r:o + 2 * r * r] = -C.T.imag.ravel()
        return np.log(s), g

    f(x0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sopt.minimize(f, x0, jac=True, method="BFGS", options=dict(maxiter=maxiter, gtol=1e-10))
    return best[0], best[1]


def hermitian_basis(r):
    """Real basis of the r x r Hermitian matrices (r^2 elements)."""
    out = []
    for i in range(r):
        E = np.zeros((r, r), complex); E[i, i] = 1; out.append(E)
    for i in range(r):
        for j in range(i + 1, r):
            E = np.zeros((r, r), complex); E[i, j] = E[j, i] = 1; out.append(E)
            F = np.zeros((r, r), complex); F[i, j] = 1j; F[j, i] = -1j; out.append(F)
    return out


def realify(H):
    """Real symmetric representation [[Re, -Im], [Im, Re]] of a complex matrix."""
    return np.block([[H.real, -H.imag], [H.imag, H.real]])


class _UpperLmi:
    """GEVP ``M^H X_L M <= beta^2 X_R``, ``I <= X_R <= cap I``, X in the commuting set (cvxpy).

    For fixed ``beta`` (a parameter: compiled once) it solves
    ``min t  s.t.  M^H X_L M - beta^2 X_R <= t I``; the returned ``X`` gives the
    candidate scaling ``D = X^(1/2)``, whose ``sigma_max(D_L M D_R^-1)`` is
    evaluated in numpy (the solver status is not trusted).
    """

    def __init__(self, M, bs, cap=1e6):
        self.bs = bs
        basis_L, basis_R, self.owner = [], [], []
        for i, b in enumerate(bs.blocks):
            zs, ws = bs.z_slice(i), bs.w_slice(i)
            hs = [np.eye(1, dtype=complex)] if b.kind == "full" else hermitian_basis(b.n_w)
            for H in hs:
                BL = np.zeros((bs.n_z, bs.n_z), complex)
                BR = np.zeros((bs.n_w, bs.n_w), complex)
                if b.kind == "full":
                    BL[zs, zs] = np.eye(b.n_z); BR[ws, ws] = np.eye(b.n_w)
                else:
                    BL[zs, zs] = H; BR[ws, ws] = H
                basis_L.append(BL); basis_R.append(BR); self.owner.append((i, H))
        self.basis_R = basis_R
        nv = len(basis_L)
        Fm = np.array([realify(M.conj().T @ BL @ M) for BL in basis_L])   # (nv, 2m, 2m)
        Fr = np.array([realify(BR) for BR in basis_R])
        self.y = cp.Variable(nv)
        self.t = cp.Variable()
        self.beta2 = cp.Parameter(nonneg=True, value=1.0)
        n2 = Fm.shape[1]
        lhs = cp.reshape(self.y @ Fm.reshape(nv, -1), (n2, n2), order="C")
        XR = cp.reshape(self.y @ Fr.reshape(nv, -1), (n2, n2), order="C")
        lmi = lhs - self.beta2 * XR
        I = np.eye(n2)
        self.prob = cp.Problem(cp.Minimize(self.t), [
            0.5 * (lmi + lmi.T) << self.t * I,
            0.5 * (XR + XR.T) >> I, 0.5 * (XR + XR.T) << cap * I])

    def solve(self, beta):
        self.beta2.value = float(beta) ** 2
        if solve_sdp(self.prob, SolverPolicy("CLARABEL")).failed:
            return None
        if self.y.value is None:
            return None
        y = np.asarray(self.y.value)
        # per-block Hermitian X_i, then D_i = X_i^(1/2)
        X = {}
        for (i, H), yi in zip(self.owner, y):
            X[i] = X.get(i, 0) + yi * H
        dscales = []
        for i, b in enumerate(self.bs.blocks):
            Xi = np.atleast_2d(X[i])
            Xi = 0.5 * (Xi + Xi.conj().T)
            lam, V = np.linalg.eigh(Xi)
            if lam.min() <= 0:
                return None
            Di = (V * np.sqrt(lam)) @ V.conj().T
            dscales.append(float(np.sqrt(lam[0])) if b.kind == "full" else Di)
        return dscales


def _normalize_dscales(bs, dscales):
    """Hermitian positive definite D_i (polar factor (D_i^H D_i)^(1/2): the unitary factor
    cancels in sigma_max), then the last block scaled to 1."""
    out = []
    for b, d in zip(bs.blocks, dscales):
        if b.kind == "full":
            out.append(abs(float(np.real(d))))
        else:
            Dm = np.atleast_2d(np.asarray(d, complex))
            lam, V = np.linalg.eigh(Dm.conj().T @ Dm)
            out.append((V * np.sqrt(np.clip(lam, 0, None))) @ V.conj().T)
    dscales = out
    last = dscales[-1]
    c = float(last) if np.isscalar(last) or np.ndim(last) == 0 else float(np.linalg.norm(last, 2))
    return [d / c for d in dscales]


def scaled_matrix(M, bs, dscales):
    """``D_L M D_R^-1`` for per-block scalings ``dscales``."""
    DL, DR = bs.scaling_matrices(dscales)
    return DL @ np.asarray(M, complex) @ np.linalg.inv(DR)


def mu_upper_bound(M, blocks: BlockStructure, *, logd0=None, lmi: bool | None = None,
                   lmi_rtol: float = 1e-4, lower: float = 0.0, lmi_cap: float = 1e6):
    """Upper bound ``min_D sigma_max(D_L M D_R^-1)`` and its scalings.

    Parameters
    ----------
    M : array_like
        ``blocks.n_z x blocks.n_w`` complex matrix.
    blocks : BlockStructure
    logd0 : array_like, optional
        Initial ``log d_i`` (one per block), e.g. from a neighbouring frequency;
        default Osborne balancing.
    lmi : bool, optional
        Polish with the LMI bisection.  Default: only if a repeated block is
        present (scalar ``d`` cannot be optimal there).
    lmi_rtol : float
        Relative width at which the bisection on ``beta`` stops.
    lower : float
        A known lower bound of mu (bisection bracket).
    lmi_cap : float
        Condition-number cap of ``X`` in the LMI (``I <= X_R <= cap I``).

    Returns
    -------
    upper : float
    dscales : list
        Per block float ``d_i`` or matrix ``D_i``, last block normalized to 1.
    info : dict
    """
    M = blocks.check_matrix(M)
    info = {"method": []}
    if logd0 is None:
        logd0 = _osborne(M, blocks)
        info["method"].append("osborne")
    ub, logd, nit = _upper_scalar(M, blocks, logd0)
    info["method"].append("bfgs")
    info["bfgs_iterations"] = nit
    dscales = [float(np.exp(x)) if b.kind == "full" else float(np.exp(x)) * np.eye(b.n_w, dtype=complex)
               for b, x in zip(blocks.blocks, logd)]
    info["logd"] = logd
    if lmi is None:
        lmi = not blocks.all_full
    info["lmi_solves"] = 0
    if lmi and ub > 0 and ub - lower > lmi_rtol * ub:
        prob = _UpperLmi(M, blocks, cap=lmi_cap)
        lo, hi = max(lower, 0.0), ub
        info["method"].append("lmi")
        for _ in range(60):
            if hi - lo <= lmi_rtol * hi:
                break
            beta = 0.5 * (lo + hi) if lo > 0.5 * hi else np.sqrt(max(lo, 1e-3 * hi) * hi)
            cand = prob.solve(beta)
            info["lmi_solves"] += 1
            val = np.inf
            if cand is not None:
                val = float(np.linalg.norm(scaled_matrix(M, blocks, cand), 2))
            if val < hi:
                hi = val
                dscales = cand
                ub = val
            if val > beta * (1 + 1e-7):
                lo = beta
    if lmi and not blocks.all_full and ub > 0:
        ub_r, ds_r = _refine_general(M, blocks, dscales)
        info["method"].append("refine")
        if ub_r < ub:
            ub, dscales = ub_r, ds_r
    dscales = _normalize_dscales(blocks, dscales)
    ub_eval = float(np.linalg.norm(scaled_matrix(M, blocks, dscales), 2))
    return ub_eval, dscales, info


# ===================================================================================== lower bound
def _align_layout(bs):
    """Per block ``(full?, z slice, w slice, identity)`` for :func:`_delta_align`."""
    return [(b.kind == "full", bs.z_slice(i), bs.w_slice(i), np.eye(b.n_w)) for i, b in enumerate(bs.blocks)]


def _delta_align(bs, a, w, layout=None):
    """Unit structured Delta (n_w x n_z) aligning Delta a with w (blocks with a_i or w_i = 0 -> 0)."""
    D = np.zeros((bs.n_w, bs.n_z), complex)
    vdot, sqrt = np.vdot, math.sqrt           # math.sqrt: correctly rounded, as np.sqrt
    for full, zs, ws, eye in (layout or _align_layout(bs)):
        ai, wi = a[zs], w[ws]
        if full:
            na = sqrt(vdot(ai, ai).real)
            nw = sqrt(vdot(wi, wi).real)
            if na > 0 and nw > 0:
                D[ws, zs] = np.outer(wi / (na * nw), ai.conj())
        else:
            c = vdot(ai, wi)                         # a_i^H w_i
            ac = abs(c)
            D[ws, zs] = (c / ac if ac > 0 else 1.0) * eye
    return D


def _spectral_radii(products):
    """``(rho, lambda)`` of each matrix of ``products`` (largest-magnitude eigenvalue, first one on ties).

    One stacked ``np.linalg.eigvals`` call: numpy runs the same LAPACK routine
    (``zgeev``) on a copy of each matrix, so every value equals the one of a call on that matrix
    alone, bit for bit (``tests/unit/test_mu_speed.py``).
    """
    if not products:
        return []
    lams = np.linalg.eigvals(np.array(products))
    out = []
    for lam in lams:
        i = int(np.argmax(np.abs(lam)))
        out.append((float(abs(lam[i])), lam[i]))
    return out


def mu_lower_bound(M, blocks: BlockStructure, *, starts=None, n_random: int = 4, max_iter: int = 300,
                   tol: float = 1e-10, seed: int = 0, target: float | None = None):
    """Lower bound of mu by the power iteration of Packard, Fan & Doyle (complex blocks).

    Parameters
    ----------
    M : array_like
    blocks : BlockStructure
    starts : list of (b, w), optional
        Initial vectors ``b`` (``n_w``) and ``w`` (``n_w``), e.g. from the upper
        bound's singular vectors (done by :func:`mu_bounds`).
    n_random : int
        Additional seeded random starts.
    max_iter, tol : int, float
        Per start: stop when ``|beta_k - beta_{k-1}| <= tol * beta_k``.
    seed : int
        Seed of the random starts.
    target : float, optional
        A known upper bound: the remaining starts are skipped once the lower
        bound is within ``1e-7`` (relative) of it.

    Returns
    -------
    lower : float
    perturbation : ndarray or None
        ``Delta_c`` with ``det(I - M Delta_c) = 0``, ``sigma_max(Delta_c) = 1/lower``.
    info : dict
    """
    M = blocks.check_matrix(M)
    rng = np.random.default_rng(seed)
    nw = blocks.n_w
    starts = list(starts or [])
    for _ in range(n_random):
        b = rng.standard_normal(nw) + 1j * rng.standard_normal(nw)
        w = rng.standard_normal(nw) + 1j * rng.standard_normal(nw)
        starts.append((b, w))
    if not starts:
        starts.append((np.ones(nw, complex), np.ones(nw, complex)))
    best = (0.0, None, None)
    iters = []
    layout = _align_layout(blocks)
    MH = M.conj().T
    for b, w in starts:
        if target is not None and best[0] >= target * (1 - 1e-7):
            break
        b = np.asarray(b, complex); w = np.asarray(w, complex)
        beta_old = -1.0
        # the iteration does not depend on the eigenvalues: those of all iterates of this start are
        # computed in one stacked call after it (same values, same order of comparison)
        deltas, products = [], []
        for it in range(max_iter):
            a = M @ b
            na = np.sqrt(np.vdot(a, a).real)
            if na == 0:
                break
            a /= na
            Dl = _delta_align(blocks, a, w, layout)
            z = Dl.conj().T @ w                      # z = Delta^H w
            w = MH @ z
            nw_ = np.sqrt(np.vdot(w, w).real)
            if nw_ == 0:
                break
            w /= nw_
            Delta = _delta_align(blocks, a, w, layout)
            b = Delta @ a                            # b = Delta a
            deltas.append(Delta); products.append(M @ Delta)
            beta = na
            if abs(beta - beta_old) <= tol * max(beta, 1e-300):
                break
            beta_old = beta
            nb = np.sqrt(np.vdot(b, b).real)
            if nb == 0:
                break
            b /= nb
        for Delta, (rho, lam) in zip(deltas, _spectral_radii(products)):
            if rho > best[0]:
                best = (rho, Delta, lam)
        iters.append(it + 1)
    lower, Delta, lam = best
    info = {"iterations": iters, "starts": len(starts)}
    if lower <= 0 or Delta is None:
        return 0.0, None, info
    return lower, Delta / lam, info


# ===================================================================================== both
def mu_bounds(M, blocks: BlockStructure, *, logd0=None, lmi: bool | str = "auto", gap_rtol: float = 1e-3,
              lmi_rtol: float = 1e-5, n_random: int = 4, seed: int = 0, max_iter: int = 300) -> MuBounds:
    """Upper and lower bounds of the structured singular value of a constant matrix.

    Parameters
    ----------
    M : array_like
        Complex ``blocks.n_z x blocks.n_w`` matrix.
    blocks : BlockStructure
    logd0 : array_like, optional
        Warm start of the scalar scalings (``log d_i`` per block).
    lmi : {"auto", True, False, "refine"}
        LMI polish of the upper bound: ``"auto"`` (default) for repeated blocks
        always and for full blocks when ``upper - lower > gap_rtol * upper``
        after the fast stages; ``"refine"``: no LMI, but the local BFGS polish
        over general invertible ``D_i`` of the repeated blocks (a valid, usually
        near-optimal bound at a fraction of the cost).
    gap_rtol : float
        Relative gap that triggers the LMI polish in ``"auto"`` mode.
    lmi_rtol : float
        Bisection tolerance of the LMI polish.
    n_random, seed, max_iter
        Random starts, their seed and the iteration cap of the power iteration.

    Returns
    -------
    MuBounds
    """
    return _mu_bounds(M, blocks, None, logd0=logd0, lmi=lmi, gap_rtol=gap_rtol, lmi_rtol=lmi_rtol,
                      n_random=n_random, seed=seed, max_iter=max_iter)


def _mu_bounds(M, blocks, fast, *, logd0=None, lmi="auto", gap_rtol=1e-3, lmi_rtol=1e-5, n_random=4, seed=0,
               max_iter=300):
    """:func:`mu_bounds`; ``fast``: the result of ``mu_upper_bound(M, blocks, logd0=logd0, lmi=False)``
    when the caller has it already (step 1 is then not repeated), else None."""
    bs = blocks
    M = bs.check_matrix(M)
    if not np.any(M):
        k = len(bs)
        ds = [1.0 if b.kind == "full" else np.eye(b.n_w, dtype=complex) for b in bs]
        DL, DR = bs.scaling_matrices(ds)
        return MuBounds(0.0, 0.0, ds, DL, DR, None, {"method": ["zero"]})
    # 1. fast upper bound (Osborne + BFGS on scalar scalings)
    ub, ds, uinfo = mu_upper_bound(M, bs, logd0=logd0, lmi=False) if fast is None else fast

    def starts_from(ds):
        DL, DR = bs.scaling_matrices(ds)
        A = DL @ M @ np.linalg.inv(DR)
        U, s, Vh = np.linalg.svd(A)
        out = []
        for k in range(min(2, len(s))):
            v, u = Vh[k].conj(), U[:, k]
            # A v = s u  ->  M (D_R^-1 v) = s D_L^-1 u ;  u^H A = s v^H -> M^H (D_L^H u) = s D_R^H v
            out.append((np.linalg.solve(DR, v), DR.conj().T @ v))
        return out

    # 2. lower bound started from the scaled singular vectors
    lb, Delta, linfo = mu_lower_bound(M, bs, starts=starts_from(ds), n_random=n_random, seed=seed,
                                      max_iter=max_iter, target=ub)
    # 3. LMI polish (repeated blocks always in "auto" mode; full blocks when the gap is large);
    #    "refine": the local polish over general D_i of the repeated blocks instead of the LMI
    polish = (lmi is True) or (lmi == "auto" and (not bs.all_full or ub - lb > gap_rtol * ub))
    if lmi == "refine" and not bs.all_full and ub > 0:
        ub2, ds2 = _refine_general(M, bs, ds)
        uinfo["method"].append("refine")
        if ub2 < ub:
            ub, ds = ub2, _normalize_dscales(bs, ds2)
        if ub - lb > gap_rtol * ub:         # retry the lower bound from the polished scalings
            lb2, Delta2, _ = mu_lower_bound(M, bs, starts=starts_from(ds), n_random=0, max_iter=max_iter)
            if lb2 > lb:
                lb, Delta = lb2, Delta2
    elif polish:
        ub2, ds2, uinfo2 = mu_upper_bound(M, bs, logd0=uinfo["logd"], lmi=True, lmi_rtol=lmi_rtol, lower=lb)
        if ub2 < ub:
            ub, ds = ub2, ds2
        uinfo["method"].append("lmi")
        uinfo["lmi_solves"] = uinfo2["lmi_solves"]
        if ub - lb > gap_rtol * ub:         # 4. retry the lower bound from the polished scalings
            lb2, Delta2, _ = mu_lower_bound(M, bs, starts=starts_from(ds), n_random=0, max_iter=max_iter)
            if lb2 > lb:
                lb, Delta = lb2, Delta2
    DL, DR = bs.scaling_matrices(ds)
    info = dict(uinfo)
    info["lower_iterations"] = linfo["iterations"]
    return MuBounds(upper=float(ub), lower=float(lb), dscales=ds, D_left=DL, D_right=DR,
                    perturbation=Delta, info=info)


# ===================================================================================== frequency sweep
def frequency_response_matrices(sys, omega) -> np.ndarray:
    """``G(j w)`` for each ``w`` in ``omega`` (array ``(len(omega), p, m)``), via a complex Schur form
    of ``A`` so each frequency costs one triangular solve."""
    A, B, C, D = control.ssdata(sys)
    omega = np.atleast_1d(np.asarray(omega, float))
    n = A.shape[0]
    out = np.empty((omega.size,) + D.shape, complex)
    if n == 0:
        out[:] = D
        return out
    T, Z = sla.schur(A.astype(complex), output="complex")
    Bt, Ct = Z.conj().T @ B, C @ Z
    I = np.eye(n)
    for k, w in enumerate(omega):
        out[k] = D + Ct @ sla.solve_triangular(1j * w * I - T, Bt)
    return out


@dataclass
class MuFrequencyResponse:
    """mu bounds of ``N(j w)`` over a frequency grid.

    Attributes
    ----------
    omega : ndarray
        Frequencies (rad/s).
    upper, lower : ndarray
        Bounds at each frequency.
    dscales : list
        Per frequency, the per-block scalings of the upper bound (last block 1).
    perturbations : list
        Per frequency, the critical constant ``Delta_c`` (or None).
    peak_upper, peak_frequency : float
        Largest upper bound on the grid and its frequency.
    peak_lower : float
        Largest lower bound on the grid (``peak_lower_frequency`` its frequency).
    blocks : BlockStructure
    """

    omega: np.ndarray
    upper: np.ndarray
    lower: np.ndarray
    dscales: list
    perturbations: list
    peak_upper: float
    peak_frequency: float
    peak_lower: float
    peak_lower_frequency: float
    blocks: BlockStructure
    info: dict = field(default_factory=dict)

    def dscale_magnitudes(self) -> np.ndarray:
        """``|d_i(j w)|`` (array ``(len(omega), n_blocks)``) of the scalar-scaled blocks (full blocks;
        NaN for repeated blocks, whose scalings are matrices)."""
        out = np.full((self.omega.size, len(self.blocks)), np.nan)
        for k, ds in enumerate(self.dscales):
            for i, (b, d) in enumerate(zip(self.blocks, ds)):
                if b.kind == "full":
                    out[k, i] = abs(float(d))
        return out


def check_frequency_grid(omega, who: str) -> np.ndarray:
    """``omega`` as a 1-D float array; ConfigError unless non-empty, finite and ``>= 0``."""
    omega = np.atleast_1d(np.asarray(omega, float))
    if omega.size == 0 or np.any(omega < 0) or not np.all(np.isfinite(omega)):
        raise ConfigError(f"{who}: omega must be a non-empty array of finite frequencies >= 0")
    return omega


def check_system(sys, blocks, what="N"):
    """``control.ss(sys)`` after checking that its size fits ``blocks`` (ConfigError otherwise)."""
    if not isinstance(sys, (control.StateSpace, control.TransferFunction)):
        raise ConfigError(f"{what} must be a control.StateSpace (got {type(sys).__name__})")
    sys = control.ss(sys)
    if sys.noutputs != blocks.n_z or sys.ninputs != blocks.n_w:
        raise ConfigError(f"{what} has {sys.noutputs} outputs and {sys.ninputs} inputs, but {blocks!r} "
                          f"needs {blocks.n_z} outputs (z) and {blocks.n_w} inputs (w)")
    return sys


def _logd_of(bs, ds):
    out = []
    for b, d in zip(bs.blocks, ds):
        if b.kind == "full":
            out.append(np.log(max(float(d), 1e-300)))
        else:
            out.append(np.log(max(abs(np.linalg.det(np.atleast_2d(d))) ** (1.0 / b.n_w), 1e-300)))
    return np.asarray(out)


def mu_frequency_response(sys, omega, blocks: BlockStructure, *, warm_start: bool = True,
                          lmi_band: float | None = None, **mu_options) -> MuFrequencyResponse:
    """mu bounds of a system over a frequency grid.

    Parameters
    ----------
    sys : control.StateSpace
        ``N(s)`` with inputs ``[w_1, ..., w_k]`` and outputs ``[z_1, ..., z_k]``
        in block order (e.g. a closed loop ``F_l(P, K)``).  Its stability is not
        checked here (mu is only meaningful for a stable ``N``).
    omega : array_like
        Frequencies (rad/s, >= 0).  The peak is taken on this grid only: a
        sharp peak between grid points is missed.
    blocks : BlockStructure
    warm_start : bool
        Start the scalar scalings at the previous frequency's optimum.
    lmi_band : float, optional
        None: :func:`mu_bounds` with ``mu_options`` at every frequency.  A number
        ``b``: a first sweep with ``lmi="refine"`` (no LMI), then :func:`mu_bounds`
        with ``mu_options`` (LMI polish) only where the first sweep's upper bound
        is within the fraction ``b`` of its peak, so the peak gets the LMI-polished
        bound and the rest of the curve the refined (valid, near-optimal) one.
        Only changes anything for structures with repeated blocks.
    **mu_options
        Passed to :func:`mu_bounds` (``lmi``, ``gap_rtol``, ``n_random``, ...).

    Returns
    -------
    MuFrequencyResponse
    """
    sys = check_system(sys, blocks)
    omega = check_frequency_grid(omega, "mu_frequency_response")
    if lmi_band is not None and not 0 <= lmi_band <= 1:
        raise ConfigError(f"mu_frequency_response: lmi_band must be in [0, 1] or None, got {lmi_band}")
    Ms = frequency_response_matrices(sys, omega)
    up, lo, dsl, pert = [], [], [], []
    logd = None
    first = mu_options if lmi_band is None else dict(mu_options, lmi="refine")
    for M in Ms:
        res = mu_bounds(M, blocks, logd0=logd if warm_start else None, **first)
        up.append(res.upper); lo.append(res.lower); dsl.append(res.dscales); pert.append(res.perturbation)
        if warm_start and res.upper > 0:
            logd = _logd_of(blocks, res.dscales)
    up, lo = np.array(up), np.array(lo)
    n_lmi = 0
    if lmi_band is not None:                 # the bounds of mu_options where they can set the peak
        for k in np.flatnonzero(up >= (1.0 - lmi_band) * up.max()):
            res = mu_bounds(Ms[k], blocks, logd0=_logd_of(blocks, dsl[k]) if up[k] > 0 else None, **mu_options)
            n_lmi += 1
            if res.upper < up[k]:
                up[k], dsl[k] = res.upper, res.dscales
            if res.lower > lo[k]:
                lo[k], pert[k] = res.lower, res.perturbation
    iu, il = int(np.argmax(up)), int(np.argmax(lo))
    return MuFrequencyResponse(omega=omega, upper=up, lower=lo, dscales=dsl, perturbations=pert,
                               peak_upper=float(up[iu]), peak_frequency=float(omega[iu]),
                               peak_lower=float(lo[il]), peak_lower_frequency=float(omega[il]),
                               blocks=blocks, info={"lmi_band_frequencies": n_lmi})


def robust_stability_performance(N, omega, uncertainty: BlockStructure, n_perf_w: int, n_perf_z: int,
                                 **mu_options):
    """Robust stability and robust performance mu of a closed loop in one call.

    ``N`` has inputs ``[w_Delta, w_perf]`` and outputs ``[z_Delta, z_perf]``
    (``uncertainty.n_w`` / ``uncertainty.n_z`` uncertainty channels first).
    Robust stability: mu of ``N11`` (uncertainty channels only) for
    ``uncertainty``; robust performance: mu of ``N`` for ``uncertainty`` plus a
    full ``n_perf_w x n_perf_z`` performance block (main loop theorem:
    ``||F_U(N, Delta)||_inf < 1`` for all ``||Delta||_inf <= 1`` iff the RP mu
    is below 1 at every frequency).

    Returns
    -------
    (MuFrequencyResponse, MuFrequencyResponse)
        Robust stability, robust performance.
    """
    N, N11, rp_blocks = robust_stability_channels(N, uncertainty, n_perf_w, n_perf_z)
    rs = mu_frequency_response(N11, omega, uncertainty, **mu_options)
    rp = mu_frequency_response(N, omega, rp_blocks, **mu_options)
    return rs, rp


def robust_stability_channels(N, uncertainty: BlockStructure, n_perf_w: int, n_perf_z: int):
    """``(N, N11, rp_blocks)``: the checked closed loop, its uncertainty channels ``z_Delta <- w_Delta``
    (robust stability) and the structure with the full performance block (robust performance)."""
    N = control.ss(N)
    rp_blocks = uncertainty.with_performance_block(n_perf_w, n_perf_z)
    check_system(N, rp_blocks)
    N11 = control.ss(N.A, N.B[:, :uncertainty.n_w], N.C[:uncertainty.n_z], N.D[:uncertainty.n_z, :uncertainty.n_w])
    return N, N11, rp_blocks


# ===================================================================================== LFTs
def upper_lft_frequency(M, Delta, n_unc_w: int, n_unc_z: int) -> np.ndarray:
    """``F_U(M, Delta) = M22 + M21 Delta (I - M11 Delta)^-1 M12`` for constant matrices.

    ``M`` is partitioned with the first ``n_unc_z`` rows / ``n_unc_w`` columns
    as the uncertainty channels; ``Delta`` is ``n_unc_w x n_unc_z``.

    Raises
    ------
    ConfigError
        If ``I - M11 Delta`` is singular (the perturbation destabilizes the loop).
    """
    M = np.asarray(M, complex); Delta = np.asarray(Delta, complex)
    M11, M12 = M[:n_unc_z, :n_unc_w], M[:n_unc_z, n_unc_w:]
    M21, M22 = M[n_unc_z:, :n_unc_w], M[n_unc_z:, n_unc_w:]
    F = np.eye(n_unc_z) - M11 @ Delta
    if np.linalg.cond(F) > 1e12:
        raise ConfigError("upper_lft_frequency: I - M11 Delta is singular (Delta is destabilizing)")
    return M22 + M21 @ Delta @ np.linalg.solve(F, M12)


def upper_lft_system(N, Delta, n_unc_w: int, n_unc_z: int) -> control.StateSpace:
    """``F_U(N, Delta)`` for a state-space ``N`` and a dynamic or constant ``Delta`` (``w = Delta z``).

    Positive feedback of the first ``n_unc_z`` outputs of ``N`` through
    ``Delta`` into its first ``n_unc_w`` inputs (the same sign convention as
    ``det(I - M Delta)``); state ``[x_N; x_Delta]``.
    """
    from .verify import closed_loop
    N = control.ss(N)
    p, m = N.noutputs, N.ninputs
    # reorder so the uncertainty channels are last: F_U(N, Delta) = F_l(N_perm, Delta)
    iperm = list(range(n_unc_w, m)) + list(range(n_unc_w))
    operm = list(range(n_unc_z, p)) + list(range(n_unc_z))
    Np = control.ss(N.A, N.B[:, iperm], N.C[operm], N.D[np.ix_(operm, iperm)])
    return closed_loop(Np, Delta, n_unc_z, n_unc_w)


# ===================================================================================== rational perturbations
def _allpass_coeff(c, w0, tol=1e-12):
    """Real first-order all-pass (or constant) interpolating a complex number at s = j w0.

    Returns ``(gain, a)``: the function is ``gain`` if ``a`` is None, else
    ``gain (a - s) / (a + s)`` with ``a > 0``, ``gain`` real, and its value at
    ``j w0`` equals ``c``; ``|.|`` is ``|c|`` at every frequency.
    """
    mag = abs(c)
    if mag == 0:
        return 0.0, None
    phi = np.angle(c)
    if abs(np.sin(phi)) <= tol:
        return float(np.sign(np.cos(phi)) * mag), None
    if w0 <= 0:
        raise ConfigError("rational_perturbation: a complex (non-real) perturbation cannot be "
                          "interpolated by a real-rational function at w = 0; use the critical frequency "
                          "of a nonzero grid point or a real perturbation")
    # (a - j w0)/(a + j w0) has phase -2 atan(w0/a) in (-pi, 0); a sign flip covers (0, pi)
    sign = 1.0
    if phi > 0:
        sign, phi = -1.0, phi - np.pi          # -e^{j(phi - pi)} = e^{j phi}
    theta = -phi / 2.0                          # = atan(w0/a) in (0, pi/2)
    a = w0 / np.tan(theta)
    return float(sign * mag), float(a)


def _scalar_allpass_ss(c, w0):
    g, a = _allpass_coeff(c, w0)
    if a is None:
        return control.ss([], [], [], [[g]])
    # g (a - s)/(a + s) = -g + 2 a g / (s + a)
    return control.ss([[-a]], [[1.0]], [[2 * a * g]], [[-g]])


def rational_perturbation(Delta, omega0: float, blocks: BlockStructure) -> control.StateSpace:
    """Stable real-rational ``Delta(s)`` in the structure with ``Delta(j omega0) = Delta``.

    Each block of the constant complex ``Delta`` is interpolated at
    ``s = j omega0`` like the mu-Toolbox's ``dypert``: a full block is written
    as ``sigma u v^H`` (its top singular triple; the lower-bound perturbations
    are rank one), and every entry of ``u`` and ``conj(v)`` is realized by a
    first-order all-pass ``+-|c| (a - s)/(a + s)`` (or a constant when real),
    so that ``Delta_i(s) = sigma u(s) v(s)^T`` is stable with
    ``||Delta_i||_inf = sigma_max(Delta_i(j omega0)) = sigma``; a repeated
    scalar ``delta I`` becomes ``delta(s) I`` with one all-pass.  Hence
    ``||Delta(s)||_inf = sigma_max(Delta)``.

    Parameters
    ----------
    Delta : array_like
        ``blocks.n_w x blocks.n_z``, in the structure.  Full blocks of rank
        greater than one are replaced by their rank-one part (a warning is issued).
    omega0 : float
        Interpolation frequency (rad/s); 0 only for a real ``Delta``.
    blocks : BlockStructure

    Returns
    -------
    control.StateSpace
        ``n_z`` inputs (``z``) and ``n_w`` outputs (``w``).
    """
    Delta = np.asarray(Delta, complex)
    if not blocks.is_in_structure(Delta, tol=1e-8):
        raise ConfigError(f"rational_perturbation: Delta is not in the structure {blocks!r}")
    if omega0 < 0 or not np.isfinite(omega0):
        raise ConfigError(f"rational_perturbation: omega0 must be finite and >= 0, got {omega0}")
    parts = []
    for i, b in enumerate(blocks.blocks):
        blk = Delta[blocks.w_slice(i), blocks.z_slice(i)]
        if b.kind == "repeated":
            Si = _scalar_allpass_ss(blk[0, 0], omega0)
            parts.append(control.append(*([Si] * b.n_w)) if b.n_w > 1 else Si)
            continue
        U, s, Vh = np.linalg.svd(blk)
        if s[0] == 0:
            parts.append(control.ss([], [], [], np.zeros((b.n_w, b.n_z))))
            continue
        if len(s) > 1 and s[1] > 1e-8 * s[0]:
            warnings.warn("rational_perturbation: a full block has rank > 1; only its rank-one part "
                          "sigma_1 u_1 v_1^H is interpolated", RuntimeWarning)
        u, v = U[:, 0] * s[0], Vh[0]                  # blk ~ u v  (v = row vector = conj of right sv)
        col = control.append(*[_scalar_allpass_ss(c, omega0) for c in u])    # diag(u_k(s))
        row = control.append(*[_scalar_allpass_ss(c, omega0) for c in v])    # diag(v_k(s))
        # Delta_i(s) = [u_1(s); ...] [v_1(s), ...] = diag(u(s)) 1_{n_w} 1_{n_z}^T diag(v(s))
        ones = control.ss([], [], [], np.ones((b.n_w, b.n_z)))
        parts.append(control.series(row, ones, col))
    return control.append(*parts) if len(parts) > 1 else parts[0]


def destabilizing_perturbation(N, omega, blocks: BlockStructure, **mu_options):
    """Smallest destabilizing structured perturbation of a stable ``N`` found on a grid.

    At the frequency of the largest mu *lower* bound, the critical constant
    ``Delta_c`` (``det(I - N(j w) Delta_c) = 0``, size ``1/mu_lower``) is
    realized as a stable real-rational ``Delta(s)`` (:func:`rational_perturbation`),
    so that the loop ``N``-``Delta(s)`` has poles at ``+-j w``.

    Returns
    -------
    dict
        ``size`` (``1/mu_lower``), ``omega``, ``Delta_constant``, ``Delta_system``
        and the :class:`MuFrequencyResponse` (``mu``).
    """
    res = mu_frequency_response(N, omega, blocks, **mu_options)
    k = int(np.argmax(res.lower))
    Dc = res.perturbations[k]
    if Dc is None:
        raise ConfigError("destabilizing_perturbation: mu lower bound is 0 on the whole grid; no "
                          "structured perturbation destabilizes N")
    return dict(size=1.0 / res.lower[k], omega=float(res.omega[k]), Delta_constant=Dc,
                Delta_system=rational_perturbation(Dc, float(res.omega[k]), blocks), mu=res)


# ===================================================================================== worst case
@dataclass
class WorstCaseGain:
    """Worst-case gain ``max ||F_U(N, Delta)||_inf`` over structured ``||Delta||_inf <= alpha``.

    Attributes
    ----------
    alpha : float
        Uncertainty size.
    upper : float
        mu-upper-bound-based bound (the peak over the grid of ``upper_curve``);
        ``inf`` if ``alpha`` times the RS mu upper bound reaches 1.
    lower : float
        Gain actually achieved, ``sigma_max(F_U(N(j w_c), Delta_bad))``, by the
        constant perturbation ``Delta_bad`` of size ``alpha``.
    frequency : float
        Critical frequency ``w_c`` (where ``lower`` is achieved).
    upper_curve, lower_curve : ndarray
        Per-frequency worst-case gain bounds (``lower_curve`` is NaN where it
        was not evaluated).
    omega : ndarray
    Delta_constant : ndarray or None
        ``Delta_bad`` (``n_w x n_z`` of the uncertainty structure), ``sigma_max = alpha``.
    Delta_system : control.StateSpace or None
        Stable real-rational ``Delta_bad(s)`` with ``Delta_bad(j w_c) = Delta_bad``
        and ``||Delta_bad(s)||_inf = alpha`` (:func:`rational_perturbation`).
    """

    alpha: float
    upper: float
    lower: float
    frequency: float
    upper_curve: np.ndarray
    lower_curve: np.ndarray
    omega: np.ndarray
    Delta_constant: np.ndarray | None
    Delta_system: control.StateSpace | None
    info: dict = field(default_factory=dict)


def _wc_scale(M, nz_u, nw_u, alpha, beta):
    """diag(alpha I, I/beta) M: uncertainty of size alpha normalized to 1, gain level beta to 1."""
    S = M.copy()
    S[:nz_u] *= alpha
    S[nz_u:] /= beta
    return S


def _below_one(S, bs, logd, mu_options):
    """Whether the mu upper bound of ``S`` is below 1, and the scalings that show it.

    The fast upper bound (Osborne + BFGS, no lower bound) decides when it is clearly
    below 1 or when the structure is all-full and the bound is clearly above; otherwise
    (near 1, or repeated blocks) :func:`mu_bounds` with ``mu_options`` decides, so the
    verdict is the one of :func:`mu_bounds` wherever its LMI polish could change it.
    """
    fast = mu_upper_bound(S, bs, logd0=logd, lmi=False)
    ub, ds, _ = fast
    gap = float(mu_options.get("gap_rtol", 1e-3))
    if ub < 1.0 or (bs.all_full and mu_options.get("lmi", "auto") is not True and ub > 1.0 / (1.0 - 10 * gap)):
        return ub < 1.0, ds
    r = _mu_bounds(S, bs, fast, logd0=logd, **mu_options)    # its first step is the bound just computed
    return r.upper < 1.0, r.dscales


def worst_case_gain(N, blocks_unc: BlockStructure, alpha: float, omega, *, rtol: float = 1e-4,
                    n_lower: int = 3, curve: bool = True, order_hint=None, **mu_options) -> WorstCaseGain:
    """Worst-case performance of ``F_U(N, Delta)`` for structured ``Delta`` of size at most ``alpha``.

    The "wcperf" construction (thesis 5.4.2): at each frequency the worst-case
    gain is the smallest ``beta`` with

        mu_{Delta_unc, Delta_perf}( diag(alpha I, I/beta) N(j w) ) <= 1,

    ``Delta_perf`` a full block over the performance channels (main loop
    theorem, scaled).  With the mu *upper* bound this gives a guaranteed upper
    bound of the worst-case gain (bisection on ``beta``).  A lower bound is
    obtained constructively at the ``n_lower`` frequencies with the largest
    upper bound: the uncertainty part ``Delta_u`` of the mu lower-bound
    perturbation at ``beta = upper`` (all blocks of unit norm, scaled to
    ``alpha``) is applied and ``sigma_max(F_U(N(j w), alpha Delta_u))`` is
    evaluated directly; this is repeated at ``beta`` = the achieved gain until
    it stops increasing.

    Parameters
    ----------
    N : control.StateSpace
        Stable closed loop, inputs ``[w_Delta, w_perf]``, outputs
        ``[z_Delta, z_perf]`` (uncertainty channels first, ordered as ``blocks_unc``).
    blocks_unc : BlockStructure
        Uncertainty structure (without the performance block).
    alpha : float
        Size of the perturbations (``> 0``).
    omega : array_like
        Frequency grid (rad/s).
    rtol : float
        Relative tolerance of the bisection on ``beta``.
    n_lower : int
        Number of frequencies at which the constructive lower bound is computed.
    curve : bool
        True: bisect at every frequency (``upper_curve`` tight to ``rtol``
        everywhere).  False: only the peak and the ``n_lower`` largest values are
        needed, so a frequency is bisected only if its bound can exceed the
        ``n_lower``-th largest bound found so far (one mu evaluation at that level
        shows it cannot); ``upper_curve`` is then a guaranteed upper bound
        everywhere, tight where ``info["tight"]`` is True.  ``upper``, ``lower``,
        ``frequency`` and ``Delta_system`` are those of ``curve=True`` (up to ``rtol``).
    order_hint : array_like, optional
        Per-frequency values whose descending order is the order in which the
        frequencies are visited with ``curve=False`` (e.g. the robust-performance mu
        or the curve of a nearby ``alpha``); default: the nominal gain.
    **mu_options
        Passed to :func:`mu_bounds`.

    Returns
    -------
    WorstCaseGain
    """
    N = control.ss(N)
    if not (alpha > 0 and np.isfinite(alpha)):
        raise ConfigError(f"worst_case_gain: alpha must be a positive finite number, got {alpha}")
    nz_u, nw_u = blocks_unc.n_z, blocks_unc.n_w
    n_pz, n_pw = N.noutputs - nz_u, N.ninputs - nw_u
    if n_pz < 1 or n_pw < 1:
        raise ConfigError(f"worst_case_gain: N ({N.noutputs} outputs, {N.ninputs} inputs) must have "
                          f"performance channels besides the {nz_u} x {nw_u} uncertainty channels")
    bs = blocks_unc.with_performance_block(n_pw, n_pz)
    omega = np.atleast_1d(np.asarray(omega, float))
    Ms = frequency_response_matrices(N, omega)
    up = np.empty(omega.size)
    tight = np.ones(omega.size, bool)
    nominal = np.array([float(np.linalg.norm(M[nz_u:, nw_u:], 2)) for M in Ms])
    if curve:
        visit = range(omega.size)
    else:
        hint = nominal if order_hint is None else np.asarray(order_hint, float)
        if hint.shape != omega.shape:
            raise ConfigError(f"worst_case_gain: order_hint has shape {hint.shape}, omega {omega.shape}")
        visit = np.argsort(-np.nan_to_num(hint, nan=-np.inf, posinf=np.finfo(float).max), kind="stable")
    done = []                                    # tight values found so far (curve=False)
    logd = None
    for k in visit:
        M = Ms[k]
        # robust stability at level alpha first: otherwise the worst-case gain is unbounded
        if not _below_one(alpha * M[:nz_u, :nw_u], blocks_unc, None, mu_options)[0]:
            up[k] = np.inf
            done.append(np.inf)
            continue
        if not curve and len(done) >= n_lower:
            level = sorted(done)[-n_lower]
            if np.isfinite(level) and level > nominal[k]:
                below, _ = _below_one(_wc_scale(M, nz_u, nw_u, alpha, level), bs, logd, mu_options)
                if below:                        # this frequency's bound is at most the n_lower-th largest
                    up[k], tight[k] = level, False
                    continue
        # bracket: nominal gain <= beta; beta_hi from a doubling search
        lo = nominal[k]
        hi = max(2.0 * lo, 1e-12)
        for _ in range(200):
            if _below_one(_wc_scale(M, nz_u, nw_u, alpha, hi), bs, logd, mu_options)[0]:
                break
            lo, hi = hi, 2 * hi
        else:
            up[k] = np.inf
            done.append(np.inf)
            continue
        while hi - lo > rtol * hi:
            mid = 0.5 * (lo + hi)
            below, ds = _below_one(_wc_scale(M, nz_u, nw_u, alpha, mid), bs, logd, mu_options)
            if below:
                hi = mid
                logd = _logd_of(bs, ds)
            else:
                lo = mid
        up[k] = hi
        done.append(hi)
    low = np.full(omega.size, np.nan)
    best = (-np.inf, None, None)
    finite = np.where(np.isfinite(up) & tight)[0]
    for k in finite[np.argsort(up[finite], kind="stable")[::-1][:n_lower]]:
        M = Ms[k]
        beta, g_best, D_best = up[k], -np.inf, None
        for _ in range(5):
            r = mu_bounds(_wc_scale(M, nz_u, nw_u, alpha, beta), bs, **mu_options)
            if r.perturbation is None:
                break
            Dfull = r.perturbation * r.lower             # unit-norm blocks (sigma_max = 1)
            Du = alpha * Dfull[:nw_u, :nz_u]
            # scale every uncertainty block to exactly alpha (power iteration blocks already have norm 1)
            try:
                g = float(np.linalg.norm(upper_lft_frequency(M, Du, nw_u, nz_u), 2))
            except ConfigError:
                break
            if g <= g_best * (1 + 1e-9):
                break
            g_best, D_best, beta = g, Du, g
        low[k] = g_best
        if g_best > best[0]:
            best = (g_best, D_best, k)
    g_low, D_bad, kb = best
    Dsys = None
    if D_bad is not None:
        Dsys = rational_perturbation(D_bad, float(omega[kb]), blocks_unc)
    iu = int(np.argmax(up))
    return WorstCaseGain(alpha=float(alpha), upper=float(up[iu]), lower=float(g_low) if D_bad is not None else np.nan,
                         frequency=float(omega[kb]) if D_bad is not None else float(omega[iu]),
                         upper_curve=up, lower_curve=low, omega=omega, Delta_constant=D_bad,
                         Delta_system=Dsys, info={"upper_frequency": float(omega[iu]), "tight": tight})
