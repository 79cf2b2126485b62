"""Gridded LPV H-infinity synthesis with parameter-dependent Lyapunov functions.

Wu, Yang, Packard & Becker (1996), "Induced L2-norm control for LPV systems with
bounded parameter variation rates"; Apkarian & Adams (1998), "Advanced
gain-scheduling techniques for uncertain systems".  The thesis names this as
beyond its scope (its references [9, 35, 39]); the formulas below extend its
LMIs (3.5.1)-(3.5.3) by the derivative terms.

Problem
-------
A generalized plant ``P(p)`` (inputs ``[w, u]``, outputs ``[z, y]``; ``u = K y``)
evaluated *exactly* at frozen values of ``p`` in a box (no LFT, no polytope), and
Lyapunov matrices

    R(p) = sum_k phi_k(p) R_k,   S(p) = sum_k psi_k(p) S_k

on basis functions chosen by the caller (:class:`PolynomialBasis`, monomials of
the normalized parameters).  At every grid point ``p`` and every admissible rate
``p_dot`` of :class:`RateModel` the LMIs (Wu et al. 1996, Thm 3.3; Apkarian &
Adams 1998, Thm 3.2)

    [N_R 0; 0 I]^T [[A R + R A^T - R_dot, R C1^T, B1],
                    [C1 R, -gamma I, D11], [B1^T, D11^T, -gamma I]] [N_R 0; 0 I] < 0
    [N_S 0; 0 I]^T [[A^T S + S A + S_dot, S B1, C1^T],
                    [B1^T S, -gamma I, D11^T], [C1, D11, -gamma I]] [N_S 0; 0 I] < 0
    [[R, I], [I, S]] > 0

(``N_R`` a basis of ``ker [B2^T D12^T]``, ``N_S`` of ``ker [C2 D21]``, all at
``p``; ``R_dot = sum_i p_dot_i dR/dp_i``) are imposed; they are affine in
``p_dot``, so for a rate box it suffices to impose them at its vertices (in the
parameters that ``R`` or ``S`` depend on).  Three kinds of rate information:

* bounds ``|p_dot_i| <= nu_i``;
* an exact kinematic identity ``p_dot = f(p)`` for some components (RTAC:
  ``p1 = cos theta``, ``p2 = theta_dot sin theta`` give ``p1_dot = -p2``): a
  Lyapunov matrix depending on those components has a known derivative, and the
  other rates need no bound;
* none: constant ``R``, ``S`` (quadratic stability).

Algorithm of :func:`lpv_grid_synthesis`
---------------------------------------
1. Constant scalings (state similarity by SLICOT TB01ID balancing of the plant at
   the box centre, unit-norm control/measurement channels, optional time scaling
   ``s -> s / omega_s``, with the rates scaled by ``1 / omega_s``): the state
   coordinates must not depend on ``p``.
2. The common margin ``t`` of all LMIs on the design grid is maximized at fixed
   ``gamma`` (one SDP, ``R(p_i), S(p_i) <= rs_bound I``); ``t(gamma)`` is negative
   below the infimum and positive above it, and its root is found by secant
   steps (a direct ``min gamma`` SDP ends in Clarabel's NumericalError on the RTAC).
3. The certificate is the max-margin point at ``gamma_1 = gamma_root (1 +
   gamma_backoff)``, accepted only if the LMIs, recomputed in numpy, hold at every
   design point (solver statuses are not trusted).
4. **Certificate check** (:func:`check_certificate`) on a grid much denser than
   the design grid and at seeded random points; the worst failing points are
   added to the design grid and steps 2-4 repeated (adaptive refinement).
5. **Controller** at any ``p`` (:class:`LPVGridController`): the bounded-real LMI
   of the closed loop after the congruence ``Pi_1 = [[R, I], [M^T, 0]]``
   (Scherer, Gahinet & Chilali 1997) with the derivative term (Apkarian & Adams
   1998, (3.13))

       Pi_1^T X_cl_dot Pi_1 = [[-R_dot, -(S R_dot + N M_dot^T)], [., S_dot]],

   is affine in ``Theta^ = [[A^, B^], [C^, D^]]`` with ``A^`` shifted by
   ``S R_dot + N M_dot^T``; with ``N`` constant (``S`` constant) or ``M``
   constant (``R`` constant) that shift vanishes and the controller does not
   depend on ``p_dot`` (Apkarian & Adams 1998, section 3.3).  ``Theta^`` is
   (:class:`ControllerOptions`) either the explicit projection-lemma solution
   (one LMI: identity or no rates) or a small SDP (rate-box vertices: one
   ``Theta^`` for all of them) at each ``p`` -- of size ~ 1/margin, a high-gain
   controller on singular problems -- or the analytic centre

       Theta^*(p) = argmin  w/2 ||Theta^||_F^2 - sum_v log det(-L_v(p, Theta^))

   of the closed-loop LMIs ``L_v`` at all rate vertices (unique, analytic in
   ``p``, moderate size), tabulated on a tensor grid and interpolated in
   ``Theta^`` (C1 cubic Hermite); the closed-loop LMI of the interpolated
   controller is re-checked in numpy at the check points (cells holding
   failures are split).
"""
from __future__ import annotations

import itertools
import time
from dataclasses import dataclass, field
from typing import Callable, Sequence

import numpy as np
import control
import cvxpy as cp

from ..errors import ConfigError, InfeasibleError, SolverError, VerificationError
from ..lft import ParameterBox
from ..analysis.verify import partition_plant, verify_controller
from ..lmi import SolverPolicy, explicit_projection_solution, null_space, solve_sdp
from .hinf_lmi import HinfLmiOptions
from .rs_lmis import controller_from_transformed

__all__ = ["PolynomialBasis", "RateModel", "LPVGridProblem", "ControllerOptions", "LPVGridOptions", "LPVGridResult",
           "refine_controller_table", "LPVGridController", "TabulatedController", "ThetaTable", "CertificateReport", "lpv_grid_synthesis", "check_certificate",
           "verify_frozen_controllers", "frozen_lti_bound", "tensor_grid", "check_points"]


# --------------------------------------------------------------------------- problem description
@dataclass(frozen=True)
class PolynomialBasis:
    """Scalar basis functions ``phi_k(theta) = prod_i theta_i^e_ki`` of the normalized parameters.

    ``theta = box.normalize(p)`` lies in ``[-1, 1]^K`` (conditioning); derivatives
    with respect to the physical ``p`` carry the factor ``1 / half_width``.

    Attributes
    ----------
    exponents : tuple of tuple of int
        One exponent vector (length ``K``) per basis function.
    """

    exponents: tuple

    def __post_init__(self):
        ex = tuple(tuple(int(e) for e in row) for row in self.exponents)
        if not ex or len({len(r) for r in ex}) != 1 or any(e < 0 for r in ex for e in r):
            raise ConfigError("PolynomialBasis: exponents must be non-empty rows of equal length, >= 0")
        if len(set(ex)) != len(ex):
            raise ConfigError("PolynomialBasis: repeated basis function")
        object.__setattr__(self, "exponents", ex)

    @classmethod
    def constant(cls, n_parameters: int) -> "PolynomialBasis":
        """The single function 1 (a constant Lyapunov matrix)."""
        return cls(((0,) * n_parameters,))

    @classmethod
    def from_degrees(cls, names: Sequence[str], degrees: dict) -> "PolynomialBasis":
        """Tensor-product monomials: degree ``degrees[name]`` in each named parameter (0 for the others).

        ``{"p1": 2}`` with names ``("p1", "p2")`` gives ``1, p1, p1^2``.
        """
        names = list(names)
        unknown = set(degrees) - set(names)
        if unknown:
            raise ConfigError(f"PolynomialBasis: unknown parameter(s) {sorted(unknown)}; known: {names}")
        ranges = [range(int(degrees.get(nm, 0)) + 1) for nm in names]
        return cls(tuple(sorted(itertools.product(*ranges), key=lambda e: (sum(e), tuple(-x for x in e)))))

    @property
    def size(self) -> int:
        return len(self.exponents)

    @property
    def depends_on(self) -> tuple:
        """Indices of the parameters that appear in some basis function."""
        ex = np.asarray(self.exponents)
        return tuple(int(i) for i in np.flatnonzero(ex.max(axis=0) > 0))

    def values(self, theta) -> np.ndarray:
        """``phi_k(theta)``, shape ``(size,)``."""
        theta = np.asarray(theta, float)
        ex = np.asarray(self.exponents)
        return np.prod(theta[None, :] ** ex, axis=1)

    def gradients(self, theta) -> np.ndarray:
        """``d phi_k / d theta_i``, shape ``(size, K)``."""
        theta = np.asarray(theta, float)
        ex = np.asarray(self.exponents)
        K = ex.shape[1]
        out = np.zeros((len(ex), K))
        for i in range(K):
            e2 = ex.copy()
            e2[:, i] = np.maximum(e2[:, i] - 1, 0)
            out[:, i] = ex[:, i] * np.prod(theta[None, :] ** e2, axis=1)
        return out

    def labels(self, names: Sequence[str]) -> list:
        """Human-readable names of the basis functions (``"1"``, ``"p1"``, ``"p1^2*p2"``)."""
        out = []
        for row in self.exponents:
            terms = [nm if e == 1 else f"{nm}^{e}" for nm, e in zip(names, row) if e]
            out.append("*".join(terms) or "1")
        return out


@dataclass(frozen=True)
class RateModel:
    """What is known about the parameter rates ``p_dot`` (physical units per second).

    Attributes
    ----------
    bounds : tuple of float, optional
        ``|p_dot_i| <= bounds[i]`` (``inf``: no bound).  ``None``: no bounds.
    identity : callable, optional
        ``identity(p) -> p_dot`` for the components in ``identity_components``
        (an exact kinematic identity, e.g. ``p1_dot = -p2``); the identity takes
        precedence over a bound for those components.
    identity_components : tuple of int
        Components of ``p_dot`` that ``identity`` gives.
    include_frozen : bool
        Also impose the LMIs at ``p_dot = 0`` (with an identity, the frozen
        operating points ``p_dot = 0``, ``p2 != 0`` are not trajectories; this
        makes every frozen closed loop certified as well).
    description : str
        Text stored with the results (e.g. ``"p1_dot = -p2 (p1 = cos theta, p2 = theta_dot sin theta)"``).
    """

    bounds: tuple | None = None
    identity: Callable | None = None
    identity_components: tuple = ()
    include_frozen: bool = False
    description: str = ""

    def __post_init__(self):
        if self.bounds is not None:
            b = tuple(float(v) for v in self.bounds)
            if any(not v >= 0 for v in b):
                raise ConfigError(f"RateModel: rate bounds must be >= 0 (inf allowed), got {b}")
            object.__setattr__(self, "bounds", b)
        comps = tuple(int(c) for c in self.identity_components)
        if comps and self.identity is None:
            raise ConfigError("RateModel: identity_components given without an identity function")
        if self.identity is not None and not comps:
            raise ConfigError("RateModel: an identity needs identity_components (which rates it gives)")
        object.__setattr__(self, "identity_components", comps)

    @property
    def kind(self) -> str:
        if self.identity is not None:
            return "identity"
        if self.bounds is not None and any(np.isfinite(self.bounds)):
            return "bounds"
        return "none"

    def check_bases(self, n_parameters: int, depends: Sequence[int]) -> None:
        """Raise :class:`ConfigError` if a Lyapunov basis depends on a parameter with unknown rate."""
        for i in depends:
            if i in self.identity_components:
                continue
            nu = np.inf if self.bounds is None else self.bounds[i]
            if not np.isfinite(nu):
                raise ConfigError(
                    f"RateModel: the Lyapunov basis depends on parameter {i}, whose rate is neither bounded "
                    "nor given by an identity; make R and S independent of it, or give a bound.")
        if self.bounds is not None and len(self.bounds) != n_parameters:
            raise ConfigError(f"RateModel: {len(self.bounds)} rate bounds for {n_parameters} parameters")

    def derivative_vertices(self, p, depends: Sequence[int]) -> np.ndarray:
        """Rates at which the LMIs are imposed at ``p`` (rows; only components in ``depends`` nonzero)."""
        p = np.asarray(p, float)
        K = p.size
        known = np.zeros(K)
        if self.identity is not None:
            f = np.asarray(self.identity(p), float).ravel()
            for c in self.identity_components:
                known[c] = f[c]
        choices = []
        for i in range(K):
            if i not in depends:
                choices.append([0.0])
            elif i in self.identity_components:
                choices.append([known[i]])
            else:
                nu = self.bounds[i]
                choices.append([-nu, nu] if nu > 0 else [0.0])
        if all(len(c) == 1 for c in choices):
            verts = np.array([[c[0] for c in choices]])
        else:
            verts = np.array(list(itertools.product(*choices)), float).reshape(-1, K)
        if self.include_frozen and np.any(verts != 0):
            verts = np.vstack([verts, np.zeros((1, K))])
        return verts


@dataclass
class LPVGridProblem:
    """Gridded LPV synthesis problem.

    Attributes
    ----------
    plant : callable or sequence of (p, control.StateSpace)
        ``plant(p) -> control.StateSpace`` or ``(A, B, C, D)`` (inputs ``[w, u]``,
        outputs ``[z, y]``; the tuple form is faster inside an ODE right-hand side),
        or a fixed grid of frozen plants (then no refinement beyond those points).
    box : ParameterBox
    nmeas, ncon : int
    R_basis, S_basis : PolynomialBasis
    rates : RateModel
    """

    plant: object
    box: ParameterBox
    nmeas: int
    ncon: int
    R_basis: PolynomialBasis
    S_basis: PolynomialBasis
    rates: RateModel = field(default_factory=RateModel)

    def __post_init__(self):
        K = self.box.n_parameters
        for nm, b in (("R_basis", self.R_basis), ("S_basis", self.S_basis)):
            if len(b.exponents[0]) != K:
                raise ConfigError(f"LPVGridProblem: {nm} has {len(b.exponents[0])} parameters, box has {K}")
        self.rates.check_bases(K, sorted(set(self.R_basis.depends_on) | set(self.S_basis.depends_on)))
        if not callable(self.plant):
            table = {tuple(np.round(np.asarray(p, float), 12)): sys for p, sys in self.plant}
            if not table:
                raise ConfigError("LPVGridProblem: empty plant grid")

            def lookup(p, table=table):
                key = tuple(np.round(np.asarray(p, float), 12))
                if key not in table:
                    raise ConfigError(f"LPVGridProblem: no frozen plant given at p = {list(key)} (a fixed grid "
                                      "cannot be refined or checked elsewhere; pass a callable)")
                return table[key]
            self._grid = np.array(list(table.keys()))
            self.plant = lookup
        else:
            self._grid = None

    @property
    def given_grid(self):
        """The points of a fixed plant grid (None for a callable plant)."""
        return self._grid


@dataclass(frozen=True)
class ControllerOptions:
    """How the controller is reconstructed from the certificate ``(R(p), S(p))`` (step 5 of the module docstring).

    Attributes
    ----------
    method : {"explicit", "central"}
        ``"explicit"``: the explicit projection-lemma solution ``Theta^(p)`` at each
        ``p``; its size grows like the inverse of the LMI margin, so on a singular
        problem (``D12 = 0``, small ``D21``) near the optimum it is a very high-gain,
        stiff controller.  ``"central"``: the analytic centre
        ``Theta^*(p) = argmin weight/2 ||Theta^||_F^2 - sum_v log det(-L_v(p, Theta^))``
        of the transformed closed-loop LMIs ``L_v`` (every rate vertex ``v``), which
        is unique and analytic in ``p``; it is computed on a tensor ``table`` of the
        box and interpolated by C1 cubic Hermite splines (in ``Theta^``; the controller
        then follows from the inverse change of variables at ``p``), and the closed-loop LMI of
        that interpolated controller is checked at the check points, the table cells
        holding failures being split (refinement).
    weight : float
        Weight of ``||Theta^||_F^2`` (scaled coordinates) in the analytic centre: smaller
        gives larger ``Theta^`` (and gains).
    table : tuple of int, optional
        Nodes per parameter of the initial table (default 9 each).
    max_refinements : int
        Rounds of splitting table cells that hold failing check points.
    """

    method: str = "explicit"
    weight: float = 1e-2
    table: tuple | None = None
    max_refinements: int = 3

    def __post_init__(self):
        if self.method not in ("explicit", "central"):
            raise ConfigError(f"ControllerOptions: method must be 'explicit' or 'central', not {self.method!r}")
        if not self.weight > 0:
            raise ConfigError("ControllerOptions: weight must be > 0")
        if self.table is not None:
            object.__setattr__(self, "table", tuple(int(k) for k in self.table))
            if any(k < 2 for k in self.table):
                raise ConfigError("ControllerOptions: table needs >= 2 nodes per parameter")


@dataclass(frozen=True)
class LPVGridOptions:
    """Options of :func:`lpv_grid_synthesis` (generic numerical defaults; designs set theirs in config).

    Attributes
    ----------
    grid : tuple of int
        Initial design grid: points per parameter (tensor grid incl. the box edges).
    check_grid : tuple of int
        Dense check grid (points per parameter).
    check_random : int
        Seeded uniformly random check points (``seed``).
    seed : int
    max_refinements : int
        Refinement rounds (each adds the worst failing check points to the design grid).
    max_added : int
        Points added per refinement round.
    frequency_scale : float
        Time scaling ``s -> s / omega_s`` of the plant (rates scaled accordingly),
        undone on the controller.
    state_scaling : {"balance", "none"}
        Constant diagonal state similarity (TB01ID at the box centre) or none.
    rs_bound : float
        ``R(p_i) <= rs_bound I`` and ``S(p_i) <= rs_bound I`` at the design points (scaled coordinates).
    gamma_backoff : float
        The certificate and the controller are built at ``gamma_root (1 + gamma_backoff)``.
    margin_cap : float
        Upper bound of the maximized margin ``t`` (relative to 1) in step 3.
    solver : str or SolverPolicy
        cvxpy solver (``"CLARABEL"`` or ``"SCS"``, with :data:`GRID_SOLVER_OPTIONS`), or a
        :class:`~lmicontrol.lmi.SolverPolicy` (options, fallbacks, retries).
    gamma_guess : float
        First level of the secant search for the root of the margin ``t(gamma)``.
    gamma_max : float
        Largest level searched: when the first two margins on the initial grid are negative,
        ``t(gamma_max)`` is evaluated once and, if not positive, the LMIs are reported
        infeasible up to ``gamma_max`` (``t`` is nondecreasing in ``gamma``).  Keep it where
        the solver is reliable (RTAC grids: Clarabel calls the margin SDP infeasible from 1e7).
    rho_factor : float
        Explicit projection-lemma solution: ``rho = rho_factor * rho_min`` (a
        fixed factor keeps the controller continuous in ``p``).
    controller : ControllerOptions
        Reconstruction of the controller.
    """

    grid: tuple = (5, 5)
    check_grid: tuple = (41, 41)
    check_random: int = 2000
    seed: int = 0
    max_refinements: int = 6
    max_added: int = 30
    frequency_scale: float = 1.0
    state_scaling: str = "balance"
    rs_bound: float = 1e4
    gamma_backoff: float = 0.01
    margin_cap: float = 1e-2
    solver: str = "CLARABEL"
    rho_factor: float = 2.0
    gamma_guess: float = 1.0
    gamma_max: float = 1e6
    controller: ControllerOptions = field(default_factory=ControllerOptions)

    def __post_init__(self):
        if not self.frequency_scale > 0:
            raise ConfigError("LPVGridOptions: frequency_scale must be > 0")
        if self.state_scaling not in ("balance", "none"):
            raise ConfigError("LPVGridOptions: state_scaling must be 'balance' or 'none'")
        if not self.gamma_max > self.gamma_guess > 0:
            raise ConfigError("LPVGridOptions: need gamma_max > gamma_guess > 0")
        if not self.gamma_backoff >= 0:
            raise ConfigError("LPVGridOptions: gamma_backoff must be >= 0")
        if any(int(g) < 1 for g in tuple(self.grid) + tuple(self.check_grid)):
            raise ConfigError("LPVGridOptions: grid sizes must be >= 1")


# --------------------------------------------------------------------------- grids
def tensor_grid(box: ParameterBox, sizes: Sequence[int]) -> np.ndarray:
    """Tensor grid of the box (rows = points), ``sizes[i]`` equally spaced values of ``p_i`` incl. the edges."""
    if len(sizes) != box.n_parameters:
        raise ConfigError(f"tensor_grid: {len(sizes)} sizes for {box.n_parameters} parameters")
    axes = [np.linspace(lo, hi, int(k)) if int(k) > 1 else np.array([0.5 * (lo + hi)])
            for lo, hi, k in zip(box.lower, box.upper, sizes)]
    mesh = np.meshgrid(*axes, indexing="ij")
    return np.stack([m.ravel() for m in mesh], axis=1)


def check_points(box: ParameterBox, grid_sizes: Sequence[int], n_random: int, seed: int) -> np.ndarray:
    """Dense tensor grid (none if ``grid_sizes`` is empty) plus ``n_random`` seeded uniform points of the box (rows)."""
    rng = np.random.default_rng(seed)
    rand = box.denormalize(box.sample_normalized(int(n_random), rng)) if n_random else np.zeros((0, box.n_parameters))
    grid = tensor_grid(box, grid_sizes) if len(grid_sizes) else np.zeros((0, box.n_parameters))
    return np.vstack([grid, rand])


# --------------------------------------------------------------------------- SDP (one entry point)
#: Solver options of the grid SDPs (larger than the LTI kernel's: hundreds of LMI blocks).
GRID_SOLVER_OPTIONS = {"CLARABEL": dict(max_iter=300, accept_unknown=True),
                       "SCS": dict(eps=1e-8, max_iters=50000)}


def _solve(problem: cp.Problem, solver) -> str:
    """Solve a grid SDP; return its status ("solver failed (...)" if it raised).

    ``solver``: a cvxpy solver name (solved with :data:`GRID_SOLVER_OPTIONS`) or a
    :class:`~lmicontrol.lmi.SolverPolicy`.  Every point is re-checked in numpy by the caller.
    """
    policy = solver if isinstance(solver, SolverPolicy) else SolverPolicy(solver, options=GRID_SOLVER_OPTIONS)
    rec = solve_sdp(problem, policy)
    return f"solver failed ({rec.error})" if rec.failed else str(rec.status)


# --------------------------------------------------------------------------- plant data
def _sym(M):
    return 0.5 * (M + np.swapaxes(M, -1, -2))


def _weighted(w, X):
    """``sum_k w_k X[k]``: ``np.tensordot(w, X, 1)`` for a vector ``w`` without its argument handling
    (the same reshape and ``np.dot`` call, hence the same bits)."""
    k = X.shape[0]
    return np.dot(np.asarray(w).reshape(1, k), X.reshape(k, -1)).reshape(X.shape[1:])


def _partition(P, nmeas, ncon):
    """:func:`~lmicontrol.analysis.verify.partition_plant` for a StateSpace or an ``(A, B, C, D)`` tuple."""
    if isinstance(P, tuple):
        A, B, C, D = (np.asarray(M, float) for M in P)
        p, m = D.shape
        m1, p1 = m - ncon, p - nmeas
        return dict(A=A, B1=B[:, :m1], B2=B[:, m1:], C1=C[:p1], C2=C[p1:], D11=D[:p1, :m1],
                    D12=D[:p1, m1:], D21=D[p1:, :m1], D22=D[p1:, m1:], n=A.shape[0], m1=m1, m2=ncon,
                    p1=p1, p2=nmeas)
    return partition_plant(P, nmeas, ncon)


class _Scaling:
    """Constant scalings: time ``s -> s/omega``, states ``x = diag(t) x~``, ``u = diag(su) u~``, ``y = diag(sy) y~``."""

    def __init__(self, pp0, omega, state_scaling):
        self.omega = float(omega)
        n = pp0["n"]
        A = pp0["A"] / self.omega
        if state_scaling == "balance" and n:
            from slycot import tb01id
            B = np.hstack([pp0["B1"], pp0["B2"]]) / np.sqrt(self.omega)
            C = np.vstack([pp0["C1"], pp0["C2"]]) / np.sqrt(self.omega)
            *_, scale = tb01id(n, B.shape[1], C.shape[0], 0.0, A.copy(), B.copy(), C.copy(), job="A")
            self.t = np.asarray(scale, float)
        else:
            self.t = np.ones(n)
        t, sw = self.t, np.sqrt(self.omega)
        B2, D12 = pp0["B2"] / t[:, None] / sw, pp0["D12"]
        C2, D21 = pp0["C2"] * t[None, :] / sw, pp0["D21"]
        cu = np.linalg.norm(np.vstack([B2, D12]), axis=0)
        self.su = 1.0 / np.where(cu > 0, cu, 1.0)
        ry = np.linalg.norm(np.hstack([C2, D21]), axis=1)
        self.sy = 1.0 / np.where(ry > 0, ry, 1.0)

    def apply(self, pp):
        """Scaled plant blocks (dict) from :func:`partition_plant` blocks."""
        t, w, sw = self.t, self.omega, np.sqrt(self.omega)
        out = dict(n=pp["n"], m1=pp["m1"], m2=pp["m2"], p1=pp["p1"], p2=pp["p2"])
        out["A"] = pp["A"] * t[None, :] / t[:, None] / w
        out["B1"] = pp["B1"] / t[:, None] / sw
        out["B2"] = pp["B2"] / t[:, None] / sw * self.su[None, :]
        out["C1"] = pp["C1"] * t[None, :] / sw
        out["C2"] = pp["C2"] * t[None, :] / sw * self.sy[:, None]
        out["D11"] = pp["D11"]
        out["D12"] = pp["D12"] * self.su[None, :]
        out["D21"] = pp["D21"] * self.sy[:, None]
        out["D22"] = pp["D22"] * self.su[None, :] * self.sy[:, None]
        return out


def _kernel(M, cache=None):
    """:func:`~lmicontrol.lmi.null_space` of ``M``, kept in ``cache`` (a dict) by the shape and exact bytes of
    ``M`` (the same matrix gives the same, read-only, array); no cache: computed."""
    if cache is None:
        return null_space(M)
    M = np.ascontiguousarray(M, float)
    key = (M.shape, M.tobytes())
    hit = cache.get(key)
    if hit is None:
        hit = cache[key] = null_space(M)
        hit.flags.writeable = False
    return hit


class _Point:
    """LMI data of one frozen point ``p`` (scaled plant, projections, basis values)."""

    gam_lam = None          # (Gam, Lam) of the closed-loop LMI, set by LPVGridController.transformed_lmi

    def __init__(self, p, sc, box, R_basis, S_basis, rates, depends):
        self.p = np.asarray(p, float)
        self.sc = sc
        self.theta = box.normalize(self.p)
        self.h = box.half_width
        self.phi, self.dphi = R_basis.values(self.theta), R_basis.gradients(self.theta) / self.h[None, :]
        self.psi, self.dpsi = S_basis.values(self.theta), S_basis.gradients(self.theta) / self.h[None, :]
        # rates in scaled time: d/dtau = (1/omega) d/dt
        self.rates = rates.derivative_vertices(self.p, depends) / sc.omega

    def set_plant(self, P, nmeas, ncon, projections=True, kernels=None):
        """Scaled plant blocks at ``p``; with ``projections`` also the data of the R- and S-LMIs.

        ``kernels``: a dict shared between points in which the null spaces are kept by the exact
        matrix (:func:`_kernel`; e.g. ``[C2 D21]`` when the measurement does not depend on ``p``).
        """
        d = self.sc.apply(_partition(P, nmeas, ncon))
        self.d = d
        if not projections:
            return self
        n, m1, p1 = d["n"], d["m1"], d["p1"]
        NR = _kernel(np.hstack([d["B2"].T, d["D12"].T]), kernels)     # (n + p1) x r1
        NS = _kernel(np.hstack([d["C2"], d["D21"]]), kernels)         # (n + m1) x r2
        r1, r2 = NR.shape[1], NS.shape[1]
        # L_R = c0r + g cgr + a R q^T + q R a^T - a R_dot a^T with [N_R 0; 0 I] applied to
        # [[A R + R A^T - R_dot, R C1^T, B1], [C1 R, -g I, D11], [B1^T, D11^T, -g I]]
        self.ar = np.vstack([NR[:n].T, np.zeros((m1, n))])
        self.qr = np.vstack([NR.T @ np.vstack([d["A"], d["C1"]]), np.zeros((m1, n))])
        self.c0r = np.zeros((r1 + m1, r1 + m1))
        self.c0r[:r1, r1:] = NR.T @ np.vstack([d["B1"], d["D11"]])
        self.c0r[r1:, :r1] = self.c0r[:r1, r1:].T
        self.cgr = np.zeros_like(self.c0r)
        self.cgr[:r1, :r1] = -NR[n:].T @ NR[n:]
        self.cgr[r1:, r1:] = -np.eye(m1)
        # L_S = c0s + g cgs + a S q^T + q S a^T + a S_dot a^T with [N_S 0; 0 I] applied to
        # [[A^T S + S A + S_dot, S B1, C1^T], [B1^T S, -g I, D11^T], [C1, D11, -g I]]
        self.as_ = np.vstack([NS[:n].T, np.zeros((p1, n))])
        self.qs = np.vstack([NS.T @ np.vstack([d["A"].T, d["B1"].T]), np.zeros((p1, n))])
        self.c0s = np.zeros((r2 + p1, r2 + p1))
        self.c0s[:r2, r2:] = NS.T @ np.vstack([d["C1"].T, d["D11"].T])
        self.c0s[r2:, :r2] = self.c0s[:r2, r2:].T
        self.cgs = np.zeros_like(self.c0s)
        self.cgs[:r2, :r2] = -NS[n:].T @ NS[n:]
        self.cgs[r2:, r2:] = -np.eye(p1)
        return self

    # numpy evaluation (certificate check)
    def lmi_values(self, Rk, Sk, gamma):
        """Largest eigenvalue of the R- and S-LMIs over the rate vertices and minus the smallest of the coupling."""
        R = np.tensordot(self.phi, Rk, 1)
        S = np.tensordot(self.psi, Sk, 1)
        dR = np.tensordot(self.rates @ self.dphi.T, Rk, 1)        # (nv, n, n)
        dS = np.tensordot(self.rates @ self.dpsi.T, Sk, 1)
        a, q = self.ar, self.qr
        LR = self.c0r + gamma * self.cgr + a @ R @ q.T + q @ R @ a.T - a @ dR @ a.T
        a, q = self.as_, self.qs
        LS = self.c0s + gamma * self.cgs + a @ S @ q.T + q @ S @ a.T + a @ dS @ a.T
        n = R.shape[0]
        C = np.block([[R, np.eye(n)], [np.eye(n), S]])
        eR = float(np.linalg.eigvalsh(_sym(LR)).max())
        eS = float(np.linalg.eigvalsh(_sym(LS)).max())
        eC = float(-np.linalg.eigvalsh(_sym(C)).min())
        return eR, eS, eC


def _sym_columns(T):
    """Columns of a linear map of a symmetric matrix: ``T[..., i, j]`` (full-matrix map) -> ``(..., n(n+1)/2)``."""
    n = T.shape[-1]
    iu, ju = np.triu_indices(n)
    cols = T[..., iu, ju] + T[..., ju, iu]
    cols[..., iu == ju] *= 0.5
    return cols


def _sym_matrix(v, n):
    iu, ju = np.triu_indices(n)
    M = np.zeros(v.shape[:-1] + (n, n))
    M[..., iu, ju] = v
    M[..., ju, iu] = v
    return M


def _affine_maps(pt, nR, nS, n):
    """Dense affine maps ``vec(L) = F x + f`` of the R-, S-LMIs (each rate vertex) and the coupling at ``pt``.

    ``x = [gamma, r_1, ..., r_nR, s_1, ..., s_nS]`` with ``r_k``, ``s_k`` the
    upper-triangular entries of ``R_k``, ``S_k``.
    """
    ne = n * (n + 1) // 2
    nx = 1 + (nR + nS) * ne
    maps = []

    def he(a, q):
        W = np.einsum("ki,lj->klij", a, q)
        return W + np.transpose(W, (1, 0, 3, 2))

    HR, DR = _sym_columns(he(pt.ar, pt.qr)), _sym_columns(np.einsum("ki,lj->klij", pt.ar, pt.ar))
    HS, DS = _sym_columns(he(pt.as_, pt.qs)), _sym_columns(np.einsum("ki,lj->klij", pt.as_, pt.as_))
    # one LMI per distinct derivative of R (of S): a constant S needs one S-LMI for all rate vertices
    for dphi in np.unique(np.round(pt.rates @ pt.dphi.T, 14), axis=0):
        m = pt.c0r.shape[0]
        F = np.zeros((m, m, nx))
        F[:, :, 0] = pt.cgr
        for k in range(nR):
            F[:, :, 1 + k * ne:1 + (k + 1) * ne] = pt.phi[k] * HR - dphi[k] * DR
        maps.append(("R", F.reshape(m * m, nx), pt.c0r.ravel(), m))
    for dpsi in np.unique(np.round(pt.rates @ pt.dpsi.T, 14), axis=0):
        m = pt.c0s.shape[0]
        F = np.zeros((m, m, nx))
        F[:, :, 0] = pt.cgs
        off = 1 + nR * ne
        for k in range(nS):
            F[:, :, off + k * ne:off + (k + 1) * ne] = pt.psi[k] * HS + dpsi[k] * DS
        maps.append(("S", F.reshape(m * m, nx), pt.c0s.ravel(), m))
    # coupling [[R, I], [I, S]]
    E = _sym_columns(np.einsum("ki,lj->klij", np.eye(n), np.eye(n)))       # vec(E_e)
    F = np.zeros((2 * n, 2 * n, nx))
    for k in range(nR):
        F[:n, :n, 1 + k * ne:1 + (k + 1) * ne] = pt.phi[k] * E
    off = 1 + nR * ne
    for k in range(nS):
        F[n:, n:, off + k * ne:off + (k + 1) * ne] = pt.psi[k] * E
    f = np.block([[np.zeros((n, n)), np.eye(n)], [np.eye(n), np.zeros((n, n))]])
    maps.append(("C", F.reshape(4 * n * n, nx), f.ravel(), 2 * n))
    # R(p), S(p) alone (for the bound)
    FR = np.zeros((n, n, nx))
    for k in range(nR):
        FR[:, :, 1 + k * ne:1 + (k + 1) * ne] = pt.phi[k] * E
    FS = np.zeros((n, n, nx))
    for k in range(nS):
        FS[:, :, off + k * ne:off + (k + 1) * ne] = pt.psi[k] * E
    maps.append(("Rb", FR.reshape(n * n, nx), np.zeros(n * n), n))
    maps.append(("Sb", FS.reshape(n * n, nx), np.zeros(n * n), n))
    return maps


class _GridSDP:
    """The gridded LMIs on a set of design points as one cvxpy problem: ``max t`` at a fixed ``gamma``.

    ``t`` is the common margin (``L_R, L_S <= -t I``, coupling ``>= t I``,
    ``t <= margin_cap``); it is free in sign, so ``t(gamma)`` is defined at every
    ``gamma``, negative below the infimum and positive above it -- its root is
    found by secant steps (:func:`_solve_grid`).  (A direct ``min gamma`` SDP ends
    in Clarabel's NumericalError on the RTAC grids: the infimum is approached
    only with growing ``R``, ``S``.)
    """

    def __init__(self, points, nR, nS, n, opt):
        self.nR, self.nS, self.n = nR, nS, n
        self.ne = n * (n + 1) // 2
        nx = 1 + (nR + nS) * self.ne
        self.x = cp.Variable(nx, name="x")
        self.t = cp.Variable(name="t")
        self.g = cp.Parameter(nonneg=True, name="gamma", value=1.0)
        cons = [self.x[0] == self.g, self.t <= opt.margin_cap]
        for pt in points:
            for kind, F, f, m in _affine_maps(pt, nR, nS, n):
                X = cp.reshape(F @ self.x + f, (m, m), order="C")
                X = 0.5 * (X + X.T)
                I = np.eye(m)
                if kind in ("R", "S"):
                    cons.append(X << -self.t * I)
                elif kind == "C":
                    cons.append(X >> self.t * I)
                else:
                    if kind == "Sb" and nS == 1 and pt is not points[0]:
                        continue                        # constant S: one bound suffices
                    cons.append(X << opt.rs_bound * I)
        self.prob = cp.Problem(cp.Maximize(self.t), cons)

    def margin(self, gamma, points, solver):
        """``(t, R_k, S_k, numpy max eig over the design points, status)`` at ``gamma``."""
        self.g.value = float(gamma)
        st = _solve(self.prob, solver)
        if self.x.value is None or self.t.value is None:
            return None, None, None, np.inf, st
        Rk, Sk = self.unpack(self.x.value)
        worst = max(max(pt.lmi_values(Rk, Sk, gamma)) for pt in points)
        return float(self.t.value), Rk, Sk, float(worst), st

    def unpack(self, x):
        ne, n = self.ne, self.n
        Rk = np.array([_sym_matrix(x[1 + k * ne:1 + (k + 1) * ne], n) for k in range(self.nR)])
        off = 1 + self.nR * ne
        Sk = np.array([_sym_matrix(x[off + k * ne:off + (k + 1) * ne], n) for k in range(self.nS)])
        return Rk, Sk


# --------------------------------------------------------------------------- certificate check
@dataclass
class CertificateReport:
    """Result of :func:`check_certificate`.

    Attributes
    ----------
    points : ndarray
        Checked parameter values (rows).
    max_eig : ndarray
        Per point: the largest of (max eig of the R-LMIs, of the S-LMIs, minus min eig of the coupling).
    ok : bool
        All ``max_eig < 0``.
    n_failed : int
    worst : float
        ``max(max_eig)``.
    worst_point : ndarray
    """

    points: np.ndarray
    max_eig: np.ndarray
    ok: bool
    n_failed: int
    worst: float
    worst_point: np.ndarray


class _Context:
    """Scalings, bases and plant evaluation shared by synthesis, check and controller."""

    def __init__(self, problem: LPVGridProblem, opt: LPVGridOptions):
        self.problem, self.opt = problem, opt
        box = problem.box
        P0 = problem.plant(box.centre)
        pp0 = _partition(P0, problem.nmeas, problem.ncon)
        self.n = pp0["n"]
        self.sc = _Scaling(pp0, opt.frequency_scale, opt.state_scaling)
        self.depends = sorted(set(problem.R_basis.depends_on) | set(problem.S_basis.depends_on))
        self._points = {}
        self._kernels = {}              # null spaces by exact matrix (_kernel)

    def point(self, p, projections=True):
        """The :class:`_Point` at ``p``, computed once per ``p`` (it depends on ``p`` only, not on the
        certificate: the check points are revisited in every refinement round and by the controller checks)."""
        key = tuple(np.asarray(p, float).ravel().tolist())
        pt = self._points.get((key, True)) or (None if projections else self._points.get((key, False)))
        if pt is None:
            pb = self.problem
            pt = _Point(p, self.sc, pb.box, pb.R_basis, pb.S_basis, pb.rates, self.depends)
            pt = pt.set_plant(pb.plant(pt.p), pb.nmeas, pb.ncon, projections, self._kernels)
            self._points[(key, projections)] = pt
        return pt


def _lmi_values_batch(pts, Rk, Sk, gamma) -> np.ndarray:
    """:meth:`_Point.lmi_values` at many points with equal block sizes at once (stacked arrays, one
    ``eigvalsh`` per LMI kind): the largest of the three values per point."""
    st = {k: np.stack([getattr(pt, k) for pt in pts]) for k in
          ("phi", "psi", "dphi", "dpsi", "rates", "ar", "qr", "c0r", "cgr", "as_", "qs", "c0s", "cgs")}
    R = np.einsum("pk,kij->pij", st["phi"], Rk)
    S = np.einsum("pk,kij->pij", st["psi"], Sk)
    dR = np.einsum("pvk,kij->pvij", np.einsum("pvd,pkd->pvk", st["rates"], st["dphi"]), Rk)
    dS = np.einsum("pvk,kij->pvij", np.einsum("pvd,pkd->pvk", st["rates"], st["dpsi"]), Sk)
    T = lambda M: np.swapaxes(M, -1, -2)                                   # noqa: E731
    a, q = st["ar"], st["qr"]
    LR = (st["c0r"] + gamma * st["cgr"] + a @ R @ T(q) + q @ R @ T(a))[:, None] - a[:, None] @ dR @ T(a)[:, None]
    a, q = st["as_"], st["qs"]
    LS = (st["c0s"] + gamma * st["cgs"] + a @ S @ T(q) + q @ S @ T(a))[:, None] + a[:, None] @ dS @ T(a)[:, None]
    n = R.shape[-1]
    C = np.zeros((len(pts), 2 * n, 2 * n))
    C[:, :n, :n], C[:, n:, n:] = R, S
    C[:, :n, n:] = C[:, n:, :n] = np.eye(n)
    eR = np.linalg.eigvalsh(_sym(LR))[..., -1].max(axis=1)
    eS = np.linalg.eigvalsh(_sym(LS))[..., -1].max(axis=1)
    eC = -np.linalg.eigvalsh(_sym(C))[..., 0]
    return np.maximum(np.maximum(eR, eS), eC)


def _check(ctx, Rk, Sk, gamma, points) -> CertificateReport:
    """:class:`CertificateReport` of ``(R_k, S_k, gamma)`` at ``points`` (numpy eigenvalues, batched by block sizes)."""
    pts = [ctx.point(p) for p in points]
    vals = np.empty(len(pts))
    groups = {}
    for i, pt in enumerate(pts):
        groups.setdefault((pt.ar.shape, pt.as_.shape, pt.rates.shape), []).append(i)
    for idx in groups.values():
        for j in range(0, len(idx), 2000):                # bounded memory
            chunk = idx[j:j + 2000]
            vals[chunk] = _lmi_values_batch([pts[i] for i in chunk], Rk, Sk, gamma)
    i = int(np.argmax(vals))
    return CertificateReport(points=np.asarray(points), max_eig=vals, ok=bool(np.all(vals < 0)),
                             n_failed=int(np.sum(vals >= 0)), worst=float(vals[i]), worst_point=np.asarray(points[i]))


def check_certificate(result: "LPVGridResult", points) -> CertificateReport:
    """Re-check the LMI certificate ``(R(p), S(p), gamma)`` of ``result`` in numpy at ``points`` (rows of ``p``).

    At each point the R-LMI and S-LMI are evaluated at every rate vertex of the
    rate model and the coupling ``[[R, I], [I, S]]``; a point passes when all
    largest eigenvalues are negative.  Gridding proves nothing between points:
    the report says how many points were checked and the worst margin.
    """
    return _check(result._ctx, result.R_coefficients, result.S_coefficients, result.gamma, points)


# --------------------------------------------------------------------------- controller
class LPVGridController:
    """The scheduled controller ``K(p)`` (and ``p_dot`` where the formulas need it).

    ``matrices(p)`` returns ``(A_K, B_K, C_K, D_K)`` in physical units (``u = K y``,
    positive feedback), cheap enough for an ODE right-hand side; ``frozen(p)``
    the :class:`control.StateSpace`.  With an exact rate identity the rate is a
    function of ``p`` and need not be given; with rate bounds (vertices) the
    controller does not depend on ``p_dot`` when ``S`` or ``R`` is constant.

    With a ``theta_table`` (:class:`ControllerOptions` ``method="central"``) the
    transformed controller variables ``Theta^(p)`` are interpolated (C1 cubic Hermite)
    in a table of analytic centres and ``matrices(p)`` is the inverse change of
    variables only (no LMI solve at ``p``).
    """

    def __init__(self, ctx, Rk, Sk, gamma, theta_table=None):
        self._ctx, self.gamma = ctx, float(gamma)
        self.Rk, self.Sk = Rk, Sk
        self.theta_table = theta_table
        pb = ctx.problem
        n = ctx.n
        self.order = n
        self.R_constant = pb.R_basis.depends_on == ()
        self.S_constant = pb.S_basis.depends_on == ()
        # the fixed factor of M N^T = I - R S, from the box centre (SVD split)
        pt0 = ctx.point(pb.box.centre)
        R0, S0 = np.tensordot(pt0.phi, Rk, 1), np.tensordot(pt0.psi, Sk, 1)
        U, sig, Vt = np.linalg.svd(np.eye(n) - R0 @ S0)
        if sig.min() < 1e-10 * max(1.0, sig.max()):
            raise SolverError("LPVGridController: I - R S is singular at the box centre; "
                              "try a larger gamma_backoff")
        self.fixed = "M" if (self.R_constant and not self.S_constant) else "N"
        self.M0 = U * np.sqrt(sig)[None, :]
        self.N0 = Vt.T * np.sqrt(sig)[None, :]
        # per-point data of the certificate (it depends on p, p_dot and the fixed R_k, S_k, gamma only):
        # transformed_lmi by (p, p_dot), M(p), N(p), S(p) B2(p) by p -- keyed on the exact bytes of p, p_dot
        self._lmi_cache, self._mn_cache, self._vertex_cache = {}, {}, {}

    def _vertices(self, p):
        """The rate vertices at ``p`` (:meth:`RateModel.derivative_vertices`), computed once per ``p`` (read-only)."""
        p = np.asarray(p, float)
        key = p.tobytes()
        hit = self._vertex_cache.get(key)
        if hit is None:
            hit = self._ctx.problem.rates.derivative_vertices(p, self._ctx.depends)
            hit.flags.writeable = False
            self._vertex_cache[key] = hit
        return hit

    def _rate(self, p, p_dot):
        """``p_dot`` as given, else the identity rate at ``p`` (zero for the other components)."""
        rates = self._ctx.problem.rates
        p = np.asarray(p, float)
        if p_dot is not None:
            return np.asarray(p_dot, float)
        v = np.zeros_like(p)
        if rates.identity is not None:
            f = np.asarray(rates.identity(p), float).ravel()
            for c in rates.identity_components:
                v[c] = f[c]
        return v

    def to_arrays(self) -> dict:
        """The controller's data as named arrays (for an ``.npz`` file; :meth:`from_arrays` rebuilds it).

        ``gamma``, ``R_coefficients``, ``S_coefficients`` (scaled coordinates), the
        scalings (``state_scaling``, ``u_scaling``, ``y_scaling``, ``frequency_scale``)
        and, for the central method, ``theta_axis_<i>`` and ``theta_values``.
        """
        sc = self._ctx.sc
        out = dict(gamma=np.array(self.gamma), R_coefficients=self.Rk, S_coefficients=self.Sk,
                   state_scaling=sc.t, u_scaling=sc.su, y_scaling=sc.sy, frequency_scale=np.array(sc.omega))
        if self.theta_table is not None:
            for i, a in enumerate(self.theta_table.axes):
                out[f"theta_axis_{i}"] = a
            out["theta_values"] = self.theta_table.values
        return out

    @classmethod
    def from_arrays(cls, problem: "LPVGridProblem", options: "LPVGridOptions", arrays) -> "LPVGridController":
        """Rebuild a controller saved by :meth:`to_arrays` for the same ``problem`` and ``options``.

        Raises
        ------
        ConfigError
            If the scalings recomputed from ``problem``/``options`` differ from the saved ones
            (the plant or the options changed since the controller was saved).
        """
        ctx = _Context(problem, options)
        sc = ctx.sc
        for name, now in (("state_scaling", sc.t), ("u_scaling", sc.su), ("y_scaling", sc.sy),
                          ("frequency_scale", sc.omega)):
            if not np.allclose(np.asarray(arrays[name], float), now, rtol=1e-12, atol=0):
                raise ConfigError(f"LPVGridController.from_arrays: saved {name} differs from the one of this "
                                  "problem/options: the plant or the options changed; re-run the design")
        table = None
        if "theta_values" in arrays:
            k = problem.box.n_parameters
            table = ThetaTable([arrays[f"theta_axis_{i}"] for i in range(k)], arrays["theta_values"])
        return cls(ctx, np.asarray(arrays["R_coefficients"], float), np.asarray(arrays["S_coefficients"], float),
                   float(np.asarray(arrays["gamma"])), table)

    @property
    def method(self) -> str:
        """``"central"`` (interpolated analytic centres) or ``"explicit"`` (projection formula at each ``p``)."""
        return "explicit" if self.theta_table is None else "central"

    def _certificate_at(self, p, p_dot=None):
        """``(pt, R, S, R_dot, S_dot)`` at ``p`` (scaled plant without projections, rate of ``_rate``)."""
        ctx = self._ctx
        pt = ctx.point(p, projections=False)
        v = self._rate(p, p_dot) / ctx.sc.omega
        R, S = _weighted(pt.phi, self.Rk), _weighted(pt.psi, self.Sk)
        dR = _weighted(pt.dphi @ v, self.Rk)
        dS = _weighted(pt.dpsi @ v, self.Sk)
        return pt, R, S, dR, dS

    def vertex_lmis(self, p):
        """``([Psi_v], Gam, Lam)``: the congruence-form closed-loop LMI at ``p`` for every rate vertex ``v``.

        ``Psi_v + Gam Theta^ Lam + (Gam Theta^ Lam)^T < 0`` at every ``v`` is the
        closed-loop bounded-real inequality with ``X_cl(p)`` along every admissible rate.
        """
        vertices = self._vertices(p)
        psis = []
        for v in vertices:
            Psi, Gam, Lam, *_ = self.transformed_lmi(p, v)
            psis.append(Psi)
        return psis, Gam, Lam

    def transformed_lmi(self, p, p_dot=None):
        """``(Psi, Gam, Lam, pt, R, S, R_dot, S_dot)``: the congruence-form closed-loop LMI at ``p`` (scaled).

        Computed once per ``(p, p_dot)`` (cached on their exact bytes; the arrays are read-only).
        """
        p = np.asarray(p, float)
        key = (p.tobytes(), None if p_dot is None else np.asarray(p_dot, float).tobytes())
        hit = self._lmi_cache.get(key)
        if hit is None:
            hit = self._lmi_cache[key] = self._transformed_lmi(p, p_dot)
        return hit

    def _transformed_lmi(self, p, p_dot):
        """:meth:`transformed_lmi` computed (not cached): (Apkarian & Adams 1998, (3.13)) in congruence form."""
        ctx = self._ctx
        pt = ctx.point(p, projections=False)
        d = pt.d
        v = self._rate(p, p_dot) / ctx.sc.omega
        R, S = _weighted(pt.phi, self.Rk), _weighted(pt.psi, self.Sk)
        dR = _weighted(pt.dphi @ v, self.Rk)
        dS = _weighted(pt.dpsi @ v, self.Sk)
        n, m1, m2, p1, p2 = d["n"], d["m1"], d["m2"], d["p1"], d["p2"]
        A, B1, B2, C1, C2, D11, D12, D21 = (d[k] for k in ("A", "B1", "B2", "C1", "C2", "D11", "D12", "D21"))
        g = self.gamma
        # Psi = [[A R + R A^T - R_dot, A, B1, R C1^T], [A^T, A^T S + S A + S_dot, S B1, C1^T],
        #        [B1^T, B1^T S, -g I, D11^T], [C1 R, C1, D11, -g I]], filled block by block (np.block is slow here)
        i1, i2, i3 = n, 2 * n, 2 * n + m1
        Psi = np.zeros((i3 + p1, i3 + p1))
        Psi[:i1, :i1] = A @ R + R @ A.T - dR
        Psi[:i1, i1:i2] = A
        Psi[:i1, i2:i3] = B1
        Psi[:i1, i3:] = R @ C1.T
        Psi[i1:i2, :i1] = A.T
        Psi[i1:i2, i1:i2] = A.T @ S + S @ A + dS
        Psi[i1:i2, i2:i3] = S @ B1
        Psi[i1:i2, i3:] = C1.T
        Psi[i2:i3, :i1] = B1.T
        Psi[i2:i3, i1:i2] = B1.T @ S
        Psi[i2:i3, i2:i3] = -g * np.eye(m1)
        Psi[i2:i3, i3:] = D11.T
        Psi[i3:, :i1] = C1 @ R
        Psi[i3:, i1:i2] = C1
        Psi[i3:, i2:i3] = D11
        Psi[i3:, i3:] = -g * np.eye(p1)
        Psi = _sym(Psi)
        if pt.gam_lam is None:                          # Gam, Lam depend on the plant at p only
            # Gam = [[0, B2], [I, 0], [0, 0], [0, D12]], Lam = [[I, 0, 0, 0], [0, C2, D21, 0]]
            Gam = np.zeros((i3 + p1, n + m2))
            Gam[:i1, n:] = B2
            Gam[i1:i2, :n] = np.eye(n)
            Gam[i3:, n:] = D12
            Lam = np.zeros((n + p2, i3 + p1))
            Lam[:n, :i1] = np.eye(n)
            Lam[n:, i1:i2] = C2
            Lam[n:, i2:i3] = D21
            pt.gam_lam = (Gam, Lam)
        Gam, Lam = pt.gam_lam
        for X in (Psi, R, S, dR, dS):
            X.flags.writeable = False
        return Psi, Gam, Lam, pt, R, S, dR, dS

    def _MN(self, R, S, dR, dS):
        """``(M, N, S R_dot + N M_dot^T)`` at ``R, S`` and their rates (:meth:`_factors`, :meth:`_shift`)."""
        M, N = self._factors(R, S)
        return M, N, self._shift(R, S, dR, dS)

    def _factors(self, R, S):
        """``M, N`` with ``M N^T = I - R S``, the ``fixed`` one of them the constant ``M0`` or ``N0``."""
        IRS = np.eye(R.shape[0]) - R @ S
        if self.fixed == "N":
            N = self.N0
            return np.linalg.solve(N, IRS.T).T, N
        M = self.M0
        return M, np.linalg.solve(M, IRS).T

    def _shift(self, R, S, dR, dS):
        """``S R_dot + N M_dot^T`` for the constant factor: ``-S_dot R`` with ``N`` constant, ``S R_dot`` with ``M``."""
        return -dS @ R if self.fixed == "N" else S @ dR

    def matrices(self, p, p_dot=None):
        """``(A_K, B_K, C_K, D_K)`` at ``p`` (physical units; ``p_dot`` only for rate bounds with both R, S varying).

        Raises
        ------
        VerificationError
            If no controller satisfying the closed-loop LMI is found at ``p``
            (``p`` outside the region where the certificate holds).
        """
        if self.theta_table is not None:
            pt, R, S, dR, dS = self._certificate_at(p, p_dot)
            return self._from_theta(self.theta_table.at(p), pt, R, S, dR, dS)
        Psi, Gam, Lam, pt, R, S, dR, dS = self.transformed_lmi(p, p_dot)
        vertices = self._vertices(p)
        if p_dot is not None or len(vertices) == 1:
            Th, lmax = self._explicit(Psi, Gam, Lam)
            if Th is None or not lmax < 0:
                raise VerificationError(
                    f"LPVGridController: no controller satisfies the closed-loop LMI at p = {np.round(p, 6).tolist()} "
                    f"(largest eigenvalue {lmax:.3g}); the certificate does not hold there: refine the grid.")
        else:
            Th = self._theta_vertices(p, vertices)
        return self._from_theta(Th, pt, R, S, dR, dS)

    def _theta_vertices(self, p, vertices):
        """One ``Theta^`` for all rate vertices (small SDP)."""
        mats = [self.transformed_lmi(p, v) for v in vertices]
        Gam, Lam = mats[0][1], mats[0][2]
        Th = cp.Variable((Gam.shape[1], Lam.shape[0]))
        t = cp.Variable()
        cons = [t <= 1.0, cp.norm(Th, "fro") <= 1e6]
        for Psi, *_ in mats:
            L = Psi + Gam @ Th @ Lam + (Gam @ Th @ Lam).T
            cons.append(0.5 * (L + L.T) << -t * np.eye(L.shape[0]))
        st = _solve(cp.Problem(cp.Maximize(t), cons), self._ctx.opt.solver)
        if Th.value is None:
            raise SolverError(f"LPVGridController: controller SDP failed at p = {np.round(p, 6).tolist()} ({st})")
        worst = max(float(np.linalg.eigvalsh(_sym(Psi + Gam @ Th.value @ Lam + (Gam @ Th.value @ Lam).T)).max())
                    for Psi, *_ in mats)
        if not worst < 0:
            raise VerificationError(f"LPVGridController: no controller for all rate vertices at p = "
                                    f"{np.round(p, 6).tolist()} (largest eigenvalue {worst:.3g}); refine the grid.")
        return np.asarray(Th.value)

    def _from_theta(self, Th, pt, R, S, dR, dS):
        d, sc = pt.d, self._ctx.sc
        n = d["n"]
        M, N, shift = self._MN(R, S, dR, dS)
        AK, BK, CK, DK = controller_from_transformed(Th[:n, :n] + shift, Th[:n, n:], Th[n:, :n], Th[n:, n:],
                                                     d["A"], d["B2"], d["C2"], R, S, M, N)
        # undo the io scaling (u = su u~, y~ = sy y) and the time scaling
        BK = BK * sc.sy[None, :]
        CK = CK * sc.su[:, None]
        DK = DK * sc.su[:, None] * sc.sy[None, :]
        w = sc.omega
        AK, BK, CK = AK * w, BK * np.sqrt(w), CK * np.sqrt(w)
        D22 = d["D22"] / sc.su[None, :] / sc.sy[:, None]
        if np.any(D22 != 0):
            # synthesized for y0 = y - D22 u: K = (I + K0 D22)^-1 K0 (state-space form)
            F = np.linalg.inv(np.eye(DK.shape[0]) + DK @ D22)
            AK, BK, CK, DK = (AK - BK @ D22 @ F @ CK, BK - BK @ D22 @ F @ DK, F @ CK, F @ DK)
        return AK, BK, CK, DK

    def tabulate(self, sizes: Sequence[int]) -> "TabulatedController":
        """The controller on a tensor grid of the box, for multilinear interpolation in simulations."""
        box = self._ctx.problem.box
        axes = [np.linspace(lo, hi, int(k)) for lo, hi, k in zip(box.lower, box.upper, sizes)]
        pts = tensor_grid(box, sizes)
        mats = [np.block([[a, b], [c, d]]) for a, b, c, d in (self.matrices(p) for p in pts)]
        return TabulatedController(axes, np.array(mats).reshape(tuple(int(k) for k in sizes) + mats[0].shape),
                                   self.order)

    def frozen(self, p, p_dot=None) -> control.StateSpace:
        """The LTI controller frozen at ``p`` (with the identity rate at ``p`` where there is one)."""
        return control.ss(*self.matrices(p, p_dot))

    def closed_loop_lmi_max_eig(self, p, p_dot=None) -> float:
        """Largest eigenvalue of the transformed closed-loop LMI at ``(p, p_dot)`` for the controller at ``p``.

        Negative means the closed-loop Lyapunov inequality with ``X_cl(p)`` holds there.
        For the central method without ``p_dot``: the largest over all rate vertices.
        """
        if self.theta_table is not None:
            Th = self.theta_table.at(p)
            if p_dot is not None:
                Psi, Gam, Lam, *_ = self.transformed_lmi(p, p_dot)
                psis = [Psi]
            else:
                psis, Gam, Lam = self.vertex_lmis(p)
            G = Gam @ Th @ Lam
            return max(float(np.linalg.eigvalsh(_sym(Psi + G + G.T)).max()) for Psi in psis)
        Psi, Gam, Lam, pt, R, S, dR, dS = self.transformed_lmi(p, p_dot)
        vertices = self._vertices(p)
        if p_dot is None and len(vertices) > 1:
            Th = self._theta_vertices(p, vertices)
            return max(self._lmi_at(Th, p, v) for v in vertices)
        Th, lmax = self._explicit(Psi, Gam, Lam)
        return float(lmax) if Th is not None else np.inf

    def _explicit(self, Psi, Gam, Lam):
        """Explicit projection-lemma solution at ``rho_factor`` (continuous in ``p``); other factors if it fails."""
        Th, lmax, _ = explicit_projection_solution(Psi, Gam, Lam, (self._ctx.opt.rho_factor,))
        if Th is None or not lmax < 0:
            Th, lmax, _ = explicit_projection_solution(Psi, Gam, Lam, (10.0, 1.2, 100.0, 1e3))
        return Th, lmax

    def closed_loop_lmi_max_eig_of(self, p, matrices, p_dot=None) -> float:
        """Largest eigenvalue of the closed-loop LMI at ``p`` for a *given* controller ``matrices``.

        ``matrices = (A_K, B_K, C_K, D_K)`` in physical units (e.g. interpolated in a
        table, :class:`lmicontrol.controllers.Gridded`); mapped to ``Theta^`` by the
        forward change of variables with the certificate's ``R(p), S(p), M(p), N(p)``
        and checked at ``p_dot``, or, without it, at every rate vertex of the rate
        model (the identity rate where there is one).  Requires ``D22 = 0``.
        """
        worst = -np.inf
        for L in self._closed_loop_lmis_of(p, matrices, p_dot):
            worst = max(worst, float(np.linalg.eigvalsh(L).max()))
        return worst

    def closed_loop_lmi_max_eigs_of(self, points, matrices, chunk: int = 2000) -> np.ndarray:
        """:meth:`closed_loop_lmi_max_eig_of` at each of ``points`` with ``matrices[i]`` the controller at ``points[i]``.

        The symmetric LMI matrices are stacked (``chunk`` points at a time, bounded memory)
        and their eigenvalues computed by one ``np.linalg.eigvalsh`` per stack.
        """
        out = np.empty(len(points))
        for j in range(0, len(points), chunk):
            lmis = [self._closed_loop_lmis_of(p, m) for p, m in zip(points[j:j + chunk], matrices[j:j + chunk])]
            groups = {}
            for i, Ls in enumerate(lmis):
                for L in Ls:
                    groups.setdefault(L.shape, []).append((i, L))
            worst = np.full(len(lmis), -np.inf)
            for items in groups.values():
                top = np.linalg.eigvalsh(np.stack([L for _, L in items]))[:, -1]
                np.maximum.at(worst, [i for i, _ in items], top)
            out[j:j + len(lmis)] = worst
        return out

    def _closed_loop_lmis_of(self, p, matrices, p_dot=None) -> list:
        """The symmetric closed-loop LMI matrices of :meth:`closed_loop_lmi_max_eig_of` (one per rate vertex)."""
        p = np.asarray(p, float)
        vertices = ([np.asarray(p_dot, float)] if p_dot is not None else
                    list(self._vertices(p)))
        # the controller in scaled units
        sc = self._ctx.sc
        AK, BK, CK, DK = (np.asarray(M, float) for M in matrices)
        w = sc.omega
        AK, BK, CK = AK / w, BK / np.sqrt(w), CK / np.sqrt(w)
        BK, CK, DK = BK / sc.sy[None, :], CK / sc.su[:, None], DK / sc.su[:, None] / sc.sy[None, :]
        lmis, Ah0 = [], None
        for v in vertices:
            Psi, Gam, Lam, pt, R, S, dR, dS = self.transformed_lmi(p, v)
            d = pt.d
            if np.any(d["D22"] != 0):
                raise ConfigError("closed_loop_lmi_max_eig_of: the plant has D22 != 0 (not supported)")
            M, N, SB2 = self._mn_at(p, R, S)
            if Ah0 is None:
                # R, S, M, N do not depend on the rate: only the shift of A^ does
                A, B2, C2 = d["A"], d["B2"], d["C2"]
                Ah0 = N @ AK @ M.T + N @ BK @ C2 @ R + SB2 @ CK @ M.T + S @ (A + B2 @ DK @ C2) @ R
                nk, ny = Ah0.shape[0], DK.shape[1]
                Th = np.empty((nk + DK.shape[0], nk + ny))
                Th[:nk, nk:] = N @ BK + SB2 @ DK
                Th[nk:, :nk] = CK @ M.T + DK @ C2 @ R
                Th[nk:, nk:] = DK
            Th[:nk, :nk] = Ah0 - self._shift(R, S, dR, dS)
            G = Gam @ Th @ Lam
            lmis.append(_sym(Psi + G + G.T))
        return lmis

    def _mn_at(self, p, R, S):
        """``(M, N, S B2)`` at ``p`` (:meth:`_MN`; ``R = R(p)``, ``S = S(p)``), computed once per ``p``."""
        key = p.tobytes()
        hit = self._mn_cache.get(key)
        if hit is None:
            M, N = self._factors(R, S)
            hit = self._mn_cache[key] = (M, N, S @ self._ctx.point(p, projections=False).d["B2"])
        return hit

    def _lmi_at(self, Th, p, v):
        Psi, Gam, Lam, *_ = self.transformed_lmi(p, v)
        G = Gam @ Th @ Lam
        return float(np.linalg.eigvalsh(_sym(Psi + G + G.T)).max())


class TabulatedController:
    """Multilinear interpolation of ``[[A_K, B_K], [C_K, D_K]](p)`` on a tensor grid (fast ``matrices(p)``).

    The controller state coordinates do not depend on ``p`` (``N`` or ``M``
    constant), so interpolating the matrices is meaningful; ``p`` outside the box
    is clamped to it.  The interpolated controller is not the certified one:
    check it with :meth:`LPVGridController.closed_loop_lmi_max_eig_of`.
    """

    def __init__(self, axes, values, order):
        self.axes = [np.asarray(a, float) for a in axes]
        self.values = values
        self.order = int(order)

    def matrices(self, p):
        """``(A_K, B_K, C_K, D_K)`` interpolated at ``p``."""
        M = _multilinear(self.axes, self.values, p)
        k = self.order
        return M[:k, :k], M[:k, k:], M[k:, :k], M[k:, k:]


def _multilinear(axes, values, p):
    """Multilinear interpolation of ``values[i1, ..., iK]`` (matrices) on the tensor grid ``axes`` at ``p`` (clamped)."""
    idx, wts = [], []
    for a, v in zip(axes, np.asarray(p, float)):
        v = min(max(v, a[0]), a[-1])
        i = int(min(max(np.searchsorted(a, v) - 1, 0), len(a) - 2))
        idx.append(i)
        wts.append((v - a[i]) / (a[i + 1] - a[i]))
    M = 0.0
    for corner in itertools.product((0, 1), repeat=len(idx)):
        w = np.prod([wt if c else 1 - wt for wt, c in zip(wts, corner)])
        if w:
            M = M + w * values[tuple(i + c for i, c in zip(idx, corner))]
    return M


def _hermite_weights(a, v):
    """Weights ``w`` (over the nodes ``a``) of the C1 cubic Hermite interpolant at ``v``: ``f(v) = sum_j w_j f_j``.

    Node slopes by central differences (one-sided at the ends); outside ``[a_0, a_-1]``
    the interpolant continues linearly with the end slope (C1 at the ends).  Two
    nodes give linear interpolation.
    """
    n = len(a)
    w = np.zeros(n)

    def slope(j):
        s = np.zeros(n)
        lo, hi = max(j - 1, 0), min(j + 1, n - 1)
        s[hi] += 1.0 / (a[hi] - a[lo])
        s[lo] -= 1.0 / (a[hi] - a[lo])
        return s

    if v <= a[0]:
        w[0] = 1.0
        return w + (v - a[0]) * slope(0)
    if v >= a[-1]:
        w[-1] = 1.0
        return w + (v - a[-1]) * slope(n - 1)
    i = int(min(max(np.searchsorted(a, v) - 1, 0), n - 2))
    h = a[i + 1] - a[i]
    t = (v - a[i]) / h
    h00, h10, h01, h11 = 2 * t ** 3 - 3 * t ** 2 + 1, t ** 3 - 2 * t ** 2 + t, -2 * t ** 3 + 3 * t ** 2, t ** 3 - t ** 2
    w[i] += h00
    w[i + 1] += h01
    return w + h10 * h * slope(i) + h11 * h * slope(i + 1)


class ThetaTable:
    """Analytic centres ``Theta^*(p)`` (scaled coordinates) on a tensor grid, interpolated by tensor-product
    C1 cubic Hermite splines (linear continuation outside the table: no kinks for the ODE integrator).

    Attributes
    ----------
    axes : list of ndarray
        Node coordinates per parameter.
    values : ndarray
        ``Theta^*`` at the nodes, shape ``(len(axes[0]), ..., rows, cols)``.
    """

    def __init__(self, axes, values):
        self.axes = [np.asarray(a, float) for a in axes]
        self.values = np.asarray(values, float)

    def at(self, p) -> np.ndarray:
        """``Theta^(p)`` interpolated (continued linearly outside the table)."""
        out = self.values
        for a, v in zip(self.axes, np.asarray(p, float)):
            w = _hermite_weights(a, v)
            nz = np.flatnonzero(w)
            out = _weighted(w[nz], out[nz])
        return out

    @property
    def n_nodes(self) -> int:
        return int(np.prod([len(a) for a in self.axes]))


# --------------------------------------------------------------------------- synthesis
@dataclass
class LPVGridResult:
    """Result of :func:`lpv_grid_synthesis`.

    Attributes
    ----------
    gamma : float
        Level of the certificate ``(R(p), S(p))`` (``gamma_min (1 + gamma_backoff)``),
        certified in numpy at every design and check point.
    gamma_min : float
        Secant estimate of the root of the margin ``t(gamma)`` on the last design grid
        (not certified; ``gamma`` is).
    controller : LPVGridController
    design_points : ndarray
        Final design grid (rows of ``p``).
    R_coefficients, S_coefficients : ndarray
        ``R_k``, ``S_k`` (scaled coordinates), shape ``(n_basis, n, n)``.
    check : CertificateReport
        The last certificate check (dense grid + random points).
    history : list of dict
        One record per refinement round: design points, gamma_min, margin, failed checks, times.
    info : dict
        Scalings, solver statuses, timings (``controller_history``: rounds of the central controller table).
    controller_check : CertificateReport or None
        Central controller: the closed-loop LMI of the reconstructed (interpolated)
        controller, largest over the rate vertices, at the check points; None for
        the explicit method (there it holds at every ``p`` where ``matrices`` succeeds).
    """

    gamma: float
    gamma_min: float
    controller: LPVGridController
    design_points: np.ndarray
    R_coefficients: np.ndarray
    S_coefficients: np.ndarray
    check: CertificateReport
    history: list
    info: dict
    controller_check: CertificateReport | None = None
    _ctx: object = None


def _solve_grid(ctx, points, opt, gamma_guess, probe=False):
    """Steps 2-3 on the given design points: root of the margin ``t(gamma)`` by secant steps, then the
    certified point at ``gamma_1 = gamma_root (1 + gamma_backoff)``.

    With ``probe`` (the first design grid), two negative margins are followed by one solve at
    ``gamma_max`` that decides feasibility.  Returns ``(gamma_root, gamma_1, R_k, S_k, record)``; every accepted point has
    all LMIs negative definite at every design point when recomputed in numpy.
    """
    pb = ctx.problem
    t0 = time.perf_counter()
    pts = [ctx.point(p) for p in points]
    sdp = _GridSDP(pts, pb.R_basis.size, pb.S_basis.size, ctx.n, opt)
    t_build = time.perf_counter() - t0
    evals = []

    def ev(g):
        t, Rk, Sk, worst, st = sdp.margin(g, pts, opt.solver)
        if t is None and "infeasible" in st and evals and all(e["t"] <= 0 for e in evals):
            # the margin SDP is feasible in exact arithmetic (t is free): after only negative margins,
            # a solver verdict "infeasible" at a large gamma means the LMIs have no positive margin
            raise InfeasibleError(
                f"lpv_grid_synthesis: the gridded LMIs have no positive margin on {len(points)} design points "
                f"for gamma up to {max(e['gamma'] for e in evals):.4g} (then the solver returned {st} at "
                f"gamma = {g:.4g}; R, S <= rs_bound = {opt.rs_bound:g}): the rate information is too weak "
                "for these Lyapunov bases. Try smaller rate bounds, richer bases, or a larger rs_bound.")
        if t is None:
            raise SolverError(f"lpv_grid_synthesis: margin SDP at gamma = {g:.6g} failed (status {st}); "
                              "try solver='SCS' or another frequency_scale")
        evals.append(dict(gamma=g, t=t, numpy_max_eig=worst, status=st))
        return t, Rk, Sk, worst

    ga = float(gamma_guess)
    ta = ev(ga)[0]
    gb = ga * (1.05 if ta < 0 else 0.98)
    tb = ev(gb)[0]
    root, accepted, probed = None, None, False
    for _ in range(12):
        if tb == ta:
            root = max(ga, gb) * 1.5 if max(ta, tb) <= 0 else min(ga, gb)
        else:
            root = gb - tb * (gb - ga) / (tb - ta)
        lo, hi = min(ga, gb), max(ga, gb)
        if probe and not probed and all(e["t"] <= 0 for e in evals):
            # two negative margins on a first grid: t(gamma) is nondecreasing in gamma (gamma enters the
            # R-, S-LMIs through -gamma I only), so t(gamma_max) <= 0 proves that no gamma <= gamma_max
            # has a positive margin -- one solve instead of a secant walk towards an asymptote t < 0
            probed = True
            tmax, _, _, wmax, st = sdp.margin(opt.gamma_max, pts, opt.solver)
            if tmax is not None and tmax <= 0:
                evals.append(dict(gamma=opt.gamma_max, t=tmax, numpy_max_eig=wmax, status=st))
                break
            # positive (or no solver verdict: at very large gamma the solver may call the always
            # feasible margin SDP infeasible): search on as before
        root = float(np.clip(root, lo / 2.0, hi * 4.0))
        if not root > 0:
            root = lo / 2.0
        g1 = root * (1 + opt.gamma_backoff)
        t1, Rk, Sk, worst = ev(g1)
        if t1 > 0 and worst < 0:
            accepted = (g1, Rk, Sk)
            break
        # keep the two most recent evaluations for the next secant step
        ga, ta, gb, tb = gb, tb, g1, t1
        if ta == tb and ga == gb:
            break
        if g1 > opt.gamma_max:
            break
    if accepted is None:
        if max(e["gamma"] for e in evals) >= opt.gamma_max or all(e["t"] <= 0 for e in evals):
            raise InfeasibleError(
                f"lpv_grid_synthesis: the gridded LMIs have no positive margin on {len(points)} design points "
                f"for gamma up to {max(e['gamma'] for e in evals):.4g} (R, S <= rs_bound = {opt.rs_bound:g}): "
                "the rate bounds are too large for these Lyapunov bases. Try smaller rate bounds, richer "
                "bases, or a larger rs_bound.")
        raise SolverError(
            f"lpv_grid_synthesis: no solver point passed the numpy check on the design grid (last: gamma = "
            f"{evals[-1]['gamma']:.6g}, margin {evals[-1]['t']:.3g}, numpy max eig "
            f"{evals[-1]['numpy_max_eig']:.3g}); try a larger gamma_backoff or solver='SCS'")
    g1, Rk, Sk = accepted
    rec = dict(design_points=len(points), gamma_root=root, gamma=g1, margin=evals[-1]["t"],
               design_max_eig=evals[-1]["numpy_max_eig"], solves=len(evals), evaluations=evals,
               time_build=t_build, time_solve=time.perf_counter() - t0 - t_build)
    return root, g1, Rk, Sk, rec


def _add_points(design, report, max_added, box):
    """The worst failing check points (at most ``max_added``, not already in the design grid)."""
    bad = np.flatnonzero(report.max_eig >= 0)
    order = bad[np.argsort(-report.max_eig[bad])]
    h = box.half_width
    new = []
    for i in order:
        p = report.points[i]
        if all(np.max(np.abs((p - q) / h)) > 1e-9 for q in list(design) + new):
            new.append(p)
        if len(new) >= max_added:
            break
    return np.vstack([design] + [np.atleast_2d(q) for q in new]) if new else design


# --------------------------------------------------------------------------- central controller
def _commutation(r, c):
    """Permutation ``T`` with ``vec(X^T) = T vec(X)`` (column-major ``vec``, ``X`` of shape ``(r, c)``)."""
    T = np.zeros((r * c, r * c))
    i, j = np.meshgrid(np.arange(r), np.arange(c), indexing="ij")
    T[(i * c + j).ravel(), (j * r + i).ravel()] = 1.0
    return T


def _central_newton(psis, Gam, Lam, weight, start, *, tol=1e-13, max_iter=60):
    """Analytic centre ``argmin weight/2 ||Th||_F^2 - sum_v log det(-(Psi_v + Gam Th Lam + (Gam Th Lam)^T))``
    by damped Newton from a strictly feasible ``start``.

    Gradient ``weight Th + 2 sum_v Gam^T Z_v Lam^T`` with ``Z_v = (-L_v)^-1``; Hessian
    ``weight I + 2 sum_v (Q_v (x) P_v + T^T (U_v^T (x) U_v))`` with ``P = Gam^T Z Gam``,
    ``Q = Lam Z Lam^T``, ``U = Lam Z Gam`` and ``T`` the commutation matrix.  The
    objective is self-concordant: step ``1 / (1 + lambda)`` in the damped phase
    (``lambda`` the Newton decrement), full steps near the centre, backtracking
    to stay strictly feasible.  Hand-written: no library solves this small
    barrier problem warm-started in about a millisecond (the cold start uses
    cvxpy, :func:`_central_sdp`).

    Returns ``(Theta, max_eig)``; ``(None, inf)`` if ``start`` is infeasible or Newton stalls.
    """
    r, c = Gam.shape[1], Lam.shape[0]
    T = _commutation(r, c)
    eye = np.eye(r * c)

    def parts(Th):
        G = Gam @ Th @ Lam
        f, g, H = 0.5 * weight * float(np.sum(Th * Th)), weight * Th, weight * eye
        lmax = -np.inf
        for Psi in psis:
            L = _sym(Psi) + G + G.T
            try:
                C = np.linalg.cholesky(-L)
            except np.linalg.LinAlgError:
                return np.inf, None, None, np.inf
            f -= 2.0 * float(np.sum(np.log(np.diag(C))))
            Ci = np.linalg.inv(C)
            Z = Ci.T @ Ci
            ZL, ZG = Z @ Lam.T, Z @ Gam
            g = g + 2.0 * (Gam.T @ ZL)
            P, Q, U = Gam.T @ ZG, Lam @ ZL, Lam @ ZG
            Hb = np.kron(Q, P) + T.T @ np.kron(U.T, U)
            H = H + Hb + Hb.T
            lmax = max(lmax, -1.0 / float(np.linalg.eigvalsh(Z).max()))
        return f, g, H, lmax

    Th = np.asarray(start, float).copy()
    f, g, H, lmax = parts(Th)
    if g is None:
        return None, np.inf
    for _ in range(max_iter):
        gv = g.ravel(order="F")
        try:
            dv = -np.linalg.solve(H, gv)
        except np.linalg.LinAlgError:
            return None, np.inf
        lam2 = float(-gv @ dv)
        if lam2 < tol:
            return Th, lmax
        D = dv.reshape((r, c), order="F")
        step = 1.0 if lam2 < 0.0625 else 1.0 / (1.0 + np.sqrt(lam2))
        while True:
            f1, g1, H1, l1 = parts(Th + step * D)
            if g1 is not None and f1 <= f - 0.25 * step * lam2 + 1e-14 * abs(f):
                break
            step *= 0.5
            if step < 1e-10:
                return (Th, lmax) if lam2 < 1e-8 else (None, np.inf)
        Th, f, g, H, lmax = Th + step * D, f1, g1, H1, l1
    return (Th, lmax) if lam2 < 1e-8 else (None, np.inf)


def _central_sdp(psis, Gam, Lam, weight, solver):
    """Cold start of :func:`_central_newton`: the same analytic centre as a cvxpy problem (log_det)."""
    Th = cp.Variable((Gam.shape[1], Lam.shape[0]), name="theta_hat")
    G = Gam @ Th @ Lam
    obj = 0.5 * weight * cp.sum_squares(Th)
    for Psi in psis:
        X = -(_sym(Psi) + G + G.T)
        obj = obj - cp.log_det(0.5 * (X + X.T))
    st = _solve(cp.Problem(cp.Minimize(obj)), solver)
    return (None if Th.value is None else np.asarray(Th.value)), st


def _closed_loop_check(K, points) -> CertificateReport:
    """Largest eigenvalue of the closed-loop LMI of ``K`` (all rate vertices) at ``points``."""
    vals = np.array([K.closed_loop_lmi_max_eig(p) for p in points])
    i = int(np.argmax(vals))
    return CertificateReport(points=np.asarray(points), max_eig=vals, ok=bool(np.all(vals < 0)),
                             n_failed=int(np.sum(vals >= 0)), worst=float(vals[i]), worst_point=np.asarray(points[i]))


def _central_table(base, axes, solved, weight, solver):
    """Analytic centres at every node of the tensor grid ``axes`` (``solved``: cache keyed by the node).

    Nodes are visited in C order; each is warm-started from a linear extrapolation
    of already solved neighbours (then from the neighbour itself), else cold-started
    by :func:`_central_sdp`.  Returns the :class:`ThetaTable` and the number of cold starts.
    """
    sizes = [len(a) for a in axes]
    values, cold = {}, 0
    for I in itertools.product(*[range(k) for k in sizes]):
        p = np.array([a[i] for a, i in zip(axes, I)])
        key = tuple(np.round(p, 12))
        if key in solved:
            values[I] = solved[key]
            continue
        psis, Gam, Lam = base.vertex_lmis(p)
        starts = []
        for ax in reversed(range(len(I))):
            if I[ax] >= 1:
                J1 = I[:ax] + (I[ax] - 1,) + I[ax + 1:]
                if I[ax] >= 2:
                    J2 = I[:ax] + (I[ax] - 2,) + I[ax + 1:]
                    a = axes[ax]
                    s_ = (a[I[ax]] - a[J1[ax]]) / (a[J1[ax]] - a[J2[ax]])
                    starts.append(values[J1] + s_ * (values[J1] - values[J2]))
                starts.append(values[J1])
        Th = None
        for st in starts:
            Th, _ = _central_newton(psis, Gam, Lam, weight, st)
            if Th is not None:
                break
        if Th is None:
            cold += 1
            Th0, status = _central_sdp(psis, Gam, Lam, weight, solver)
            if Th0 is not None:
                Th, _ = _central_newton(psis, Gam, Lam, weight, Th0)
            if Th is None:
                raise VerificationError(
                    f"lpv_grid_synthesis: no controller satisfies the closed-loop LMI at the table node "
                    f"p = {np.round(p, 6).tolist()} (cold start status {status}); the certificate does not hold "
                    "there: refine the design grid or use a larger gamma_backoff")
        values[I] = solved[key] = Th
    arr = np.array([values[I] for I in itertools.product(*[range(k) for k in sizes])])
    return ThetaTable(axes, arr.reshape(tuple(sizes) + arr.shape[1:])), cold


def _central_controller(ctx, Rk, Sk, gamma, checks, opt):
    """Central controller (:class:`ControllerOptions`): table of analytic centres, closed-loop LMI of the
    interpolated controller checked at ``checks``, table cells holding failures split.

    Returns ``(controller, report, history)``.
    """
    co = opt.controller
    pb = ctx.problem
    box = pb.box
    sizes = co.table or (9,) * box.n_parameters
    if len(sizes) != box.n_parameters:
        raise ConfigError(f"ControllerOptions: table has {len(sizes)} sizes for {box.n_parameters} parameters")
    axes = [np.linspace(lo, hi, int(k)) for lo, hi, k in zip(box.lower, box.upper, sizes)]
    base = LPVGridController(ctx, Rk, Sk, gamma)
    solved, history = {}, []
    for it in range(co.max_refinements + 1):
        t0 = time.perf_counter()
        table, cold = _central_table(base, axes, solved, co.weight, opt.solver)
        t_table = time.perf_counter() - t0
        K = LPVGridController(ctx, Rk, Sk, gamma, table)
        t0 = time.perf_counter()
        report = _closed_loop_check(K, checks)
        history.append(dict(table=[len(a) for a in axes], nodes=table.n_nodes, cold_starts=cold,
                            check_points=len(checks), check_failed=report.n_failed, check_worst=report.worst,
                            theta_norm_max=float(np.sqrt(np.max(np.sum(table.values ** 2, axis=(-2, -1))))),
                            time_table=t_table, time_check=time.perf_counter() - t0))
        if report.ok or it == co.max_refinements:
            break
        axes = _split_intervals(axes, report.points[report.max_eig >= 0])
    return K, report, history


def _split_intervals(axes, bad, which=None):
    """Tensor refinement: every interval of the axes ``which`` (default all) holding one of the points ``bad`` is halved."""
    new_axes = []
    for ax, a in enumerate(axes):
        if which is not None and ax not in which:
            new_axes.append(a)
            continue
        i = np.unique(np.clip(np.searchsorted(a, bad[:, ax]) - 1, 0, len(a) - 2))
        new_axes.append(np.unique(np.concatenate([a, 0.5 * (a[i] + a[i + 1])])))
    return new_axes


def refine_controller_table(controller: "LPVGridController", interpolant: Callable, sizes: Sequence[int], points,
                            *, max_refinements: int):
    """A table of the reconstructed controller whose *interpolant* keeps the closed-loop LMI at ``points``.

    The controller matrices ``controller.matrices(p)`` (physical units) are
    tabulated on a tensor grid of the box, initially uniform with ``sizes`` nodes per
    parameter; ``interpolant(axes, A, B, C, D)`` (node arrays, grid axes first)
    builds the interpolated controller (an object with ``matrices(p)``, e.g.
    :class:`lmicontrol.controllers.Gridded`), and the closed-loop LMI of *that*
    controller (:meth:`LPVGridController.closed_loop_lmi_max_eig_of`, every rate
    vertex) is evaluated at ``points``.  Refinement: the intervals holding failing
    points are halved along one axis or along all of them, whichever removes the
    most failures per added node (tried on the failing points); the next rounds
    check the points that failed, and a round whose failing points all pass checks
    every point again.  Node values are computed once (cached by node).

    Returns
    -------
    table, report, history
        The interpolated controller, its :class:`CertificateReport` at every one of
        ``points`` (``report.ok``: every point passes), one record per round (table
        sizes, checked points, failures, worst eigenvalue, the split axes).
    """
    box = controller._ctx.problem.box
    k = box.n_parameters
    if len(sizes) != k:
        raise ConfigError(f"refine_controller_table: {len(sizes)} sizes for {k} parameters")
    pts = np.asarray(points, float)
    cache = {}

    def build(axes):
        shape = tuple(len(a) for a in axes)
        mats = []
        for I in itertools.product(*[range(n) for n in shape]):
            p = np.array([a[i] for a, i in zip(axes, I)])
            key = tuple(np.round(p, 12))
            if key not in cache:
                cache[key] = controller.matrices(p)
            mats.append(cache[key])
        return interpolant(axes, *(np.array([m[j] for m in mats]).reshape(shape + mats[0][j].shape)
                                   for j in range(4)))

    def lmi(table, where):
        return controller.closed_loop_lmi_max_eigs_of(where, [table.matrices(p) for p in where])

    axes = [np.linspace(lo, hi, int(n)) for lo, hi, n in zip(box.lower, box.upper, sizes)]
    table = build(axes)
    vals, history, split = lmi(table, pts), [], None
    checked = np.arange(len(pts))
    for it in range(int(max_refinements) + 1):
        bad = checked[vals >= 0]
        history.append(dict(table=[len(a) for a in axes], nodes=int(np.prod([len(a) for a in axes])),
                            check_points=int(len(checked)), check_failed=int(len(bad)),
                            check_worst=float(vals.max()), split_axes=split))
        if not len(bad):
            if len(checked) == len(pts):
                break
            checked = np.arange(len(pts))                # the failing points pass: check everything again
            vals = lmi(table, pts)
            history[-1].update(check_points=len(pts), check_failed=int(np.sum(vals >= 0)),
                               check_worst=float(vals.max()))
            if np.all(vals < 0):
                break
            bad = checked[vals >= 0]
        if it == int(max_refinements):
            break
        best = None
        n0 = int(np.prod([len(a) for a in axes]))
        for cand in [(j,) for j in range(k)] + ([tuple(range(k))] if k > 1 else []):
            refined = _split_intervals(axes, pts[bad], cand)
            t = build(refined)
            v = lmi(t, pts[bad])
            added = int(np.prod([len(a) for a in refined])) - n0
            score = (len(bad) - int(np.sum(v >= 0))) / max(added, 1)
            if best is None or score > best[0]:
                best = (score, cand, refined, t, v)
        _, split, axes, table, vals = best
        split = list(split)
        checked = bad
    vals = vals if len(checked) == len(pts) else lmi(table, pts)
    i = int(np.argmax(vals))
    report = CertificateReport(points=pts, max_eig=vals, ok=bool(np.all(vals < 0)), n_failed=int(np.sum(vals >= 0)),
                               worst=float(vals[i]), worst_point=pts[i])
    return table, report, history


def lpv_grid_synthesis(problem: LPVGridProblem, options: LPVGridOptions | None = None) -> LPVGridResult:
    """Gridded LPV H-infinity synthesis with parameter-dependent Lyapunov matrices (module docstring).

    Parameters
    ----------
    problem : LPVGridProblem
    options : LPVGridOptions, optional

    Returns
    -------
    LPVGridResult
        ``result.check.ok`` tells whether the certificate passed the dense check
        within ``max_refinements`` rounds (it is returned either way; callers
        that need a certified controller must test it).

    Raises
    ------
    InfeasibleError
        The gridded LMIs are infeasible (rates too large for the bases).
    SolverError
        The SDP solver failed or its point fails the numpy check on the design grid.
    """
    opt = options or LPVGridOptions()
    if opt.controller.method == "central" and not (problem.R_basis.depends_on == () or problem.S_basis.depends_on == ()):
        if problem.rates.kind == "bounds" or problem.rates.include_frozen:
            raise ConfigError("ControllerOptions: method 'central' with several rate vertices needs R or S "
                              "constant (otherwise the controller depends on p_dot); use method 'explicit'")
    t_start = time.perf_counter()
    ctx = _Context(problem, opt)
    box = problem.box
    if problem.given_grid is not None:
        design = problem.given_grid
        checks = problem.given_grid
    else:
        design = tensor_grid(box, opt.grid)
        checks = check_points(box, opt.check_grid, opt.check_random, opt.seed)
    history = []
    guess = opt.gamma_guess
    for it in range(opt.max_refinements + 1):
        gmin, g1, Rk, Sk, rec = _solve_grid(ctx, design, opt, guess, probe=it == 0)
        guess = g1
        t0 = time.perf_counter()
        report = _check(ctx, Rk, Sk, g1, checks)
        rec.update(check_points=len(checks), check_failed=report.n_failed, check_worst=report.worst,
                   time_check=time.perf_counter() - t0)
        history.append(rec)
        if report.ok or problem.given_grid is not None or it == opt.max_refinements:
            break
        design = _add_points(design, report, opt.max_added, box)
    if opt.controller.method == "central":
        controller, controller_check, controller_history = _central_controller(ctx, Rk, Sk, g1, checks, opt)
    else:
        controller, controller_check, controller_history = LPVGridController(ctx, Rk, Sk, g1), None, []
    info = dict(state_scaling=ctx.sc.t, u_scaling=ctx.sc.su, y_scaling=ctx.sc.sy, frequency_scale=ctx.sc.omega,
                rate_model=problem.rates.kind, R_basis=problem.R_basis.labels(box.names),
                S_basis=problem.S_basis.labels(box.names), controller_method=opt.controller.method,
                controller_history=controller_history, time_total=time.perf_counter() - t_start)
    return LPVGridResult(gamma=g1, gamma_min=gmin, controller=controller, design_points=np.asarray(design),
                         R_coefficients=Rk, S_coefficients=Sk, check=report, history=history, info=info,
                         controller_check=controller_check, _ctx=ctx)


# --------------------------------------------------------------------------- frozen verification
def verify_frozen_controllers(result: LPVGridResult, points, *, rtol: float = 1e-6, controller=None) -> dict:
    """Frozen closed loops ``F_l(P(p), K(p))`` at ``points``: internal stability and H-infinity norm.

    The norm is computed by SLICOT AB13DD (``control.linfnorm``) and a second
    method (:func:`~lmicontrol.analysis.verify.verify_controller`); the
    closed-loop LMI of the controller is also evaluated.  ``controller`` (an object
    with ``frozen(p)`` and ``matrices(p)``, e.g. the interpolated table of
    :func:`refine_controller_table`) replaces ``result.controller``; its closed-loop
    LMI is evaluated through :meth:`LPVGridController.closed_loop_lmi_max_eig_of`.

    Returns
    -------
    dict
        ``n_points``, ``all_stable``, ``worst_norm``, ``worst_point``, ``n_above_gamma``
        (norm > gamma (1 + rtol)), ``norms`` (array), ``closed_loop_lmi_worst`` and ``failures``
        (list of (p, message) for points where the check could not be done).
    """
    pb = result._ctx.problem
    K = result.controller if controller is None else controller
    norms, lmis, failures, stable = [], [], [], []
    for p in np.asarray(points, float):
        try:
            Kp = K.frozen(p)
        except (VerificationError, SolverError) as exc:
            failures.append((p.tolist(), str(exc)))
            norms.append(np.inf)
            stable.append(False)
            continue
        Pp = pb.plant(p)
        Pp = control.ss(*Pp) if isinstance(Pp, tuple) else Pp
        ver = verify_controller(Pp, Kp, pb.nmeas, pb.ncon, result.gamma, rtol=rtol,
                                raise_on_failure=False)
        stable.append(ver["stable"])
        norms.append(ver["verified_norm"])
        if not ver["ok"] and ver["stable"] and ver["verified_norm"] <= result.gamma * (1 + rtol):
            failures.append((p.tolist(), ver["message"]))
        lmis.append(K.closed_loop_lmi_max_eig(p) if controller is None else
                    result.controller.closed_loop_lmi_max_eig_of(p, controller.matrices(p)))
    norms = np.asarray(norms)
    i = int(np.argmax(norms))
    return dict(n_points=len(norms), all_stable=bool(all(stable)), worst_norm=float(norms[i]),
                worst_point=np.asarray(points)[i].tolist(),
                n_above_gamma=int(np.sum(norms > result.gamma * (1 + rtol))), norms=norms,
                closed_loop_lmi_worst=float(max(lmis)) if lmis else np.nan, failures=failures)


# --------------------------------------------------------------------------- frozen LTI lower bound
def frozen_lti_bound(problem: LPVGridProblem, points, *, frequency_scale: float = 1.0,
                     hinf_options: HinfLmiOptions | None = None, admissible_only: bool = False) -> dict:
    """Largest frozen LTI-optimal gamma over ``points``: no scheduled controller beats it.

    At each point the H-infinity optimum of the frozen plant ``P(p)`` is bracketed
    by :func:`lmicontrol.synthesis.hinf_lmi.hinfsyn_lmi` (certified feasible
    ``gamma_lmi``, solver-infeasible ``gamma_lower``; the controller is verified
    there).  A constant ``p`` is an admissible trajectory whenever ``p_dot = 0`` is
    allowed by the rate model -- with an identity only where ``identity(p) = 0``
    (RTAC: ``p2 = 0``), which ``admissible`` marks.

    Parameters
    ----------
    frequency_scale : float
        Time scaling ``s -> s / omega_s`` of each frozen plant (does not change its norms).
    hinf_options : HinfLmiOptions, optional
        Options of ``hinfsyn_lmi``.
    admissible_only : bool
        Solve only at the admissible points (``bound`` is the same: the frozen optimum at a
        point that is not a constant trajectory bounds nothing); the others are dropped
        from the returned arrays and counted in ``skipped``.

    Returns
    -------
    dict
        ``points``, ``gamma_lmi`` and ``gamma_lower`` (arrays, NaN where the synthesis failed),
        ``admissible`` (bool array), ``bound`` (max ``gamma_lower`` over admissible points),
        ``bound_all`` (over all solved points), ``argmax`` (point of ``bound``), ``failures``
        (list of (p, error)), ``skipped`` (points not solved).
    """
    from .hinf_lmi import hinfsyn_lmi
    from ..errors import LmiControlError
    pts = np.asarray(points, float)
    rates = problem.rates

    def admissible(p):
        if rates.identity is None:
            return True
        f = np.asarray(rates.identity(p), float)
        return bool(np.all(np.abs(f[list(rates.identity_components)]) == 0))

    n_all = len(pts)
    if admissible_only:
        pts = pts[[admissible(p) for p in pts]]
    glmi, glow, adm, failures = [], [], [], []
    w = float(frequency_scale)
    for p in pts:
        P = problem.plant(p)
        A, B, C, D = P if isinstance(P, tuple) else control.ssdata(P)
        Ps = control.ss(A / w, B / np.sqrt(w), C / np.sqrt(w), D)
        try:
            res = hinfsyn_lmi(Ps, problem.nmeas, problem.ncon, options=hinf_options)
            glmi.append(res.gamma_lmi)
            glow.append(res.info.get("gamma_lower", res.gamma_lmi))
        except LmiControlError as exc:
            glmi.append(np.nan); glow.append(np.nan)
            failures.append((p.tolist(), f"{type(exc).__name__}: {str(exc)[:200]}"))
        adm.append(admissible(p))
    glmi, glow, adm = np.array(glmi), np.array(glow), np.array(adm)
    sel = np.where(adm & np.isfinite(glow))[0]
    i = int(sel[np.argmax(glow[sel])]) if sel.size else None
    return dict(points=pts, gamma_lmi=glmi, gamma_lower=glow, admissible=adm,
                bound=float(glow[i]) if i is not None else np.nan,
                bound_all=float(np.nanmax(glow)) if np.any(np.isfinite(glow)) else np.nan,
                argmax=pts[i].tolist() if i is not None else None, failures=failures, skipped=n_all - len(pts))
