"""Polytopic missile autopilot ``missile_poly`` (chapter 7 compared with its reference [3], issue 10)."""
import numpy as np
import pytest

from lmicontrol.cases.missile import (missile_poly_controller_matrices, missile_poly_design, missile_poly_problem,
                                      missile_poly_simulation)
from lmicontrol.lft import theta_matrix, upper_lft
from lmicontrol.lpv_plants import missile_lft_plant
from lmicontrol.synthesis.polytopic import box_corners


@pytest.fixture(scope="module")
def problem(config):
    return missile_poly_problem(config)


def test_polytopic_plant_is_the_lft_plant_of_missile_gs(config, problem):
    """Same interconnection and weights as missile_gs: frozen plants equal F_u(P_lft, Theta(p))."""
    weights = config["designs"]["missile_gs"]["weights"]
    bounds = config["missile"]["parameter_bounds"]
    lft = missile_lft_plant(bounds["Z_alpha"], bounds["M_alpha"], weights["W1"]["num"], weights["W1"]["den"],
                            weights["W2"]["num"], weights["W2"]["den"])
    assert problem.plant.n_vertices == 4 and (problem.nmeas, problem.ncon) == (2, 1)
    assert problem.system.n_states == lft.plant.nstates == 6
    for p in ([0.5, 0.0], [2.0, 50.0], [4.0, 106.0], [3.1, 7.0]):
        mine = problem.system.state_space(p)
        theirs = upper_lft(lft.plant, theta_matrix(lft.lft.box.normalize(p), lft.block_sizes), lft.lft.r)
        for w in (0.03, 1.0, 20.0, 3e3):
            np.testing.assert_allclose(mine(1j * w), theirs(1j * w), rtol=1e-8, atol=1e-10)


def test_controller_interpolation_reproduces_vertices(problem):
    import control
    rng = np.random.default_rng(5)
    Ks = [control.ss(rng.standard_normal((3, 3)), rng.standard_normal((3, 2)), rng.standard_normal((1, 3)),
                     rng.standard_normal((1, 2))) for _ in range(4)]
    mats = missile_poly_controller_matrices(problem, Ks)
    for K, corner in zip(Ks, box_corners(problem.box)):
        np.testing.assert_allclose(mats(corner)[0], K.A, atol=1e-12)
    np.testing.assert_allclose(mats([9.0, -5.0])[2], mats([4.0, 0.0])[2])            # clipped onto the box


@pytest.fixture(scope="module")
def design(problem):
    return missile_poly_design(problem)


@pytest.mark.slow
def test_missile_poly_gamma_and_frozen_points(design):
    """Quadratic (arbitrarily fast) performance on the exact 4-vertex polytope; checked at 204 frozen points."""
    assert design.order == 6
    assert 0.1 < design.gamma < 0.34                  # below the LFT design's gamma (0.34) on the same criterion
    fz = design.frozen
    assert fz["n_points"] == 204 and fz["all_stable"] and fz["n_above_gamma"] == 0
    assert fz["worst_norm"] <= design.gamma
    A = [np.asarray(K.A) for K in design.vertex_controllers]
    assert all(K.ninputs == 2 and K.noutputs == 1 for K in design.vertex_controllers) and len(A) == 4


@pytest.mark.slow
def test_missile_poly_step_responses(design, problem):
    """Unit a_zv steps along trajectories 1 and 2 settle (5 % band) within about 0.3 s and 0.65 s."""
    sims = missile_poly_simulation(problem, design.vertex_controllers)
    m1, m2 = sims["trajectory_1"]["metrics"], sims["trajectory_2"]["metrics"]
    assert m1["parameters_inside_box"] and m2["parameters_inside_box"]
    assert m1["settling_time_5pct_s"] < 0.35 and m2["settling_time_5pct_s"] < 0.7
    assert abs(m1["final_value"] - 1.0) < 0.03 and abs(m2["final_value"] - 1.0) < 0.03
