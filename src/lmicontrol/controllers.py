"""Typed controllers: what a synthesis writes and what an analysis or a simulation reads.

Four kinds, written by :func:`lmicontrol.io.write_controller` and read back by
:func:`lmicontrol.io.read_controller` (file format: ``results/README.md``):

* :class:`LTI` (``kind = "lti"``) -- an LTI controller ``u = K y`` (H-infinity, mu designs);
* :class:`LFTScheduled` (``kind = "lft"``) -- an LFT gain-scheduled controller
  ``u = F_l(K, Theta(p)) y`` (4.3.6), ``K`` with inputs ``[y, theta-channel]`` and
  outputs ``[u, theta-channel]``, Theta built from the normalized parameters (4.3.2);
* :class:`Polytopic` (``kind = "polytopic"``) -- a polytopic controller
  ``K(p) = sum_i alpha_i(p) K_i`` over the corners of a box (section 4.2);
* :class:`Gridded` (``kind = "gridded"``) -- a gridded LPV controller (issue 13, beyond
  the thesis): ``[[A_K, B_K], [C_K, D_K]](p)`` tabulated on a tensor grid of the box and
  interpolated by a tensor-product cubic spline.

Every kind has ``frozen(p)``, the LTI controller at a parameter value (a
:class:`control.StateSpace`; the LTI kind ignores ``p``).  The scheduled kinds also
have ``box`` and ``matrices(p) -> (A, B, C, D)``, what
:class:`lmicontrol.simulation.ScheduledController` needs to schedule them:
``ScheduledController(K.matrices, scheduling)``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import control
from scipy.interpolate import NdBSpline, make_interp_spline

from .errors import ConfigError
from .lft import ParameterBox, lower_lft, scheduled_controller_partition, theta_matrix

__all__ = ["Controller", "LTI", "LFTScheduled", "Polytopic", "Gridded", "box_metadata", "box_from_metadata"]


def box_metadata(box: ParameterBox) -> dict:
    """``parameter_names``, ``parameter_lower``, ``parameter_upper`` of a box (the stored form)."""
    return {"parameter_names": list(box.names), "parameter_lower": list(box.lower),
            "parameter_upper": list(box.upper)}


def box_from_metadata(meta: dict) -> ParameterBox:
    """Inverse of :func:`box_metadata`; :class:`ConfigError` naming the missing key."""
    missing = [k for k in ("parameter_names", "parameter_lower", "parameter_upper") if k not in meta]
    if missing:
        raise ConfigError(f"controller metadata has no parameter box (missing {missing})")
    return ParameterBox(tuple(meta["parameter_names"]), tuple(meta["parameter_lower"]),
                        tuple(meta["parameter_upper"]))


class Controller:
    """Common part of the four kinds.

    Each kind has a ``metadata`` dict, the JSON stored with the controller: the
    feedback convention, the certified ``gamma`` and the kind's partition entries
    (see each kind); it is written as-is.
    """

    kind = ""
    metadata: dict
    #: Metadata entries also written to the MATLAB file, in this order (after the arrays).
    MAT_KEYS: tuple = ()

    def frozen(self, p=None) -> control.StateSpace:  # pragma: no cover - overridden
        raise NotImplementedError

    def arrays(self) -> dict:  # pragma: no cover - overridden
        raise NotImplementedError

    def mat_contents(self) -> dict:
        """The ``.mat`` variables: the arrays, then :attr:`MAT_KEYS` of the metadata."""
        return dict(self.arrays(), **{key: self.metadata[key] for key in self.MAT_KEYS if key in self.metadata})


@dataclass
class LTI(Controller):
    """LTI controller ``u = K y`` (positive feedback on the plant's measurements).

    Metadata: ``feedback``, ``gamma``, and the partition of the plant it was
    designed for (``n_y`` measurements, ``n_u`` controls).
    """

    system: control.StateSpace
    metadata: dict = field(default_factory=dict)

    kind = "lti"
    MAT_KEYS = ("gamma", "feedback")

    def frozen(self, p=None) -> control.StateSpace:
        """The controller itself (an LTI controller does not depend on ``p``)."""
        return self.system

    def arrays(self) -> dict:
        A, B, C, D = control.ssdata(self.system)
        return {"A": A, "B": B, "C": C, "D": D}


@dataclass
class LFTScheduled(Controller):
    """LFT gain-scheduled controller ``u = F_l(K, Theta(p)) y`` (4.3.6).

    ``system`` is ``K`` with inputs ``[y, theta-channel]`` and outputs
    ``[u, theta-channel]``; ``Theta(p) = blockdiag(theta_i I_{r_i})`` (4.3.2) with
    ``theta = box.normalize(p)``.  Metadata: ``feedback``, ``gamma``,
    ``block_sizes``, ``r``, ``nmeas``, ``ncon`` and the box.
    """

    system: control.StateSpace
    block_sizes: list
    box: ParameterBox
    metadata: dict = field(default_factory=dict)

    kind = "lft"
    MAT_KEYS = ("gamma", "block_sizes", "r", "feedback", "parameter_lower", "parameter_upper")

    def __post_init__(self):
        # K partitioned once for the per-step update rule (matrices); treat system as immutable
        self._partition = scheduled_controller_partition(self.system, self.r)

    @property
    def r(self) -> int:
        return int(sum(self.block_sizes))

    def theta(self, p) -> np.ndarray:
        """``Theta(p)`` (4.3.2) at the physical parameters ``p``."""
        return theta_matrix(self.box.normalize(p), self.block_sizes)

    def matrices(self, p):
        """``(A, B, C, D)`` of ``F_l(K, Theta(p))``: the update rule of the simulator.

        Equal, bit for bit, to :func:`lmicontrol.lft.scheduled_controller_matrices`
        ``(system, theta(p), r)``; ``K`` is partitioned once, when the controller is built.
        """
        return self._partition.close(self.theta(p))

    def frozen(self, p) -> control.StateSpace:
        """``F_l(K, Theta(p))``, the LTI controller frozen at the physical parameters ``p``."""
        return lower_lft(self.system, self.theta(p), self.r)

    def arrays(self) -> dict:
        A, B, C, D = control.ssdata(self.system)
        return {"A": A, "B": B, "C": C, "D": D}


@dataclass
class Polytopic(Controller):
    """Polytopic controller ``K(p) = sum_i alpha_i(p) K_i`` (section 4.2).

    ``A, B, C, D`` are the vertex realizations stacked along the first axis, vertex
    ``i`` at corner ``i`` of the box in the order of
    :meth:`~lmicontrol.lft.ParameterBox.normalized_corners` (first parameter
    slowest); ``alpha(p)`` are the multilinear coordinates
    (:meth:`~lmicontrol.lft.ParameterBox.multilinear_weights`).  A parameter outside
    the box is projected onto it (the controller is defined on the box only; the
    caller reports such excursions).  Metadata: ``feedback``, ``gamma`` and the box.
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    box: ParameterBox
    metadata: dict = field(default_factory=dict)

    kind = "polytopic"
    MAT_KEYS = ("gamma", "feedback", "parameter_names", "parameter_lower", "parameter_upper")

    def __post_init__(self):
        self.A, self.B, self.C, self.D = (np.asarray(M, float) for M in (self.A, self.B, self.C, self.D))
        n_vertices = 2 ** self.box.n_parameters
        if not self.A.shape[0] == self.B.shape[0] == self.C.shape[0] == self.D.shape[0] == n_vertices:
            raise ConfigError(f"polytopic controller: need 2^{self.box.n_parameters} vertex realizations, got "
                              f"{self.A.shape[0]}, {self.B.shape[0]}, {self.C.shape[0]}, {self.D.shape[0]}")
        self._lower, self._upper = np.asarray(self.box.lower, float), np.asarray(self.box.upper, float)
        # the vertex stacks as (vertices, rows * cols) matrices, for matrices(p)
        self._flat = [(M.reshape(n_vertices, math.prod(M.shape[1:])), M.shape[1:]) for M in (self.A, self.B, self.C, self.D)]

    @property
    def corners(self) -> np.ndarray:
        """The box corners (rows, physical units), vertex ``i`` at row ``i``."""
        return self.box.denormalize(self.box.normalized_corners())

    @property
    def vertices(self) -> list:
        """The vertex controllers ``K_i`` as :class:`control.StateSpace`."""
        return [control.ss(*(M[i] for M in (self.A, self.B, self.C, self.D))) for i in range(self.A.shape[0])]

    def matrices(self, p):
        """``(A_K, B_K, C_K, D_K)`` of ``K(p)``, ``p`` projected onto the box.

        ``K(p) = sum_i alpha_i(p) K_i`` as one product of the weights with the
        flattened vertex stack per matrix (what ``np.tensordot(alpha, M, axes=1)``
        computes, without its per-call set-up).
        """
        alpha = self.box.multilinear_weights(np.clip(np.asarray(p, float), self._lower, self._upper))
        alpha = alpha.reshape(1, -1)
        return tuple(np.dot(alpha, flat).reshape(shape) for flat, shape in self._flat)

    def frozen(self, p) -> control.StateSpace:
        """``K(p)`` as an LTI controller."""
        return control.ss(*self.matrices(p))

    def arrays(self) -> dict:
        return {"A": self.A, "B": self.B, "C": self.C, "D": self.D, "corners": self.corners}


@dataclass
class Gridded(Controller):
    """Gridded LPV controller ``K(p)`` (Wu et al. 1996; Apkarian & Adams 1998): a table on a tensor grid.

    ``A, B, C, D`` are the controller matrices at the nodes of the tensor grid
    ``axes`` (one increasing node array per parameter, in physical units), shape
    ``(len(axes[0]), ..., len(axes[k-1]), rows, cols)``: ``A[i, j]`` is ``A_K`` at
    ``(axes[0][i], axes[1][j])``.  Between the nodes ``[[A_K, B_K], [C_K, D_K]](p)``
    is the tensor-product cubic spline through the node values (not-a-knot end
    conditions, degree ``min(3, nodes - 1)`` per axis: ``scipy.interpolate.make_interp_spline``
    along each axis in turn, evaluated by ``scipy.interpolate.NdBSpline``): C2
    inside, exact at the nodes.  Outside the box the end polynomials continue the
    spline (smooth, for the ODE integrator); the controller is certified on the box
    only and the caller keeps ``p`` near it.  The controller state coordinates do not
    depend on ``p``, so interpolating the matrices is meaningful; whether the
    interpolated controller keeps the synthesis certificate is checked by the
    designer (:func:`lmicontrol.synthesis.lpv_grid.refine_controller_table`).
    Metadata: ``feedback``, ``gamma``, the box and ``interpolation``.
    """

    axes: list
    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    box: ParameterBox
    metadata: dict = field(default_factory=dict)

    kind = "gridded"
    MAT_KEYS = ("gamma", "feedback", "interpolation", "parameter_names", "parameter_lower", "parameter_upper")
    INTERPOLATION = ("tensor-product cubic spline through the node values, not-a-knot, degree min(3, nodes - 1) "
                     "per axis (scipy make_interp_spline along each axis, NdBSpline); end polynomials outside")

    def __post_init__(self):
        self.axes = [np.asarray(a, float) for a in self.axes]
        self.A, self.B, self.C, self.D = (np.asarray(M, float) for M in (self.A, self.B, self.C, self.D))
        k = self.box.n_parameters
        shape = tuple(len(a) for a in self.axes)
        if len(self.axes) != k:
            raise ConfigError(f"gridded controller: {len(self.axes)} node axes for {k} parameters")
        for i, a in enumerate(self.axes):
            if a.ndim != 1 or a.size < 2 or np.any(np.diff(a) <= 0):
                raise ConfigError(f"gridded controller: axis {i} must hold at least 2 increasing nodes")
        for name, M in zip("ABCD", (self.A, self.B, self.C, self.D)):
            if M.ndim != k + 2 or M.shape[:k] != shape:
                raise ConfigError(f"gridded controller: {name} has shape {M.shape}, expected {shape} + (rows, cols)")
        n, ny, nu = self.A.shape[-1], self.B.shape[-1], self.C.shape[-2]
        if self.A.shape[-2] != n or self.B.shape[-2] != n or self.C.shape[-1] != n or self.D.shape[-2:] != (nu, ny):
            raise ConfigError("gridded controller: A, B, C, D do not form a state-space realization")
        self._order = n
        values = np.concatenate([np.concatenate([self.A, self.B], axis=-1),
                                 np.concatenate([self.C, self.D], axis=-1)], axis=-2)
        coefficients, knots, degrees = values, [], []
        for ax, a in enumerate(self.axes):
            deg = min(3, a.size - 1)
            spline = make_interp_spline(a, coefficients, k=deg, axis=ax)
            coefficients = np.moveaxis(spline.c, 0, ax)
            knots.append(spline.t)
            degrees.append(deg)
        self._spline = NdBSpline(tuple(knots), coefficients, tuple(degrees), extrapolate=True)

    @property
    def order(self) -> int:
        return self._order

    @property
    def nmeas(self) -> int:
        return int(self.B.shape[-1])

    @property
    def ncon(self) -> int:
        return int(self.C.shape[-2])

    @property
    def nodes(self) -> np.ndarray:
        """The table nodes (rows of ``p``, first parameter slowest)."""
        mesh = np.meshgrid(*self.axes, indexing="ij")
        return np.stack([m.ravel() for m in mesh], axis=1)

    def matrices(self, p):
        """``(A_K, B_K, C_K, D_K)`` of the spline at ``p`` (physical units)."""
        M = self._spline(np.asarray(p, float))
        n = self._order
        return M[:n, :n], M[:n, n:], M[n:, :n], M[n:, n:]

    def frozen(self, p) -> control.StateSpace:
        """``K(p)`` as an LTI controller."""
        return control.ss(*self.matrices(p))

    def arrays(self) -> dict:
        out = {"A": self.A, "B": self.B, "C": self.C, "D": self.D}
        out.update({f"axis_{i}": a for i, a in enumerate(self.axes)})
        return out
