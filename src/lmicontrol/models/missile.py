"""Parameter-dependent pitch-axis missile model of chapter 7 (section 7.2).

State ``x = [alpha, q]`` (angle of attack, pitch rate), input ``delta_m`` (fin
deflection), outputs ``[a_zv, q]`` with ``a_zv = -alpha`` the normalized vertical
acceleration.  ``Z_alpha`` and ``M_alpha`` are the scheduling parameters.
"""
from __future__ import annotations

import numpy as np
import control

from ..errors import ConfigError


def _check_interval(name, bounds):
    lo, hi = (float(b) for b in bounds)
    if not (np.isfinite(lo) and np.isfinite(hi)):
        raise ConfigError(f"{name} bounds {bounds!r} must be finite")
    if not lo < hi:
        raise ConfigError(f"{name} bounds {bounds!r} are inverted or empty: need lower < upper")
    return lo, hi


class MissileModel:
    """Linear parameter-varying missile ``x_dot = A(Z, M) x + B delta_m``, ``y = C x``."""

    def __init__(self, z_alpha_bounds=(0.5, 4.0), m_alpha_bounds=(0.0, 106.0)):
        self.z_alpha_bounds = _check_interval("Z_alpha", z_alpha_bounds)
        self.m_alpha_bounds = _check_interval("M_alpha", m_alpha_bounds)

    # Affine decomposition A(Z, M) = A0 + Z A_Z + M A_M (section 7.2).
    A0 = np.array([[0.0, 1.0], [0.0, 0.0]])
    A_Z = np.array([[-1.0, 0.0], [0.0, 0.0]])
    A_M = np.array([[0.0, 0.0], [-1.0, 0.0]])
    B = np.array([[0.0], [1.0]])
    C = np.array([[-1.0, 0.0], [0.0, 1.0]])

    def affine_matrices(self) -> dict[str, np.ndarray]:
        """``{"A0", "A_Z", "A_M", "B", "C"}`` with ``A = A0 + Z_alpha A_Z + M_alpha A_M``."""
        return {"A0": self.A0.copy(), "A_Z": self.A_Z.copy(), "A_M": self.A_M.copy(),
                "B": self.B.copy(), "C": self.C.copy()}

    def state_matrix(self, z_alpha: float, m_alpha: float) -> np.ndarray:
        return self.A0 + z_alpha * self.A_Z + m_alpha * self.A_M

    def state_space(self, z_alpha: float, m_alpha: float) -> control.StateSpace:
        """Frozen LTI model at ``(Z_alpha, M_alpha)``; characteristic polynomial s^2 + Z s + M."""
        return control.ss(self.state_matrix(z_alpha, m_alpha), self.B, self.C, np.zeros((2, 1)),
                          inputs=["delta_m"], outputs=["a_zv", "q"], states=["alpha", "q"])

    def vector_field(self, x, u, params) -> np.ndarray:
        """``x_dot`` for the time-varying parameters ``params = (Z_alpha(t), M_alpha(t))``."""
        return self.state_matrix(*params) @ np.asarray(x, float) + self.B @ np.atleast_1d(u)

    def contains(self, z_alpha, m_alpha, tol: float = 1e-12) -> bool:
        (zl, zh), (ml, mh) = self.z_alpha_bounds, self.m_alpha_bounds
        z, m = np.asarray(z_alpha), np.asarray(m_alpha)
        return bool(np.all((z >= zl - tol) & (z <= zh + tol) & (m >= ml - tol) & (m <= mh + tol)))
