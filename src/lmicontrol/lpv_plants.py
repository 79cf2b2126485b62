"""Augmented LFT plants of gain-scheduled designs: the common container and weight realizations.

A builder of an LFT design (e.g. :func:`lmicontrol.cases.rtac.rtac_lft_plant`,
:func:`lmicontrol.cases.missile.missile_lft_plant`) returns an
:class:`LPVDesignPlant`: an upper-LFT plant in the normalized parameters with the
ordering of (4.3.8) -- inputs ``[theta-channel, w, u]``, outputs
``[theta-channel, z, y]`` -- plus the numbers of measurements and controls, ready
for :func:`lmicontrol.synthesis.lft_gain_scheduling.lft_gain_scheduled_hinf`.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import control

from .errors import ConfigError
from .lft import LFTPlant
from .weights import Weight

__all__ = ["LPVDesignPlant", "proper_weight_matrices"]


@dataclass
class LPVDesignPlant:
    """Augmented LFT plant of a gain-scheduled design.

    Attributes
    ----------
    lft : LFTPlant
        ``lft.plant`` has inputs ``[w_theta (r), w (m1), u (m2)]`` and outputs
        ``[z_theta (r), z (p1), y (p2)]``.
    nmeas, ncon : int
        ``p2`` and ``m2``.
    open_loop : LFTPlant
        The LFT of the bare LPV model (no weights), for simulation and plots.
    info : dict
        Signal names and the realization choices.
    """

    lft: LFTPlant
    nmeas: int
    ncon: int
    open_loop: LFTPlant | None = None
    info: dict = field(default_factory=dict)

    @property
    def plant(self) -> control.StateSpace:
        return self.lft.plant

    @property
    def block_sizes(self) -> list:
        return self.lft.block_sizes


def proper_weight_matrices(weight: Weight, balanced: bool):
    """``(A, B, C, D)`` of a proper scalar weight; ``balanced`` balances the realization.

    Balancing matters for weights that span decades (e.g. (7.3.3), 3e-3 to 1e4
    rad/s: its companion realization has entries up to 1e10 and ruins the LMI
    conditioning).  Raises :class:`ConfigError` for an improper weight.
    """
    if not weight.is_proper:
        raise ConfigError(f"{weight.name} must be proper for the LFT plant")
    return control.ssdata(weight.ss(balanced=balanced))
