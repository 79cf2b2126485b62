"""Two-link manipulator (chapter 5, Appendix B): its designs built from the config.

Designs (``designs/<id>`` of the config):

* ``manip_hinf`` -- mixed-sensitivity H-infinity design at a fixed ``q2`` (5.4.1):
  :func:`hinf_problem`;
* ``manip_lpv`` -- polytopic gain-scheduled design on the pre-filtered quasi-LPV
  model (5.4.3): :func:`lpv_problem`, built by :func:`manipulator_polytopic_problem`.

The mu-synthesis design ``manip_mu`` (5.4.2) is in
:mod:`lmicontrol.cases.manipulator_mu`.
"""
from __future__ import annotations

import numpy as np
import control

from ..errors import ConfigError
from ..interconnect import mixed_sensitivity_plant
from ..lft import AffineParameterDependentSystem, ParameterBox
from ..models.manipulator import ManipulatorParameters, TwoLinkManipulator
from ..trajectories import damped_spiral
from ..weights import Weight
from . import DesignProblem, design_section, design_weights

__all__ = ["DESIGNS", "SECTIONS", "model", "problem", "hinf_problem", "lpv_problem", "lpv_box",
           "manipulator_polytopic_problem", "spiral"]

#: Design ids built here.
DESIGNS = ("manip_hinf", "manip_lpv")

#: The config sections :func:`problem` reads, per design (declared by the rules that build the plants).
SECTIONS = {
    "manip_hinf": ("manipulator/parameters", "designs/manip_hinf/method", "designs/manip_hinf/q2_deg",
                   "designs/manip_hinf/weights", "designs/manip_hinf/synthesis"),
    "manip_lpv": ("manipulator/parameters", "manipulator/lpv/parameter_bounds",
                  "manipulator/lpv/prefilter_time_constant", "designs/manip_lpv/method",
                  "designs/manip_lpv/weights", "designs/manip_lpv/synthesis"),
}


def model(config) -> TwoLinkManipulator:
    """The manipulator of Table 5.1 (``manipulator/parameters``)."""
    return TwoLinkManipulator(ManipulatorParameters.from_config(config["manipulator"]["parameters"]))


def _method(config, design: str, expected: str) -> str:
    method = design_section(config, design)["method"]
    if method != expected:
        raise ConfigError(f"config.yaml: designs/{design}/method is {method!r}, but the {design} plant is built "
                          f"for the {expected!r} synthesis")
    return method


def hinf_problem(config) -> DesignProblem:
    """Mixed-sensitivity plant ``[W1 S; W2 K S; W3 T]`` of section 5.4.1 at the design ``q2``.

    The manipulator is linearized at ``q1 = 0``, ``q2 = designs/manip_hinf/q2_deg``
    (5.3.3)-(5.3.4); ``extras["linear"]`` is that linearization, ``extras["sizes"]``
    the partition ``n_w, n_u, n_z, n_y``.
    """
    design = design_section(config, "manip_hinf")
    method = _method(config, "manip_hinf", "hinf_lmi")
    q2_deg = design["q2_deg"]
    linear = model(config).linearize(0.0, np.deg2rad(q2_deg))
    w = design_weights(config, "manip_hinf")
    plant, sizes = mixed_sensitivity_plant(linear, w["W1"], w["W2"], w["W3"])
    metadata = dict(sizes, q2_deg=q2_deg, description="mixed sensitivity [W1 S; W2 KS; W3 T]: inputs [r, u], "
                                                      "outputs [z1, z2, z3, y = r - q]")
    return DesignProblem(design="manip_hinf", method=method, plant=plant, nmeas=sizes["n_y"], ncon=sizes["n_u"],
                         options=dict(design["synthesis"]), metadata=metadata,
                         extras={"linear": linear, "sizes": sizes})


def lpv_box(config) -> ParameterBox:
    """The box of Table 5.2 (``manipulator/lpv/parameter_bounds``)."""
    bounds = config["manipulator"]["lpv"]["parameter_bounds"]
    names = tuple(bounds)
    return ParameterBox(names, tuple(bounds[n][0] for n in names), tuple(bounds[n][1] for n in names))


def lpv_problem(config) -> DesignProblem:
    """Descriptor LPV generalized plant of section 5.4.3 (:func:`manipulator_polytopic_problem`).

    Pre-filter time constant ``manipulator/lpv/prefilter_time_constant``, weights
    ``designs/manip_lpv/weights`` and the box of Table 5.2.
    """
    design = design_section(config, "manip_lpv")
    method = _method(config, "manip_lpv", "polytopic")
    weights = design_weights(config, "manip_lpv")
    system, nmeas, ncon = manipulator_polytopic_problem(
        model(config), config["manipulator"]["lpv"]["prefilter_time_constant"], lpv_box(config),
        W1=weights["W1"], W2=weights["W2"])
    metadata = {"model": "(5.4.17)-(5.4.20) with the mixed-sensitivity weights W1, W2 (Figure 5.23); "
                         "inputs [r, u], outputs [W1 e, W2 u, e]"}
    return DesignProblem(design="manip_lpv", method=method, plant=system, nmeas=nmeas, ncon=ncon, box=system.box,
                         options=dict(design["synthesis"]), metadata=metadata)


def problem(config, design_id: str) -> DesignProblem:
    """The problem of design ``design_id`` (one of :data:`DESIGNS`) from the config."""
    builders = {"manip_hinf": hinf_problem, "manip_lpv": lpv_problem}
    if design_id not in builders:
        raise ConfigError(f"cases.manipulator builds the designs {sorted(builders)}, not {design_id!r}")
    return builders[design_id](config)


def manipulator_polytopic_problem(manipulator: TwoLinkManipulator, time_constant: float, box: ParameterBox,
                                  W1: Weight, W2: Weight) -> tuple[AffineParameterDependentSystem, int, int]:
    """Descriptor generalized plant of the manipulator gain-scheduled design, section 5.4.3.

    Quasi-LPV model (5.4.17) ``E(p) x_dot = A(p) x + B u`` with
    ``p = [m1(x2), m2(x2) x3, m2(x2) x4]``, control pre-filter ``1/(1 + sT)``
    (5.4.18)-(5.4.20) and the mixed-sensitivity interconnection (Figures
    5.22-5.23, assumed to be that of section 5.4.1 without ``W3``): ``w = r``,
    ``e = r - q``, ``z = [W1 e; W2 u]``, ``y = e``, each weight on both channels.

    The weights act on ``[x_G, u]`` only, and the mixed-sensitivity plant is
    affine in the plant matrices, so the generalized plant is affine in ``p``
    in descriptor form with ``E_gen(p) = diag(E(p), I)``.

    Parameters
    ----------
    manipulator : TwoLinkManipulator
    time_constant : float
        ``T`` of the pre-filter (5.4.18).
    box : ParameterBox
        Box of ``(p1, p2, p3)`` (Table 5.2).
    W1, W2 : Weight
        Performance and control weights.

    Returns
    -------
    (AffineParameterDependentSystem, nmeas, ncon)
    """
    pf = TwoLinkManipulator.prefiltered_quasi_lpv(manipulator.quasi_lpv_matrices(), time_constant)   # (5.4.20)
    ng = pf["A0"].shape[0]
    Cg = pf["C"]

    def gen(Ag):
        P, sizes = mixed_sensitivity_plant(control.ss(Ag, pf["B"], Cg, np.zeros((Cg.shape[0], 2))), W1, W2)
        A, B, C, D = control.ssdata(P)
        return np.block([[A, B], [C, D]]), sizes

    S0, sizes = gen(pf["A0"])
    n = S0.shape[0] - sizes["n_z"] - sizes["n_y"]
    # the generalized plant is affine in A_G: S_j = S(A0 + A_j) - S(A0) exactly
    terms = [np.zeros_like(S0), gen(pf["A0"] + pf["Ap2"])[0] - S0, gen(pf["A0"] + pf["Ap3"])[0] - S0]
    E0 = np.eye(n)
    E0[:ng, :ng] = pf["E0"]
    E1 = np.zeros((n, n))
    E1[:ng, :ng] = pf["Ep1"]
    system = AffineParameterDependentSystem(system_matrix=S0, system_terms=terms, n_states=n, box=box,
                                            descriptor=E0, descriptor_terms=[E1, np.zeros((n, n)),
                                                                             np.zeros((n, n))])
    return system, sizes["n_y"], sizes["n_u"]


def spiral(t, spiral: dict) -> np.ndarray:
    """Scheduling parameters of Figure 5.24 (section 5.4.3), shape ``(len(t), 3)``.

    ``p1 = a1 e^(-d t) cos(w t)``, ``p2 = a2 e^(-d t) sin(w t)``,
    ``p3 = a3 e^(-d t) cos(w t)`` with ``spiral = {amplitudes: [a1, a2, a3],
    decay: d, omega: w}`` (``manipulator/lpv/spiral`` of the config).
    """
    a, d, w = spiral["amplitudes"], spiral["decay"], spiral["omega"]
    return np.stack([damped_spiral(t, 0.0, a[0], d, w, "cos"), damped_spiral(t, 0.0, a[1], d, w, "sin"),
                     damped_spiral(t, 0.0, a[2], d, w, "cos")], axis=-1)
