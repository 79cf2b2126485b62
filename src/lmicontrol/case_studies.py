"""Assembly of the case-study problems from configuration (shared by workflow scripts and tests)."""
from __future__ import annotations

import numpy as np

from .models import ManipulatorParameters, TwoLinkManipulator, RTAC, RTACParameters
from .weights import weight_from_spec
from .interconnect import mixed_sensitivity_plant, weighted_disturbance_plant


def design_weights(config: dict, design: str) -> dict:
    """The weights of ``designs/<design>`` as :class:`~lmicontrol.weights.Weight` objects."""
    return {name: weight_from_spec(spec, name) for name, spec in config["designs"][design]["weights"].items()}


def manipulator(config: dict) -> TwoLinkManipulator:
    return TwoLinkManipulator(ManipulatorParameters.from_config(config["manipulator"]["parameters"]))


def rtac(config: dict) -> RTAC:
    return RTAC(RTACParameters.from_config(config["rtac"]["parameters"]))


def manip_hinf_problem(config: dict):
    """Linearized manipulator at the design q2 and the mixed-sensitivity plant of section 5.4.1."""
    design = config["designs"]["manip_hinf"]
    linear = manipulator(config).linearize(0.0, np.deg2rad(design["q2_deg"]))
    w = design_weights(config, "manip_hinf")
    plant, sizes = mixed_sensitivity_plant(linear, w["W1"], w["W2"], w["W3"])
    return linear, plant, sizes


def rtac_hinf_problem(config: dict, theta_deg: float):
    """RTAC linearized at ``theta_deg`` and the augmented plant of section 6.3 (w = F, u = N, y = [theta z])."""
    linear = rtac(config).linearize(np.deg2rad(theta_deg))
    w = design_weights(config, "rtac_hinf")
    plant, sizes = weighted_disturbance_plant(linear, 1, w["W2"], w["W3"])
    return linear, plant, sizes


def lft_controller_box(meta: dict):
    """The parameter box stored with a cached LFT plant or controller (``lft_synthesis`` metadata)."""
    from .lft import ParameterBox
    return ParameterBox(tuple(meta["parameter_names"]), tuple(meta["parameter_lower"]),
                        tuple(meta["parameter_upper"]))


def scheduled_lft_controller(controller, meta: dict, scheduling):
    """Simulator controller ``u = F_l(K, Theta(p)) y`` (4.3.6) for a cached LFT controller.

    ``scheduling(t, x, y)`` returns the *physical* parameters ``p``; they are
    normalized with the box stored in ``meta``.
    """
    from .lft import theta_matrix, scheduled_controller_matrices
    from .simulation import ScheduledController
    box, blocks = lft_controller_box(meta), meta["block_sizes"]
    r = int(sum(blocks))
    return ScheduledController(
        lambda p: scheduled_controller_matrices(controller, theta_matrix(box.normalize(p), blocks), r),
        scheduling=scheduling)


def frozen_lft_controller(controller, meta: dict, p):
    """LTI controller ``F_l(K, Theta(p))`` frozen at the physical parameters ``p``."""
    from .lft import theta_matrix, lower_lft
    blocks = meta["block_sizes"]
    return lower_lft(controller, theta_matrix(lft_controller_box(meta).normalize(p), blocks), int(sum(blocks)))
