"""Parameter trajectories for the simulations of gain-scheduled controllers."""
from __future__ import annotations

import numpy as np

from .errors import ConfigError


def damped_spiral(t, offset: float, amplitude: float, decay: float, omega: float, phase: str = "cos"):
    """``offset + amplitude exp(-decay t) trig(omega t)`` (trajectory 1 of section 7.3.2, Figure 5.24)."""
    trig = {"cos": np.cos, "sin": np.sin}[phase]
    return offset + amplitude * np.exp(-decay * np.asarray(t)) * trig(omega * np.asarray(t))


def piecewise_linear(t, times, values):
    """Linear interpolation through ``(times, values)``, constant outside; corners at the breakpoints."""
    times, values = np.asarray(times, float), np.asarray(values, float)
    if times.shape != values.shape or times.size < 2:
        raise ConfigError("piecewise-linear trajectory needs matching 'times' and values with >= 2 points")
    if np.any(np.diff(times) <= 0):
        raise ConfigError(f"piecewise-linear trajectory: times {times.tolist()} must be strictly increasing")
    return np.interp(np.asarray(t, float), times, values)


def missile_trajectories(design: dict):
    """Callables ``t -> (Z_alpha, M_alpha)`` for trajectories 1 and 2 of ``designs/missile_gs``."""
    t1 = design["trajectory_1"]
    t2 = design["trajectory_2"]

    def trajectory_1(t):
        return (damped_spiral(t, **t1["Z_alpha"], phase="cos"), damped_spiral(t, **t1["M_alpha"], phase="sin"))

    def trajectory_2(t):
        return (piecewise_linear(t, t2["times"], t2["Z_alpha"]), piecewise_linear(t, t2["times"], t2["M_alpha"]))

    return {"trajectory_1": trajectory_1, "trajectory_2": trajectory_2}


def manipulator_spiral(t, spiral: dict) -> np.ndarray:
    """Scheduling parameters of Figure 5.24 (section 5.4.3), shape ``(len(t), 3)``.

    ``p1 = a1 e^(-d t) cos(w t)``, ``p2 = a2 e^(-d t) sin(w t)``,
    ``p3 = a3 e^(-d t) cos(w t)`` with ``spiral = {amplitudes: [a1, a2, a3],
    decay: d, omega: w}`` (``manipulator/lpv/spiral`` of the config).
    """
    a, d, w = spiral["amplitudes"], spiral["decay"], spiral["omega"]
    return np.stack([damped_spiral(t, 0.0, a[0], d, w, "cos"), damped_spiral(t, 0.0, a[1], d, w, "sin"),
                     damped_spiral(t, 0.0, a[2], d, w, "cos")], axis=-1)
