"""Rotational/translational actuator (RTAC) benchmark of chapter 6 (section 6.2).

State ``x = [theta, z, theta_dot, z_dot]``, input ``u = [F, N]`` (disturbance force
on the cart, control torque on the proof mass), scheduling parameters
``p = [cos theta, theta_dot sin theta]``.
"""
from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np
import control

from ..errors import ConfigError


@dataclass(frozen=True)
class RTACParameters:
    """Nominal laboratory configuration of Table 6.1 (SI units)."""

    M: float = 1.3608
    m: float = 0.096
    e: float = 0.0592
    I: float = 2.175e-4
    k: float = 186.3
    epsilon: float = 0.200

    def __post_init__(self):
        for f in fields(self):
            value = getattr(self, f.name)
            if not (np.isfinite(value) and value > 0):
                raise ConfigError(
                    f"RTAC parameter {f.name} = {value!r} must be finite and > 0 (see Table 6.1)")

    @classmethod
    def from_config(cls, cfg: dict) -> "RTACParameters":
        return cls(**cfg)

    @property
    def coupling(self) -> float:
        """``epsilon = m e / sqrt((I + m e^2)(M + m))`` -- the coupling of Table 6.1, derived."""
        return self.m * self.e / np.sqrt((self.I + self.m * self.e ** 2) * (self.M + self.m))


class RTAC:
    """Nonlinear RTAC dynamics (6.2.1)-(6.2.2) and the descriptor LPV form (6.2.3)."""

    n_states = 4

    def __init__(self, params: RTACParameters | None = None):
        self.params = params or RTACParameters()
        # the parameter-independent entries of (6.2.3), filled once (vector_field runs at every step)
        P = self.params
        self._me = P.m * P.e
        self._E0 = np.eye(4)
        self._E0[2, 2], self._E0[3, 3] = P.I + P.m * P.e ** 2, P.M + P.m
        self._A0 = np.zeros((4, 4))
        self._A0[0, 2] = self._A0[1, 3] = 1.0
        self._A0[3, 1] = -P.k
        self._B = np.array([[0.0, 0.0], [0.0, 0.0], [0.0, 1.0], [1.0, 0.0]])

    def descriptor_matrices(self, p1: float, p2: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(E(p1), A(p2), B)`` of (6.2.3) (new arrays at every call)."""
        E = self._E0.copy()
        E[2, 3] = E[3, 2] = self._me * p1
        A = self._A0.copy()
        A[3, 2] = self._me * p2
        return E, A, self._B.copy()

    def scheduling_parameters(self, x) -> np.ndarray:
        """``p = [cos x1, x3 sin x1]`` (section 6.2)."""
        return np.array([np.cos(x[0]), x[2] * np.sin(x[0])])

    def vector_field(self, x, u) -> np.ndarray:
        """``x_dot = E(p1)^-1 (A(p2) x + B u)`` -- exact rewriting of (6.2.1)-(6.2.2)."""
        p1, p2 = self.scheduling_parameters(x)
        E, A, B = self.descriptor_matrices(p1, p2)
        return np.linalg.solve(E, A @ np.asarray(x, float) + B @ np.asarray(u, float))

    def linearize(self, theta0: float) -> control.StateSpace:
        """Jacobian linearization at ``theta = theta0``, ``theta_dot = 0``, ``z = 0``.

        At such an equilibrium the derivatives of the ``cos(theta)`` coupling and of
        the centripetal term vanish, so the linear model is ``E(cos theta0) x_dot = A(0) x + B u``.
        Inputs ``[F, N]``, outputs ``[theta, z]``.
        """
        E, A, B = self.descriptor_matrices(np.cos(theta0), 0.0)
        Ainv = np.linalg.solve(E, A)
        Binv = np.linalg.solve(E, B)
        C = np.hstack([np.eye(2), np.zeros((2, 2))])
        return control.ss(Ainv, Binv, C, np.zeros((2, 2)), inputs=["F", "N"], outputs=["theta", "z"],
                          states=["theta", "z", "dtheta", "dz"])
