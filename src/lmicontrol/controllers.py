"""Typed controllers: what a synthesis writes and what an analysis or a simulation reads.

Three kinds, written by :func:`lmicontrol.io.write_controller` and read back by
:func:`lmicontrol.io.read_controller` (file format: ``results/README.md``):

* :class:`LTI` (``kind = "lti"``) -- an LTI controller ``u = K y`` (H-infinity, mu designs);
* :class:`LFTScheduled` (``kind = "lft"``) -- an LFT gain-scheduled controller
  ``u = F_l(K, Theta(p)) y`` (4.3.6), ``K`` with inputs ``[y, theta-channel]`` and
  outputs ``[u, theta-channel]``, Theta built from the normalized parameters (4.3.2);
* :class:`Polytopic` (``kind = "polytopic"``) -- a polytopic controller
  ``K(p) = sum_i alpha_i(p) K_i`` over the corners of a box (section 4.2).

Every kind has ``frozen(p)``, the LTI controller at a parameter value (a
:class:`control.StateSpace`; the LTI kind ignores ``p``).  The scheduled kinds also
have ``box`` and ``matrices(p) -> (A, B, C, D)``, what
:class:`lmicontrol.simulation.ScheduledController` needs to schedule them:
``ScheduledController(K.matrices, scheduling)``.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import control

from .errors import ConfigError
from .lft import ParameterBox, lower_lft, scheduled_controller_matrices, theta_matrix

__all__ = ["Controller", "LTI", "LFTScheduled", "Polytopic", "box_metadata", "box_from_metadata"]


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
    """Common part of the three kinds.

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

    @property
    def r(self) -> int:
        return int(sum(self.block_sizes))

    def theta(self, p) -> np.ndarray:
        """``Theta(p)`` (4.3.2) at the physical parameters ``p``."""
        return theta_matrix(self.box.normalize(p), self.block_sizes)

    def matrices(self, p):
        """``(A, B, C, D)`` of ``F_l(K, Theta(p))``: the update rule of the simulator."""
        return scheduled_controller_matrices(self.system, self.theta(p), self.r)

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

    @property
    def corners(self) -> np.ndarray:
        """The box corners (rows, physical units), vertex ``i`` at row ``i``."""
        return self.box.denormalize(self.box.normalized_corners())

    @property
    def vertices(self) -> list:
        """The vertex controllers ``K_i`` as :class:`control.StateSpace`."""
        return [control.ss(*(M[i] for M in (self.A, self.B, self.C, self.D))) for i in range(self.A.shape[0])]

    def matrices(self, p):
        """``(A_K, B_K, C_K, D_K)`` of ``K(p)``, ``p`` projected onto the box."""
        alpha = self.box.multilinear_weights(np.clip(np.asarray(p, float), self._lower, self._upper))
        return tuple(np.tensordot(alpha, M, axes=1) for M in (self.A, self.B, self.C, self.D))

    def frozen(self, p) -> control.StateSpace:
        """``K(p)`` as an LTI controller."""
        return control.ss(*self.matrices(p))

    def arrays(self) -> dict:
        return {"A": self.A, "B": self.B, "C": self.C, "D": self.D, "corners": self.corners}
