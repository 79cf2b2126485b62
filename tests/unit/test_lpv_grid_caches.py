"""Per-point caches of lmicontrol.synthesis.lpv_grid.LPVGridController: same arrays, keyed correctly, same bits."""
import numpy as np
import control
import pytest

from lmicontrol.lft import ParameterBox
from lmicontrol.synthesis.lpv_grid import (LPVGridController, LPVGridOptions, LPVGridProblem, PolynomialBasis,
                                           RateModel, lpv_grid_synthesis)

BOX2 = ParameterBox(("p1", "p2"), (-1.0, -1.0), (1.0, 1.0))
SMALL = LPVGridOptions(grid=(3, 3), check_grid=(5, 5), check_random=20, seed=1, max_refinements=3, max_added=10)


def toy_plant(p):
    """Mass-spring-damper with stiffness 1 + 0.8 p1 and damping 0.3 + 0.2 p2; z = [x1, u], y = x1 + 0.1 w2."""
    p1, p2 = p
    A = np.array([[0.0, 1.0], [-(1.0 + 0.8 * p1), -(0.3 + 0.2 * p2)]])
    B = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 1.0]])
    C = np.array([[1.0, 0.0], [0.0, 0.0], [1.0, 0.0]])
    D = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, 0.1, 0.0]])
    return control.ss(A, B, C, D)


def toy_problem(rates):
    return LPVGridProblem(plant=toy_plant, box=BOX2, nmeas=1, ncon=1,
                          R_basis=PolynomialBasis.from_degrees(BOX2.names, {"p1": 1}),
                          S_basis=PolynomialBasis.constant(2), rates=rates)


@pytest.fixture(scope="module")
def bounds_result():
    """Rate bounds on p1: two rate vertices at every point (the explicit controller)."""
    return lpv_grid_synthesis(toy_problem(RateModel(bounds=(1.0, np.inf))), SMALL)


def fresh(result):
    """The same certificate in a new controller (empty caches)."""
    K = result.controller
    return LPVGridController.from_arrays(toy_problem(RateModel(bounds=(1.0, np.inf))), SMALL, K.to_arrays())


def test_transformed_lmi_is_cached_by_p_and_p_dot(bounds_result):
    K = fresh(bounds_result)
    p = np.array([0.3, -0.4])
    a = K.transformed_lmi(p, [0.5, 0.0])
    b = K.transformed_lmi(p.copy(), np.array([0.5, 0.0]))
    assert all(x is y for x, y in zip(a, b))                          # the cached arrays themselves
    c = K.transformed_lmi(p, [-0.5, 0.0])                             # another rate: another entry
    assert not np.array_equal(a[0], c[0])
    assert np.array_equal(a[4], c[4]) and not np.array_equal(a[6], c[6])   # same R(p), other R_dot
    d = K.transformed_lmi([0.35, -0.4], [0.5, 0.0])                   # another point: another entry
    assert not np.array_equal(a[4], d[4])
    with pytest.raises(ValueError):
        a[0][0, 0] = 1.0                                              # cached arrays are read-only
    # the cached value equals the one of a controller that never saw p
    e = fresh(bounds_result).transformed_lmi(p, [0.5, 0.0])
    for x, y in zip(a[:3] + a[4:], e[:3] + e[4:]):
        assert np.array_equal(x, y)


def test_closed_loop_lmi_of_is_the_max_over_vertices_and_repeatable(bounds_result):
    """The rate-independent part of Theta^ is shared by the vertices: the result over all vertices is the max
    of the single-vertex results (each computed on its own), bit for bit, and a second call gives the same."""
    K = fresh(bounds_result)
    pts = np.array([[0.3, -0.4], [-0.8, 0.9], [1.0, 0.0]])
    for p in pts:
        mats = K.matrices(p, p_dot=[0.0, 0.0])
        vertices = toy_problem(RateModel(bounds=(1.0, np.inf))).rates.derivative_vertices(p, (0,))   # R(p1), S const
        assert len(vertices) == 2
        single = [fresh(bounds_result).closed_loop_lmi_max_eig_of(p, mats, p_dot=v) for v in vertices]
        both = K.closed_loop_lmi_max_eig_of(p, mats)
        assert both == max(single)
        assert K.closed_loop_lmi_max_eig_of(p, mats) == both
        assert np.isfinite(both)


def test_closed_loop_lmi_of_exact_controller_is_negative(bounds_result):
    """The controller reconstructed at p (all rate vertices) passes its own closed-loop LMI, through the cache."""
    K = bounds_result.controller
    for p in bounds_result.design_points:
        mats = K.matrices(p)
        v1 = K.closed_loop_lmi_max_eig_of(p, mats)
        v2 = K.closed_loop_lmi_max_eig_of(p, mats)
        assert v1 == v2 and v1 < 0


def test_batched_closed_loop_lmi_equals_per_point(bounds_result):
    """closed_loop_lmi_max_eigs_of (stacked eigvalsh) gives the per-point values bit for bit, in order."""
    K = bounds_result.controller
    rng = np.random.default_rng(3)
    pts = BOX2.denormalize(BOX2.sample_normalized(12, rng))
    mats = [K.matrices(p, p_dot=[0.0, 0.0]) for p in pts]
    mats[5] = tuple(2.0 * m for m in mats[5])                        # a different controller at one point
    per_point = np.array([fresh(bounds_result).closed_loop_lmi_max_eig_of(p, m) for p, m in zip(pts, mats)])
    batched = K.closed_loop_lmi_max_eigs_of(pts, mats, chunk=5)      # three chunks
    assert batched.shape == (12,) and np.array_equal(batched, per_point)
    assert len(set(per_point.tolist())) == 12                         # distinct values: the order is checked

