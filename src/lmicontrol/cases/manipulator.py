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
import scipy.linalg as sla

from ..errors import ConfigError, InfeasibleError, SolverError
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
    "manip_lpv_nonlinear",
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
