"""Planar two-link robot manipulator of chapter 5 (sections 5.2, 5.3, 5.4.1, 5.4.3, Appendix B).

State ``x = [q1, q2, q1_dot, q2_dot]`` (5.2.10), input ``u = [u1, u2]`` joint torques,
horizontal plane so that gravity vanishes (5.2.1).
"""
from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np
import control

from ..errors import ConfigError


@dataclass(frozen=True)
class ManipulatorParameters:
    """Physical parameters of Table 5.1 (SI units, ``delta_e`` in radians).

    Raises
    ------
    ConfigError
        If a mass, inertia or length is not strictly positive.
    """

    m1: float = 1.0
    me: float = 2.0
    I1: float = 0.12
    Ie: float = 0.25
    l1: float = 1.0
    lc1: float = 0.5
    lce: float = 0.6
    delta_e: float = np.deg2rad(30.0)

    def __post_init__(self):
        for f in fields(self):
            value = getattr(self, f.name)
            if not np.isfinite(value):
                raise ConfigError(f"manipulator parameter {f.name} = {value!r} is not finite")
            if f.name != "delta_e" and value <= 0:
                raise ConfigError(
                    f"manipulator parameter {f.name} = {value!r} must be > 0 "
                    "(masses, inertias and lengths are physical, positive quantities; see Table 5.1)")

    @classmethod
    def from_config(cls, cfg: dict) -> "ManipulatorParameters":
        """Build from the ``manipulator.parameters`` block of ``config.yaml`` (``delta_e_deg`` in degrees)."""
        c = dict(cfg)
        c["delta_e"] = np.deg2rad(c.pop("delta_e_deg"))
        return cls(**c)

    @property
    def inertia_constants(self) -> tuple[float, float, float, float]:
        """The constants ``(a1, a2, a3, a4)`` of (5.2.6)-(5.2.9)."""
        a1 = self.I1 + self.m1 * self.lc1 ** 2 + self.Ie + self.me * self.lce ** 2 + self.me * self.l1 ** 2
        a2 = self.Ie + self.me * self.lce ** 2
        a3 = self.me * self.l1 * self.lce * np.cos(self.delta_e)
        a4 = self.me * self.l1 * self.lce * np.sin(self.delta_e)
        return float(a1), float(a2), float(a3), float(a4)


class TwoLinkManipulator:
    """Nonlinear dynamics H(q) q'' + C(q, q') q' = u of (5.2.1) and its linear models."""

    n_states = 4
    n_inputs = 2

    def __init__(self, params: ManipulatorParameters | None = None):
        self.params = params or ManipulatorParameters()
        self.a1, self.a2, self.a3, self.a4 = self.params.inertia_constants

    # -- terms of (5.2.2)-(5.2.5) ------------------------------------------------
    def m1_term(self, q2):
        """``m1(q2) = a3 cos q2 + a4 sin q2`` (5.4.6)."""
        return self.a3 * np.cos(q2) + self.a4 * np.sin(q2)

    def coriolis_coefficient(self, q2):
        """``h = a3 sin q2 - a4 cos q2`` (5.2.5), also ``m2(q2)`` of (5.4.10)."""
        return self.a3 * np.sin(q2) - self.a4 * np.cos(q2)

    def inertia_matrix(self, q2) -> np.ndarray:
        """Inertia matrix ``H(q2)`` of (5.2.2)-(5.2.4)."""
        m = self.m1_term(q2)
        return np.array([[self.a1 + 2 * m, self.a2 + m], [self.a2 + m, self.a2]])

    def inertia_determinant(self, q2):
        """``det H = a1 a2 - a2^2 - (a3 cos q2 + a4 sin q2)^2`` (B.0.1); accepts arrays."""
        return self.a1 * self.a2 - self.a2 ** 2 - self.m1_term(np.asarray(q2)) ** 2

    # -- nonlinear model ---------------------------------------------------------
    def vector_field(self, x, u) -> np.ndarray:
        """``x_dot = f(x, u)`` from (5.2.11)-(5.2.14), solved for the accelerations."""
        q2, dq1, dq2 = x[1], x[2], x[3]
        h = self.coriolis_coefficient(q2)
        # C(q, q_dot) q_dot of (5.2.1)
        coriolis = np.array([-h * dq2 * dq1 - h * (dq1 + dq2) * dq2, h * dq1 ** 2])
        accel = np.linalg.solve(self.inertia_matrix(q2), np.asarray(u, float) - coriolis)
        return np.array([dq1, dq2, accel[0], accel[1]])

    def linearize(self, q1: float = 0.0, q2: float = 0.0) -> control.StateSpace:
        """Jacobian linearization at ``(q1, q2)`` with zero velocity and torque (5.3.3)-(5.3.4).

        The result depends on ``q2`` only: ``A = [[0, I], [0, 0]]``, ``B = [[0], [H^-1]]``,
        outputs are the joint angles ``C = [I, 0]``.
        """
        del q1  # the dynamics do not depend on q1 (section 5.3)
        zero, eye = np.zeros((2, 2)), np.eye(2)
        A = np.block([[zero, eye], [zero, zero]])
        B = np.vstack([zero, np.linalg.inv(self.inertia_matrix(q2))])
        C = np.hstack([eye, zero])
        return control.ss(A, B, C, np.zeros((2, 2)),
                          inputs=["u1", "u2"], outputs=["q1", "q2"],
                          states=["q1", "q2", "dq1", "dq2"])

    # -- descriptor and quasi-LPV forms -----------------------------------------
    def descriptor_matrices(self) -> dict[str, np.ndarray]:
        """``E = E0 + cos(q2) E1 + sin(q2) E2`` of section 5.4.1 plus the constant A, B, C."""
        a1, a2, a3, a4 = self.a1, self.a2, self.a3, self.a4
        E0 = np.diag([1.0, 1.0, 0.0, 0.0])
        E0[2:, 2:] = [[a1, a2], [a2, a2]]
        E1 = np.zeros((4, 4))
        E1[2:, 2:] = [[2 * a3, a3], [a3, 0.0]]
        E2 = np.zeros((4, 4))
        E2[2:, 2:] = [[2 * a4, a4], [a4, 0.0]]
        A = np.zeros((4, 4))
        A[0, 2] = A[1, 3] = 1.0
        B = np.vstack([np.zeros((2, 2)), np.eye(2)])
        C = np.hstack([np.eye(2), np.zeros((2, 2))])
        return {"E0": E0, "E1": E1, "E2": E2, "A": A, "B": B, "C": C}

    def quasi_lpv_matrices(self) -> dict[str, np.ndarray]:
        """Affine quasi-LPV model ``E(p) x_dot = A(p) x + B u`` of (5.4.17).

        ``E(p) = E0 + p1 Ep1``, ``A(p) = A0 + p2 Ap2 + p3 Ap3`` with
        ``p1 = m1(x2)``, ``p2 = m2(x2) x3``, ``p3 = m2(x2) x4``.
        """
        d = self.descriptor_matrices()
        Ep1 = np.zeros((4, 4))
        Ep1[2:, 2:] = [[2.0, 1.0], [1.0, 0.0]]
        Ap2 = np.zeros((4, 4))
        Ap2[2, 3], Ap2[3, 2] = 2.0, -1.0
        Ap3 = np.zeros((4, 4))
        Ap3[2, 3] = 1.0
        return {"E0": d["E0"], "Ep1": Ep1, "A0": d["A"], "Ap2": Ap2, "Ap3": Ap3, "B": d["B"], "C": d["C"]}

    def scheduling_parameters(self, x) -> np.ndarray:
        """``p = [m1(x2), m2(x2) x3, m2(x2) x4]`` of section 5.4.3."""
        m2 = self.coriolis_coefficient(x[1])
        return np.array([self.m1_term(x[1]), m2 * x[2], m2 * x[3]])

    def quasi_lpv_vector_field(self, x, u, p=None) -> np.ndarray:
        """``x_dot = E(p)^-1 (A(p) x + B u)``; equals :meth:`vector_field` when ``p`` is the true one."""
        m = self.quasi_lpv_matrices()
        p = self.scheduling_parameters(x) if p is None else p
        E = m["E0"] + p[0] * m["Ep1"]
        A = m["A0"] + p[1] * m["Ap2"] + p[2] * m["Ap3"]
        return np.linalg.solve(E, A @ x + m["B"] @ np.asarray(u, float))

    @staticmethod
    def prefiltered_lpv_vector_field(prefiltered: dict[str, np.ndarray], x, u, p) -> np.ndarray:
        """``x_dot`` of the pre-filtered LPV model (5.4.20) at a given (exogenous) ``p``.

        ``prefiltered`` is the output of :meth:`prefiltered_quasi_lpv`; the
        state is ``[x, u_tilde]``.  With ``p`` a prescribed function of time this
        is the linear parameter-varying system simulated by ``pdsimul``
        (Figure 5.25); with ``p = scheduling_parameters(x)`` it is the exact
        nonlinear model plus the filter.
        """
        E = prefiltered["E0"] + p[0] * prefiltered["Ep1"]
        A = prefiltered["A0"] + p[1] * prefiltered["Ap2"] + p[2] * prefiltered["Ap3"]
        return np.linalg.solve(E, A @ np.asarray(x, float) + prefiltered["B"] @ np.asarray(u, float))

    @staticmethod
    def prefiltered_quasi_lpv(quasi_lpv: dict[str, np.ndarray], time_constant: float) -> dict[str, np.ndarray]:
        """Augment the quasi-LPV model with the control pre-filter 1/(1 + sT) of (5.4.18)-(5.4.20).

        The new state is ``[x, u_tilde]`` and the new input ``u`` enters only the
        filter, so that B2 no longer depends on ``p`` (section 5.4.3).
        """
        if not time_constant > 0:
            raise ConfigError(f"pre-filter time constant T = {time_constant!r} must be > 0 (5.4.18)")
        n, m = quasi_lpv["B"].shape

        def embed(M, lower_right):
            out = np.zeros((n + m, n + m))
            out[:n, :n] = M
            out[n:, n:] = lower_right
            return out

        zero_m = np.zeros((m, m))
        A0 = embed(quasi_lpv["A0"], -np.eye(m) / time_constant)
        A0[:n, n:] = quasi_lpv["B"]
        return {
            "E0": embed(quasi_lpv["E0"], np.eye(m)),
            "Ep1": embed(quasi_lpv["Ep1"], zero_m),
            "A0": A0,
            "Ap2": embed(quasi_lpv["Ap2"], zero_m),
            "Ap3": embed(quasi_lpv["Ap3"], zero_m),
            "B": np.vstack([np.zeros((n, m)), np.eye(m) / time_constant]),
            "C": np.hstack([quasi_lpv["C"], np.zeros((quasi_lpv["C"].shape[0], m))]),
        }
