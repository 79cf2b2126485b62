"""Per-call evaluation of scheduled controllers: the fast paths give the same bits as the plain formulas."""
import numpy as np
import pytest
import control

from lmicontrol.controllers import LFTScheduled, Polytopic
from lmicontrol.lft import (ConstantFeedbackPartition, ParameterBox, close_constant_feedback,
                            scheduled_controller_matrices, scheduled_controller_partition)
from lmicontrol.models import MissileModel, RTAC
from lmicontrol.simulation import ScheduledController, simulate_closed_loop
from lmicontrol.trajectories import repeat_last


def _reference_closure(A, B, C, D, in_idx, out_idx, gain, keep_in, keep_out):
    """The closed loop u[in_idx] = gain y[out_idx] written out with per-call indexing (4.3.6)."""
    gain = np.atleast_2d(gain)
    F = np.eye(len(in_idx)) - gain @ D[np.ix_(out_idx, in_idx)]
    if np.linalg.cond(F) > 1e12:
        raise ValueError("ill-posed")
    Phi = np.linalg.solve(F, gain)
    B_w, D_yw, C_z, D_zv = B[:, in_idx], D[np.ix_(keep_out, in_idx)], C[out_idx], D[np.ix_(out_idx, keep_in)]
    return (A + B_w @ Phi @ C_z, B[:, keep_in] + B_w @ Phi @ D_zv,
            C[keep_out] + D_yw @ Phi @ C_z, D[np.ix_(keep_out, keep_in)] + D_yw @ Phi @ D_zv)


def _random_lft_controller(rng, n=5, nmeas=3, ncon=2, blocks=(2, 1), scale=0.3):
    r = sum(blocks)
    K = control.ss(rng.normal(size=(n, n)), rng.normal(size=(n, nmeas + r)),
                   rng.normal(size=(ncon + r, n)), scale * rng.normal(size=(ncon + r, nmeas + r)))
    box = ParameterBox(("a", "b"), (-1.0, 2.0), (3.0, 5.0))
    return LFTScheduled(system=K, block_sizes=list(blocks), box=box), r


@pytest.mark.parametrize("scale", [0.05, 2.0])          # ||Theta D|| below and above the fast bound
def test_partition_closes_bit_for_bit_like_the_written_out_formula(scale):
    rng = np.random.default_rng(7)
    A, B, C, D = rng.normal(size=(4, 4)), rng.normal(size=(4, 5)), rng.normal(size=(6, 4)), scale * rng.normal(size=(6, 5))
    in_idx, out_idx, keep_in, keep_out = [3, 4], [4, 5], [0, 1, 2], [0, 1, 2, 3]
    partition = ConstantFeedbackPartition(A, B, C, D, in_idx, out_idx, keep_in, keep_out)
    for _ in range(20):
        gain = np.diag(rng.uniform(-1, 1, size=2))
        expected = _reference_closure(A, B, C, D, in_idx, out_idx, gain, keep_in, keep_out)
        for got in (partition.close(gain), close_constant_feedback(A, B, C, D, in_idx, out_idx, gain, keep_in, keep_out)):
            for g, e in zip(got, expected):
                assert g.shape == e.shape and np.array_equal(g, e)


def test_partition_reports_an_ill_posed_loop_past_the_fast_check():
    D = np.zeros((2, 2))
    D[1, 1] = 2.0                                       # I - Theta D singular for theta_2 = 0.5
    partition = ConstantFeedbackPartition(np.zeros((1, 1)), np.ones((1, 2)), np.ones((2, 1)), D, [1], [1], [0], [0])
    with pytest.raises(ValueError, match="ill-posed"):
        partition.close(np.array([[0.5]]))
    Ac, Bc, Cc, Dc = partition.close(np.array([[0.4]]))    # ||Theta D|| = 0.8: SVD check, well posed
    assert Ac[0, 0] == pytest.approx(0.4 / (1 - 0.8))
    assert partition.close(np.array([[0.1]]))[0][0, 0] == pytest.approx(0.1 / (1 - 0.2))


def test_lft_controller_matrices_equal_scheduled_controller_matrices_bit_for_bit():
    rng = np.random.default_rng(11)
    for scale in (0.3, 3.0):
        controller, r = _random_lft_controller(rng, scale=scale)
        partition = scheduled_controller_partition(controller.system, r)
        for p in rng.uniform([-1.0, 2.0], [3.0, 5.0], size=(15, 2)):
            expected = scheduled_controller_matrices(controller.system, controller.theta(p), r)
            for got in (controller.matrices(p), partition.close(controller.theta(p))):
                for g, e in zip(got, expected):
                    assert np.array_equal(g, e)
        assert controller.matrices([1.0, 3.5])[0].shape == (5, 5)


def test_polytopic_matrices_equal_the_tensordot_blend_bit_for_bit():
    rng = np.random.default_rng(3)
    box = ParameterBox(("p1", "p2"), (0.5, 0.0), (4.0, 106.0))
    A, B, C, D = rng.normal(size=(4, 3, 3)), rng.normal(size=(4, 3, 2)), rng.normal(size=(4, 1, 3)), rng.normal(size=(4, 1, 2))
    K = Polytopic(A=A, B=B, C=C, D=D, box=box)
    for p in np.vstack([rng.uniform([0.0, -10.0], [5.0, 120.0], size=(20, 2)), [[0.5, 0.0], [4.0, 106.0]]]):
        alpha = box.multilinear_weights(np.clip(p, box.lower, box.upper))
        for got, M in zip(K.matrices(p), (A, B, C, D)):
            assert np.array_equal(got, np.tensordot(alpha, M, axes=1))
    np.testing.assert_array_equal(K.matrices([4.0, 106.0])[0], A[3])     # corner 3 = (upper, upper)


def test_parameter_box_returns_copies_of_its_cached_arrays():
    box = ParameterBox(("a", "b"), (0.0, -2.0), (1.0, 2.0))
    box.centre[:] = 99.0
    box.half_width[:] = 99.0
    box.normalized_corners()[:] = 99.0
    np.testing.assert_array_equal(box.normalize([1.0, 2.0]), [1.0, 1.0])
    np.testing.assert_array_equal(box.multilinear_weights([0.0, -2.0]), [1.0, 0.0, 0.0, 0.0])
    np.testing.assert_array_equal(box.centre, [0.5, 0.0])


def test_repeat_last_calls_again_only_when_the_argument_changes():
    calls = []

    def f(t):
        calls.append(t)
        t = np.asarray(t, float)
        return np.copysign(1.0, t) * np.exp(t)         # tells -0.0 from 0.0

    g = repeat_last(f)
    first = g(0.3)
    assert g(0.3) is first and g(np.float64(0.3)) is first and len(calls) == 1
    assert np.array_equal(g(0.4), f(0.4)) and len(calls) == 3
    assert g(0.0) == 1.0 and g(-0.0) == -1.0 and len(calls) == 5     # -0.0 is not 0.0
    assert np.array_equal(g([1.0, 2.0]), f(np.array([1.0, 2.0])))


def test_scheduled_controller_cache_returns_the_same_matrices_until_rho_changes():
    evaluated = []

    def matrices(rho):
        evaluated.append(np.array(rho))
        return np.zeros((1, 1)), np.ones((1, 2)), np.full((1, 1), rho[0]), np.array([[rho[1], 0.0]])

    K = ScheduledController(matrices, lambda t, x, y: np.array([t, 2.0 * t]))
    a = K.matrices(0.5, None, None)
    assert K.matrices(0.5, np.ones(2), None) is a and len(evaluated) == 1
    b = K.matrices(0.25, None, None)
    assert len(evaluated) == 2 and b[2][0, 0] == 0.25 and b[3][0, 0] == 0.5
    uncached = ScheduledController(matrices, lambda t, x, y: np.array([t, 2.0 * t]), cache=False)
    uncached.matrices(0.5, None, None)
    uncached.matrices(0.5, None, None)
    assert len(evaluated) == 4


def _missile_run(cache, iteration):
    missile = MissileModel()
    rho = lambda t: np.array([1.0 + 0.5 * np.sin(t), 20.0 + 10.0 * np.cos(0.5 * t)])    # noqa: E731
    calls = []

    def matrices(r):
        calls.append(1)
        return _missile_matrices(r)

    K = ScheduledController(matrices, lambda t, x, y: rho(t), cache=cache)
    result = simulate_closed_loop(lambda t, x, v: missile.vector_field(x, v, rho(t)), K, x0=np.zeros(2), t_final=1.0,
                                  output=lambda t, x: missile.C @ x,
                                  controller_input=lambda t, y: np.array([1.0 - y[0], y[1]]),
                                  dt=1e-3, iteration=iteration, record=lambda t, x, y: rho(t))
    return result, len(calls)


@pytest.mark.parametrize("iteration", ["fixed-point", "newton"])
def test_cached_schedule_gives_identical_trajectories_with_fewer_evaluations(iteration):
    cached, n_cached = _missile_run(True, iteration)
    plain, n_plain = _missile_run(False, iteration)
    for name in ("x", "xk", "u", "y", "e", "recorded", "plant_input"):
        assert np.array_equal(getattr(cached, name), getattr(plain, name)), name
    # plain: one per evaluation of the loop (+ the size check at t = 0), none for the output on the
    # grid (the matrices of the accepted states are kept); cached: one per grid time (t = 0 twice)
    assert n_plain == plain.stats.n_fev + 1
    assert n_cached == cached.t.size
    # u on the grid is C(rho) xk + D(rho) e at the accepted state, computed as from the stored trajectory
    for i in range(0, cached.t.size, 97):
        _, _, C, D = _missile_matrices(cached.recorded[:, i])
        assert np.array_equal(cached.u[:, i], C @ cached.xk[:, i] + D @ cached.e[:, i])
    assert np.array_equal(cached.y[0], -cached.x[0]) and 0.5 < cached.y[0, -1] < 1.2   # a_zv rises to the step


def _missile_matrices(r):
    return (np.zeros((1, 1)), np.array([[1.0, 0.0]]), np.array([[-30.0 - 0.1 * r[1]]]),
            np.array([[-10.0, -(4.0 + r[0])]]))


def test_rtac_descriptor_matrices_are_fresh_arrays_of_6_2_3():
    model = RTAC()
    P = model.params
    E, A, B = model.descriptor_matrices(0.8, -0.3)
    me = P.m * P.e
    np.testing.assert_array_equal(E[2:, 2:], [[P.I + P.m * P.e ** 2, me * 0.8], [me * 0.8, P.M + P.m]])
    np.testing.assert_array_equal(E[:2], np.eye(4)[:2])
    np.testing.assert_array_equal(A, [[0, 0, 1, 0], [0, 0, 0, 1], [0, 0, 0, 0], [0, -P.k, me * -0.3, 0]])
    np.testing.assert_array_equal(B, [[0, 0], [0, 0], [0, 1], [1, 0]])
    E[:] = A[:] = B[:] = 0.0                              # callers may modify what they get
    E2, A2, B2 = model.descriptor_matrices(0.8, -0.3)
    assert E2[2, 2] == P.I + P.m * P.e ** 2 and A2[3, 1] == -P.k and B2[3, 0] == 1.0
