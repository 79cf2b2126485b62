"""The LMI layer: building blocks, one way to solve an SDP, and numpy certificates.

Every LMI kernel of the package (H-infinity synthesis, polytopic and LFT gain
scheduling, quadratic stability, the mu upper bound) builds its semidefinite
programs with cvxpy and solves them through :func:`solve_sdp` under a
:class:`SolverPolicy` (solver, options, fallback solvers, retry option sets).
No solver status is trusted: a point counts only after its LMIs have been
evaluated in numpy (:func:`max_eig`, :func:`min_eig`, :func:`certify`).

This module sits at the bottom of the package: it imports numpy, scipy and
cvxpy only.

Public API
----------
``sym``, ``blkdiag``, ``null_space``, ``explicit_projection_solution``,
``ruiz_symmetric_scaling`` (building blocks); ``SolverPolicy``,
``SolveRecord``, ``run_solver``, ``solve_sdp``, ``DEFAULT_SOLVER_OPTIONS``
(solving); ``max_eig``, ``min_eig``, ``certify`` (certificates).
"""
from __future__ import annotations

import time
import warnings
from dataclasses import dataclass, field, replace
from types import MappingProxyType
from typing import Mapping

import numpy as np
import scipy.linalg as sla
import cvxpy as cp

__all__ = [
    "sym", "blkdiag", "null_space", "explicit_projection_solution", "ruiz_symmetric_scaling",
    "DEFAULT_SOLVER_OPTIONS", "USABLE_STATUSES", "SolverPolicy", "SolveRecord", "run_solver", "solve_sdp",
    "max_eig", "min_eig", "certify",
]


# ===================================================================================== building blocks
def sym(M):
    """Symmetric part ``(M + M^T) / 2`` of a numpy array or a cvxpy expression."""
    return 0.5 * (M + M.T)


def blkdiag(*mats):
    """Block-diagonal matrix of numpy arrays and/or cvxpy expressions.

    All numpy: a numpy array (:func:`scipy.linalg.block_diag`); otherwise a
    cvxpy expression (``cvxpy.bmat`` with zero off-diagonal blocks).
    """
    if all(isinstance(m, np.ndarray) for m in mats):
        return sla.block_diag(*mats)
    sizes = [(m.shape[0], m.shape[1]) for m in mats]
    rows = [[Mi if i == j else np.zeros((sizes[i][0], sizes[j][1])) for j in range(len(mats))]
            for i, Mi in enumerate(mats)]
    return cp.bmat(rows)


def null_space(M, rcond: float = 1e-10):
    """Orthonormal basis of the null space of ``M`` (relative rank tolerance ``rcond``).

    An empty ``M`` (no rows) has the whole space as null space: the identity.
    """
    if M.size == 0:
        return np.eye(M.shape[1])
    return sla.null_space(M, rcond=rcond)


def ruiz_symmetric_scaling(M, iters: int = 20):
    """Diagonal ``d > 0`` with ``max_j |d_i M_ij d_j|`` close to 1 for every row (symmetric Ruiz).

    A congruence ``diag(d) M diag(d)`` keeps the inertia of a symmetric ``M``
    and equilibrates its entries before an eigenvalue-sensitive computation.
    """
    d = np.ones(M.shape[0])
    for _ in range(iters):
        r = np.abs(M * d[:, None] * d[None, :]).max(axis=1)
        r = np.where(r > 0, r, 1.0)
        d = d / np.sqrt(r)
        if np.all(np.abs(r - 1) < 1e-3):
            break
    return d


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


# ===================================================================================== solving
#: Options of every solve unless a policy says otherwise.  Clarabel: the faer
#: (supernodal dense-block LDL) linear solver on one thread -- the KKT systems of
#: these small SDPs have dense PSD-cone blocks -- and ``accept_unknown``, so that a
#: solve stopped by "InsufficientProgress" still returns its last iterate, which the
#: numpy certificate then accepts or rejects (benchmarks/hinf_results.md).
DEFAULT_SOLVER_OPTIONS = MappingProxyType({
    "CLARABEL": MappingProxyType(dict(tol_gap_abs=1e-8, tol_gap_rel=1e-8, tol_feas=1e-8, max_iter=100,
                                      direct_solve_method="faer", max_threads=1, accept_unknown=True)),
    "SCS": MappingProxyType(dict(eps=1e-7, max_iters=20000)),
})

#: Statuses after which a solve is not retried with the next solver.
USABLE_STATUSES = (cp.OPTIMAL, cp.OPTIMAL_INACCURATE, cp.INFEASIBLE, cp.INFEASIBLE_INACCURATE)


@dataclass(frozen=True)
class SolverPolicy:
    """How a kernel's SDPs are solved.

    Attributes
    ----------
    solver : str
        cvxpy solver name tried first (``"CLARABEL"``, ``"SCS"``).
    fallbacks : tuple of str
        Solvers tried in turn when ``solver`` raises or ends with a status not
        in ``usable_statuses`` (``solver`` itself is skipped in this list).
    options : mapping or None
        ``{solver: {option: value}}`` passed to ``Problem.solve``; None:
        :data:`DEFAULT_SOLVER_OPTIONS`; ``{}``: cvxpy's defaults.
    retry_options : mapping
        ``{solver: (extra options, ...)}``: when the solver raises (e.g.
        Clarabel's NumericalError), the same solver is tried again with each
        extra option set in turn (on top of ``options``) before moving on.
    usable_statuses : tuple of str
        Statuses that end the search over solvers.
    """

    solver: str = "CLARABEL"
    fallbacks: tuple = ()
    options: Mapping | None = None
    retry_options: Mapping = field(default_factory=dict)
    usable_statuses: tuple = USABLE_STATUSES

    def __post_init__(self):
        if not isinstance(self.solver, str) or not self.solver:
            raise ValueError(f"SolverPolicy: solver must be a cvxpy solver name, got {self.solver!r}")
        object.__setattr__(self, "fallbacks", tuple(s for s in (self.fallbacks or ()) if s))

    @property
    def solvers(self) -> list:
        """``solver`` followed by the fallbacks (without repetition)."""
        return [self.solver] + [s for s in self.fallbacks if s != self.solver]

    def only(self, solver: str | None = None) -> "SolverPolicy":
        """The same policy with one solver (``solver``, default the first) and no fallback."""
        return replace(self, solver=solver or self.solver, fallbacks=())

    def options_for(self, solver: str) -> dict:
        base = DEFAULT_SOLVER_OPTIONS if self.options is None else self.options
        return dict(base.get(solver, {}))

    @classmethod
    def from_config(cls, spec, default: "SolverPolicy | None" = None) -> "SolverPolicy":
        """A policy from a config value: a solver name, or a mapping of the fields above.

        Fields not given keep the values of ``default`` (the kernel's policy).
        """
        default = default or cls()
        if spec is None:
            return default
        if isinstance(spec, str):
            return replace(default, solver=spec)
        if not isinstance(spec, Mapping):
            raise ValueError(f"solver: expected a solver name or a mapping, got {spec!r}")
        unknown = set(spec) - {"solver", "fallbacks", "options"}
        if unknown:
            raise ValueError(f"solver: unknown key(s) {sorted(unknown)}; valid: solver, fallbacks, options")
        kw = dict(spec)
        if "fallbacks" in kw:
            kw["fallbacks"] = tuple(kw["fallbacks"] or ())
        return replace(default, **kw)


@dataclass
class SolveRecord:
    """Outcome of :func:`solve_sdp`.

    Attributes
    ----------
    status : str
        Final cvxpy status, or ``"solver failed"`` if every attempt raised.
    solver : str
        The solver that produced it.
    time : float
        Wall time of that solver's attempts (s).
    error : str or None
        The solver's error message when it raised, else None.
    """

    status: str
    solver: str
    time: float
    error: str | None = None

    @property
    def failed(self) -> bool:
        """The solver raised (no status)."""
        return self.error is not None

    def describe(self) -> str:
        """``"<solver>: <error>"`` or ``"<solver>: status <status>"``."""
        return f"{self.solver}: {self.error}" if self.failed else f"{self.solver}: status {self.status}"


def run_solver(problem, solver: str, options: Mapping | None = None) -> None:
    """One ``problem.solve(solver=solver, **options)``, solver warnings silenced.

    A Clarabel build without the faer linear solver ("Bad settings" naming
    ``direct_solve_method``) is retried with its default linear solver, so older
    wheels still work (only slower).  Solver errors propagate
    (``cvxpy.error.SolverError``).
    """
    opts = dict(options or {})
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        try:
            problem.solve(solver=solver, **opts)
        except Exception as exc:  # clarabel raises a bare Exception for bad settings
            if "direct_solve_method" not in str(exc):
                raise
            opts.pop("direct_solve_method")
            opts.pop("max_threads", None)
            problem.solve(solver=solver, **opts)


def solve_sdp(problem, policy: SolverPolicy | None = None) -> SolveRecord:
    """Solve a cvxpy problem under ``policy``; never raises for a solver failure.

    Each solver of ``policy.solvers`` is tried in turn, each with its option
    sets (``options`` plus, after a solver error, each of ``retry_options``);
    the search stops at the first status in ``policy.usable_statuses``.  The
    returned record says what happened; the caller decides what a failure
    means (no status here is a certificate -- see :func:`certify`).
    """
    policy = policy or SolverPolicy()
    last = None
    for s in policy.solvers:
        t0 = time.perf_counter()
        err = None
        for extra in (policy.retry_options.get(s) or ({},)):
            try:
                run_solver(problem, s, dict(policy.options_for(s), **extra))
                err = None
                break
            except cp.error.SolverError as exc:
                err = exc
        dt = time.perf_counter() - t0
        last = SolveRecord("solver failed", s, dt, str(err)) if err is not None else SolveRecord(problem.status, s, dt)
        if err is None and problem.status in policy.usable_statuses:
            return last
    return last


# ===================================================================================== certificates
def max_eig(M) -> float:
    """Largest eigenvalue of the symmetric part of ``M`` (numpy)."""
    return float(np.linalg.eigvalsh(sym(np.asarray(M))).max())


def min_eig(M) -> float:
    """Smallest eigenvalue of the symmetric part of ``M`` (numpy)."""
    return float(np.linalg.eigvalsh(sym(np.asarray(M))).min())


def certify(negative=(), positive=()) -> tuple[bool, dict]:
    """Check strict LMIs in numpy: every matrix of ``negative`` ``< 0``, every one of ``positive`` ``> 0``.

    Parameters
    ----------
    negative, positive : mapping or sequence of ndarray
        Named (mapping) or numbered (sequence) matrices.

    Returns
    -------
    (bool, dict)
        Whether all hold, and per matrix the eigenvalue that decides it (largest
        of a ``negative`` one, smallest of a ``positive`` one).
    """
    def items(x):
        return x.items() if isinstance(x, Mapping) else enumerate(x)
    worst = {}
    ok = True
    for k, M in items(negative):
        worst[k] = max_eig(M)
        ok = ok and worst[k] < 0
    for k, M in items(positive):
        worst[k] = min_eig(M)
        ok = ok and worst[k] > 0
    return bool(ok), worst
