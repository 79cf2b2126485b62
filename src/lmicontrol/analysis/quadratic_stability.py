"""Quadratic stability of polytopic (descriptor) systems, ``quadstab`` of thesis (5.4.21)-(5.4.22).

For ``E(a) x_dot = A(a) x`` with ``(E(a), A(a)) = sum_i a_i (E_i, A_i)`` (``a`` in
the unit simplex, the same weights for ``E`` and ``A``; ``E(a)`` invertible),
seek one ``Q > 0`` with

    A(a) Q E(a)^T + E(a) Q A(a)^T < 0      for every a               (5.4.21)

Then ``V(x) = x^T Q^-1 x`` (5.4.22) decreases along every trajectory for
*arbitrarily fast* variations of ``a(t)``: (5.4.21) is the congruence
``E (.) E^T`` of ``(E^-1 A) Q + Q (E^-1 A)^T < 0``.

Exactness of the vertex test
----------------------------
``F(a) = A(a) Q E(a)^T + E(a) Q A(a)^T = sum_{i,k} a_i a_k (A_i Q E_k^T + E_k Q A_i^T)``
is *quadratic* in ``a`` unless ``E`` is constant.

* ``E_i`` all equal (``relaxation="vertex"``, chosen by ``"auto"``): ``F`` is
  affine in ``a``, and ``F(Pi_i) < 0`` at the vertices is necessary and
  sufficient.
* Parameter-dependent ``E`` (``relaxation="pairwise"``, chosen by ``"auto"``):
  the vertex conditions ``F_ii = A_i Q E_i^T + E_i Q A_i^T < 0`` and the pair
  conditions ``F_ik = A_i Q E_k^T + A_k Q E_i^T + E_k Q A_i^T + E_i Q A_k^T <= 0``
  (``i < k``) imply ``F(a) = sum a_i^2 F_ii + sum_{i<k} a_i a_k F_ik < 0`` on the
  whole simplex -- sufficient, conservative.  The numpy certificate allows
  ``F_ik <= delta I`` with ``delta < 2 t / (N - 1)`` (``F_ii <= -t I``), since
  ``sum a_i^2 >= 1/N`` and ``sum_{i<k} a_i a_k <= (N - 1) / (2N)``.
* ``relaxation="vertex"`` with parameter-dependent ``E`` reproduces a pure
  vertex test (as ``quadstab`` applied to a polytopic descriptor model does):
  **not** a proof; the result then says ``covers_polytope = False`` and reports
  the largest eigenvalue of ``F(a)`` over seeded random points of the simplex.

Rescaling of stiff closed loops
-------------------------------
For any ``Q``, ``F(a)`` has an eigenvalue at least as negative as
``2 min Re lambda`` and one at least as large as ``2 max Re lambda`` of
``E^-1 A`` (Rayleigh quotients at the eigenvectors), so in the original
coordinates the data of (5.4.21) spans the whole spectrum of the closed loop:
for the manipulator loops of section 5.4.3 (poles from about ``-1e7`` to
``-1e-4``) eleven decades, which interior-point solvers cannot resolve in
double precision (Clarabel NumericalError, SCS not converging).  Both sides of
the test are invariant under two congruences: the variable change ``Q = T Q~ T^T``
and the constraint congruence ``L F L^T`` (``T``, ``L`` invertible).
``scaling="lyapunov"`` takes ``L = E_c^-1`` and ``T = Q0^(1/2)`` where ``Q0``
solves the Lyapunov equation of the polytope centre,
``M_c Q0 + Q0 M_c^T = -I`` with ``M_c = E_c^-1 A_c`` (``E_c``, ``A_c`` the vertex
means): in these coordinates ``Q~ = I`` gives ``F~ = -I`` at the centre, and
the SDP data are of order one whatever the spread of the poles.
``scaling="balance"`` is the diagonal similarity of
``scipy.linalg.matrix_balance`` (enough for mildly stiff systems).

Hand-written (small cvxpy SDP + numpy certificate): no maintained Python
library offers ``quadstab``.
"""
from __future__ import annotations

import time
import warnings
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg as sla
import cvxpy as cp

from ..errors import ConfigError, InfeasibleError, SolverError

__all__ = ["QuadraticStabilityResult", "quadratic_stability", "lyapunov_derivative"]


@dataclass
class QuadraticStabilityResult:
    """Result of :func:`quadratic_stability`.

    Attributes
    ----------
    Q : ndarray
        ``Q > 0`` of (5.4.21), in the original coordinates; ``P = Q^-1`` is the
        Lyapunov matrix of (5.4.22).
    margin : float
        ``t`` with ``F~_ii <= -t I`` in the coordinates of the solve, ``Q~ <= I``
        (``scaling="lyapunov"``: relative to the centre's ``-I``, so ``t = 1``
        would mean every vertex decays like the centre; ``"balance"``/``"none"``:
        normalized by ``||Q~||_2 <= 1``).
    relaxation : str
        ``"vertex"`` or ``"pairwise"``.
    covers_polytope : bool
        True when the certificate proves (5.4.21) on the whole polytope
        (constant ``E``, or the pairwise relaxation).
    certificate : dict
        numpy checks in the original coordinates: ``Q_min_eig``,
        ``Q_condition``, ``vertex_max_eig`` (worst ``F_ii``, relative to
        ``max ||F_ii||``), ``pair_max_eig`` (worst ``F_ik``), ``bound_ok``;
        ``sampled_max_eig``: largest relative eigenvalue of ``F(a)`` over
        ``n_check`` seeded random points of the simplex, and
        ``sampled_stable``: all ``E(a)^-1 A(a)`` Hurwitz there;
        ``scaled_vertex_max_eig``, ``scaled_pair_max_eig``, ``scaled_Q_min_eig``:
        the same checks in the coordinates of the solve (congruent, hence
        equivalent); ``scaled_rounding_bound``: estimate ``2 n eps ||A~|| ||Q~||
        ||E~||`` of the rounding error of the computed ``F~_ii`` -- the
        certificate requires ``F~_ii <= -scaled_rounding_bound I`` (and the pair
        bound with the same allowance), ``bound_ok``; ``rounding_bound``: the
        same estimate for the original-coordinate ``F_ii``, relative to
        ``max ||F_ii||`` (for stiff loops it exceeds ``|vertex_max_eig|``: the
        original-coordinate numbers are then reported, not relied on).
    info : dict
        Solver status and time, ``scaling``, ``state_scaling`` (the diagonal of
        ``"balance"``), ``reference_condition`` (condition number of ``Q0``).
    """

    Q: np.ndarray
    margin: float
    relaxation: str
    covers_polytope: bool
    certificate: dict = field(default_factory=dict)
    info: dict = field(default_factory=dict)

    @property
    def P(self) -> np.ndarray:
        """Lyapunov matrix ``P = Q^-1`` of (5.4.22)."""
        return np.linalg.inv(self.Q)


def _sym(M):
    return 0.5 * (M + M.T)


def lyapunov_derivative(A, E, Q):
    """``A Q E^T + E Q A^T`` (left side of (5.4.21))."""
    M = A @ Q @ E.T
    return M + M.T


def _lyapunov_scaling(Es, As):
    """``(L, T, cond Q0)`` of the ``"lyapunov"`` rescaling (module docstring); None if the centre is not Hurwitz."""
    N = len(As)
    Ec, Ac = sum(Es) / N, sum(As) / N
    L = np.linalg.inv(Ec)
    Mc = L @ Ac
    if float(np.max(np.linalg.eigvals(Mc).real)) >= 0:
        return None
    Q0 = _sym(sla.solve_continuous_lyapunov(Mc, -np.eye(Mc.shape[0])))
    w, V = np.linalg.eigh(Q0)
    if not w.min() > 0:
        return None
    return L, V * np.sqrt(w)[None, :], float(w.max() / w.min())


def quadratic_stability(E_vertices, A_vertices, *, relaxation: str = "auto", solver: str = "CLARABEL",
                        scaling="lyapunov", n_check: int = 500, seed: int = 0,
                        stability_tol: float = 1e-9) -> QuadraticStabilityResult:
    """Common quadratic Lyapunov function of a polytopic descriptor system (``quadstab``, (5.4.21)-(5.4.22)).

    Parameters
    ----------
    E_vertices : list of ndarray or None
        ``E_i`` (``None``: identity at every vertex).  Must be invertible.
    A_vertices : list of ndarray
        ``A_i``, paired with ``E_i`` (the same polytopic weights for both).
    relaxation : {"auto", "vertex", "pairwise"}
        See the module docstring; ``"auto"`` is exact for constant ``E`` and
        sufficient (pairwise) otherwise.
    solver : str
        cvxpy SDP solver.
    scaling : {"lyapunov", "balance", "none"} or bool
        Coordinates of the solve (module docstring, "Rescaling"); all are
        congruences (same feasibility), ``Q`` is returned in the original
        coordinates.  ``"lyapunov"`` falls back to ``"balance"`` when the
        polytope centre is not Hurwitz.  ``True`` means ``"balance"``, ``False``
        ``"none"``.
    n_check : int
        Seeded random points of the simplex (Dirichlet(1)) for the sampled checks.
    seed : int
    stability_tol : float
        Vertices whose ``E_i^-1 A_i`` has an eigenvalue with real part
        ``>= -stability_tol`` make the problem infeasible.

    Returns
    -------
    QuadraticStabilityResult

    Raises
    ------
    ConfigError
        Mismatched or non-square data, singular ``E_i``, unknown option.
    InfeasibleError
        A vertex is not Hurwitz, or no ``Q`` satisfies the conditions (the
        solver proves infeasibility or the best margin is not positive).
    SolverError
        The solver failed, or returned a point that fails the numpy certificate.
    """
    As = [np.atleast_2d(np.asarray(A, float)) for A in A_vertices]
    if not As:
        raise ConfigError("quadratic_stability: need at least one vertex")
    n = As[0].shape[0]
    Es = [np.eye(n) for _ in As] if E_vertices is None else [np.atleast_2d(np.asarray(E, float)) for E in E_vertices]
    if len(Es) != len(As):
        raise ConfigError(f"quadratic_stability: {len(Es)} E vertices for {len(As)} A vertices")
    for i, (E, A) in enumerate(zip(Es, As)):
        if A.shape != (n, n) or E.shape != (n, n):
            raise ConfigError(f"quadratic_stability: vertex {i}: A and E must be {n} x {n}, got {A.shape}, {E.shape}")
        if not (np.all(np.isfinite(A)) and np.all(np.isfinite(E))):
            raise ConfigError(f"quadratic_stability: vertex {i} has non-finite entries")
        s = np.linalg.svd(E, compute_uv=False)
        if s[-1] < 1e-12 * max(1.0, s[0]):
            raise ConfigError(f"quadratic_stability: E at vertex {i} is singular (sigma_min {s[-1]:.3g})")
    N = len(As)
    E_const = all(np.array_equal(E, Es[0]) for E in Es)
    if relaxation == "auto":
        relaxation = "vertex" if E_const else "pairwise"
    if relaxation not in ("vertex", "pairwise"):
        raise ConfigError(f"quadratic_stability: unknown relaxation {relaxation!r}")
    scaling = {True: "balance", False: "none"}.get(scaling, scaling) if isinstance(scaling, bool) else scaling
    if scaling not in ("lyapunov", "balance", "none"):
        raise ConfigError(f"quadratic_stability: scaling must be 'lyapunov', 'balance' or 'none', not {scaling!r}")
    covers = E_const or relaxation == "pairwise"

    # necessary condition: every vertex Hurwitz (clear message instead of a solver verdict)
    explicit = [np.linalg.solve(E, A) for E, A in zip(Es, As)]
    for i, M in enumerate(explicit):
        alpha = float(np.max(np.linalg.eigvals(M).real))
        if alpha >= -stability_tol:
            raise InfeasibleError(
                f"quadratic_stability: vertex {i} is not stable (spectral abscissa of E^-1 A = {alpha:.4g}); "
                "no common quadratic Lyapunov function exists. The closed loop is not stable at this "
                "corner of the parameter box: redesign the controller or shrink the box.")

    # congruences: constraint L F L^T, variable Q = T Q~ T^T (same feasibility)
    d = np.ones(n)
    ref_cond = None
    lyap = _lyapunov_scaling(Es, As) if scaling == "lyapunov" else None
    if scaling == "lyapunov" and lyap is None:
        scaling = "balance"                                                 # centre not Hurwitz
    if lyap is not None:
        L, T, ref_cond = lyap
        At = [L @ A @ T for A in As]
        Et = [L @ E @ T for E in Es]
    else:
        if scaling == "balance":                                            # x = D x~ (diagonal)
            _, (d, _perm) = sla.matrix_balance(sum(explicit) / N, permute=False, separate=True)
            d = np.asarray(d, float)
        L, T = np.diag(1.0 / d), np.diag(d)
        At = [A * d[None, :] / d[:, None] for A in As]
        Et = [E * d[None, :] / d[:, None] for E in Es]

    Qv = cp.Variable((n, n), symmetric=True, name="Q")
    t = cp.Variable(name="t")
    cons = [Qv << np.eye(n), Qv >> t * np.eye(n) if lyap is None else Qv >> 0, t <= 1.0]
    for A, E in zip(At, Et):
        M = A @ Qv @ E.T
        cons.append(_sym(M + M.T) << -t * np.eye(n))                       # (5.4.21) at vertex i
    if relaxation == "pairwise":
        for i in range(N):
            for k in range(i + 1, N):
                M = At[i] @ Qv @ Et[k].T + At[k] @ Qv @ Et[i].T
                cons.append(_sym(M + M.T) << 0)                              # cross terms a_i a_k
    prob = cp.Problem(cp.Maximize(t), cons)
    t0 = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        try:
            _solve(prob, solver)
        except cp.error.SolverError as exc:
            raise SolverError(f"quadratic_stability: solver {solver} failed ({exc}) with scaling {scaling!r}; "
                              "try solver='SCS' or scaling='lyapunov'") from exc
    info = dict(status=prob.status, solver=solver, time=time.perf_counter() - t0, scaling=scaling,
                state_scaling=d, reference_condition=ref_cond,
                n_vertices=N, n_pairs=N * (N - 1) // 2 if relaxation == "pairwise" else 0)
    if prob.status in (cp.INFEASIBLE, cp.INFEASIBLE_INACCURATE):
        raise InfeasibleError(f"quadratic_stability: the solver proved the {relaxation} conditions infeasible "
                              "(no common Q)")
    if Qv.value is None or t.value is None:
        raise SolverError(f"quadratic_stability: solver {solver} returned no point (status {prob.status})")
    tval = float(t.value)
    if not tval > 0:
        raise InfeasibleError(
            f"quadratic_stability: no common Q > 0 satisfies A_i Q E_i^T + E_i Q A_i^T < 0"
            + (" and the pairwise cross-term conditions" if relaxation == "pairwise" else "")
            + f" (best margin t = {tval:.3g} <= 0, status {prob.status}): the polytope is not quadratically "
            "stable" + (" (or the sufficient pairwise relaxation is too conservative; relaxation='vertex' "
                        "gives a vertex-only test that is not a proof)" if relaxation == "pairwise" else "") + ".")

    # ---------------------------------------------------------------- numpy certificate (coordinates of the solve)
    Qt = _sym(Qv.value)
    qmin = float(np.linalg.eigvalsh(Qt).min())
    Fv = [lyapunov_derivative(A, E, Qt) for A, E in zip(At, Et)]
    vmax = max(float(np.linalg.eigvalsh(F).max()) for F in Fv)
    pmax = -np.inf
    if relaxation == "pairwise":
        for i in range(N):
            for k in range(i + 1, N):
                M = At[i] @ Qt @ Et[k].T + At[k] @ Qt @ Et[i].T
                pmax = max(pmax, float(np.linalg.eigvalsh(M + M.T).max()))
    # rounding error of the computed F~ (products of the scaled data; Higham-style n eps |A||Q||E| estimate)
    qnorm = float(np.linalg.norm(Qt, 2))
    rnd = 2 * n * np.finfo(float).eps * qnorm * max(np.linalg.norm(A, 2) * np.linalg.norm(E, 2)
                                                     for A, E in zip(At, Et))
    # Q~ > 0 follows from F~ < 0 at a Hurwitz vertex (Lyapunov); it is checked as well
    if relaxation == "pairwise":
        bound_ok = qmin > 0 and vmax < -rnd and (N == 1 or max(pmax + rnd, 0.0) < 2 * (-vmax - rnd) / (N - 1))
    else:
        bound_ok = qmin > 0 and vmax < -rnd
    if not bound_ok:
        raise SolverError(
            f"quadratic_stability: the solver's point fails the numpy certificate (min eig Q {qmin:.3g}, "
            f"worst vertex {vmax:.3g}, worst pair {pmax:.3g}, rounding estimate {rnd:.3g}); numerical trouble, "
            "the result is not trusted. Try scaling='lyapunov' or another solver.")
    Q = _sym(T @ Qt @ T.T)                                                  # back to the original coordinates
    Q = Q / np.linalg.norm(Q, 2)

    # original coordinates: vertex and sampled checks (independent of the relaxation)
    rng = np.random.default_rng(seed)
    Forig = [lyapunov_derivative(A, E, Q) for A, E in zip(As, Es)]
    fscale = max(np.linalg.norm(F, 2) for F in Forig) or 1.0
    rounding = n * np.finfo(float).eps * max(np.linalg.norm(A, 2) * np.linalg.norm(E, 2) for A, E in zip(As, Es)) / fscale
    smax, sstable = -np.inf, True
    for a in rng.dirichlet(np.ones(N), size=n_check) if N > 1 else []:
        A = sum(w * M for w, M in zip(a, As))
        E = sum(w * M for w, M in zip(a, Es))
        smax = max(smax, float(np.linalg.eigvalsh(lyapunov_derivative(A, E, Q)).max()) / fscale)
        sstable = sstable and float(np.max(np.linalg.eigvals(np.linalg.solve(E, A)).real)) < 0
    cert = dict(Q_min_eig=float(np.linalg.eigvalsh(Q).min()), Q_condition=float(np.linalg.cond(Q)),
                vertex_max_eig=max(float(np.linalg.eigvalsh(F).max()) for F in Forig) / fscale,
                pair_max_eig=pmax, bound_ok=bool(bound_ok),
                scaled_vertex_max_eig=vmax, scaled_pair_max_eig=pmax, scaled_Q_min_eig=qmin,
                scaled_rounding_bound=float(rnd), rounding_bound=float(rounding),
                sampled_max_eig=smax, sampled_stable=bool(sstable), n_check=int(n_check) if N > 1 else 0)
    return QuadraticStabilityResult(Q=Q, margin=tval, relaxation=relaxation, covers_polytope=bool(covers),
                                    certificate=cert, info=info)


def _solve(prob, solver):
    """The one SDP solve of this module (the lead may route it through ``lmi.solve_sdp``)."""
    prob.solve(solver=solver)
