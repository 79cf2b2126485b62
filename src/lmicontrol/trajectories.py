"""Parameter trajectories for the simulations of gain-scheduled controllers (generic shapes).

The trajectories of each case study are assembled from these in its module
(:func:`lmicontrol.cases.manipulator.spiral`, :func:`lmicontrol.cases.missile.trajectories`).
"""
from __future__ import annotations

import numpy as np

from .errors import ConfigError


def damped_spiral(t, offset: float, amplitude: float, decay: float, omega: float, phase: str):
    """``offset + amplitude exp(-decay t) trig(omega t)``, ``trig`` = ``phase`` (``"cos"`` or ``"sin"``).

    The shape of trajectory 1 of section 7.3.2 and of Figure 5.24.
    """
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
