"""Plotting layer: one consistent style and deterministic PDF/PNG output.

Figures are written without timestamps (PDF ``CreationDate`` and PNG
``Software`` metadata removed), so two runs give byte-identical files.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from .files import atomic_path  # noqa: E402

STYLE = {
    "figure.figsize": (6.4, 4.2),
    "axes.grid": True,
    "grid.alpha": 0.35,
    "grid.linestyle": ":",
    "axes.titlesize": 11,
    "axes.labelsize": 10,
    "legend.fontsize": 9,
    "lines.linewidth": 1.5,
    "font.family": "DejaVu Sans",
    "pdf.fonttype": 42,
    "svg.hashsalt": "lmicontrol",
    "path.simplify": False,
}


def new_figure(nrows: int = 1, ncols: int = 1, **kwargs):
    """A figure in the project style; returns ``(fig, axes)`` like :func:`matplotlib.pyplot.subplots`."""
    plt.rcParams.update(STYLE)
    kwargs.setdefault("constrained_layout", True)
    return plt.subplots(nrows, ncols, **kwargs)


def save_figure(fig, paths, dpi: int = 150) -> None:
    """Save ``fig`` to each path (format from the suffix) atomically and without timestamps."""
    for path in paths:
        path = Path(path)
        fmt = path.suffix.lstrip(".").lower()
        metadata = {"pdf": {"CreationDate": None, "ModDate": None, "Producer": None, "Creator": "lmicontrol"},
                    "png": {"Software": None}}.get(fmt, {})
        with atomic_path(path) as tmp:
            fig.savefig(tmp, format=fmt, dpi=dpi, metadata=metadata)
    plt.close(fig)


def sigma(sys, omega: np.ndarray) -> np.ndarray:
    """Singular values of ``sys(j omega)`` at each frequency, shape ``(len(omega), min(p, m))``."""
    resp = sys(1j * np.asarray(omega))
    resp = np.asarray(resp)
    if resp.ndim == 1:  # SISO
        return np.abs(resp)[:, None]
    return np.stack([np.linalg.svd(resp[:, :, k], compute_uv=False) for k in range(resp.shape[-1])])


def magnitude_db(values) -> np.ndarray:
    return 20.0 * np.log10(np.maximum(np.abs(values), 1e-300))


def frequency_axis(ax, xlabel: str = "Frequency (rad/s)", ylabel: str = "Singular values (dB)") -> None:
    ax.set_xscale("log")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.grid(True, which="both")
