"""Weighting functions (section 3.4.1) and their construction from configuration.

A weight is kept as an exact rational function ``num(s)/den(s)`` (a
:class:`Weight`), because some thesis weights are improper -- W3 of section 5.4.1
is ``(s + 0.5)^2 / 25`` -- and must not be approximated by adding fast poles.
Proper weights convert to python-control systems with :meth:`Weight.tf` and
:meth:`Weight.ss`; improper ones are absorbed into a strictly proper plant by
:func:`lmicontrol.interconnect.improper_weight_times_plant`.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import control

from .errors import ConfigError


@dataclass(frozen=True)
class Weight:
    """Scalar rational weight ``num(s)/den(s)`` (coefficients in descending powers of s)."""

    num: tuple[float, ...]
    den: tuple[float, ...]
    name: str = "W"

    def __post_init__(self):
        num = np.trim_zeros(np.asarray(self.num, float), "f")
        den = np.trim_zeros(np.asarray(self.den, float), "f")
        if num.size == 0 or den.size == 0:
            raise ConfigError(f"weight {self.name}: numerator and denominator must be nonzero polynomials")
        if not (np.all(np.isfinite(num)) and np.all(np.isfinite(den))):
            raise ConfigError(f"weight {self.name}: coefficients must be finite")
        object.__setattr__(self, "num", tuple(float(c) for c in num))
        object.__setattr__(self, "den", tuple(float(c) for c in den))

    # -- properties --------------------------------------------------------------
    @property
    def poles(self) -> np.ndarray:
        return np.roots(self.den)

    @property
    def zeros(self) -> np.ndarray:
        return np.roots(self.num)

    @property
    def is_proper(self) -> bool:
        return len(self.num) <= len(self.den)

    @property
    def relative_degree(self) -> int:
        """``deg(den) - deg(num)``; negative for an improper weight."""
        return len(self.den) - len(self.num)

    def __call__(self, s):
        return np.polyval(self.num, s) / np.polyval(self.den, s)

    def inverse(self, name: str | None = None) -> "Weight":
        return Weight(self.den, self.num, name or f"{self.name}^-1")

    def check_stable_minimum_phase(self, allow_imaginary_zeros: bool = True) -> "Weight":
        """Raise :class:`ConfigError` unless every pole is in the open left half-plane and
        no zero lies in the open right half-plane.

        Zeros on the imaginary axis (e.g. the s^2 of the missile's high-pass W2,
        (7.3.3)) are allowed by default: they do not make the weight non-minimum-phase
        in the sense that matters for the augmented plant.
        """
        poles, zeros = self.poles, self.zeros
        scale = max(1.0, *np.abs(poles), *np.abs(zeros)) if poles.size + zeros.size else 1.0
        if poles.size and np.max(poles.real) >= -1e-12 * scale:
            raise ConfigError(
                f"weight {self.name} is not stable: pole(s) {np.round(poles[poles.real >= 0], 6).tolist()} "
                "are not in the open left half-plane; weights must be stable (section 3.4.1) -- "
                "check the sign of the denominator coefficients")
        limit = 1e-12 * scale if allow_imaginary_zeros else -1e-12 * scale
        if zeros.size and np.max(zeros.real) > limit:
            raise ConfigError(
                f"weight {self.name} is non-minimum-phase: zero(s) "
                f"{np.round(zeros[zeros.real > limit], 6).tolist()} lie in the right half-plane; "
                "its inverse would be unstable -- check the sign of the numerator coefficients")
        return self

    # -- conversions -------------------------------------------------------------
    def tf(self) -> control.TransferFunction:
        if not self.is_proper:
            raise ConfigError(f"weight {self.name} is improper and has no state-space realization; "
                              "use interconnect.improper_weight_times_plant")
        return control.tf(list(self.num), list(self.den))

    def ss(self, balanced: bool = False) -> control.StateSpace:
        """State-space realization (minimal); ``balanced=True`` balances it (for conditioning)."""
        sys = control.ss(self.tf())
        if balanced and sys.nstates:
            sys = control.balred(sys, sys.nstates, method="truncate")
        return sys


def weight_from_spec(spec: dict, name: str = "W") -> Weight:
    """Build a :class:`Weight` from a configuration entry.

    ``spec`` has either ``gain``/``zeros``/``poles`` (zero-pole-gain) or
    ``num``/``den`` (polynomials), and ``given: inverse`` when the thesis states
    the inverse weight (as it does for most weights of chapters 5 and 6) or
    ``given: direct``.  The returned weight is the weight itself, checked to be
    stable and minimum-phase.
    """
    if "num" in spec:
        num, den = spec["num"], spec["den"]
    else:
        num = np.atleast_1d(spec["gain"] * np.poly(spec.get("zeros", []))).tolist()
        den = np.atleast_1d(np.poly(spec.get("poles", []))).tolist()
    given = spec.get("given", "direct")
    if given not in ("direct", "inverse"):
        raise ConfigError(f"weight {name}: 'given' must be 'direct' or 'inverse', not {given!r}")
    stated = Weight(tuple(num), tuple(den), f"{name}^-1" if given == "inverse" else name)
    weight = stated.inverse(name) if given == "inverse" else stated
    return weight.check_stable_minimum_phase()


def performance_weight(M_s: float, omega_b: float, epsilon: float, k: int = 1, name: str = "W_e") -> Weight:
    """Sensitivity weight ``W_e = ((s / M_s^(1/k) + omega_b) / (s + omega_b epsilon^(1/k)))^k`` (section 3.4.1).

    ``1/|W_e|`` tends to ``epsilon`` at low frequency and to ``M_s`` at high frequency.
    """
    if not (M_s > 0 and omega_b > 0 and epsilon > 0 and int(k) == k and k >= 1):
        raise ConfigError("performance_weight needs M_s > 0, omega_b > 0, epsilon > 0 and integer k >= 1")
    root_M, root_eps = M_s ** (1.0 / k), epsilon ** (1.0 / k)
    num = np.poly1d([1.0 / root_M, omega_b]) ** k
    den = np.poly1d([1.0, omega_b * root_eps]) ** k
    return Weight(tuple(num.coeffs), tuple(den.coeffs), name)


def robustness_weight(M_u: float, omega_bc: float, epsilon1: float, k: int = 1, name: str = "W_u") -> Weight:
    """Complementary-sensitivity weight ``W_u = ((s + omega_bc / M_u^(1/k)) / (epsilon1^(1/k) s + omega_bc))^k``
    (section 3.4.1)."""
    if not (M_u > 0 and omega_bc > 0 and epsilon1 > 0 and int(k) == k and k >= 1):
        raise ConfigError("robustness_weight needs M_u > 0, omega_bc > 0, epsilon1 > 0 and integer k >= 1")
    num = np.poly1d([1.0, omega_bc / M_u ** (1.0 / k)]) ** k
    den = np.poly1d([epsilon1 ** (1.0 / k), omega_bc]) ** k
    return Weight(tuple(num.coeffs), tuple(den.coeffs), name)


def diagonal_weight(weight: Weight, size: int, balanced: bool = False) -> control.StateSpace:
    """``weight * I_size`` as a state-space system (block diagonal, ``size`` copies)."""
    block = weight.ss(balanced=balanced)
    return control.append(*([block] * size)) if size > 1 else block
