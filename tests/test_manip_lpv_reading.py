"""The thesis's reading of the polytopic manipulator design (section 5.4.3, issue 10) and the exact cover.

Fast tests: plant sizes, the exact cover contains the true plant, scheduling and
controller inputs.  Slow tests (``-m slow``, a few minutes): the two syntheses
with their frozen-point and quadratic-stability checks.
"""
from dataclasses import replace

import numpy as np
import control
import pytest

from lmicontrol.errors import ConfigError
from lmicontrol.cases.manipulator import (ManipLpvOptions, controller_input, exact_cover, manip_lpv_design,
                                          manip_lpv_problem, manipulator_lpv_plant, scheduled_controller_matrices)
from lmicontrol.case_studies import manip_lpv_problem as legacy_problem, manipulator, design_weights
from lmicontrol.synthesis.hinf_lmi import check_stabilizable_detectable
from lmicontrol.analysis.verify import partition_plant
from lmicontrol.synthesis.polytopic import box_corners, polytopic_coordinates


def explicit_matrix(system, p):
    E, A, B, C, D = system.matrices(p)
    return np.block([[np.linalg.solve(E, A), np.linalg.solve(E, B)], [C, D]])


@pytest.fixture(scope="module")
def problems(config):
    return {did: manip_lpv_problem(config, did) for did in ("manip_lpv", "manip_lpv_exact")}


# ----------------------------------------------------------------------------- plant and reading
def test_reading_has_the_thesis_io_sizes(problems):
    """'8 vertex systems, each having 12 states, 4 inputs and 2 outputs' (5.4.3): y = [e; q_dot], u = 2 torques."""
    pr = problems["manip_lpv"]
    assert pr.options.measurement == ("e", "q_dot")
    assert pr.system.n_states == 12 and (pr.nmeas, pr.ncon) == (4, 2) and pr.plant.n_vertices == 8
    assert problems["manip_lpv_exact"].plant.n_vertices == 16


def test_e_reading_is_the_legacy_plant_and_q_dot_rows_are_velocities(config, problems):
    """With y = e the builder reproduces the pipeline's plant; the extra rows of [e; q_dot] measure q_dot."""
    lpv = config["manipulator"]["lpv"]
    w = design_weights(config, "manip_lpv")
    bounds = [tuple(lpv["parameter_bounds"][k]) for k in ("p1", "p2", "p3")]
    mine, nmeas, _ = manipulator_lpv_plant(manipulator(config), lpv["prefilter_time_constant"], bounds, w["W1"], w["W2"])
    ref, _, _ = legacy_problem(config)
    assert nmeas == 2
    np.testing.assert_array_equal(mine.system_matrix, ref.system_matrix)
    sys_q = problems["manip_lpv"].system
    n = sys_q.n_states
    C_y = sys_q.system_matrix[n + 4:, :]                  # outputs [z (4), e (2), q_dot (2)]
    np.testing.assert_array_equal(C_y[2:, :n], np.hstack([np.zeros((2, 2)), np.eye(2), np.zeros((2, 8))]))
    assert not np.any(C_y[2:, n:])                        # D21 = D22 = 0 for q_dot: noise-free, singular problem
    with pytest.raises(ConfigError, match="measurement"):
        manipulator_lpv_plant(manipulator(config), 1e-3, bounds, w["W1"], w["W2"], measurement=("e", "x"))


def test_exact_cover_contains_the_true_plant(problems):
    """E(p)^-1 A(p) at random true points is the convex combination alpha(theta(p)) of the 16 vertices."""
    pr = problems["manip_lpv_exact"]
    vertices = [np.block([[P.A, P.B], [P.C, P.D]]) for P in pr.plant.vertices]
    rng = np.random.default_rng(11)
    worst, alpha_min = 0.0, 1.0
    for theta in rng.uniform(-1, 1, size=(300, 3)):
        p = pr.parameter_box.denormalize(theta)
        alpha = polytopic_coordinates(pr.scheduling(p), pr.box)
        assert alpha.min() >= -1e-12 and abs(alpha.sum() - 1) < 1e-12
        alpha_min = min(alpha_min, alpha.min())
        true = explicit_matrix(pr.system, p)
        worst = max(worst, np.abs(sum(a * V for a, V in zip(alpha, vertices)) - true).max() / np.abs(true).max())
    assert worst < 1e-12
    # the corner cover does not contain it (E(p)^-1 is rational in p1)
    corners = problems["manip_lpv"]
    p = np.array([0.3, 1.0, -2.0])
    alpha = polytopic_coordinates(p, corners.box)
    member = sum(a * np.block([[P.A, P.B], [P.C, P.D]]) for a, P in zip(alpha, corners.plant.vertices))
    assert np.abs(member - explicit_matrix(corners.system, p)).max() > 1e-3


def test_issue_coordinates_contain_a_non_stabilizable_plant(problems):
    """The box over (1/det H, p1/det H) contains a singular E^-1 (det H0 t1^2 = t2^2): rejected with a reason."""
    system = problems["manip_lpv"].system
    with pytest.raises(ConfigError, match="singular"):
        exact_cover(system, "p1/det")
    tangent = exact_cover(system, "tangent")
    c0 = tangent.det_coefficients[0]
    t1 = 0.5                                       # inside the issue's box [0.435, 1.164] x [-1.397, 1.397]
    Einv = tangent.einv[0] + t1 * tangent.einv[1] + np.sqrt(c0) * t1 * tangent.einv[2]
    n = system.n_states
    S = system.system_matrix
    P = control.ss(Einv @ S[:n, :n], Einv @ S[:n, n:], S[n:, :n], S[n:, n:])
    q = partition_plant(P, 4, 2)
    with pytest.raises(Exception, match="not stabilizable"):
        check_stabilizable_detectable(q["A"], q["B2"], q["C2"])


def test_scheduled_controller_matrices_at_vertices_and_inputs(problems):
    """K(theta(p)) reproduces vertex controllers at the corners of the cover; y = [r - q; q_dot]."""
    pr = problems["manip_lpv"]
    rng = np.random.default_rng(2)
    stack = tuple(rng.standard_normal((8,) + shape) for shape in ((3, 3), (3, 4), (2, 3), (2, 4)))
    mats = scheduled_controller_matrices(pr, stack)
    for i, corner in enumerate(box_corners(pr.box)):
        np.testing.assert_allclose(mats(corner)[1], stack[1][i], atol=1e-12)
    np.testing.assert_allclose(mats([5.0, 0.0, 0.0])[0], mats([1.2, 0.0, 0.0])[0])      # clipped to the box
    g = controller_input(pr, [0.5, 1.0])
    np.testing.assert_allclose(g(0.0, np.array([0.1, 0.2, 3.0, 4.0, 9.0, 9.0])), [0.4, 0.8, 3.0, 4.0])
    with pytest.raises(ConfigError):
        ManipLpvOptions(cover="ellipsoid")


# ----------------------------------------------------------------------------- the designs (slow)
@pytest.fixture(scope="module")
def corner_design(problems):
    pr = problems["manip_lpv"]
    return manip_lpv_design(replace(pr, options=replace(pr.options, frozen_points=100)))


@pytest.fixture(scope="module")
def exact_design(problems):
    pr = problems["manip_lpv_exact"]
    return manip_lpv_design(replace(pr, options=replace(pr.options, frozen_points=100)))


@pytest.mark.slow
def test_corner_design_gamma_sizes_and_frozen_points(corner_design):
    """gamma of the [e; q_dot] reading ~ 1.869 (thesis 1.87; the y = e reading gives 291), 12 states, 4 inputs."""
    r = corner_design.result
    assert r.gamma_lmi == pytest.approx(1.869, rel=5e-3)
    assert r.gamma < 1.9 and r.order == 12
    K = r.vertex_controllers[0]
    assert (K.nstates, K.ninputs, K.noutputs) == (12, 4, 2)
    fz = corner_design.frozen
    assert fz["n_points"] == 108 and fz["all_stable"]
    assert 1.8 < fz["worst_norm"] <= r.gamma


@pytest.mark.slow
def test_corner_design_quadstab_certified(corner_design):
    """(5.4.21) on the descriptor closed loop (pairwise relaxation, covers the true loop), Lyapunov-rescaled."""
    qs = corner_design.quadstab
    assert qs["certified"] and qs["relaxation"] == "pairwise" and qs["covers_true_plant"]
    assert qs["scaled_vertex_max_eig"] + qs["scaled_rounding_bound"] < 0
    assert qs["closed_loop_order"] == 24


@pytest.mark.slow
def test_exact_design_proves_gamma_on_the_true_plant(exact_design):
    """16-vertex exact cover: gamma close to the corner design's, verified on the true frozen plant."""
    r = exact_design.result
    assert r.gamma_lmi == pytest.approx(1.873, rel=5e-3) and r.order == 12
    fz = exact_design.frozen
    assert fz["all_stable"] and fz["n_above_gamma"] == 0 and fz["worst_norm"] <= r.gamma
    qs = exact_design.quadstab
    assert qs["certified"] and qs["relaxation"] == "vertex" and qs["covers_polytope"]
