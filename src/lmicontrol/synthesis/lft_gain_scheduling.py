"""LFT gain-scheduled H-infinity synthesis (Apkarian & Gahinet 1995; thesis section 4.3).

The LPV plant is an upper LFT ``F_u(P(s), Theta)`` in normalized parameters,
``Theta = blockdiag(theta_1 I_r1, ..., theta_K I_rK)``, ``|theta_i| <= 1``
(4.3.1)-(4.3.8).  The controller ``K(s)`` has inputs ``[y, theta-channel]`` and
outputs ``[u, theta-channel]`` and is scheduled as ``u = F_l(K, Theta) y``
(4.3.6), positive feedback.  Plant ordering (4.3.8): inputs
``[theta-channel (r), w (m1), u (m2)]``, outputs ``[theta-channel (r), z (p1), y (p2)]``.

Algorithm
---------
1. LMIs (4.3.9)-(4.3.12) in ``(R, S, L3, J3)`` with ``L3, J3`` in the set
   ``L_Delta`` of matrices commuting with Theta (a full symmetric block per
   parameter, scalar for a non-repeated one); gamma minimized by bisection.
2. Reconstruction (section 4.3.1): ``M N^T = I - R S`` from the SVD, ``X_cl``
   from (4.3.17), the scaling ``L`` of (4.3.18)-(4.3.19) and the LMI
   (4.3.21)-(4.3.23) for the controller data ``Omega``.
3. Verification: every returned controller is checked at the corners of the
   parameter box and at random frozen Theta (seeded): closed loop internally
   stable and H-infinity norm at most gamma; a failure raises
   :class:`~lmicontrol.errors.VerificationError`.  With a ``gamma_ladder``
   (option), steps 2-3 are repeated at ``f * gamma_lmi`` for the factors in
   order and the first verified controller is returned (needed when the LMI
   certificate does not cover the box, as for the RTAC in the thesis form).

Scalings of the parameter channels
----------------------------------
The thesis LMIs (``scaling_form="thesis"``) put gamma on the theta channels as
well: ``-gamma L`` and ``-gamma L^-1`` (4.3.9), (4.3.10), (4.3.22).  The
scaled-small-gain certificate they give is ``||T|| < gamma`` for *all*
trajectories with ``||Theta(t)|| <= 1/gamma`` -- it covers the normalized
box only when gamma <= 1 (the missile, gamma ~ 0.34).  ``scaling_form="unit"``
uses ``-L`` and ``-L^-1`` on the theta channels and gamma only on the
performance channel, which certifies ``||T|| < gamma`` for ``||Theta(t)|| <= 1``
whatever gamma; gamma then enters linearly and is minimized in one SDP.

Numerical safeguards (all options of :class:`LFTSynthesisOptions`).  The
missile (chapter 7) is badly conditioned at the optimum: its weights span 0.2
to 1e4 rad/s and the corner ``M_alpha = 0`` puts a plant pole at s = 0, so the
infimum of (4.3.9)-(4.3.12) is approached only as ``R, S`` grow.  What the
missile needs (each measured to be necessary, see ``benchmarks/lft_results.md``):

* ``frequency_scale``: time scaling ``s -> s / omega_s`` of the plant (100 for
  the missile), undone on the controller;
* ``gamma_backoff``: the controller is built at ``1.1 gamma_lmi``, and
  ``reconstruction_split`` computes ``(R, S, L3, J3)`` at
  ``gamma_lmi 1.1^0.5`` so that the controller LMI has a margin;
* ``decay_fraction``: that last solve uses ``A + alpha I`` (margin in the
  directions where gamma does not enter);
* ``centering="trace"``: ``min trace(R) + trace(S)`` with the coupling tightened
  to ``[[R, beta I], [beta I, S]] >= 0`` (``coupling_beta``) -- a bound
  ``kappa`` on ``R, S, L3, J3`` (``centering="kappa"``) leaves every variable
  free below the bound and fails;
* ``rebalance_iterations``: the plant is put in coordinates where a solution is
  balanced (``R = S``, ``L3 = J3``; state similarity and theta-channel
  transformations commuting with Theta, neither changing the problem);
* ``scaling_completion="balanced"``: ``L1 = L3``, ``L2 = L3^1/2 (L3 - J3^-1)^1/2``
  in (4.3.18) (``"identity"``: ``L2 = I``, ``L1 = (L3 - J3^-1)^-1``, nearly
  singular ``L`` when ``L3 J3 >> 1``); both commute with the structure, unlike
  the thesis's ``L2 = U^T`` from an SVD for repeated blocks;
* symmetric split ``M = U Sigma^1/2``, ``N = V Sigma^1/2`` of ``I - R S``;
* the Omega LMI (4.3.21) solved after the congruence ``diag(X_cl^-1/2, I, I)``
  and a QR normalization of its outer factors (``reconstruction="x_cl"``); the
  alternative ``reconstruction="congruence"`` (change of variables, no
  ``X_cl``) works on small problems but not on the missile.

The thesis's code assumes as many exogenous inputs as errors (``m1 = p1``);
the scaled bounded-real lemma used here does not (the missile has m1 = 1, p1 = 2).
"""
from __future__ import annotations

import logging
import math
import time
from dataclasses import dataclass, field, asdict, replace

import numpy as np
import scipy.linalg as sla
import control
import cvxpy as cp

from ..errors import ConfigError, InfeasibleError, SolverError, VerificationError
from ..lft import theta_matrix, upper_lft, lower_lft
from ..lmi import SolverPolicy, blkdiag, explicit_projection_solution, solve_sdp, sym
from ..options import KernelOptionsMixin, options_from_mapping
from ..analysis.verify import VerifyOptions, verify_controller
from .rs_lmis import controller_from_transformed

__all__ = ["LFTSynthesisOptions", "LFTGainScheduledResult", "lft_gain_scheduled_hinf", "lft_lmi_gamma", "lft_lmis_feasible",
           "partition_lft_plant", "verify_gain_scheduled"]

_log = logging.getLogger(__name__)


# --------------------------------------------------------------------------------------
# Options and result
# --------------------------------------------------------------------------------------
# statuses after which an LFT solve is not retried with the fallback solver
_LFT_USABLE = ("optimal", "optimal_inaccurate", "infeasible", "unbounded")


@dataclass
class LFTSynthesisOptions(KernelOptionsMixin):
    """Options of :func:`lft_gain_scheduled_hinf`.

    Attributes
    ----------
    scaling_form : {"thesis", "unit"}
        See the module docstring.  ``"thesis"`` reproduces (4.3.9)-(4.3.12)
        (certificate for ``||Theta|| <= 1/gamma``); ``"unit"`` certifies the
        normalized box ``||Theta|| <= 1``.
    gamma_backoff : float
        The controller is reconstructed at ``gamma = gamma_backoff * gamma_lmi``
        (the LMIs are badly conditioned at the optimum) when ``gamma_ladder`` is
        empty.  Also sets the reconstruction margin, see ``reconstruction_split``.
    gamma_ladder : tuple of float
        Rule, fixed before any controller is looked at, for the level at which the
        controller is built when gamma is minimized (``gamma=None``; a ladder with a
        prescribed gamma is a :class:`ConfigError`).  Empty (default): one attempt
        at ``gamma_backoff * gamma_lmi``, as without the option.  Otherwise, for each
        factor ``f`` in the given order, the controller is reconstructed at
        ``gamma = f * gamma_lmi`` (exactly as for a prescribed gamma of that value:
        ``(R, S, L3, J3)`` at ``gamma / gamma_backoff ** reconstruction_split``) and
        verified on the frozen parameter box (corners + ``n_random`` points); the
        first rung whose reconstruction succeeds *and* whose verification passes is
        returned.  Every attempt -- ``factor``, ``gamma``, ``outcome``
        (``"passed"``, ``"reconstruction_failed"``, ``"verification_failed"``),
        ``reason``, ``time`` (and ``frozen_worst_norm`` for the rung returned) --
        is recorded in ``result.info["gamma_ladder"]``; if no rung passes,
        :class:`VerificationError` (some rung failed the verification) or
        :class:`SolverError` (all failed in the reconstruction) lists them all.
        Why: in the thesis form the LMI certificate covers only
        ``||Theta|| <= 1/gamma``, which for ``gamma > 1`` is not the parameter box
        (RTAC: gamma_lmi = 4.45 and no certificate covers the box, see
        :func:`lmicontrol.lpv_plants.rtac_lft_plant`); whether a controller works
        on the box is then decided by the frozen-parameter check, not by the LMIs.
        The ladder makes that choice by a rule stated in advance (the factors are
        part of the configuration) instead of by trying levels against the check
        and keeping one.  The returned gamma is the verified frozen bound of the
        rung, not a certified LPV level.  Factors must be >= 1.
    bisection_rtol : float
        Relative width of the final gamma bracket.
    gamma_upper : float
        First upper bound tried (doubled until feasible, at most ``gamma_max``).
    gamma_max : float
    frequency_scale : float or "auto"
        ``omega_s`` of the time scaling ``s -> s / omega_s`` (1: none).  ``"auto"``
        takes the geometric mean of the smallest and largest nonzero eigenvalue
        moduli of ``A``.  Which values work for the case studies is recorded in
        ``benchmarks/lft_results.md``.
    io_scaling : bool
        Diagonal scaling of controls, measurements and theta channels before
        the LMIs (:func:`_io_scaled_plant`), undone on the controller.
    bound_variables : bool
        Compute the centred (well-conditioned) solution at the final gamma
        (see ``centering``); False keeps the first feasible point.
    kappa_max : float
        Hard bound ``R, S, L3, J3 <= kappa_max I`` in every solve, bisection
        included (keeps the SDPs bounded).  ``gamma_lmi`` depends on it when the
        infimum needs unbounded ``R, S``.
    reconstruction_split : float
        ``(R, S, L3, J3)`` for the reconstruction are computed at
        ``gamma_rs = gamma / gamma_backoff ** reconstruction_split`` and the
        Omega LMI at ``gamma``; the gap is the strictness margin of (4.3.21)
        (0: none, the Omega LMI is then only feasible up to round-off).  With a
        prescribed gamma, ``gamma_rs`` falls back on gamma if infeasible.
    decay_fraction : float
        The final ``(R, S, L3, J3)`` solve uses ``A + alpha I`` with ``alpha =
        decay_fraction * min |Re eig(A)|`` (divided by 4 until feasible, 0 at
        worst).  The LMIs (4.3.9), (4.3.10) contain directions (e.g. states
        with ``C2 x = 0``) where gamma does not enter; without the shift their
        margin, and the controller LMI's, is only the solver round-off -- on the
        missile, whose weights span 0.2 to 1e4 rad/s, 1e-8 of the LMI norm.
    centering : {"kappa", "trace"}
        Objective of the well-conditioned solve: the bound ``kappa`` or
        ``trace(R) + trace(S)`` (with ``kappa <= trace_kappa_bound``).
    trace_kappa_bound : float
    kappa_relax : float or None
        After the smallest ``kappa*``, the margin ``t`` of (4.3.9), (4.3.10)
        (``<= -t I``) is maximized under ``kappa <= kappa_relax kappa*``
        (None: skip).  Needed because the outer factors contain directions where
        gamma does not enter, whose margin is otherwise only ``lmi_margin``.
    coupling_beta : float
        In the final (reconstruction) solve only, the coupling LMIs (4.3.11),
        (4.3.12) are tightened to ``[[R, beta I], [beta I, S]] >= 0`` and
        ``[[L3, beta I], [beta I, J3]] >= 0``.
    rebalance_iterations : int
        Before the final solve, the plant is put in coordinates where the
        previous solution is balanced (``R = S`` diagonal by a state
        similarity; ``L3 = J3`` by a theta-channel transformation commuting
        with Theta).  Neither changes the problem, only its conditioning.
    feasibility_rtol : float
        A solver point is accepted when (checked in numpy) the strict LMIs
        (4.3.9), (4.3.10) have negative largest eigenvalue and the couplings
        (4.3.11), (4.3.12) smallest eigenvalue above ``-feasibility_rtol``
        times their size.
    lmi_margin : float
        Strictness: every strict LMI is imposed as ``<= -lmi_margin I``.
    coupling_margin : float
        ``[[R, I], [I, S]] >= coupling_margin I`` and the same for ``(L3, J3)``;
        the latter must be strictly positive definite for ``L1`` to exist.
    reconstruction : {"congruence", "x_cl"}
        ``"x_cl"``: the thesis route of section 4.3.1 -- ``X_cl`` from (4.3.17)
        and the LMI (4.3.21)-(4.3.23) in ``Omega`` (default).  ``"congruence"``:
        the same bounded-real LMI after the congruence with
        ``[[R, I], [M^T, 0]]``, affine in transformed controller data and free of
        ``X_cl`` (whose condition number grows like ``||R|| ||S||``); see
        :func:`_reconstruct_congruence` (which form works for the case studies:
        ``benchmarks/lft_results.md``).
    scaling_completion : {"balanced", "identity"}
        Choice of ``L1, L2`` in (4.3.18), see :func:`_scaling_L`.
    theta_scaling_bound : float or None
        In the final solve (after rebalancing, where ``L3 ~ J3``), also
        ``L3, J3 <= theta_scaling_bound I``: this bounds ``L3 J3``, hence the
        condition number of ``L``.  None: only ``kappa``.
    omega_congruence : bool
        Solve the Omega LMI after the congruence with ``X_cl^-1/2``.
    omega_margin_fraction : float
        The Omega LMI is solved in two steps: the best margin ``t*`` (most
        negative largest eigenvalue) under ``||Omega|| <= omega_norm_bound``,
        then the smallest ``||Omega||`` keeping ``omega_margin_fraction * t*``.
    omega_norm_bound : float or None
        Bound on the (normalized) controller data in the Omega LMI; None (default):
        none -- a bound of 1e6 made the missile's Omega LMI infeasible.
    solver : SolverPolicy
        How every SDP is solved: cvxpy's default solver options, no fallback
        solver by default (on the RTAC data Clarabel fails in the unit form and
        SCS then takes about a minute and returns points that fail the numpy
        check; that problem is infeasible, no LFT certificate covers the RTAC
        box).  A prescribed gamma whose solve fails is retried with SCS.
    verify : VerifyOptions
        Frozen-parameter verification: ``n_points`` random frozen Theta besides
        the corners (``seed``), norms may exceed gamma by ``rtol``, the
        Hamiltonian cross-check at the ``crosscheck`` points ("corners", "all",
        "none").
    """

    scaling_form: str = "thesis"
    gamma_backoff: float = 1.1
    gamma_ladder: tuple = ()
    bisection_rtol: float = 2e-3
    gamma_upper: float = 1.0
    gamma_max: float = 1e6
    frequency_scale: float | str = 1.0
    io_scaling: bool = False
    bound_variables: bool = True
    kappa_max: float = 1e9
    lmi_margin: float = 1e-7
    coupling_margin: float = 1e-7
    reconstruction_split: float = 0.5
    decay_fraction: float = 0.5
    centering: str = "trace"
    trace_kappa_bound: float = 1e6
    kappa_relax: float | None = None
    coupling_beta: float = 1.05
    rebalance_iterations: int = 1
    feasibility_rtol: float = 1e-8
    reconstruction: str = "x_cl"
    scaling_completion: str = "balanced"
    theta_scaling_bound: float | None = 100.0
    omega_congruence: bool = True
    omega_margin_fraction: float = 0.5
    omega_norm_bound: float | None = None
    solver: SolverPolicy = SolverPolicy(options={}, usable_statuses=_LFT_USABLE)
    verify: VerifyOptions = VerifyOptions(crosscheck="corners", n_points=200)

    @classmethod
    def from_config(cls, spec) -> "LFTSynthesisOptions":
        """Options from a config mapping (``designs/<id>/synthesis``); unknown keys are a ConfigError."""
        return options_from_mapping(cls, spec)

    def __post_init__(self):
        if self.scaling_form not in ("thesis", "unit"):
            raise ConfigError(f"scaling_form must be 'thesis' or 'unit', not {self.scaling_form!r}")
        if not self.gamma_backoff >= 1.0:
            raise ConfigError("gamma_backoff must be >= 1")
        if isinstance(self.gamma_ladder, (int, float, str)) or self.gamma_ladder is None:
            raise ConfigError(f"gamma_ladder must be a sequence of factors, not {self.gamma_ladder!r}")
        try:
            self.gamma_ladder = tuple(float(f) for f in self.gamma_ladder)
        except (TypeError, ValueError) as exc:
            raise ConfigError(f"gamma_ladder must be a sequence of numbers: {exc}") from exc
        if not all(math.isfinite(f) and f >= 1.0 for f in self.gamma_ladder):
            raise ConfigError(f"gamma_ladder factors must be finite and >= 1, got {self.gamma_ladder}")
        if self.verify.crosscheck not in ("corners", "all", "none"):
            raise ConfigError("verify.crosscheck must be 'corners', 'all' or 'none'")
        if not (isinstance(self.frequency_scale, str) and self.frequency_scale == "auto"):
            if not float(self.frequency_scale) > 0:
                raise ConfigError("frequency_scale must be > 0 or 'auto'")


@dataclass
class LFTGainScheduledResult:
    """Result of :func:`lft_gain_scheduled_hinf`.

    Attributes
    ----------
    controller : control.StateSpace
        ``K(s)``, inputs ``[y (p2), theta-channel (r)]``, outputs
        ``[u (m2), theta-channel (r)]`` (4.3.13); scheduled as ``u = F_l(K, Theta) y``.
    gamma : float
        Performance level the controller was built for and verified against
        (``gamma_lmi`` times the ``gamma_backoff`` or the chosen ``gamma_ladder``
        factor, or the prescribed gamma).
    gamma_lmi : float
        Optimal gamma of the LMIs (4.3.9)-(4.3.12) (upper end of the bisection bracket).
    order : int
        Number of controller states ``k``.
    block_sizes : list of int
        ``[r_1, ..., r_K]`` of Theta.
    frozen_worst_norm : float
        Largest closed-loop H-infinity norm over the verified frozen Theta.
    frozen_points : int
        Number of frozen Theta checked (corners + random).
    info : dict
        Timings, solver data, conditioning, scaling form, the certified
        ``||Theta||`` radius, the frozen Theta of the worst norm, ...; with a
        ``gamma_ladder``, ``"gamma_ladder"`` (every attempt) and
        ``"gamma_ladder_factor"`` (the factor returned).
    """

    controller: control.StateSpace
    gamma: float
    gamma_lmi: float
    order: int
    block_sizes: list
    frozen_worst_norm: float
    frozen_points: int
    info: dict = field(default_factory=dict)

    @property
    def r(self) -> int:
        return int(sum(self.block_sizes))

    def scheduled(self, theta) -> control.StateSpace:
        """Frozen controller ``F_l(K, Theta(theta))`` at normalized ``theta``."""
        return lower_lft(self.controller, theta_matrix(theta, self.block_sizes), self.r)


# --------------------------------------------------------------------------------------
# Plant partition (4.3.8)
# --------------------------------------------------------------------------------------
def partition_lft_plant(P, block_sizes, nmeas: int, ncon: int) -> dict:
    """Split ``P`` of (4.3.8) into its blocks.

    Returns
    -------
    dict
        ``A, B_th, B1, B2, C_th, C1, C2, D_thth, D_th1, D_th2, D_1th, D11, D12,
        D_2th, D21, D22`` and the sizes ``n, r, m1, m2, p1, p2``.
    """
    A, B, C, D = control.ssdata(P)
    r = int(sum(block_sizes))
    n = A.shape[0]
    m, p = B.shape[1], C.shape[0]
    m1, p1 = m - r - ncon, p - r - nmeas
    if min(m1, p1) < 0 or ncon < 1 or nmeas < 1:
        raise ConfigError(f"partition_lft_plant: plant with {m} inputs / {p} outputs cannot hold "
                          f"r = {r} theta channels, {ncon} controls and {nmeas} measurements")
    iu = [slice(0, r), slice(r, r + m1), slice(r + m1, m)]
    iy = [slice(0, r), slice(r, r + p1), slice(r + p1, p)]
    out = dict(A=A, B_th=B[:, iu[0]], B1=B[:, iu[1]], B2=B[:, iu[2]],
               C_th=C[iy[0]], C1=C[iy[1]], C2=C[iy[2]], n=n, r=r, m1=m1, m2=ncon, p1=p1, p2=nmeas)
    names = ["th", "1", "2"]
    for a, ra in zip(names, iy):
        for b, cb in zip(names, iu):
            key = "D11" if (a, b) == ("1", "1") else "D12" if (a, b) == ("1", "2") else \
                "D21" if (a, b) == ("2", "1") else "D22" if (a, b) == ("2", "2") else f"D_{a}{b}"
            out[key] = D[ra, cb]
    return out


# --------------------------------------------------------------------------------------
# Helpers
# --------------------------------------------------------------------------------------
def _structured_variable(block_sizes, name):
    """Symmetric variable in L_Delta: one full symmetric block per parameter (4.3.12)."""
    blocks = [cp.Variable((ri, ri), symmetric=True, name=f"{name}{i}") for i, ri in enumerate(block_sizes)]
    r = int(sum(block_sizes))
    if len(blocks) == 1:
        return blocks[0], blocks
    rows = []
    for i, Bi in enumerate(blocks):
        row = []
        for j, rj in enumerate(block_sizes):
            row.append(Bi if i == j else np.zeros((block_sizes[i], rj)))
        rows.append(row)
    return cp.bmat(rows), blocks


def _io_scaled_plant(P, block_sizes, nmeas, ncon):
    """Diagonal scalings that leave every frozen closed loop unchanged (hand-written).

    * controls ``u = Su u~``: unit column norms of ``[B2; D_theta2; D12]``;
    * measurements ``y~ = Sy y``: unit row norms of ``[C2, D_2theta, D21]``;
    * theta channels ``w~ = d w``, ``z~ = d z`` (one scalar per block, commutes with
      Theta): ``||B_theta,i|| = ||C_theta,i||`` after scaling.

    Returns the scaled plant and ``(Su, Sy)`` (diagonals), to be undone on the controller.
    """
    A, B, C, D = control.ssdata(P)
    m, p = B.shape[1], C.shape[0]
    r = int(sum(block_sizes))
    cols = np.vstack([B[:, m - ncon:], D[:, m - ncon:]])
    u_scale = 1.0 / np.maximum(np.linalg.norm(cols, axis=0), 1e-300)
    rows = np.hstack([C[p - nmeas:], D[p - nmeas:]])
    y_scale = 1.0 / np.maximum(np.linalg.norm(rows, axis=1), 1e-300)
    d = np.ones(r)
    k = 0
    for ri in block_sizes:
        sl = slice(k, k + ri)
        nb = np.linalg.norm(np.vstack([B[:, sl], D[r:, sl]]))
        nc = np.linalg.norm(np.hstack([C[sl], D[sl, r:]]))
        if nb > 0 and nc > 0:
            d[sl] = np.sqrt(nb / nc)
        k += ri
    in_s = np.concatenate([1.0 / d, np.ones(m - r - ncon), u_scale])     # w = d^-1 w~, u = Su u~
    out_s = np.concatenate([d, np.ones(p - r - nmeas), y_scale])         # z~ = d z,  y~ = Sy y
    return (control.ss(A, B * in_s[None, :], out_s[:, None] * C, out_s[:, None] * D * in_s[None, :]),
            u_scale, y_scale)


def _frequency_scale(A, option):
    if isinstance(option, str):
        mod = np.abs(np.linalg.eigvals(A)) if A.size else np.array([])
        mod = mod[mod > 1e-9 * max(1.0, mod.max(initial=0.0))]
        return float(np.sqrt(mod.min() * mod.max())) if mod.size else 1.0
    return float(option)


def _solve(problem, policy):
    """Solve a cvxpy problem under ``policy``; returns its status (``"solver_error (NAME): ..."`` if it raised)."""
    rec = solve_sdp(problem, policy)
    return f"solver_error ({rec.solver}): " + rec.error[:80] if rec.failed else rec.status


# --------------------------------------------------------------------------------------
# Step 1: the LMIs (4.3.9)-(4.3.12)
# --------------------------------------------------------------------------------------
class _CharacterizationLMIs:
    """The LMI system (4.3.9)-(4.3.12) for a plant partition (generalized to m1 != p1)."""

    def __init__(self, parts, block_sizes, options: LFTSynthesisOptions):
        self.p = parts
        self.block_sizes = list(block_sizes)
        self.opt = options
        p = parts
        n, r, m1, p1 = p["n"], p["r"], p["m1"], p["p1"]
        self.B1h = np.hstack([p["B_th"], p["B1"]])                       # hat B1
        self.C1h = np.vstack([p["C_th"], p["C1"]])                       # hat C1
        self.D11h = np.block([[p["D_thth"], p["D_th1"]], [p["D_1th"], p["D11"]]])
        D12h = np.vstack([p["D_th2"], p["D12"]])
        D21h = np.hstack([p["D_2th"], p["D21"]])
        # Outer factors N_R, N_S: bases of ker [B2^T, D12h^T] and ker [C2, D21h].
        NR0 = sla.null_space(np.hstack([p["B2"].T, D12h.T]))
        NS0 = sla.null_space(np.hstack([p["C2"], D21h]))
        self.NR = sla.block_diag(NR0, np.eye(r + m1))
        self.NS = sla.block_diag(NS0, np.eye(r + p1))
        self.decay = 0.0

    def build(self, gamma, gamma_is_variable=False, beta=1.0, margin=None, theta_bound=None):
        """cvxpy variables and constraints at fixed gamma (or gamma a variable, unit form).

        ``beta`` tightens the coupling LMIs to ``[[R, beta I], [beta I, S]] >= 0``;
        ``margin`` (a cvxpy expression ``t``) imposes (4.3.9), (4.3.10) as ``<= -t I``
        instead of ``<= -lmi_margin I``.
        """
        p, opt = self.p, self.opt
        n, r, m1, p1 = p["n"], p["r"], p["m1"], p["p1"]
        A = p["A"] + self.decay * np.eye(n)      # decay-rate shift (0 for (4.3.9)-(4.3.12) proper)
        R = cp.Variable((n, n), symmetric=True, name="R")
        S = cp.Variable((n, n), symmetric=True, name="S")
        if r:
            L3, _ = _structured_variable(self.block_sizes, "L3_")
            J3, _ = _structured_variable(self.block_sizes, "J3_")
        g_perf = cp.Variable(nonneg=True, name="gamma") if gamma_is_variable else gamma
        g_th = 1.0 if (opt.scaling_form == "unit" or gamma_is_variable) else gamma

        def scal(Y3, q):  # diag(g_th Y3, g_perf I_q)   -- theta channels, performance channels
            perf = g_perf * np.eye(q) if q else None
            if r and q:
                return blkdiag(g_th * Y3, perf)
            return g_th * Y3 if r else perf

        def plain(Y3, q):  # diag(Y3, I_q)
            if r and q:
                return blkdiag(Y3, np.eye(q))
            return Y3 if r else np.eye(q)

        # (4.3.9), generalized: N_R^T [[AR+RA', R C1h', B1h Jin], [C1h R, -Gout(J3), D11h Jin],
        #                              [Jin B1h', Jin D11h', -Gin(J3)]] N_R < 0
        Jin = plain(J3 if r else None, m1)
        lmi_R = cp.bmat([
            [A @ R + R @ A.T, R @ self.C1h.T, self.B1h @ Jin],
            [self.C1h @ R, -scal(J3 if r else None, p1), self.D11h @ Jin],
            [Jin @ self.B1h.T, Jin @ self.D11h.T, -scal(J3 if r else None, m1)]])
        # (4.3.10): N_S^T [[A'S+SA, S B1h, C1h' Lout], [B1h' S, -Gin(L3), D11h' Lout],
        #                  [Lout C1h, Lout D11h, -Gout(L3)]] N_S < 0
        Lout = plain(L3 if r else None, p1)
        lmi_S = cp.bmat([
            [A.T @ S + S @ A, S @ self.B1h, self.C1h.T @ Lout],
            [self.B1h.T @ S, -scal(L3 if r else None, m1), self.D11h.T @ Lout],
            [Lout @ self.C1h, Lout @ self.D11h, -scal(L3 if r else None, p1)]])
        eps, cm = (opt.lmi_margin if margin is None else margin), opt.coupling_margin
        kappa = cp.Variable(nonneg=True, name="kappa")
        cons = [
            sym(self.NR.T @ lmi_R @ self.NR) << -eps * np.eye(self.NR.shape[1]),
            sym(self.NS.T @ lmi_S @ self.NS) << -eps * np.eye(self.NS.shape[1]),
            sym(cp.bmat([[R, beta * np.eye(n)], [beta * np.eye(n), S]])) >> cm * np.eye(2 * n),   # (4.3.11)
            R << kappa * np.eye(n), S << kappa * np.eye(n), kappa <= opt.kappa_max,
        ]
        if r:
            cons += [sym(cp.bmat([[L3, beta * np.eye(r)], [beta * np.eye(r), J3]])) >> cm * np.eye(2 * r),  # (4.3.12)
                     L3 << kappa * np.eye(r), J3 << kappa * np.eye(r)]
            if theta_bound is not None:
                cons += [L3 << theta_bound * np.eye(r), J3 << theta_bound * np.eye(r)]
        variables = dict(R=R, S=S, L3=L3 if r else None, J3=J3 if r else None, kappa=kappa,
                         gamma=g_perf if gamma_is_variable else None)
        return variables, cons

    def solve(self, gamma, minimize_kappa):
        """Solve at fixed gamma; returns (feasible, values dict, status).

        ``minimize_kappa=False``: plain feasibility of (4.3.9)-(4.3.12)
        (bisection).  ``True``: the solution used for the reconstruction -- the
        smallest bound ``kappa`` on ``R, S, L3, J3`` with the coupling LMIs
        tightened to ``[[R, beta I], [beta I, S]] >= 0`` (``beta =
        coupling_beta``), which keeps ``I - R S`` and ``L3 - J3^-1`` away from
        singularity (``R S >= beta^2``, ``L3 J3 >= beta^2``).  If that problem
        fails numerically, the feasible point is returned.
        """
        v, cons = self.build(gamma)
        prob = cp.Problem(cp.Minimize(0), cons)
        status = _solve(prob, self.opt.solver)
        if status not in ("optimal", "optimal_inaccurate"):
            return False, None, status
        vals = self._values(v)
        ok, worst = self.check(vals, gamma)
        if not ok:
            return False, vals, f"{status} but relative residual {worst:.2e} > 0"
        if not minimize_kappa:
            return True, vals, status
        v_k, cons_k = self.build(gamma, beta=self.opt.coupling_beta,
                                 theta_bound=self.opt.theta_scaling_bound)
        if self.opt.centering == "trace":
            cons_k.append(v_k["kappa"] <= self.opt.trace_kappa_bound)
            objective = cp.trace(v_k["R"]) + cp.trace(v_k["S"])
        else:
            objective = v_k["kappa"]
        prob_k = cp.Problem(cp.Minimize(objective), cons_k)
        status_k = _solve(prob_k, self.opt.solver)
        if status_k in ("optimal", "optimal_inaccurate") and v_k["kappa"].value is not None:
            vals_k = self._values(v_k)
            if self.check(vals_k, gamma, strict=True)[0]:
                vals = vals_k
        vals["kappa_status"] = status_k
        if self.opt.kappa_relax is None:
            return True, vals, status
        # Largest margin t of (4.3.9), (4.3.10) under kappa <= kappa_relax kappa*: the
        # directions of the outer factors where gamma does not enter (e.g. x with C2 x = 0
        # in (4.3.10)) otherwise keep only the tiny lmi_margin, and so does the Omega LMI.
        t = cp.Variable(name="t")
        v_t, cons_t = self.build(gamma, beta=self.opt.coupling_beta, margin=t,
                                 theta_bound=self.opt.theta_scaling_bound)
        if self.opt.centering == "trace":
            trace_star = float(np.trace(vals["R"]) + np.trace(vals["S"]))
            cons_t += [cp.trace(v_t["R"]) + cp.trace(v_t["S"]) <= self.opt.kappa_relax * trace_star,
                       v_t["kappa"] <= self.opt.trace_kappa_bound]
        else:
            cons_t.append(v_t["kappa"] <= self.opt.kappa_relax * vals["kappa"])
        prob_t = cp.Problem(cp.Maximize(t), cons_t)
        status_t = _solve(prob_t, self.opt.solver)
        if status_t in ("optimal", "optimal_inaccurate") and t.value is not None and t.value > 0:
            vals_t = self._values(v_t)
            if self.check(vals_t, gamma, strict=True)[0]:
                vals_t.update(kappa_status=status_k, lmi_margin=float(t.value), kappa_star=vals["kappa"])
                return True, vals_t, status_t
        vals["margin_status"] = f"{status_t}, t = {t.value}"
        return True, vals, status

    def _values(self, v):
        r = self.p["r"]
        vals = {k: (None if x is None else np.asarray(x.value, float)) for k, x in v.items()
                if k in ("R", "S", "L3", "J3")}
        vals["R"] = 0.5 * (vals["R"] + vals["R"].T)
        vals["S"] = 0.5 * (vals["S"] + vals["S"].T)
        if r:
            vals["L3"] = 0.5 * (vals["L3"] + vals["L3"].T)
            vals["J3"] = 0.5 * (vals["J3"] + vals["J3"].T)
        else:
            vals["L3"] = vals["J3"] = np.zeros((0, 0))
        vals["kappa"] = float(v["kappa"].value)
        if v.get("gamma") is not None:
            vals["gamma"] = float(v["gamma"].value)
        return vals

    def check(self, vals, gamma, strict=False):
        """Independent numpy check of the LMIs at a solution; returns (ok, worst eigenvalue).

        ``strict``: also require ``R S - I`` and ``L3 J3 - I`` nonsingular, i.e. the
        coupling LMIs (4.3.11), (4.3.12) strictly positive definite (needed by the
        reconstruction).
        """
        p, r, m1, p1 = self.p, self.p["r"], self.p["m1"], self.p["p1"]
        A, R, S, L3, J3 = p["A"], vals["R"], vals["S"], vals["L3"], vals["J3"]
        n = A.shape[0]
        g_th = 1.0 if self.opt.scaling_form == "unit" else gamma
        Jin = sla.block_diag(J3, np.eye(m1))
        Lout = sla.block_diag(L3, np.eye(p1))
        Gout = lambda Y, q: sla.block_diag(g_th * Y, gamma * np.eye(q))
        lmi_R = np.block([[A @ R + R @ A.T, R @ self.C1h.T, self.B1h @ Jin],
                          [self.C1h @ R, -Gout(J3, p1), self.D11h @ Jin],
                          [Jin @ self.B1h.T, Jin @ self.D11h.T, -Gout(J3, m1)]])
        lmi_S = np.block([[A.T @ S + S @ A, S @ self.B1h, self.C1h.T @ Lout],
                          [self.B1h.T @ S, -Gout(L3, m1), self.D11h.T @ Lout],
                          [Lout @ self.C1h, Lout @ self.D11h, -Gout(L3, p1)]])
        eR = np.linalg.eigvalsh(sym(self.NR.T @ lmi_R @ self.NR)).max()
        eS = np.linalg.eigvalsh(sym(self.NS.T @ lmi_S @ self.NS)).max()
        eC = -np.linalg.eigvalsh(np.block([[R, np.eye(n)], [np.eye(n), S]])).min()
        eL = -np.linalg.eigvalsh(np.block([[L3, np.eye(r)], [np.eye(r), J3]])).min() if r else -1.0
        # The strict LMIs (4.3.9), (4.3.10) must hold strictly (that is what certifies gamma);
        # the non-strict couplings (4.3.11), (4.3.12) within round-off relative to their size.
        scale_c = 1.0 + max(np.abs(R).max(), np.abs(S).max())
        scale_l = 1.0 + (max(np.abs(L3).max(), np.abs(J3).max()) if r else 0.0)
        worst = max(eR, eS, eC / scale_c, eL / scale_l)
        ok = eR < 0 and eS < 0 and eC <= self.opt.feasibility_rtol * scale_c \
            and eL <= self.opt.feasibility_rtol * scale_l
        if strict:
            ok = ok and eC < 0 and eL < 0
        return bool(ok), float(worst)


def _balancing_transform(P_c, P_o):
    """``T`` with ``T P_c T^T = T^-T P_o T^-1 = Sigma`` (diagonal), as in balanced realization.

    ``P_c = Lc Lc^T`` (Cholesky), ``Lc^T P_o Lc = U Sigma^2 U^T``,
    ``T = Sigma^1/2 U^T Lc^-1``.  Hand-written: scipy/python-control only balance
    Gramians of a given system, not two arbitrary positive definite matrices.
    """
    Lc = np.linalg.cholesky(sym(P_c))
    w, U = np.linalg.eigh(sym(Lc.T @ P_o @ Lc))
    sigma = np.sqrt(np.maximum(w, 1e-300))
    T = (np.sqrt(sigma)[:, None] * U.T) @ np.linalg.inv(Lc)
    return T


def _rebalanced_plant(P, block_sizes, vals, return_values=False):
    """Plant in coordinates where ``(R, S)`` and each ``(J3_i, L3_i)`` are balanced.

    States: ``x~ = T x`` (``R -> T R T^T``, ``S -> T^-T S T^-1``).  Theta
    channels: ``w~ = D w``, ``z~ = D z`` with ``D = blockdiag(D_i)``, ``D_i`` acting
    inside the repeated block of ``theta_i`` (so ``D Theta = Theta D`` and
    ``F_u(P~, Theta) = F_u(P, Theta)``); ``J3 -> D J3 D^T``, ``L3 -> D^-T L3 D^-1``.
    """
    A, B, C, Dm = control.ssdata(P)
    T = _balancing_transform(vals["R"], vals["S"])
    Ti = np.linalg.inv(T)
    r = int(sum(block_sizes))
    Dch = np.eye(r)
    k = 0
    for ri in block_sizes:
        sl = slice(k, k + ri)
        Dch[sl, sl] = _balancing_transform(vals["J3"][sl, sl], vals["L3"][sl, sl])
        k += ri
    m, p = B.shape[1], C.shape[0]
    Lin = sla.block_diag(np.linalg.inv(Dch), np.eye(m - r))   # inputs:  w = D^-1 w~
    Lout = sla.block_diag(Dch, np.eye(p - r))                 # outputs: z~ = D z
    P_new = control.ss(T @ A @ Ti, T @ B @ Lin, Lout @ C @ Ti, Lout @ Dm @ Lin)
    if not return_values:
        return P_new
    Dinv = np.linalg.inv(Dch)
    new_vals = dict(vals)
    new_vals.update(R=sym(T @ vals["R"] @ T.T), S=sym(Ti.T @ vals["S"] @ Ti),
                    J3=sym(Dch @ vals["J3"] @ Dch.T), L3=sym(Dinv.T @ vals["L3"] @ Dinv))
    return P_new, new_vals


# --------------------------------------------------------------------------------------
# Step 2: controller reconstruction (section 4.3.1)
# --------------------------------------------------------------------------------------
def _scaling_L(L3, J3, r, completion="balanced"):
    """Completion ``L = [[L1, L2], [L2^T, L3]] > 0`` with ``(L^-1)_22 = J3`` (4.3.18)-(4.3.19).

    Needs ``G = L3 - J3^-1 > 0``; then ``L2^T L1^-1 L2 = G``.  Both choices
    below are block diagonal with the structure of Theta, so they commute with it
    (the thesis's ``L2 = U^T`` from an SVD does not, for repeated blocks):

    * ``"identity"``: ``L2 = I``, ``L1 = G^-1`` (the prototype's choice);
    * ``"balanced"``: ``L1 = L3``, ``L2 = L3^1/2 G^1/2`` -- condition number of
      ``L`` about ``4 ||L3 J3||`` instead of growing with ``||L3|| / ||G||``.
    """
    if not r:
        return np.zeros((0, 0)), np.zeros((0, 0))
    gap = sym(L3 - np.linalg.inv(J3))
    g_eigs = np.linalg.eigvalsh(gap)
    if g_eigs.min() <= 0:
        raise SolverError(f"reconstruction: L3 - J3^-1 is not positive definite (min eig "
                          f"{g_eigs.min():.3g}); increase coupling_beta")
    if completion == "identity":
        L1 = sym(np.linalg.inv(gap))
        L2 = np.eye(r)
    else:
        L1 = L3
        L2 = _sqrtm_pd(L3)[0] @ _sqrtm_pd(gap)[0]
    L = sym(np.block([[L1, L2], [L2.T, L3]]))
    return L, sym(np.linalg.inv(L))


def _sqrtm_pd(M):
    w, V = np.linalg.eigh(sym(M))
    return (V * np.sqrt(w)) @ V.T, (V / np.sqrt(w)) @ V.T


def _ruiz_equilibration(M, iterations=30):
    """Diagonal ``t`` making the rows/columns of ``diag(t) M diag(t)`` of unit max-norm (Ruiz 2001)."""
    t = np.ones(M.shape[0])
    for _ in range(iterations):
        Mt = np.abs(t[:, None] * M * t[None, :])
        row = np.sqrt(np.maximum(Mt.max(axis=1), 1e-300))
        t = t / row
        if np.all(np.abs(row - 1) < 1e-3):
            break
    return t


def _reconstruct_congruence(parts, block_sizes, vals, gamma, options, info):
    """Controller from the congruence (change-of-variables) form of the scaled BRL.

    With the scaling ``L`` fixed, the gain-scheduled problem is the LTI
    H-infinity problem of the augmented plant whose controls are ``[u, z_K_theta]``
    and measurements ``[y, w_K_theta]`` (the controller's theta channels), with
    inputs scaled by ``Lambda_in^-1/2`` and outputs by ``Lambda_out^-1/2``
    (``Lambda_in = diag(g L, gamma I)``, ``Lambda_out = diag(g L^-1, gamma I)``,
    ``g = gamma`` in the thesis form, 1 in the unit form; (4.3.20)-(4.3.22)).
    The congruence ``diag([[R, I], [M^T, 0]], I, I)`` of its bounded-real LMI
    gives an LMI affine in ``Theta^ = [[A^, B^], [C^, D^]]`` (Scherer, Gahinet &
    Chilali 1997) whose projections are (4.3.9) and (4.3.10); ``X_cl`` is never
    formed or inverted.  Solved by the explicit projection-lemma formula, with
    an SDP fallback.
    """
    p = parts
    n, r, m1, m2, p1, p2 = p["n"], p["r"], p["m1"], p["m2"], p["p1"], p["p2"]
    A = p["A"]
    R, S, L3, J3 = vals["R"], vals["S"], vals["L3"], vals["J3"]
    Z = np.zeros
    L, L_inv = _scaling_L(L3, J3, r, options.scaling_completion)
    info["cond_L"] = float(np.linalg.cond(L)) if r else 1.0
    g_th = 1.0 if options.scaling_form == "unit" else gamma
    Lam_in = sla.block_diag(g_th * L, gamma * np.eye(m1))
    Lam_out = sla.block_diag(g_th * L_inv, gamma * np.eye(p1))
    _, Lin_mh = _sqrtm_pd(Lam_in)
    _, Lout_mh = _sqrtm_pd(Lam_out)
    # Augmented plant: inputs [w_K_theta, w_theta, w], outputs [z_K_theta, z_theta, z].
    B1a = np.hstack([Z((n, r)), p["B_th"], p["B1"]]) @ Lin_mh
    B2a = np.hstack([p["B2"], Z((n, r))])
    C1a = Lout_mh @ np.vstack([Z((r, n)), p["C_th"], p["C1"]])
    D11a = Lout_mh @ np.block([[Z((r, r)), Z((r, r)), Z((r, m1))],
                               [Z((r, r)), p["D_thth"], p["D_th1"]],
                               [Z((p1, r)), p["D_1th"], p["D11"]]]) @ Lin_mh
    D12a = Lout_mh @ np.block([[Z((r, m2)), np.eye(r)], [p["D_th2"], Z((r, r))], [p["D12"], Z((p1, r))]])
    C2a = np.vstack([p["C2"], Z((r, n))])
    D21a = np.block([[Z((p2, r)), p["D_2th"], p["D21"]], [np.eye(r), Z((r, r)), Z((r, m1))]]) @ Lin_mh
    ma, pa = B1a.shape[1], C1a.shape[0]
    mu, py = B2a.shape[1], C2a.shape[0]
    U, sig, Vt = np.linalg.svd(np.eye(n) - R @ S)
    info["I_minus_RS_singular_values"] = sig.tolist()
    root = np.sqrt(sig)
    M = U * root                          # symmetric split, M N^T = I - R S
    N = Vt.T * root
    Psi = sym(np.block([
        [A @ R + R @ A.T, A, B1a, R @ C1a.T],
        [A.T, A.T @ S + S @ A, S @ B1a, C1a.T],
        [B1a.T, B1a.T @ S, -np.eye(ma), D11a.T],
        [C1a @ R, C1a, D11a, -np.eye(pa)]]))
    Gam = np.block([[Z((n, n)), B2a], [np.eye(n), Z((n, mu))], [Z((ma, n)), Z((ma, mu))], [Z((pa, n)), D12a]])
    Lam = np.block([[np.eye(n), Z((n, n)), Z((n, ma)), Z((n, pa))], [Z((py, n)), C2a, D21a, Z((py, pa))]])
    # Projection margins (must be < 0: they are (4.3.9), (4.3.10) up to congruence).
    WG = sla.null_space(Gam.T)
    WL = sla.null_space(Lam)
    info["projection_max_eig"] = [float(np.linalg.eigvalsh(sym(WG.T @ Psi @ WG)).max()),
                                  float(np.linalg.eigvalsh(sym(WL.T @ Psi @ WL)).max())]
    # Diagonal equilibration T Psi T (Ruiz), Gam -> T Gam, Lam -> Lam T: same solutions Theta^.
    T = _ruiz_equilibration(Psi)
    Psi_e, Gam_e, Lam_e = sym(T[:, None] * Psi * T[None, :]), T[:, None] * Gam, Lam * T[None, :]
    Th, lmax_e, rho = explicit_projection_solution(Psi_e, Gam_e, Lam_e)
    info["explicit_max_eig_equilibrated"] = lmax_e
    if Th is not None:
        G = Gam @ Th @ Lam
        lmax = float(np.linalg.eigvalsh(sym(Psi + G + G.T)).max())
    else:
        lmax = np.inf
    info["theta_method"] = "explicit"
    if Th is None or not lmax < 0:
        Thv = cp.Variable((n + mu, n + py), name="Theta_hat")
        t = cp.Variable(name="t")
        scale = float(np.linalg.norm(Psi_e, 2))
        G = Gam_e @ Thv @ Lam_e
        F = Psi_e / scale + (G + G.T) / scale
        cons = [sym(F) << t * np.eye(F.shape[0]), t >= -1.0]
        if options.omega_norm_bound is not None:
            cons.append(cp.sigma_max(Thv) <= options.omega_norm_bound * scale)
        prob = cp.Problem(cp.Minimize(t), cons)
        status = _solve(prob, options.solver)
        info["theta_sdp_t"] = None if t.value is None else float(t.value)
        if Thv.value is None:
            raise SolverError(f"reconstruction: congruence-form controller LMI not solved ({status}); "
                              f"projection margins {info['projection_max_eig']}")
        Th = np.asarray(Thv.value)
        G = Gam @ Th @ Lam
        lmax = float(np.linalg.eigvalsh(sym(Psi + G + G.T)).max())
        info["theta_method"] = f"SDP ({status})"
    info["omega_lmi_max_eig"] = lmax
    if not lmax < 0:
        raise SolverError(f"reconstruction: the controller LMI (congruence form of (4.3.21)) is not "
                          f"satisfied (largest eigenvalue {lmax:.3g}; projection margins "
                          f"{info['projection_max_eig']}); try a larger gamma_backoff")
    AK, BK, CK, DK = controller_from_transformed(Th[:n, :n], Th[:n, n:], Th[n:, :n], Th[n:, n:],
                                                 A, B2a, C2a, R, S, M, N)
    return AK, BK, CK, DK, n


def _reconstruct(parts, block_sizes, vals, gamma, options: LFTSynthesisOptions, info):
    if options.reconstruction == "congruence":
        return _reconstruct_congruence(parts, block_sizes, vals, gamma, options, info)
    return _reconstruct_xcl(parts, block_sizes, vals, gamma, options, info)


def _reconstruct_xcl(parts, block_sizes, vals, gamma, options: LFTSynthesisOptions, info):
    p = parts
    n, r, m1, m2, p1, p2 = p["n"], p["r"], p["m1"], p["m2"], p["p1"], p["p2"]
    A = p["A"]
    R, S, L3, J3 = vals["R"], vals["S"], vals["L3"], vals["J3"]
    # M N^T = I - R S by SVD, symmetric split M = U Sigma^1/2, N = V Sigma^1/2.
    U, sig, Vt = np.linalg.svd(np.eye(n) - R @ S)
    k = n                                   # full order: rank(I - RS) = n generically
    info["I_minus_RS_singular_values"] = sig.tolist()
    root = np.sqrt(sig)
    M = U * root
    N = Vt.T * root
    # (4.3.17): X_cl [[I, R], [0, M^T]] = [[S, I], [N^T, 0]]
    lhs = np.block([[np.eye(n), R], [np.zeros((k, n)), M.T]])
    rhs = np.block([[S, np.eye(n)], [N.T, np.zeros((k, n))]])
    X_cl = np.linalg.solve(lhs.T, rhs.T).T
    X_cl = sym(X_cl)
    x_eigs = np.linalg.eigvalsh(X_cl)
    info["X_cl_eig_range"] = [float(x_eigs.min()), float(x_eigs.max())]
    if x_eigs.min() <= 0:
        raise SolverError(f"reconstruction: X_cl of (4.3.17) is not positive definite (eigenvalues "
                          f"{x_eigs.min():.3g} .. {x_eigs.max():.3g}); try a larger gamma_backoff or "
                          "bound_variables=True")
    # (4.3.18)-(4.3.19): L1, L2 commuting with Theta, see _scaling_L.
    L, L_inv = _scaling_L(L3, J3, r, options.scaling_completion)
    g_th = 1.0 if options.scaling_form == "unit" else gamma
    Lam_in = sla.block_diag(g_th * L, gamma * np.eye(m1))        # gamma * cal L   (4.3.20)
    Lam_out = sla.block_diag(g_th * L_inv, gamma * np.eye(p1))   # gamma * cal J
    # Shorthands (4.3.16); closed-loop inputs [w_K_theta, w_theta, w], outputs [z_K_theta, z_theta, z].
    Z = np.zeros
    A0 = sla.block_diag(A, Z((k, k)))
    B0 = np.block([[Z((n, r)), p["B_th"], p["B1"]], [Z((k, r)), Z((k, r)), Z((k, m1))]])
    Bcal = np.block([[Z((n, k)), p["B2"], Z((n, r))], [np.eye(k), Z((k, m2)), Z((k, r))]])
    C0 = np.block([[Z((r, n)), Z((r, k))], [p["C_th"], Z((r, k))], [p["C1"], Z((p1, k))]])
    D11cal = np.block([[Z((r, r)), Z((r, r)), Z((r, m1))],
                       [Z((r, r)), p["D_thth"], p["D_th1"]],
                       [Z((p1, r)), p["D_1th"], p["D11"]]])
    D12cal = np.block([[Z((r, k)), Z((r, m2)), np.eye(r)],
                       [Z((r, k)), p["D_th2"], Z((r, r))],
                       [Z((p1, k)), p["D12"], Z((p1, r))]])
    Ccal = np.block([[Z((k, n)), np.eye(k)], [p["C2"], Z((p2, k))], [Z((r, n)), Z((r, k))]])
    D21cal = np.block([[Z((k, r)), Z((k, r)), Z((k, m1))],
                       [Z((p2, r)), p["D_2th"], p["D21"]],
                       [np.eye(r), Z((r, r)), Z((r, m1))]])
    if p["D22"].size and np.any(p["D22"]):
        raise ConfigError("lft_gain_scheduled_hinf: D22 must be zero (loop-shift it first)")
    # Congruence T = diag(X^-1/2, I, I): X -> I, A0 -> X^1/2 A0 X^-1/2, ...
    if options.omega_congruence:
        w, V = np.linalg.eigh(X_cl)
        Xh = (V * np.sqrt(w)) @ V.T
        Xmh = (V / np.sqrt(w)) @ V.T
    else:
        Xh = X_cl
        Xmh = np.eye(n + k)
        # without congruence: Psi uses X_cl directly (T = I)
    if options.omega_congruence:
        At = Xh @ A0 @ Xmh
        Psi = np.block([[At.T + At, Xh @ B0, Xmh @ C0.T],
                        [B0.T @ Xh, -Lam_in, D11cal.T],
                        [C0 @ Xmh, D11cal, -Lam_out]])
        Pbar = np.hstack([Bcal.T @ Xh, Z((Bcal.shape[1], Lam_in.shape[0])), D12cal.T])
        Qbar = np.hstack([Ccal @ Xmh, D21cal, Z((Ccal.shape[0], Lam_out.shape[0]))])
    else:
        Psi = np.block([[A0.T @ X_cl + X_cl @ A0, X_cl @ B0, C0.T],
                        [B0.T @ X_cl, -Lam_in, D11cal.T],
                        [C0, D11cal, -Lam_out]])                                # (4.3.22)
        Pbar = np.hstack([Bcal.T @ X_cl, Z((Bcal.shape[1], Lam_in.shape[0])), D12cal.T])  # (4.3.23)
        Qbar = np.hstack([Ccal, D21cal, Z((Ccal.shape[0], Lam_out.shape[0]))])
    Psi = sym(Psi)
    # Projection-lemma diagnostics: both projections must be negative definite.
    WP = sla.null_space(Pbar)
    WQ = sla.null_space(Qbar)
    info["projection_max_eig"] = [float(np.linalg.eigvalsh(sym(WP.T @ Psi @ WP)).max()),
                                  float(np.linalg.eigvalsh(sym(WQ.T @ Psi @ WQ)).max())]
    dim = Psi.shape[0]
    # Preconditioning (hand-written; cvxpy has none for this structure): with the QR
    # factorizations Pbar^T = U_P R_P and Qbar^T = U_Q R_Q, (4.3.21) reads
    # Psi + U_P Omt U_Q^T + U_Q Omt^T U_P^T < 0 in Omt = R_P Omega R_Q^T, whose outer
    # factors are orthonormal; Psi is normalized to unit norm.
    U_P, R_P = np.linalg.qr(Pbar.T)
    U_Q, R_Q = np.linalg.qr(Qbar.T)
    psi_scale = float(np.linalg.norm(Psi, 2))
    Psi_n = Psi / psi_scale
    Omt = cp.Variable((U_P.shape[1], U_Q.shape[1]), name="Omega_tilde")
    t = cp.Variable(name="t")
    F = Psi_n + U_P @ Omt @ U_Q.T + U_Q @ Omt.T @ U_P.T                 # (4.3.21), normalized
    cons = [sym(F) << t * np.eye(dim), t >= -1.0]
    if options.omega_norm_bound is not None:
        cons.append(cp.sigma_max(Omt) <= options.omega_norm_bound)
    prob = cp.Problem(cp.Minimize(t), cons)
    status = _solve(prob, options.solver)
    if status not in ("optimal", "optimal_inaccurate") or t.value is None:
        raise SolverError(f"reconstruction: Omega LMI (4.3.21) solver status {status}")
    t_best = float(t.value)
    info["omega_best_margin"] = t_best * psi_scale
    info["omega_best_margin_relative"] = t_best
    if t_best >= 0:
        raise SolverError(f"reconstruction: the Omega LMI (4.3.21) is infeasible numerically "
                          f"(best largest eigenvalue {t_best:.3g} relative to ||Psi|| >= 0); try a "
                          "larger gamma_backoff or a frequency_scale")
    Omt_best = Omt.value
    rho = cp.Variable(name="rho")
    target = options.omega_margin_fraction * t_best
    prob2 = cp.Problem(cp.Minimize(rho), [sym(F) << target * np.eye(dim), cp.sigma_max(Omt) <= rho])
    status2 = _solve(prob2, options.solver)
    Omt_val = Omt.value if (status2 in ("optimal", "optimal_inaccurate") and Omt.value is not None) \
        else Omt_best
    def to_omega(Ot):
        return psi_scale * np.linalg.solve(R_P, np.linalg.solve(R_Q, np.asarray(Ot, float).T).T)

    def max_eig(Om):
        F_val = Psi + Pbar.T @ Om @ Qbar + Qbar.T @ Om.T @ Pbar
        return float(np.linalg.eigvalsh(sym(F_val)).max())

    Om = to_omega(Omt_val)
    lmax = max_eig(Om)
    if lmax >= 0 and Omt_best is not None:       # min-norm point inaccurate: best-margin point
        Om = to_omega(Omt_best)
        lmax = max_eig(Om)
    info["omega_lmi_max_eig"] = lmax
    info["omega_norm"] = float(np.linalg.norm(Om, 2))
    if lmax >= 0:
        raise SolverError(f"reconstruction: Omega violates (4.3.21) (largest eigenvalue "
                          f"{lmax:.3g}); solver inaccurate")
    # Omega = [[A_K, B_K1, B_Ktheta], [C_K1, D_K11, D_K1theta], [C_Ktheta, D_Ktheta1, D_Kthetatheta]]
    AK, BK = Om[:k, :k], Om[:k, k:]
    CK, DK = Om[k:, :k], Om[k:, k:]
    return AK, BK, CK, DK, k


# --------------------------------------------------------------------------------------
# Step 3: verification
# --------------------------------------------------------------------------------------
def verify_gain_scheduled(P, K, block_sizes, nmeas, ncon, gamma, n_random=200, seed=0, rtol=1e-6,
                          crosscheck="corners", box_corners=None):
    """Frozen-parameter verification of a gain-scheduled controller.

    For every corner of ``[-1, 1]^K`` and ``n_random`` uniform random points
    (``numpy.random.default_rng(seed)``), the closed loop
    ``F_l(F_u(P, Theta), F_l(K, Theta))`` must be internally stable with
    H-infinity norm at most ``gamma (1 + rtol)``
    (:func:`lmicontrol.analysis.verify.verify_controller`).

    Returns
    -------
    dict
        ``worst_norm``, ``worst_theta``, ``points``, ``norms`` (array).

    Raises
    ------
    VerificationError
        At the first failing Theta, naming it.
    """

    nK = len(block_sizes)
    r = int(sum(block_sizes))
    grids = np.meshgrid(*([[-1.0, 1.0]] * nK), indexing="ij")
    corners = np.stack([g.ravel() for g in grids], axis=1) if nK else np.zeros((1, 0))
    rng = np.random.default_rng(seed)
    random_pts = rng.uniform(-1.0, 1.0, size=(n_random if nK else 0, nK))
    points = np.vstack([corners, random_pts])
    norms = np.empty(len(points))
    for i, theta in enumerate(points):
        Theta = theta_matrix(theta, block_sizes)
        Pf = upper_lft(P, Theta, r)
        Kf = lower_lft(K, Theta, r)
        check = crosscheck == "all" or (crosscheck == "corners" and i < len(corners))
        try:
            res = verify_controller(Pf, Kf, nmeas, ncon, gamma, rtol=rtol, crosscheck=check)
        except VerificationError as exc:
            raise VerificationError(f"gain-scheduled controller fails at frozen theta = "
                                    f"{np.round(theta, 4).tolist()}: {exc}") from exc
        norms[i] = res["verified_norm"]
    iw = int(np.argmax(norms))
    return dict(worst_norm=float(norms[iw]), worst_theta=points[iw].tolist(), points=len(points),
                norms=norms, n_corners=len(corners))


# --------------------------------------------------------------------------------------
# Main entry point
# --------------------------------------------------------------------------------------
def _scaled_problem(P, block_sizes, nmeas, ncon, opt):
    """The plant after the time scaling and the optional I/O scaling: ``(Ps, omega_s, u_scale, y_scale)``."""
    parts0 = partition_lft_plant(P, block_sizes, nmeas, ncon)
    # Time scaling s -> s / omega_s: A/omega, B and C by 1/sqrt(omega) (same H-inf norms).
    omega_s = _frequency_scale(parts0["A"], opt.frequency_scale)
    A, B, C, D = control.ssdata(P)
    Ps = control.ss(A / omega_s, B / np.sqrt(omega_s), C / np.sqrt(omega_s), D)
    u_scale, y_scale = np.ones(ncon), np.ones(nmeas)
    if opt.io_scaling:
        Ps, u_scale, y_scale = _io_scaled_plant(Ps, block_sizes, nmeas, ncon)
    return Ps, omega_s, u_scale, y_scale


def lft_lmi_gamma(P, block_sizes, nmeas: int, ncon: int, options: LFTSynthesisOptions | None = None) -> float:
    """Smallest certified gamma of the LMIs (4.3.9)-(4.3.12) (step 1 of :func:`lft_gain_scheduled_hinf`).

    The same scalings and bisection as the synthesis, without the controller
    reconstruction: an upper bound of the LMI infimum backed by a numpy-checked
    point (``options.scaling_form`` decides the certificate's parameter set).
    """
    opt = options or LFTSynthesisOptions()
    P = control.ss(P)
    block_sizes = [int(b) for b in block_sizes]
    Ps = _scaled_problem(P, block_sizes, nmeas, ncon, opt)[0]
    lmis = _CharacterizationLMIs(partition_lft_plant(Ps, block_sizes, nmeas, ncon), block_sizes, opt)
    return _minimize_gamma(lmis, opt, {"bisection": []})


def lft_lmis_feasible(P, block_sizes, nmeas: int, ncon: int, gamma: float,
                      options: LFTSynthesisOptions | None = None) -> bool:
    """Whether (4.3.9)-(4.3.12) have a numpy-certified solution at the prescribed ``gamma``.

    False means that the solver found no certified point (an infeasibility
    verdict of the solver, or a point that fails the check).
    """
    opt = options or LFTSynthesisOptions()
    P = control.ss(P)
    block_sizes = [int(b) for b in block_sizes]
    Ps = _scaled_problem(P, block_sizes, nmeas, ncon, opt)[0]
    lmis = _CharacterizationLMIs(partition_lft_plant(Ps, block_sizes, nmeas, ncon), block_sizes, opt)
    return bool(lmis.solve(float(gamma), minimize_kappa=False)[0])


def lft_gain_scheduled_hinf(P, block_sizes, nmeas: int, ncon: int, gamma: float | None = None,
                            options: LFTSynthesisOptions | None = None
                            ) -> LFTGainScheduledResult:
    """LFT gain-scheduled H-infinity controller (Apkarian-Gahinet; section 4.3).

    Parameters
    ----------
    P : control.StateSpace
        LTI part of the LFT plant (4.3.8): inputs ``[w_theta (r), w (m1), u (m2)]``,
        outputs ``[z_theta (r), z (p1), y (p2)]``, ``D22 = 0``.  The parameters
        must be normalized to ``|theta_i| <= 1`` (see :mod:`lmicontrol.lft`).
    block_sizes : sequence of int
        ``[r_1, ..., r_K]`` of Theta (4.3.2); ``[]`` for an LTI problem.
    nmeas, ncon : int
        ``p2`` and ``m2``.
    gamma : float, optional
        Prescribed performance level.  If given, the LMIs are solved at this
        gamma (no bisection) and an infeasible gamma raises
        :class:`InfeasibleError`; if None, gamma is minimized and the controller
        built at ``gamma_backoff * gamma_lmi``, or at the first rung
        ``f * gamma_lmi`` of ``gamma_ladder`` that gives a verified controller.
    options : LFTSynthesisOptions, optional

    Returns
    -------
    LFTGainScheduledResult

    Raises
    ------
    InfeasibleError
        The LMIs (4.3.9)-(4.3.12) are infeasible at the requested gamma (or at
        ``gamma_max``).
    SolverError
        The solver failed or the reconstruction is numerically impossible.
    VerificationError
        The controller fails the frozen-parameter verification (with a
        ``gamma_ladder``: no rung passes; the message lists every attempt).
    """
    t_start = time.perf_counter()
    opt = options or LFTSynthesisOptions()
    block_sizes = [int(b) for b in block_sizes]
    if any(b < 1 for b in block_sizes):
        raise ConfigError("block_sizes must be positive integers")
    P = control.ss(P)
    Ps, omega_s, u_scale, y_scale = _scaled_problem(P, block_sizes, nmeas, ncon, opt)
    parts = partition_lft_plant(Ps, block_sizes, nmeas, ncon)
    lmis = _CharacterizationLMIs(parts, block_sizes, opt)
    info = dict(scaling_form=opt.scaling_form, frequency_scale=omega_s, solver=opt.solver.solver,
                options=asdict(opt), bisection=[])

    if gamma is not None and opt.gamma_ladder:
        raise ConfigError("gamma_ladder is a rule for choosing gamma after the bisection: "
                          "use it with gamma=None, not with a prescribed gamma")

    t0 = time.perf_counter()
    if gamma is not None:
        gamma = float(gamma)
        ok, vals, status = lmis.solve(gamma, minimize_kappa=False)
        if not ok and str(status).startswith("solver_error"):
            # Interior-point solvers often stop with a numerical error on infeasible LMIs;
            # ask the fallback (SCS by default here) for a decision.
            lmis.opt = replace(opt, solver=replace(opt.solver, fallbacks=opt.solver.fallbacks or ("SCS",)))
            ok, vals, status = lmis.solve(gamma, minimize_kappa=False)
            lmis.opt = opt
        if not ok:
            raise InfeasibleError(
                f"LFT gain scheduling: the LMIs (4.3.9)-(4.3.12) are infeasible at gamma = {gamma:.6g} "
                f"(last solver status: {status}); increase gamma or call with gamma=None to "
                "compute the optimal level")
        gamma_lmi = gamma
    else:
        gamma_lmi = _minimize_gamma(lmis, opt, info)
    info["time_lmi"] = time.perf_counter() - t0
    info["certified_theta_radius_lmi"] = 1.0 if opt.scaling_form == "unit" else 1.0 / gamma_lmi
    ctx = dict(gamma_lmi=gamma_lmi, P=P, Ps=Ps, lmis=lmis, block_sizes=block_sizes, nmeas=nmeas, ncon=ncon, opt=opt,
               omega_s=omega_s, u_scale=u_scale, y_scale=y_scale)

    if not opt.gamma_ladder:
        # Prescribed gamma, or gamma_backoff * gamma_lmi: one attempt, its errors propagate.
        gamma_used = gamma if gamma is not None else opt.gamma_backoff * gamma_lmi
        K, k, ver = _controller_at(gamma_used, check_rs=gamma is not None, info=info, **ctx)
    else:
        # gamma ladder: the first rung gamma_lmi * f whose controller is reconstructed and
        # passes the frozen verification is returned; every attempt is recorded.
        attempts = []
        info["gamma_ladder"] = attempts
        chosen = None
        for f in opt.gamma_ladder:
            g = f * gamma_lmi
            info_f = dict(info)
            info_f.pop("gamma_ladder")
            ta = time.perf_counter()
            rec = dict(factor=f, gamma=g)
            try:
                K, k, ver = _controller_at(g, check_rs=True, info=info_f, **ctx)
            except VerificationError as exc:
                rec.update(outcome="verification_failed", reason=str(exc))
            except (SolverError, InfeasibleError, np.linalg.LinAlgError) as exc:
                rec.update(outcome="reconstruction_failed", reason=f"{type(exc).__name__}: {exc}")
                for key in ("omega_best_margin_relative", "omega_lmi_max_eig"):
                    if key in info_f:
                        rec[key] = info_f[key]
            else:
                rec.update(outcome="passed", reason="", frozen_worst_norm=ver["worst_norm"],
                           worst_theta=ver["worst_theta"], order=k)
                chosen = (g, K, k, ver, info_f)
            rec["time"] = time.perf_counter() - ta
            attempts.append(rec)
            _log.info("gamma ladder: factor %g, gamma %.6g: %s %s", f, g, rec["outcome"], rec["reason"])
            if chosen is not None:
                break
        if chosen is None:
            listing = "; ".join(f"factor {a['factor']:g} (gamma {a['gamma']:.6g}): {a['outcome']}: "
                                f"{a['reason']}" for a in attempts)
            msg = (f"LFT gain scheduling: no rung of gamma_ladder {tuple(opt.gamma_ladder)} above "
                   f"gamma_lmi = {gamma_lmi:.6g} gives a verified controller -- {listing}")
            exc_cls = VerificationError if any(a["outcome"] == "verification_failed" for a in attempts) \
                else SolverError
            err = exc_cls(msg)
            err.info = info
            raise err
        gamma_used, K, k, ver, info_f = chosen
        info_f["gamma_ladder"] = attempts
        info_f["gamma_ladder_factor"] = attempts[-1]["factor"]
        info = info_f

    info["worst_theta"] = ver["worst_theta"]
    info["certified_theta_radius"] = 1.0 if opt.scaling_form == "unit" else 1.0 / gamma_used
    info["time_total"] = time.perf_counter() - t_start
    return LFTGainScheduledResult(controller=K, gamma=gamma_used, gamma_lmi=gamma_lmi, order=k,
                                  block_sizes=block_sizes, frozen_worst_norm=ver["worst_norm"],
                                  frozen_points=ver["points"], info=info)


def _controller_at(gamma_used, *, gamma_lmi, P, Ps, lmis, block_sizes, nmeas, ncon, opt, omega_s,
                   u_scale, y_scale, info, check_rs):
    """Reconstruct (section 4.3.1) and verify the controller at the level ``gamma_used``.

    ``Ps``/``lmis``: the (time- and io-) scaled plant and its LMIs, before rebalancing
    (they are not modified).  ``(R, S, L3, J3)`` are computed at ``gamma_rs = gamma_used /
    gamma_backoff ** reconstruction_split``; with ``check_rs``, ``gamma_used`` if that is
    infeasible.  Returns ``(K, k, verification dict)``; raises SolverError / VerificationError.
    """
    # Well-conditioned (R, S, L3, J3) at gamma_rs < gamma_used, in rebalanced coordinates.
    # Solving the characterization LMIs strictly below the level used in Psi (4.3.22)
    # gives the Omega LMI (4.3.21) a margin proportional to gamma_used - gamma_rs.
    t0 = time.perf_counter()
    gamma_rs = gamma_used / opt.gamma_backoff ** opt.reconstruction_split
    if check_rs and gamma_rs != gamma_used:
        ok, _, _ = lmis.solve(gamma_rs, minimize_kappa=False)
        if not ok:
            gamma_rs = gamma_used
    info["gamma_rs"] = gamma_rs
    info["rebalance_kappa"] = []
    parts = lmis.p
    for _ in range(opt.rebalance_iterations):
        ok, vals, status = lmis.solve(gamma_rs, minimize_kappa=True)
        if not ok:
            break
        info["rebalance_kappa"].append(vals["kappa"])
        try:
            Ps = _rebalanced_plant(Ps, block_sizes, vals)
        except np.linalg.LinAlgError:       # R or S not numerically positive definite
            break
        parts = partition_lft_plant(Ps, block_sizes, nmeas, ncon)
        lmis = _CharacterizationLMIs(parts, block_sizes, opt)
    # Decay-rate margin: the final (R, S) solve uses A + alpha I, which gives (4.3.9), (4.3.10)
    # -- and hence the controller LMI -- a margin 2 alpha R (resp. S) in the directions where
    # gamma does not enter; alpha is a fraction of the slowest plant mode and is halved
    # until feasible (0 at worst).
    eig_re = np.abs(np.linalg.eigvals(parts["A"]).real)
    eig_re = eig_re[eig_re > 1e-9 * max(1.0, eig_re.max(initial=0.0))]
    alpha = opt.decay_fraction * float(eig_re.min()) if (eig_re.size and opt.decay_fraction > 0) else 0.0
    for _ in range(6):
        lmis.decay = alpha
        ok, vals, status = lmis.solve(gamma_rs, minimize_kappa=opt.bound_variables)
        if ok or alpha == 0.0:
            break
        alpha = 0.0 if _ == 4 else alpha / 4
    lmis.decay = 0.0
    info["decay_rate"] = alpha * omega_s
    if ok and opt.rebalance_iterations > 0:
        # Final coordinates: the solution itself balanced (R = S, L3 = J3 diagonal), so that
        # the diagonal equilibration of the controller LMI acts like R^-1/2, S^-1/2.
        try:
            Ps, vals = _rebalanced_plant(Ps, block_sizes, vals, return_values=True)
            parts = partition_lft_plant(Ps, block_sizes, nmeas, ncon)
        except np.linalg.LinAlgError:
            pass
    if not ok:
        raise SolverError(f"LFT gain scheduling: LMIs not solved at gamma {gamma_rs:.6g} "
                          f"(optimum {gamma_lmi:.6g}): {status}")
    info["kappa"] = vals["kappa"]
    info["kappa_status"] = vals.get("kappa_status")
    info["lmi_margin"] = vals.get("lmi_margin")
    info["margin_status"] = vals.get("margin_status")
    info["eig_R"] = [float(e) for e in np.linalg.eigvalsh(vals["R"])[[0, -1]]]
    info["eig_S"] = [float(e) for e in np.linalg.eigvalsh(vals["S"])[[0, -1]]]
    info["L3"] = vals["L3"].tolist()
    info["J3"] = vals["J3"].tolist()
    try:
        AK, BK, CK, DK, k = _reconstruct(parts, block_sizes, vals, gamma_used, opt, info)
    except SolverError as exc:
        exc.info = info          # diagnostics for the caller
        raise
    # Undo the time scaling: K(s) = K_scaled(s / omega_s).
    AK, BK, CK = AK * omega_s, BK * np.sqrt(omega_s), CK * np.sqrt(omega_s)
    r = int(sum(block_sizes))
    # Undo the control/measurement scaling: u = Su u~, y~ = Sy y  ->  K = diag(Su, I) K~ diag(Sy, I).
    out_s = np.concatenate([u_scale, np.ones(r)])
    in_s = np.concatenate([y_scale, np.ones(r)])
    BK, CK, DK = BK * in_s[None, :], out_s[:, None] * CK, out_s[:, None] * DK * in_s[None, :]
    in_names = [f"y[{i}]" for i in range(nmeas)] + [f"w_K_theta[{i}]" for i in range(r)]
    out_names = [f"u[{i}]" for i in range(ncon)] + [f"z_K_theta[{i}]" for i in range(r)]
    K = control.ss(AK, BK, CK, DK, inputs=in_names, outputs=out_names)
    info["time_reconstruction"] = time.perf_counter() - t0

    t0 = time.perf_counter()
    ver = verify_gain_scheduled(P, K, block_sizes, nmeas, ncon, gamma_used, n_random=opt.verify.n_points,
                                seed=opt.verify.seed, rtol=opt.verify.rtol, crosscheck=opt.verify.crosscheck)
    info["time_verification"] = time.perf_counter() - t0
    return K, k, ver


def _minimize_gamma(lmis: _CharacterizationLMIs, opt: LFTSynthesisOptions, info) -> float:
    """Optimal gamma of (4.3.9)-(4.3.12): bisection (thesis form) or one SDP (unit form).

    In the unit form gamma enters linearly; the SDP optimum is confirmed by the
    fixed-gamma problem, and the bisection is the fallback when the SDP fails.
    In the bisection a solver failure counts as "infeasible", so the returned
    value is an upper bound of the infimum in any case (each accepted level is
    certified by the numpy check of :meth:`_CharacterizationLMIs.check`).
    """
    g = None
    if opt.scaling_form == "unit":
        v, cons = lmis.build(None, gamma_is_variable=True)
        prob = cp.Problem(cp.Minimize(v["gamma"]), cons)
        status = _solve(prob, opt.solver)
        g = float(v["gamma"].value) if (status in ("optimal", "optimal_inaccurate")
                                         and v["gamma"].value is not None) else None
        info["gamma_sdp_status"] = status
    if opt.scaling_form == "unit" and g is not None:
        # Confirm with the fixed-gamma problem (strictness margins included); step up if needed,
        # else fall back on the bisection.
        for _ in range(5):
            ok, _, status = lmis.solve(g, minimize_kappa=False)
            info["bisection"].append((g, ok))
            if ok:
                return g
            g *= 1 + 4 * opt.bisection_rtol
        info["gamma_sdp_unconfirmed"] = float(v["gamma"].value)
    hi = opt.gamma_upper
    lo = 0.0
    while True:
        ok, _, status = lmis.solve(hi, minimize_kappa=False)
        info["bisection"].append((hi, ok))
        if ok:
            break
        lo = hi
        hi *= 2.0
        if hi > opt.gamma_max:
            raise InfeasibleError(f"LFT gain scheduling: LMIs (4.3.9)-(4.3.12) infeasible up to "
                                  f"gamma = {opt.gamma_max:g} ({status}); the plant may not admit "
                                  "a gain-scheduled controller for this parameter box")
    while hi - lo > opt.bisection_rtol * hi:
        mid = 0.5 * (lo + hi)
        ok, _, status = lmis.solve(mid, minimize_kappa=False)
        info["bisection"].append((mid, ok))
        if ok:
            hi = mid
        else:
            lo = mid
    return hi
