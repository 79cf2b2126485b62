"""Linear fractional transformations (LFTs) of parameter-dependent systems (section 4.3).

An LPV plant whose matrices depend affinely (or, through a parameter-dependent
descriptor matrix ``E(p)``, rationally) on measured parameters ``p`` is written as
the upper LFT (4.3.1)

    [z_theta; outputs] = P(s) [w_theta; inputs],   w_theta = Theta z_theta,
    Theta = blockdiag(theta_1 I_r1, ..., theta_K I_rK)                    (4.3.2)

in *normalized* parameters ``theta_i = (p_i - c_i) / h_i`` in ``[-1, 1]``
(``c_i`` the centre and ``h_i`` the half-width of the range of ``p_i``).  Plants
built here follow the ordering of (4.3.8): inputs ``[theta-channel, original
inputs]``, outputs ``[theta-channel, original outputs]``.  A gain-scheduled
controller ``K`` has the opposite convention: inputs ``[y, theta-channel]``,
outputs ``[u, theta-channel]``, scheduled as ``u = F_l(K, Theta) y`` (4.3.6).

The frozen evaluations :func:`upper_lft` and :func:`lower_lft` close the
theta-channel with a *constant* ``Theta`` at the level of the state-space
matrices (exact, no frequency-domain algebra), which is what the frozen-parameter
verification and the simulator need.  python-control has no structured-LFT
support, so this small amount of matrix algebra is hand-written.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import control

from .errors import ConfigError

__all__ = [
    "ParameterBox", "AffineParameterDependentSystem", "LFTPlant",
    "affine_to_lft", "theta_matrix", "upper_lft", "lower_lft",
    "scheduled_controller_matrices", "scheduled_controller_partition", "close_constant_feedback",
    "ConstantFeedbackPartition",
]


# --------------------------------------------------------------------------------------
# Parameter box and normalization
# --------------------------------------------------------------------------------------
@dataclass(frozen=True)
class ParameterBox:
    """Box of admissible parameter values ``lower_i <= p_i <= upper_i``.

    The normalization ``theta_i = (p_i - centre_i) / half_width_i`` maps the box
    onto ``[-1, 1]^K`` (the ``|theta_i| <= 1`` convention of section 4.3).
    """

    names: tuple[str, ...]
    lower: tuple[float, ...]
    upper: tuple[float, ...]

    def __post_init__(self):
        names = tuple(str(n) for n in self.names)
        lower = tuple(float(v) for v in self.lower)
        upper = tuple(float(v) for v in self.upper)
        if not (len(names) == len(lower) == len(upper)):
            raise ConfigError("ParameterBox: names, lower and upper must have the same length")
        for n, lo, hi in zip(names, lower, upper):
            if not (np.isfinite(lo) and np.isfinite(hi)) or not lo < hi:
                raise ConfigError(f"ParameterBox: range of {n} [{lo}, {hi}] must be finite "
                                  "with lower < upper")
        object.__setattr__(self, "names", names)
        object.__setattr__(self, "lower", lower)
        object.__setattr__(self, "upper", upper)
        # computed once for the per-step evaluations (normalize, multilinear_weights) of a simulation
        lo, hi = np.asarray(lower), np.asarray(upper)
        object.__setattr__(self, "_centre", 0.5 * (lo + hi))
        object.__setattr__(self, "_half_width", 0.5 * (hi - lo))
        object.__setattr__(self, "_corners", self._corner_grid(len(names)))

    @property
    def n_parameters(self) -> int:
        return len(self.names)

    @property
    def centre(self) -> np.ndarray:
        return self._centre.copy()

    @property
    def half_width(self) -> np.ndarray:
        return self._half_width.copy()

    def normalize(self, p) -> np.ndarray:
        """Physical parameters -> normalized ``theta`` (``[-1, 1]`` inside the box)."""
        return (np.asarray(p, float) - self._centre) / self._half_width

    def denormalize(self, theta) -> np.ndarray:
        """Normalized ``theta`` -> physical parameters."""
        return self.centre + np.asarray(theta, float) * self.half_width

    def contains(self, p, tol: float = 1e-12) -> bool:
        theta = self.normalize(p)
        return bool(np.all(np.abs(theta) <= 1 + tol))

    @staticmethod
    def _corner_grid(K: int) -> np.ndarray:
        """The ``2^K`` vertices of ``[-1, 1]^K`` (rows, first coordinate slowest)."""
        grids = np.meshgrid(*([[-1.0, 1.0]] * K), indexing="ij")
        return np.stack([g.ravel() for g in grids], axis=1) if K else np.zeros((1, 0))

    def normalized_corners(self) -> np.ndarray:
        """The ``2^K`` vertices of ``[-1, 1]^K`` (rows)."""
        return self._corners.copy()

    def multilinear_weights(self, p) -> np.ndarray:
        """Convex weights ``alpha`` of ``p`` over :meth:`normalized_corners` (multilinear interpolation).

        ``alpha_i = prod_j (1 + c_ij theta_j) / 2`` with ``theta = normalize(p)``
        clipped to ``[-1, 1]`` and ``c_i`` the normalized corner ``i``: ``alpha_i >= 0``,
        ``sum alpha_i = 1``, ``sum alpha_i Pi_i = p`` inside the box -- the polytopic
        coordinates of section 4.2 used to schedule ``K(p) = sum alpha_i(p) K_i``.
        A point outside the box gets the weights of its projection onto the box.
        """
        theta = np.clip(self.normalize(np.atleast_1d(np.asarray(p, float)).ravel()), -1.0, 1.0)
        return np.prod(0.5 * (1.0 + self._corners * theta[None, :]), axis=1)

    def sample_normalized(self, n: int, rng: np.random.Generator) -> np.ndarray:
        """``n`` points drawn uniformly in ``[-1, 1]^K`` (rows)."""
        return rng.uniform(-1.0, 1.0, size=(n, self.n_parameters))


# --------------------------------------------------------------------------------------
# Affine (descriptor) parameter-dependent systems
# --------------------------------------------------------------------------------------
@dataclass
class AffineParameterDependentSystem:
    """``E(p) x_dot = A(p) x + B(p) u``, ``y = C(p) x + D(p) u`` with affine dependence.

    ``[[A(p), B(p)], [C(p), D(p)]] = system_matrix + sum_i p_i system_terms[i]`` and
    ``E(p) = descriptor + sum_i p_i descriptor_terms[i]`` (identity and zero terms
    when omitted).  ``E(p)`` must be invertible on the whole box; the LFT then
    represents ``E(p)^-1`` exactly (rational dependence), see :func:`affine_to_lft`.

    Parameters
    ----------
    system_matrix : ndarray, shape (n + p, n + m)
        Constant part ``[[A0, B0], [C0, D0]]``.
    system_terms : list of ndarray
        One matrix of the same shape per parameter (``M_i``).
    n_states : int
    box : ParameterBox
    descriptor, descriptor_terms : ndarray (n, n), list of ndarray, optional
    input_names, output_names : list of str, optional
    """

    system_matrix: np.ndarray
    system_terms: list
    n_states: int
    box: ParameterBox
    descriptor: np.ndarray | None = None
    descriptor_terms: list | None = None
    input_names: list | None = None
    output_names: list | None = None

    def __post_init__(self):
        self.system_matrix = np.atleast_2d(np.asarray(self.system_matrix, float))
        self.system_terms = [np.asarray(M, float).reshape(self.system_matrix.shape)
                             for M in self.system_terms]
        n = self.n_states
        if self.descriptor is None:
            self.descriptor = np.eye(n)
        self.descriptor = np.asarray(self.descriptor, float).reshape(n, n)
        if self.descriptor_terms is None:
            self.descriptor_terms = [np.zeros((n, n)) for _ in self.system_terms]
        self.descriptor_terms = [np.asarray(E, float).reshape(n, n) for E in self.descriptor_terms]
        K = self.box.n_parameters
        if len(self.system_terms) != K or len(self.descriptor_terms) != K:
            raise ConfigError(f"AffineParameterDependentSystem: need one system term and one "
                              f"descriptor term per parameter ({K})")

    @property
    def n_inputs(self) -> int:
        return self.system_matrix.shape[1] - self.n_states

    @property
    def n_outputs(self) -> int:
        return self.system_matrix.shape[0] - self.n_states

    def matrices(self, p):
        """``(E, A, B, C, D)`` at physical parameters ``p``."""
        p = np.atleast_1d(np.asarray(p, float))
        M = self.system_matrix + sum(pi * Mi for pi, Mi in zip(p, self.system_terms))
        E = self.descriptor + sum(pi * Ei for pi, Ei in zip(p, self.descriptor_terms))
        n = self.n_states
        return E, M[:n, :n], M[:n, n:], M[n:, :n], M[n:, n:]

    def state_space(self, p) -> control.StateSpace:
        """Frozen explicit state-space model ``(E^-1 A, E^-1 B, C, D)`` at ``p``."""
        E, A, B, C, D = self.matrices(p)
        return control.ss(np.linalg.solve(E, A), np.linalg.solve(E, B), C, D)


def _low_rank_factor(M, tol):
    """``M = U @ V`` with ``U`` (rows x r), ``V`` (r x cols), ``r = rank(M)``.

    Symmetric split of the SVD, ``U = U_s sqrt(S)``, ``V = sqrt(S) V_s^T``, so both
    factors have the same scale (better conditioned LFT channels).
    """
    if not np.any(M):
        return np.zeros((M.shape[0], 0)), np.zeros((0, M.shape[1]))
    U, s, Vt = np.linalg.svd(M)
    r = int(np.sum(s > tol * s[0]))
    root = np.sqrt(s[:r])
    return U[:, :r] * root, root[:, None] * Vt[:r]


@dataclass
class LFTPlant:
    """Upper-LFT representation ``F_u(plant, Theta)`` of an LPV system (4.3.1).

    Attributes
    ----------
    plant : control.StateSpace
        LTI part ``P(s)``; inputs ``[w_theta (r), inputs]``, outputs
        ``[z_theta (r), outputs]``.
    block_sizes : list of int
        ``[r_1, ..., r_K]``: parameter ``theta_i`` is repeated ``r_i`` times in Theta.
    box : ParameterBox
        Physical ranges; Theta is built from ``box.normalize(p)``.
    """

    plant: control.StateSpace
    block_sizes: list
    box: ParameterBox
    info: dict = field(default_factory=dict)

    @property
    def r(self) -> int:
        return int(sum(self.block_sizes))

    def theta(self, p) -> np.ndarray:
        """Theta matrix (4.3.2) for *physical* parameters ``p``."""
        return theta_matrix(self.box.normalize(p), self.block_sizes)

    def frozen(self, p) -> control.StateSpace:
        """``F_u(P, Theta(p))`` -- the LTI plant frozen at physical parameters ``p``."""
        return upper_lft(self.plant, self.theta(p), self.r)

    def frozen_normalized(self, theta) -> control.StateSpace:
        """``F_u(P, Theta)`` at normalized parameters ``theta``."""
        return upper_lft(self.plant, theta_matrix(theta, self.block_sizes), self.r)


def theta_matrix(theta, block_sizes) -> np.ndarray:
    """``blockdiag(theta_1 I_r1, ..., theta_K I_rK)`` (4.3.2)."""
    theta = np.atleast_1d(np.asarray(theta, float))
    if len(theta) != len(block_sizes):
        raise ValueError(f"theta_matrix: {len(theta)} parameter values for "
                         f"{len(block_sizes)} blocks")
    return np.diag(np.repeat(theta, np.asarray(block_sizes, int))) if len(block_sizes) \
        else np.zeros((0, 0))


def affine_to_lft(system: AffineParameterDependentSystem, rank_tol: float = 1e-12) -> LFTPlant:
    """Exact upper-LFT realization of an affine (descriptor) parameter-dependent system.

    In normalized parameters the system matrix is ``Mbar + sum_i theta_i h_i M_i``
    with ``Mbar = M0 + sum_i c_i M_i``; each ``h_i M_i`` is factored as ``U_i V_i``
    with ``r_i^M = rank(M_i)`` (SVD), so that the parameter enters through
    ``r_i^M`` repeated channels.  A parameter-dependent descriptor
    ``E(theta) = Ebar + sum_i theta_i U^E_i V^E_i`` adds channels
    ``z^E_i = V^E_i x_dot``, ``w^E_i = theta_i z^E_i`` and
    ``x_dot = Ebar^-1 (A x + B u - sum_i U^E_i w^E_i)``, which represents
    ``E(theta)^-1`` exactly (rational dependence) through a nonzero
    ``D_theta_theta``.  The channels of parameter ``i`` from both sources form one
    repeated block, ``r_i = r_i^E + r_i^M``.

    Parameters
    ----------
    system : AffineParameterDependentSystem
    rank_tol : float
        Relative singular-value threshold for the rank of each term.

    Returns
    -------
    LFTPlant
        With ``F_u(plant, Theta(theta))`` equal to the system at
        ``p = box.denormalize(theta)``.

    Raises
    ------
    ConfigError
        If ``E`` is singular at the centre of the box.
    """
    box = system.box
    n, m, p = system.n_states, system.n_inputs, system.n_outputs
    c, h = box.centre, box.half_width
    M_bar = system.system_matrix + sum(ci * Mi for ci, Mi in zip(c, system.system_terms))
    E_bar = system.descriptor + sum(ci * Ei for ci, Ei in zip(c, system.descriptor_terms))
    if np.linalg.cond(E_bar) > 1e12:
        raise ConfigError("affine_to_lft: descriptor matrix E is singular at the centre of the box")
    A_bar, B_bar = M_bar[:n, :n], M_bar[:n, n:]
    C_bar, D_bar = M_bar[n:, :n], M_bar[n:, n:]

    # Per-parameter factors; channel order: for each parameter, E-channels then M-channels.
    UE, VE, UM, VM, sizes, owner = [], [], [], [], [], []
    for i in range(box.n_parameters):
        Ue, Ve = _low_rank_factor(h[i] * system.descriptor_terms[i], rank_tol)
        Um, Vm = _low_rank_factor(h[i] * system.system_terms[i], rank_tol)
        UE.append(Ue); VE.append(Ve); UM.append(Um); VM.append(Vm)
        sizes.append(Ue.shape[1] + Um.shape[1])
    r = int(sum(sizes))

    # Columns of the theta inputs w (r) in the state equation  E_bar x_dot = ... ;
    # rows of z = [V^E x_dot ; V^M [x; u]].
    G_state = np.zeros((n, r))      # E_bar x_dot = A x + B u + G_state w
    G_out = np.zeros((p, r))        # y = C x + D u + G_out w
    Z_xdot = np.zeros((r, n))       # z = Z_xdot x_dot + Z_x x + Z_u u
    Z_x = np.zeros((r, n))
    Z_u = np.zeros((r, m))
    k = 0
    for i in range(box.n_parameters):
        re, rm = UE[i].shape[1], UM[i].shape[1]
        G_state[:, k:k + re] = -UE[i]
        Z_xdot[k:k + re] = VE[i]
        k += re
        G_state[:, k:k + rm] = UM[i][:n]
        G_out[:, k:k + rm] = UM[i][n:]
        Z_x[k:k + rm] = VM[i][:, :n]
        Z_u[k:k + rm] = VM[i][:, n:]
        k += rm
    A = np.linalg.solve(E_bar, A_bar)
    B_u = np.linalg.solve(E_bar, B_bar)
    B_theta = np.linalg.solve(E_bar, G_state)
    # z = Z_xdot (A x + B_u u + B_theta w) + Z_x x + Z_u u
    C_theta = Z_xdot @ A + Z_x
    D_theta_theta = Z_xdot @ B_theta
    D_theta_u = Z_xdot @ B_u + Z_u
    Bfull = np.hstack([B_theta, B_u])
    Cfull = np.vstack([C_theta, C_bar])
    Dfull = np.block([[D_theta_theta, D_theta_u], [G_out, D_bar]])
    in_names = [f"w_theta[{j}]" for j in range(r)] + list(
        system.input_names or [f"u[{j}]" for j in range(m)])
    out_names = [f"z_theta[{j}]" for j in range(r)] + list(
        system.output_names or [f"y[{j}]" for j in range(p)])
    plant = control.ss(A, Bfull, Cfull, Dfull, inputs=in_names, outputs=out_names)
    return LFTPlant(plant=plant, block_sizes=sizes, box=box,
                    info={"descriptor_channels": [U.shape[1] for U in UE],
                          "system_channels": [U.shape[1] for U in UM]})


# --------------------------------------------------------------------------------------
# Frozen (constant Theta) evaluation
# --------------------------------------------------------------------------------------
class ConstantFeedbackPartition:
    """A state-space system partitioned once for closing ``u[in_idx] = gain @ y[out_idx]``.

    The blocks of ``(A, B, C, D)`` that the closed loop needs are cut out (as
    copies, by fancy indexing) when the partition is built; :meth:`close` then
    only forms the closed loop for a given ``gain``.  This is the update rule of
    a scheduled LFT controller (4.3.6), evaluated at every step of a simulation:
    building the partition once removes the per-call indexing from the loop,
    and :func:`close_constant_feedback` is this class used once, so both give the
    same floating-point results.

    Parameters
    ----------
    A, B, C, D : array_like
        The open-loop realization.
    in_idx, out_idx : sequence of int
        The inputs closed by the feedback and the outputs it feeds back.
    keep_in, keep_out : sequence of int
        The inputs and outputs of the closed-loop map.
    """

    #: ``||gain @ D_loop||_F <= CONTRACTION_BOUND`` proves ``cond(I - gain D_loop) <= 3``
    #: (well-posed); only loops above it get the singular-value check.
    CONTRACTION_BOUND = 0.5
    #: Condition number of ``I - gain D_loop`` above which the loop counts as ill-posed.
    ILL_POSED_CONDITION = 1e12

    def __init__(self, A, B, C, D, in_idx, out_idx, keep_in, keep_out):
        A, B, C, D = (np.asarray(M) for M in (A, B, C, D))
        in_idx, out_idx, keep_in, keep_out = (list(idx) for idx in (in_idx, out_idx, keep_in, keep_out))
        self.n_loop = len(in_idx)
        self._A = A
        self._D_loop = D[np.ix_(out_idx, in_idx)]
        self._eye = np.eye(self.n_loop)
        self._B_w = B[:, in_idx]
        self._D_yw = D[np.ix_(keep_out, in_idx)]
        self._C_z = C[out_idx]
        self._D_zv = D[np.ix_(out_idx, keep_in)]
        self._B_v = B[:, keep_in]
        self._C_y = C[keep_out]
        self._D_yv = D[np.ix_(keep_out, keep_in)]

    def _check_well_posed(self, loop_gain, F):
        """Raise ``ValueError`` if ``cond(F) > ILL_POSED_CONDITION``, ``F = I - loop_gain``.

        ``||loop_gain||_2 <= ||loop_gain||_F = q < 1`` bounds the singular values
        of ``F`` to ``[1 - q, 1 + q]``; with ``q <= CONTRACTION_BOUND`` the
        condition number is at most 3 and the (costlier) SVD is skipped -- the
        verdict is the one ``np.linalg.cond`` would give.  A NaN or larger ``q``
        goes to ``np.linalg.cond``.
        """
        flat = loop_gain.ravel()
        if np.sqrt(flat @ flat) <= self.CONTRACTION_BOUND:
            return
        if np.linalg.cond(F) > self.ILL_POSED_CONDITION:
            raise ValueError("close_constant_feedback: LFT is ill-posed (I - Theta D_theta_theta singular)")

    def close(self, gain):
        """``(A, B, C, D)`` of the closed loop from ``u[keep_in]`` to ``y[keep_out]`` with ``u[in_idx] = gain y[out_idx]``.

        With ``w = u[in_idx]``, ``z = y[out_idx]`` and ``v = u[keep_in]``:
        ``w = Phi (C_z x + D_zv v)``, ``Phi = (I - gain D_zw)^-1 gain``, so
        ``A_c = A + B_w Phi C_z``, ``B_c = B_v + B_w Phi D_zv``,
        ``C_c = C_y + D_yw Phi C_z``, ``D_c = D_yv + D_yw Phi D_zv``
        (the lower LFT (4.3.6) for the controller, the upper LFT (4.3.1) for a plant).

        Raises
        ------
        ValueError
            If the loop is ill-posed (``I - gain D[out_idx, in_idx]`` singular).
        """
        gain = np.atleast_2d(gain)
        if self.n_loop:
            loop_gain = gain @ self._D_loop
            F = self._eye - loop_gain
            self._check_well_posed(loop_gain, F)
            Phi = np.linalg.solve(F, gain)          # w = Phi (C_z x + D_zv v)
        else:
            Phi = np.zeros((0, 0))
        B_w_Phi = self._B_w @ Phi
        D_yw_Phi = self._D_yw @ Phi
        A_c = self._A + B_w_Phi @ self._C_z
        B_c = self._B_v + B_w_Phi @ self._D_zv
        C_c = self._C_y + D_yw_Phi @ self._C_z
        D_c = self._D_yv + D_yw_Phi @ self._D_zv
        return A_c, B_c, C_c, D_c


def close_constant_feedback(A, B, C, D, in_idx, out_idx, gain, keep_in, keep_out):
    """Close ``u[in_idx] = gain @ y[out_idx]`` on a state-space system (matrix level).

    Returns ``(A, B, C, D)`` of the map from ``u[keep_in]`` to ``y[keep_out]``
    (:meth:`ConstantFeedbackPartition.close`; build the partition once when the
    same system is closed with many gains).

    Raises
    ------
    ValueError
        If the loop is ill-posed (``I - gain D[out_idx, in_idx]`` singular).
    """
    return ConstantFeedbackPartition(A, B, C, D, in_idx, out_idx, keep_in, keep_out).close(gain)


def upper_lft(P, Theta, r: int) -> control.StateSpace:
    """``F_u(P, Theta)`` for a constant ``Theta``: the *first* ``r`` inputs/outputs of P are closed.

    ``w_theta = Theta z_theta``; the result maps the remaining inputs to the
    remaining outputs (4.3.1).
    """
    A, B, C, D = control.ssdata(P)
    m, p = B.shape[1], C.shape[0]
    Theta = np.asarray(Theta, float).reshape(r, r)
    Ac, Bc, Cc, Dc = close_constant_feedback(A, B, C, D, list(range(r)), list(range(r)), Theta,
                                             list(range(r, m)), list(range(r, p)))
    return control.ss(Ac, Bc, Cc, Dc)


def scheduled_controller_partition(K, r: int) -> ConstantFeedbackPartition:
    """``K`` partitioned for ``F_l(K, Theta)`` (4.3.6): the *last* ``r`` inputs/outputs are closed.

    ``K`` has inputs ``[y, theta-channel]`` and outputs ``[u, theta-channel]``
    (4.3.13); ``partition.close(Theta)`` equals
    :func:`scheduled_controller_matrices` ``(K, Theta, r)``.
    """
    A, B, C, D = control.ssdata(K)
    m, p = B.shape[1], C.shape[0]
    return ConstantFeedbackPartition(A, B, C, D, range(m - r, m), range(p - r, p), range(m - r), range(p - r))


def scheduled_controller_matrices(K, Theta, r: int):
    """``(A, B, C, D)`` of ``F_l(K, Theta)`` (4.3.6): the *last* ``r`` inputs/outputs are closed.

    ``K`` has inputs ``[y, theta-channel]`` and outputs ``[u, theta-channel]``
    (4.3.13); this is the rule the simulator uses to update the controller
    matrices from the measured parameters (for many ``Theta``, build
    :func:`scheduled_controller_partition` once).
    """
    return scheduled_controller_partition(K, r).close(np.asarray(Theta, float).reshape(r, r))


def lower_lft(K, Theta, r: int) -> control.StateSpace:
    """``F_l(K, Theta)`` as a :class:`control.StateSpace` (see :func:`scheduled_controller_matrices`)."""
    return control.ss(*scheduled_controller_matrices(K, Theta, r))
