"""Polytopic gain-scheduled manipulator designs of section 5.4.3 (design ids ``manip_lpv``, ``manip_lpv_exact``).

Two designs share one descriptor LPV generalized plant (5.4.17)-(5.4.20) with
the mixed-sensitivity weights of Figures 5.22-5.23 (``w = r``, ``e = r - q``,
``z = [W1 e; W2 u]``):

``manip_lpv`` (the thesis's reading)
    Vertices are the explicit systems ``E(Pi_i)^-1 A(Pi_i)`` at the 8 corners of
    Table 5.2 (``hinfgs`` on a descriptor ``psys``).  The measurement is read
    from the thesis's I/O sizes ("each system having 12 states, 4 inputs and 2
    outputs"): ``y = [e; q_dot]`` (``designs/manip_lpv/measurement``).  The
    corner polytope does **not** contain the true plant (``E(p)^-1`` is
    rational in ``p1``), so the synthesis certificate proves nothing for the
    true plant; it is checked at frozen points and by (5.4.21).

``manip_lpv_exact`` (beyond the thesis)
    ``E(p)^-1 = adj E(p) / det E(p)``: for the manipulator only the 2 x 2 inertia
    block ``H(p1)`` depends on ``p``, its adjugate is affine in ``p1``, so the
    explicit plant is multi-affine in ``theta = (1/det H, p1/det H, p2, p3)``.
    The 16 corners of the box of ``theta`` (the image of Table 5.2) are the
    vertices; multilinear interpolation reproduces multi-affine functions, so
    the true explicit plant at every ``p`` of Table 5.2 is the polytope member at
    ``theta(p)`` -- the synthesis certificate (common ``X_cl``) is a proof of
    quadratic stability and of the gamma bound for arbitrarily fast ``p(t)``
    on the true descriptor plant.  The controller is scheduled on ``theta(p)``.

Conventions as in :mod:`lmicontrol.synthesis.polytopic`: inputs ``[w, u]``,
outputs ``[z, y]``, ``u = K y`` (positive feedback on ``y = [e; q_dot]``).
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
import control

from ..errors import ConfigError
from ..lft import AffineParameterDependentSystem, ParameterBox
from ..models.manipulator import ManipulatorParameters, TwoLinkManipulator
from ..weights import Weight, weight_from_spec
from ..analysis.verify import verify_controller
from ..synthesis.polytopic import (PolytopicPlant, box_corners, descriptor_closed_loop_vertices,
                                   descriptor_to_polytopic, parameter_box, polytopic_coordinates,
                                   polytopic_hinf)

__all__ = [
    "MEASUREMENT_SIGNALS", "ManipLpvOptions", "ManipLpvProblem", "ExactCover", "ManipLpvDesign",
    "manipulator_lpv_plant", "exact_cover", "manip_lpv_problem", "manip_lpv_design", "frozen_point_check",
    "scheduled_closed_loop_vertices", "scheduled_controller_matrices", "controller_input",
    "nonlinear_closed_loop_jacobian", "manip_lpv_nonlinear", "quadstab_check", "manip_lpv_problem_from_parts",
    "EXACT_COVER_COORDINATES",
]

#: Signals the controller of the 5.4.3 plant can be fed (``designs/<id>/measurement``).
MEASUREMENT_SIGNALS = ("e", "q", "q_dot", "r", "u_tilde")


# --------------------------------------------------------------------------- generalized plant
def manipulator_lpv_plant(manipulator: TwoLinkManipulator, time_constant: float, bounds, W1: Weight, W2: Weight,
                          measurement=("e",), control_weight_on: str = "u"):
    """Descriptor LPV generalized plant of section 5.4.3 with a chosen measurement.

    Quasi-LPV manipulator (5.4.17) with the pre-filter ``u_tilde = u / (1 + sT)``
    (5.4.18)-(5.4.20), state ``[q, q_dot, u_tilde, x_W1, x_W2]`` (6 + 4 + 2 = 12
    with the weights of 5.4.3), ``E_gen(p) = diag(E(p), I)``; signals
    ``w = r``, ``e = r - q``, ``z = [W1 e; W2 v]`` with ``v = u`` (the weight on
    the controller output, before the pre-filter) or ``v = u_tilde``;
    ``y`` = the signals of ``measurement`` stacked in that order.

    Parameters
    ----------
    manipulator : TwoLinkManipulator
    time_constant : float
        ``T`` of (5.4.18).
    bounds : sequence of (float, float)
        Ranges of ``p1, p2, p3`` (Table 5.2).
    W1, W2 : Weight
        Scalar weights, applied on both channels.
    measurement : sequence of str
        Names from :data:`MEASUREMENT_SIGNALS` (``"e"``: ``r - q``; ``"q"``;
        ``"q_dot"``; ``"r"``; ``"u_tilde"``: the filtered torque).
    control_weight_on : {"u", "u_tilde"}

    Returns
    -------
    (AffineParameterDependentSystem, nmeas, ncon)
        Exact: the generalized plant is affine in the plant matrices, so
        ``S(p) = S0 + sum p_j S_j`` and ``E(p) = E0 + p1 E1`` hold identically.

    Raises
    ------
    ConfigError
        Unknown measurement signal or weight position, empty measurement.
    """
    measurement = tuple(measurement)
    if not measurement or any(m not in MEASUREMENT_SIGNALS for m in measurement):
        raise ConfigError(f"manipulator_lpv_plant: measurement {list(measurement)} must be a non-empty list of "
                          f"{list(MEASUREMENT_SIGNALS)}")
    if control_weight_on not in ("u", "u_tilde"):
        raise ConfigError(f"manipulator_lpv_plant: control_weight_on must be 'u' or 'u_tilde', "
                          f"not {control_weight_on!r}")
    pf = TwoLinkManipulator.prefiltered_quasi_lpv(manipulator.quasi_lpv_matrices(), time_constant)  # (5.4.20)
    ng, m = pf["A0"].shape[0], pf["B"].shape[1]
    a1, b1, c1, d1 = (np.kron(np.eye(m), M) for M in control.ssdata(W1.ss()))
    a2, b2, c2, d2 = (np.kron(np.eye(m), M) for M in control.ssdata(W2.ss()))
    n1, n2 = a1.shape[0], a2.shape[0]
    n = ng + n1 + n2
    ncol = n + 2 * m                                   # columns [x_G, x_W1, x_W2, w, u]

    def rows(k, x_g=None, w=None, u=None):
        out = np.zeros((k, ncol))
        if x_g is not None:
            out[:, :ng] = x_g
        if w is not None:
            out[:, n:n + m] = w
        if u is not None:
            out[:, n + m:] = u
        return out

    x_w1 = np.zeros((n1, ncol)); x_w1[:, ng:ng + n1] = np.eye(n1)
    x_w2 = np.zeros((n2, ncol)); x_w2[:, ng + n1:n] = np.eye(n2)
    Cg = pf["C"]
    zero = np.zeros((m, ng))
    q = rows(m, x_g=Cg)
    q_dot = rows(m, x_g=np.hstack([zero[:, :2], np.eye(2), zero[:, 4:]]))
    u_tilde = rows(m, x_g=np.hstack([zero[:, :4], np.eye(m)]))
    r = rows(m, w=np.eye(m))
    u = rows(m, u=np.eye(m))
    e = r - q
    signals = {"e": e, "q": q, "q_dot": q_dot, "r": r, "u_tilde": u_tilde}
    v = u if control_weight_on == "u" else u_tilde

    def system_matrix(Ag):
        dx_g = rows(ng, x_g=Ag, u=pf["B"])
        dyn = np.vstack([dx_g, a1 @ x_w1 + b1 @ e, a2 @ x_w2 + b2 @ v])
        out = np.vstack([c1 @ x_w1 + d1 @ e, c2 @ x_w2 + d2 @ v] + [signals[s] for s in measurement])
        return np.vstack([dyn, out])

    S0 = system_matrix(pf["A0"])
    # affine in A_G: S_j = S(A0 + A_j) - S(A0) exactly (A_G enters only the dx_G rows)
    terms = [np.zeros_like(S0), system_matrix(pf["A0"] + pf["Ap2"]) - S0, system_matrix(pf["A0"] + pf["Ap3"]) - S0]
    E0 = np.eye(n)
    E0[:ng, :ng] = pf["E0"]
    E1 = np.zeros((n, n))
    E1[:ng, :ng] = pf["Ep1"]
    box = parameter_box(bounds, names=("p1", "p2", "p3"))
    system = AffineParameterDependentSystem(system_matrix=S0, system_terms=terms, n_states=n, box=box,
                                            descriptor=E0, descriptor_terms=[E1, np.zeros((n, n)), np.zeros((n, n))])
    return system, m * len(measurement), m


# --------------------------------------------------------------------------- exact cover of E(p)^-1
#: Scheduling coordinates of the exact cover (see :func:`exact_cover`).
EXACT_COVER_COORDINATES = ("tangent", "p1", "p1/det")


@dataclass
class ExactCover:
    """Exact polytopic cover of an explicit descriptor plant through ``E(p)^-1 = adj E / det E``.

    For ``E(p) = E0 + p1 E1`` with ``E1`` supported on a 2 x 2 block ``H(p1) =
    H0 + p1 H1`` (``E`` block diagonal, the rest constant) the adjugate of the
    2 x 2 block is affine, ``adj H(p1) = adj H0 + p1 adj H1``, so with
    ``t1 = 1/det H(p1)`` and ``t2 = p1/det H(p1)``

        E(p)^-1 = Einv0 + t1 Einv1 + t2 Einv2,   Einv1 = adj H0, Einv2 = adj H1

    (embedded in the block).  When ``p1`` enters only ``E`` the explicit
    matrices ``[[E^-1 A(p), E^-1 B], [C, D]]`` are then affine in ``(t1, t2)``
    for fixed ``(p2, ...)`` and affine in each ``p_j``; the scheduling
    coordinates ``theta`` parametrize a region of the ``(t1, t2)`` plane that
    contains the curve ``(t1(p1), t2(p1))`` by a multi-affine map of a box, so
    the explicit plant is multi-affine in ``theta = (theta1, theta2, p2, ...)``
    and multilinear interpolation over the box of ``theta`` reproduces the true
    explicit plant at ``theta(p)`` exactly (:attr:`coordinates_kind`):

    ``"tangent"``
        ``theta = (t1, tau, p2, ...)``, ``t2 = tau w(t1)``, ``|tau| <= 1``, with
        ``w`` the tangent of the curve at its end ``p1 = h`` (symmetric range
        ``|p1| <= h``, ``det H = c0 - p1^2``): a trapezoid in ``(t1, t2)``
        around the (concave) curve, the tightest of the three.
    ``"p1"``
        ``theta = (t1, p1, p2, ...)``, ``t2 = t1 p1``: the trapezoid
        ``|t2| <= h t1``.
    ``"p1/det"``
        ``theta = (t1, t2, p2, ...)``: a box in ``(t1, t2)`` (issue 10's
        coordinates); for the manipulator it contains singular ``E^-1`` and is
        rejected by :func:`exact_cover`.

    Attributes
    ----------
    system : AffineParameterDependentSystem
        The descriptor plant (box of ``p``).
    box : ParameterBox
        Box of ``theta``.
    coordinates_kind : str
        One of :data:`EXACT_COVER_COORDINATES`.
    block : ndarray of int
        Indices of the 2 x 2 block of ``E`` that depends on ``p1``.
    det_coefficients : (float, float, float)
        ``det H(p1) = c0 + c1 p1 + c2 p1^2``.
    einv : (ndarray, ndarray, ndarray)
        ``Einv0, Einv1, Einv2``.
    tangent : (float, float)
        ``(w0, w1)`` of ``w(t1) = w0 + w1 t1`` (``"tangent"`` only, else ``(0, 0)``).
    """

    system: AffineParameterDependentSystem
    box: ParameterBox
    coordinates_kind: str
    block: np.ndarray
    det_coefficients: tuple
    einv: tuple
    tangent: tuple = (0.0, 0.0)

    def coordinates(self, p) -> np.ndarray:
        """Scheduling coordinates ``theta(p)`` of the physical parameters ``p`` (see :class:`ExactCover`)."""
        p = np.atleast_1d(np.asarray(p, float))
        c0, c1, c2 = self.det_coefficients
        t1 = 1.0 / (c0 + c1 * p[0] + c2 * p[0] ** 2)
        t2 = p[0] * t1
        if self.coordinates_kind == "p1":
            second = p[0]
        elif self.coordinates_kind == "p1/det":
            second = t2
        else:
            second = t2 / (self.tangent[0] + self.tangent[1] * t1)
        return np.concatenate([[t1, second], p[1:]])

    def t_coordinates(self, theta) -> tuple:
        """``(t1, t2) = (1/det H, p1/det H)`` represented by ``theta`` (multi-affine in ``theta[:2]``)."""
        a, b = float(theta[0]), float(theta[1])
        if self.coordinates_kind == "p1":
            return a, a * b
        if self.coordinates_kind == "p1/det":
            return a, b
        return a, b * (self.tangent[0] + self.tangent[1] * a)

    def inverse_descriptor(self, theta) -> np.ndarray:
        """``E^-1`` at ``theta`` (equal to ``E(p)^-1`` at ``theta = theta(p)``)."""
        t1, t2 = self.t_coordinates(theta)
        return self.einv[0] + t1 * self.einv[1] + t2 * self.einv[2]

    def explicit_matrix(self, theta) -> np.ndarray:
        """``[[E^-1 A, E^-1 B], [C, D]]`` at ``theta`` (multi-affine in theta)."""
        theta = np.asarray(theta, float)
        n = self.system.n_states
        # p1 does not enter S (checked in exact_cover): S depends on theta[2:] = (p2, ...) only
        S = self.system.system_matrix + sum(t * M for t, M in zip(theta[2:], self.system.system_terms[1:]))
        return np.vstack([self.inverse_descriptor(theta) @ S[:n], S[n:]])

    def vertex_plants(self) -> list:
        """Explicit generalized plants at the ``2^k`` corners of :attr:`box` (ordering of ``box_corners``)."""
        n = self.system.n_states
        mats = [self.explicit_matrix(c) for c in box_corners(self.box)]
        return [control.ss(M[:n, :n], M[:n, n:], M[n:, :n], M[n:, n:]) for M in mats]

    def frozen_plant(self, p) -> control.StateSpace:
        """True frozen explicit plant ``(E(p)^-1 A(p), E(p)^-1 B(p), C, D)`` at the physical ``p``."""
        return self.system.state_space(p)


def _range_of_ratio(c, lo, hi, numerator_power):
    """Exact range of ``p^k / (c0 + c1 p + c2 p^2)`` (k = 0 or 1) on ``[lo, hi]`` (denominator without zeros)."""
    c0, c1, c2 = c
    cand = [lo, hi]
    if numerator_power == 0 and c2 != 0:
        cand.append(-c1 / (2 * c2))                       # extremum of the denominator
    if numerator_power == 1 and c2 != 0 and c0 / c2 > 0:
        cand += [np.sqrt(c0 / c2), -np.sqrt(c0 / c2)]     # d/dp [p / d(p)] = (c0 - c2 p^2) / d^2
    vals = [p ** numerator_power / (c0 + c1 * p + c2 * p * p) for p in cand if lo <= p <= hi]
    return min(vals), max(vals)


def exact_cover(system: AffineParameterDependentSystem, coordinates: str = "tangent") -> ExactCover:
    """Exact cover of a descriptor plant whose ``E(p)`` depends on ``p1`` through one 2 x 2 block.

    The manipulator of (5.4.17)-(5.4.20): ``E(p) = diag(I, H(p1), I)`` with the
    inertia matrix ``H = H0 + p1 H1`` of (5.2.2)-(5.2.4), ``det H(p1) = a1 a2 -
    a2^2 - p1^2`` (B.0.1).  See :class:`ExactCover` for the coordinates.

    Every point of the cover must have an invertible ``E^-1`` block
    ``t1 adj H0 + t2 adj H1``; the matrices with this block positive (negative)
    definite form a convex cone, so it is enough that the block is definite, of
    one sign, at the corners of the region in the ``(t1, t2)`` plane.  For the
    manipulator the box of issue 10's ``(1/det H, p1/det H)`` fails this: its
    ``det(t1 adj H0 + t2 adj H1) = det H0 t1^2 - t2^2`` vanishes on
    ``t2 = 1.516 t1`` inside the box, where ``u`` cannot move ``q`` -- the vertex
    polytope then contains non-stabilizable plants and the vertex LMIs have no
    solution for any gamma.

    Raises
    ------
    ConfigError
        If ``p1`` enters ``A, B, C, D`` or another parameter enters ``E``; if the
        ``p1``-dependent part of ``E`` is not one 2 x 2 diagonal block; if
        ``det H(p1)`` vanishes on the range of ``p1``; if the cover contains a
        singular ``E^-1``; ``"tangent"`` on a non-symmetric range or with
        ``c1 != 0``; unknown ``coordinates``.
    """
    if coordinates not in EXACT_COVER_COORDINATES:
        raise ConfigError(f"exact_cover: coordinates must be one of {list(EXACT_COVER_COORDINATES)}, "
                          f"not {coordinates!r}")
    n = system.n_states
    E0, Es = system.descriptor, system.descriptor_terms
    if np.any(system.system_terms[0] != 0) or any(np.any(Ej != 0) for Ej in Es[1:]):
        raise ConfigError("exact_cover: needs p1 to enter only E(p) and p2, ... only A, B, C, D")
    E1 = Es[0]
    block = np.flatnonzero(np.any(E1 != 0, axis=0) | np.any(E1 != 0, axis=1))
    if block.size != 2:
        raise ConfigError(f"exact_cover: the p1-dependent part of E must be a 2 x 2 block, it touches "
                          f"states {block.tolist()}")
    rest = np.setdiff1d(np.arange(n), block)
    if np.any(E0[np.ix_(block, rest)] != 0) or np.any(E0[np.ix_(rest, block)] != 0):
        raise ConfigError("exact_cover: E(p) must be block diagonal with respect to its p1-dependent block")
    H0, H1 = E0[np.ix_(block, block)], E1[np.ix_(block, block)]

    def adj(M):
        return np.array([[M[1, 1], -M[0, 1]], [-M[1, 0], M[0, 0]]])

    c = (float(np.linalg.det(H0)), float(np.trace(adj(H0) @ H1)), float(np.linalg.det(H1)))
    lo, hi = system.box.lower[0], system.box.upper[0]
    dets = [c[0] + c[1] * p + c[2] * p * p for p in (lo, hi)]
    vertex = -c[1] / (2 * c[2]) if c[2] != 0 else np.nan
    det_at_vertex = c[0] + c[1] * vertex + c[2] * vertex ** 2 if lo < vertex < hi else dets[0]
    if dets[0] * dets[1] <= 0 or dets[0] * det_at_vertex <= 0:
        raise ConfigError(f"exact_cover: det H(p1) = {c[0]:.6g} + {c[1]:.6g} p1 + {c[2]:.6g} p1^2 vanishes on "
                          f"[{lo}, {hi}]; E(p) is singular there. Shrink the range of p1.")
    Einv0 = np.zeros((n, n))
    Einv0[np.ix_(rest, rest)] = np.linalg.inv(E0[np.ix_(rest, rest)])
    Einv1, Einv2 = np.zeros((n, n)), np.zeros((n, n))
    Einv1[np.ix_(block, block)] = adj(H0)
    Einv2[np.ix_(block, block)] = adj(H1)
    t1_range = _range_of_ratio(c, lo, hi, 0)
    p1name = system.box.names[0]
    tangent = (0.0, 0.0)
    if coordinates == "p1":
        names, second = ("1/det H", p1name), (lo, hi)
    elif coordinates == "p1/det":
        names, second = ("1/det H", f"{p1name}/det H"), _range_of_ratio(c, lo, hi, 1)
    else:
        if c[1] != 0 or lo != -hi or c[2] >= 0:
            raise ConfigError("exact_cover: 'tangent' coordinates need a symmetric range |p1| <= h and "
                              "det H = c0 - |c2| p1^2; use coordinates='p1'")
        # t2(t1) = sqrt(c0 t1^2 - t1) (c2 = -1 scaled) is concave; its tangent at p1 = h bounds |t2|
        h = hi
        t1h = 1.0 / dets[1]
        slope = (c[0] - c[2] * h * h) / (-2.0 * c[2] * h)                  # dt2/dt1 at p1 = h
        w1 = slope
        w0 = h * t1h - slope * t1h
        if not w0 + w1 * t1_range[0] > 0:
            raise ConfigError("exact_cover: the tangent trapezoid degenerates; use coordinates='p1'")
        tangent = (float(w0), float(w1))
        names, second = ("1/det H", f"{p1name}/(det H w)"), (-1.0, 1.0)
    box = ParameterBox(names + tuple(system.box.names[1:]), (t1_range[0], second[0]) + tuple(system.box.lower[1:]),
                       (t1_range[1], second[1]) + tuple(system.box.upper[1:]))
    cover = ExactCover(system=system, box=box, coordinates_kind=coordinates, block=block, det_coefficients=c,
                       einv=(Einv0, Einv1, Einv2), tangent=tangent)
    # E^-1 block definite (one sign) at the corners of the region => on all of it (convex cone)
    signs = set()
    for corner in _corners2(box):
        t1, t2 = cover.t_coordinates(corner)
        ev = np.linalg.eigvalsh(t1 * adj(H0) + t2 * adj(H1))
        signs.add(int(np.sign(ev[0])) if ev[0] * ev[-1] > 0 else 0)
    if 0 in signs or len(signs) > 1:
        raise ConfigError(f"exact_cover: with coordinates {coordinates!r} the cover contains points where E^-1 is "
                          "singular (the 2 x 2 block t1 adj H0 + t2 adj H1 is not definite at every corner of "
                          "the (t1, t2) region): u cannot move q there, the vertex plants are not "
                          "stabilizable and the vertex LMIs are infeasible for every gamma. Use "
                          "coordinates='tangent' or 'p1'.")
    return cover


def _corners2(box):
    """The four corners of the first two coordinates of ``box`` (other coordinates at the box centre)."""
    out = []
    for a in (box.lower[0], box.upper[0]):
        for b in (box.lower[1], box.upper[1]):
            out.append(np.concatenate([[a, b], box.centre[2:]]))
    return np.array(out)


# --------------------------------------------------------------------------- problem from the config
@dataclass(frozen=True)
class ManipLpvOptions:
    """Settings of a polytopic manipulator design (``designs/<id>`` of the config).

    Attributes
    ----------
    measurement : tuple of str
        Controller inputs (names of :data:`MEASUREMENT_SIGNALS`).
    cover : {"corners", "exact"}
        ``"corners"``: explicit systems at the corners of Table 5.2
        (:func:`~lmicontrol.synthesis.polytopic.descriptor_to_polytopic`);
        ``"exact"``: :func:`exact_cover`.
    exact_coordinates : str
        Coordinates of the exact cover (:data:`EXACT_COVER_COORDINATES`).
    control_weight_on : {"u", "u_tilde"}
        Signal weighted by ``W2``.
    synthesis : dict
        Keyword options of :func:`~lmicontrol.synthesis.polytopic.polytopic_hinf`.
    frozen_points : int
        Seeded random frozen points of the true descriptor plant checked after
        the synthesis (besides the 8 corners of Table 5.2).
    seed : int
        Seed of these points and of the kernel's own random checks.
    """

    measurement: tuple = ("e",)
    cover: str = "corners"
    exact_coordinates: str = "tangent"
    control_weight_on: str = "u"
    synthesis: dict = field(default_factory=dict)
    frozen_points: int = 400
    seed: int = 0

    def __post_init__(self):
        if self.cover not in ("corners", "exact"):
            raise ConfigError(f"ManipLpvOptions: cover must be 'corners' or 'exact', not {self.cover!r}")
        if self.exact_coordinates not in EXACT_COVER_COORDINATES:
            raise ConfigError(f"ManipLpvOptions: exact_coordinates must be one of {list(EXACT_COVER_COORDINATES)}")
        if int(self.frozen_points) < 0:
            raise ConfigError("ManipLpvOptions: frozen_points must be >= 0")
        object.__setattr__(self, "measurement", tuple(self.measurement))


@dataclass
class ManipLpvProblem:
    """Everything a polytopic manipulator design needs: plant, vertex data, box and options.

    Attributes
    ----------
    design_id : str
    system : AffineParameterDependentSystem
        Descriptor generalized plant over the box of Table 5.2 (``p``).
    plant : PolytopicPlant
        Vertex plants; ``plant.box`` is the scheduling box (``p`` for the corner
        cover, ``theta`` for the exact cover).
    nmeas, ncon : int
    options : ManipLpvOptions
    cover : DescriptorCoverReport or ExactCover
    manipulator : TwoLinkManipulator
        The nonlinear model (for simulations and ``p(x)``).
    time_constant : float
        ``T`` of the pre-filter (5.4.18).
    """

    design_id: str
    system: AffineParameterDependentSystem
    plant: PolytopicPlant
    nmeas: int
    ncon: int
    options: ManipLpvOptions
    cover: object
    manipulator: TwoLinkManipulator
    time_constant: float

    @property
    def box(self) -> ParameterBox:
        """Scheduling box of the vertex plants."""
        return self.plant.box

    @property
    def parameter_box(self) -> ParameterBox:
        """Box of the physical parameters ``p`` (Table 5.2)."""
        return self.system.box

    def scheduling(self, p) -> np.ndarray:
        """Scheduling coordinates of the physical ``p``: ``p`` itself, or ``theta(p)`` of the exact cover."""
        p = np.asarray(p, float)
        return self.cover.coordinates(p) if isinstance(self.cover, ExactCover) else p

    def frozen_plant(self, p) -> control.StateSpace:
        """True frozen explicit plant ``(E(p)^-1 A(p), E(p)^-1 B(p), C, D)``."""
        return self.system.state_space(p)


def _design_section(config: dict, design_id: str) -> dict:
    try:
        return config["designs"][design_id]
    except KeyError:
        raise ConfigError(f"config has no section designs/{design_id}") from None


def manip_lpv_problem(config: dict, design_id: str = "manip_lpv") -> ManipLpvProblem:
    """Polytopic problem of ``designs/<design_id>`` (section 5.4.3): ``manip_lpv`` or ``manip_lpv_exact``.

    Reads ``manipulator/parameters`` (Table 5.1), ``manipulator/lpv`` (Table 5.2
    box, ``T`` of (5.4.18)) and the design section: ``cover``,
    ``exact_coordinates``, ``synthesis``, ``frozen_points``; the weights and
    ``measurement`` come from the section itself or, when it has a ``plant``
    key, from the design section it names (the exact design shares the plant
    of ``manip_lpv``).  Seed: ``numerics/random_seed``.

    Raises
    ------
    ConfigError
        Missing sections or invalid values.
    """
    section = _design_section(config, design_id)
    plant_section = _design_section(config, section["plant"]) if "plant" in section else section
    params = ManipulatorParameters.from_config(config["manipulator"]["parameters"])
    lpv = config["manipulator"]["lpv"]
    weights = {name: weight_from_spec(spec, name) for name, spec in plant_section["weights"].items()}
    options = ManipLpvOptions(measurement=tuple(plant_section.get("measurement", ("e",))),
                              cover=section.get("cover", "corners"),
                              exact_coordinates=section.get("exact_coordinates", "tangent"),
                              control_weight_on=plant_section.get("control_weight_on", "u"),
                              synthesis=dict(section.get("synthesis", {})),
                              frozen_points=int(section.get("frozen_points", 400)),
                              seed=int(config["numerics"]["random_seed"]))
    bounds = [tuple(lpv["parameter_bounds"][name]) for name in ("p1", "p2", "p3")]
    return manip_lpv_problem_from_parts(TwoLinkManipulator(params), lpv["prefilter_time_constant"], bounds,
                                        weights["W1"], weights["W2"], options, design_id)


def manip_lpv_problem_from_parts(manipulator: TwoLinkManipulator, time_constant: float, bounds, W1: Weight,
                                 W2: Weight, options: ManipLpvOptions, design_id: str = "manip_lpv") -> ManipLpvProblem:
    """:class:`ManipLpvProblem` from explicit parts (used by :func:`manip_lpv_problem` and the benchmarks)."""
    system, nmeas, ncon = manipulator_lpv_plant(manipulator, time_constant, bounds, W1, W2,
                                                options.measurement, options.control_weight_on)
    if options.cover == "corners":
        plant, cover = descriptor_to_polytopic(system, nmeas, ncon, seed=options.seed)
    else:
        cover = exact_cover(system, options.exact_coordinates)
        plant = PolytopicPlant(cover.vertex_plants(), nmeas, ncon, box=cover.box)
    return ManipLpvProblem(design_id=design_id, system=system, plant=plant, nmeas=nmeas, ncon=ncon,
                           options=options, cover=cover, manipulator=manipulator, time_constant=float(time_constant))


# --------------------------------------------------------------------------- design and its checks
@dataclass
class ManipLpvDesign:
    """A polytopic manipulator design and its independent checks.

    Attributes
    ----------
    problem : ManipLpvProblem
    result : PolytopicHinfResult
        Vertex controllers ``K_i`` (``nmeas`` inputs, ``ncon`` outputs), ``gamma``...
    frozen : dict
        :func:`frozen_point_check` on the true descriptor plant.
    quadstab : dict
        (5.4.21) on the scheduled closed loop (:func:`quadstab_check`).
    timings : dict
        Seconds per step.
    """

    problem: ManipLpvProblem
    result: object
    frozen: dict = field(default_factory=dict)
    quadstab: dict = field(default_factory=dict)
    timings: dict = field(default_factory=dict)

    def summary(self) -> dict:
        """Numbers for ``results/summary.json`` (gamma, order, n_inputs, n_vertices, frozen, quadstab)."""
        r = self.result
        return {"gamma": float(r.gamma), "gamma_lmi": float(r.gamma_lmi), "order": int(r.order),
                "n_inputs": int(self.problem.nmeas), "n_outputs": int(self.problem.ncon),
                "n_vertices": int(self.problem.plant.n_vertices), "cover": self.problem.options.cover,
                "measurement": list(self.problem.options.measurement),
                "frozen_worst_norm": self.frozen.get("worst_norm"), "frozen_points": self.frozen.get("n_points"),
                "frozen_all_stable": self.frozen.get("all_stable"),
                "quadstab": bool(self.quadstab.get("certified", False)), "quadstab_margin": self.quadstab.get("margin")}


def manip_lpv_design(problem: ManipLpvProblem, *, quadstab: bool = True) -> ManipLpvDesign:
    """Polytopic H-infinity synthesis (section 4.2, ``hinfgs``) of a manipulator problem and its checks.

    1. :func:`~lmicontrol.synthesis.polytopic.polytopic_hinf` on the vertex
       plants (corner cover: the kernel's random checks use the true frozen
       descriptor plant; exact cover: polytope members, which include the true
       plant at ``theta(p)``).
    2. :func:`frozen_point_check`: corners of Table 5.2 and
       ``options.frozen_points`` seeded random points of the *true* descriptor
       plant with the scheduled controller ``K(theta(p))``.
    3. :func:`quadstab_check` (5.4.21) on the scheduled closed loop (optional).

    Raises
    ------
    SynthesisError, VerificationError
        From the kernel (see :func:`~lmicontrol.synthesis.polytopic.polytopic_hinf`).
    """
    t0 = time.perf_counter()
    opts = dict(problem.options.synthesis)
    opts.setdefault("seed", problem.options.seed)
    frozen_plant = problem.frozen_plant if problem.options.cover == "corners" else None
    result = polytopic_hinf(problem.plant, frozen_plant=frozen_plant, **opts)
    t1 = time.perf_counter()
    frozen = frozen_point_check(problem, result, problem.options.frozen_points, problem.options.seed)
    t2 = time.perf_counter()
    qs = quadstab_check(problem, result) if quadstab else {}
    t3 = time.perf_counter()
    return ManipLpvDesign(problem=problem, result=result, frozen=frozen, quadstab=qs,
                          timings={"synthesis": t1 - t0, "frozen_check": t2 - t1, "quadstab": t3 - t2})


def frozen_point_check(problem: ManipLpvProblem, result, n_points: int, seed: int = 0) -> dict:
    """Frozen closed loops ``F_l(P_true(p), K(theta(p)))`` at the corners of Table 5.2 and ``n_points`` random points.

    ``P_true(p)`` is the explicit frozen descriptor plant ``E(p)^-1 A(p)``
    (not a polytope member), ``K`` the scheduled controller at the scheduling
    coordinates of ``p``; each loop goes through
    :func:`~lmicontrol.analysis.verify.verify_controller` (internal stability,
    ``linfnorm`` cross-checked by a second method).  Points are drawn with
    ``np.random.default_rng(seed)`` uniformly in the box of ``p``.

    Returns
    -------
    dict
        ``n_points`` (corners included), ``all_stable``, ``worst_norm`` (largest
        verified norm), ``worst_p``, ``n_above_gamma`` (norm > ``result.gamma``
        (1 + 1e-6)), ``n_norm_disagreements`` (the two norm computations differ by
        more than ``verify_controller``'s tolerance; the larger is kept),
        ``messages`` (up to 5), ``gamma``.
    """
    box = problem.parameter_box
    rng = np.random.default_rng(seed)
    points = list(box_corners(box)) + [box.denormalize(th) for th in box.sample_normalized(int(n_points), rng)]
    worst, worst_p, stable, above, disagree, msgs = 0.0, None, True, 0, 0, []
    for p in points:
        K = result.controller_at(problem.scheduling(p))
        try:
            ver = verify_controller(problem.frozen_plant(p), K, problem.nmeas, problem.ncon, None,
                                    raise_on_failure=False)
        except (np.linalg.LinAlgError, ValueError) as exc:     # numerical breakdown of a norm computation
            stable = False
            msgs.append(f"p = {np.round(p, 4).tolist()}: {type(exc).__name__}: {exc}")
            continue
        stable = stable and bool(ver["stable"])
        if not ver["stable"]:
            msgs.append(f"p = {np.round(p, 4).tolist()}: {ver['message']}")
            continue
        if ver["message"]:
            disagree += 1
            msgs.append(f"p = {np.round(p, 4).tolist()}: {ver['message']}")
        norm = float(ver["verified_norm"])
        above += norm > result.gamma * (1 + 1e-6)
        if norm > worst:
            worst, worst_p = norm, np.asarray(p).tolist()
    return {"n_points": len(points), "all_stable": bool(stable), "worst_norm": worst, "worst_p": worst_p,
            "n_above_gamma": int(above), "n_norm_disagreements": int(disagree), "messages": msgs[:5],
            "gamma": float(result.gamma), "seed": int(seed)}


def scheduled_closed_loop_vertices(problem: ManipLpvProblem, result):
    """Vertex pairs ``(E_cl,i, A_cl,i)`` of the scheduled closed loop for (5.4.21).

    Corner cover: the descriptor closed loop ``diag(E(p), I)``, same polytopic
    coordinates for ``E_cl`` and ``A_cl``
    (:func:`~lmicontrol.synthesis.polytopic.descriptor_closed_loop_vertices`);
    the test then needs the pairwise relaxation.  Exact cover: the explicit
    closed loop, affine in the vertex data (``B2, C2`` constant), ``E = I``:
    ``(None, [A_cl,i])`` and the vertex test is exact; because the true plant is
    the polytope member at ``theta(p)``, it covers the true closed loop.
    """
    if problem.options.cover == "corners":
        return descriptor_closed_loop_vertices(problem.system, result, problem.nmeas, problem.ncon)
    from ..analysis.verify import closed_loop
    return None, [np.asarray(closed_loop(P, K, problem.nmeas, problem.ncon).A, float)
                  for P, K in zip(problem.plant.vertices, result.vertex_controllers)]


def quadstab_check(problem: ManipLpvProblem, result, **options) -> dict:
    """``quadstab`` (5.4.21)-(5.4.22) on the scheduled closed loop, Lyapunov-rescaled.

    Calls :func:`lmicontrol.analysis.quadratic_stability.quadratic_stability`
    on :func:`scheduled_closed_loop_vertices` (default ``scaling="lyapunov"``;
    ``options`` are passed on).  A failure is reported, not raised.

    Returns
    -------
    dict
        ``certified`` (a certificate that passed the numpy checks),
        ``covers_polytope``, ``covers_true_plant`` (the polytope contains the true
        scheduled loop: exact cover, or the descriptor corner form, whose
        ``(E_cl, A_cl)`` are affine in ``p``), ``relaxation``, ``margin``,
        ``scaled_vertex_max_eig``, ``scaled_rounding_bound``,
        ``reference_condition``, ``status``, ``time``, ``message``.
    """
    from ..analysis.quadratic_stability import quadratic_stability
    from ..errors import LmiControlError
    Es, As = scheduled_closed_loop_vertices(problem, result)
    t0 = time.perf_counter()
    try:
        qs = quadratic_stability(Es, As, **options)
    except LmiControlError as exc:
        return {"certified": False, "message": f"{type(exc).__name__}: {exc}", "time": time.perf_counter() - t0,
                "closed_loop_order": int(As[0].shape[0])}
    c = qs.certificate
    return {"certified": bool(c["bound_ok"]), "covers_polytope": bool(qs.covers_polytope),
            "covers_true_plant": bool(qs.covers_polytope), "relaxation": qs.relaxation, "margin": float(qs.margin),
            "scaled_vertex_max_eig": float(c["scaled_vertex_max_eig"]),
            "scaled_pair_max_eig": float(c["scaled_pair_max_eig"]),
            "scaled_rounding_bound": float(c["scaled_rounding_bound"]),
            "sampled_max_eig": float(c["sampled_max_eig"]), "sampled_stable": bool(c["sampled_stable"]),
            "reference_condition": qs.info["reference_condition"], "scaling": qs.info["scaling"],
            "status": qs.info["status"], "time": time.perf_counter() - t0, "message": "",
            "closed_loop_order": int(As[0].shape[0])}


# --------------------------------------------------------------------------- scheduled controller in simulations
def scheduled_controller_matrices(problem: ManipLpvProblem, vertex_controllers, *, clip: bool = True):
    """``matrices(p) -> (A_K, B_K, C_K, D_K)`` of ``K(theta(p)) = sum alpha_i(theta(p)) K_i`` at a measured ``p``.

    For :class:`lmicontrol.simulation.ScheduledController` (the scheduling
    callable returns the physical ``p = p(x)`` of section 5.4.3).  With ``clip``
    a ``p`` outside Table 5.2's box is projected onto it first (the controller
    is defined on the box only; callers report the excursion); ``clip=False``
    raises :class:`ConfigError` instead.

    Parameters
    ----------
    problem : ManipLpvProblem
    vertex_controllers : list of control.StateSpace or tuple of stacked arrays
        ``K_i`` in the order of the vertices, or ``(A, B, C, D)`` stacked along
        the first axis (as cached in ``controller.npz``).
    """
    if isinstance(vertex_controllers, tuple):
        A, B, C, D = (np.asarray(M, float) for M in vertex_controllers)
    else:
        A, B, C, D = (np.stack([np.asarray(M, float) for M in mats])
                      for mats in zip(*[control.ssdata(K) for K in vertex_controllers]))
    if A.shape[0] != problem.plant.n_vertices:
        raise ConfigError(f"scheduled_controller_matrices: {A.shape[0]} vertex controllers for "
                          f"{problem.plant.n_vertices} vertices")
    pbox = problem.parameter_box
    lo, hi = np.asarray(pbox.lower, float), np.asarray(pbox.upper, float)
    sbox = problem.box

    def matrices(p):
        p = np.asarray(p, float)
        if clip:
            p = np.clip(p, lo, hi)
        alpha = polytopic_coordinates(problem.scheduling(p), sbox)
        return (np.tensordot(alpha, A, axes=1), np.tensordot(alpha, B, axes=1), np.tensordot(alpha, C, axes=1),
                np.tensordot(alpha, D, axes=1))
    return matrices


def controller_input(problem: ManipLpvProblem, reference):
    """``g(t, y)`` giving the controller its measurement from ``y = x = [q, q_dot, u_tilde]``.

    Stacks the signals of ``options.measurement`` (``e = r - q``, ``q``,
    ``q_dot``, ``r``, ``u_tilde``) in the order of the generalized plant, so the
    loop is ``u = K(p) y`` as in the synthesis (positive feedback).
    ``reference`` is a constant ``r`` or a callable ``r(t)``.
    """
    meas = problem.options.measurement
    ref = reference if callable(reference) else (lambda t, r=np.asarray(reference, float): r)

    def g(t, y):
        r = np.asarray(ref(t), float)
        parts = {"e": lambda: r - y[0:2], "q": lambda: y[0:2], "q_dot": lambda: y[2:4], "r": lambda: r,
                 "u_tilde": lambda: y[4:6]}
        return np.concatenate([parts[m]() for m in meas])
    return g


def nonlinear_closed_loop_jacobian(problem: ManipLpvProblem, matrices, reference):
    """``jac(t, z)`` of the nonlinear scheduled loop of :func:`manip_lpv_nonlinear`, ``z = [x, x_K]``.

    The controller-state columns are exact (``d x_K'/d x_K = A_K(p)``,
    ``d u_tilde'/d x_K = C_K(p) / T``, the manipulator rows do not depend on
    ``x_K``); the 6 plant-state columns (through ``f(x)``, ``p(x)`` and ``y``) are
    forward differences.  Forward differences over the controller columns --
    what ``solve_ivp`` does without ``jac`` -- are the problem: the stiff
    controller rows (``|A_K|`` up to 1e7) make BDF/Radau crawl (measured: 46 000
    steps and 27 000 Jacobians for 3 s, against 300 steps and 3 Jacobians with
    this one; ``benchmarks/simulation_results.md``).
    """
    robot, T = problem.manipulator, problem.time_constant
    g = controller_input(problem, reference)

    def field(t, z):
        x, xk = z[:6], z[6:]
        A, B, C, D = matrices(robot.scheduling_parameters(x[:4]))
        y = g(t, x)
        u = C @ xk + D @ y
        return np.concatenate([robot.vector_field(x[:4], x[4:]), (u - x[4:]) / T, A @ xk + B @ y])

    def jac(t, z):
        z = np.asarray(z, float)
        J = np.empty((z.size, z.size))
        A, _, C, _ = matrices(robot.scheduling_parameters(z[:4]))
        f0 = field(t, z)
        for j in range(6):
            h = 1e-7 * max(1.0, abs(z[j]))
            zz = z.copy()
            zz[j] += h
            J[:, j] = (field(t, zz) - f0) / h
        J[:6, 6:] = 0.0
        J[4:6, 6:] = C / T
        J[6:, 6:] = A
        return J
    return jac


def manip_lpv_nonlinear(problem: ManipLpvProblem, vertex_controllers, settings: dict, *, jacobian: bool = True):
    """Nonlinear run of Figure 5.26: manipulator + pre-filter, controller scheduled by the measured ``p(x)``.

    Plant: :meth:`TwoLinkManipulator.vector_field` driven by the filtered
    torque ``u_tilde`` (5.4.18), state ``[q, q_dot, u_tilde]``; controller
    ``u = K(theta(p(x))) y`` with ``y`` from :func:`controller_input`
    (reference: ``settings["target_deg"]`` from ``settings["initial_deg"]``).
    ``p`` outside Table 5.2 is clipped for the controller and reported.

    Parameters
    ----------
    settings : dict
        ``initial_deg``, ``target_deg``, ``t_final``, ``dt``, ``method``,
        ``iteration`` (``designs/<id>/nonlinear`` of the config); optional
        ``scipy_method``, ``rtol``, ``atol``.

    jacobian : bool
        Pass :func:`nonlinear_closed_loop_jacobian` to the integrator (Newton
        iteration of the trapezoidal rule, ``jac`` of ``solve_ivp``); False: the
        integrators' own forward differences.

    Returns
    -------
    (SimulationResult, dict)
        The trajectory (``recorded`` = ``p(t)``) and its metrics: final error,
        settling times (5 %), overshoot, peak torque, ``inside_design_box``,
        ``time_outside_box_s``, ``first_exit_s``, ``p_peak``, integrator, wall time.
    """
    from ..simulation import ScheduledController, simulate_closed_loop
    from ..analysis.responses import settling_time
    T, manipulator = problem.time_constant, problem.manipulator
    box = problem.parameter_box
    lo, hi = np.asarray(box.lower, float), np.asarray(box.upper, float)
    q0, target = np.deg2rad(settings["initial_deg"]), np.deg2rad(settings["target_deg"])
    matrices = scheduled_controller_matrices(problem, vertex_controllers)
    controller = ScheduledController(matrices, lambda t, x, y: manipulator.scheduling_parameters(x[:4]),
                                     name=f"{problem.design_id} K(p)")

    def plant(t, x, u):
        return np.concatenate([manipulator.vector_field(x[:4], x[4:]), (np.asarray(u, float) - x[4:]) / T])

    extra = {k: settings[k] for k in ("scipy_method", "rtol", "atol", "max_step") if k in settings}
    if jacobian:
        extra["jacobian"] = nonlinear_closed_loop_jacobian(problem, matrices, target)
    t0 = time.perf_counter()
    res = simulate_closed_loop(plant, controller, x0=np.concatenate([q0, np.zeros(4)]), t_final=settings["t_final"],
                               output=lambda t, x: x, controller_input=controller_input(problem, target),
                               method=settings["method"], dt=settings["dt"],
                               iteration=settings.get("iteration", "fixed-point"),
                               record=lambda t, x, y: manipulator.scheduling_parameters(x[:4]),
                               admissible=lambda t, x, y: bool(np.all(
                                   np.abs(box.normalize(manipulator.scheduling_parameters(x[:4]))) <= 1.0)),
                               **extra)
    wall = time.perf_counter() - t0
    q = np.rad2deg(res.x[:2])
    goal, start = np.rad2deg(target), np.rad2deg(q0)
    outside = ~np.asarray(res.admissible, bool)
    dt_out = float(res.t[1] - res.t[0])
    metrics = {
        "final_error_deg": (q[:, -1] - goal).tolist(),
        "settling_time_s": [settling_time(res.t, q[i], goal[i], band=0.05) for i in range(2)],
        "overshoot_percent": [float(100 * np.max((q[i] - goal[i]) * np.sign(goal[i] - start[i]))
                                    / abs(goal[i] - start[i])) for i in range(2)],
        "peak_torque": float(np.max(np.abs(res.u))),
        "inside_design_box": bool(not outside.any()),
        "time_outside_box_s": float(np.sum(outside) * dt_out),
        "first_exit_s": float(res.t[np.argmax(outside)]) if outside.any() else None,
        "p_peak": np.max(np.abs(np.asarray(res.recorded)), axis=1).tolist(),
        "integrator": res.stats.method, "steps": int(res.stats.n_steps), "wall_time_s": wall,
    }
    return res, metrics

