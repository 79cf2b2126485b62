"""Tests of lmicontrol.simulation (closed-loop nonlinear simulation, thesis section 2.5)."""
import numpy as np
import pytest
import control
import scipy.integrate
import scipy.linalg

from lmicontrol.errors import ConfigError, SimulationError
from lmicontrol.models import TwoLinkManipulator, RTAC, MissileModel
from lmicontrol.simulation import (LTIController, ScheduledController, SimulationResult,
                                   simulate_closed_loop, tracking_error)

TARGET = np.deg2rad([30.0, 60.0])
S = control.tf("s")


# ---------------------------------------------------------------------------
# helpers
# ---------------------------------------------------------------------------
def _linear_loop():
    """Lightly damped plant y'' + 0.5 y' + 2 y = u with a lead controller K = 5 (s+2)/(s+10)."""
    A = np.array([[0.0, 1.0], [-2.0, -0.5]])
    B = np.array([[0.0], [1.0]])
    C = np.array([[1.0, 0.0]])
    K = control.ss(5 * (S + 2) / (S + 10))
    return A, B, C, K


def _linear_exact(A, B, C, K, r, x0, t):
    """Exact closed-loop response to the constant reference r by the matrix exponential."""
    Ak, Bk, Ck, Dk = (np.atleast_2d(M) for M in (K.A, K.B, K.C, K.D))
    # u = Ck xk + Dk (r - C x), xk' = Ak xk + Bk (r - C x)
    Acl = np.block([[A - B @ Dk @ C, B @ Ck], [-Bk @ C, Ak]])
    Bcl = np.vstack([B @ Dk, Bk]) * r
    n = Acl.shape[0]
    aug = np.zeros((n + 1, n + 1))
    aug[:n, :n], aug[:n, n:] = Acl, Bcl
    z0 = np.concatenate([x0, np.zeros(Ak.shape[0]), [1.0]])
    return np.column_stack([(scipy.linalg.expm(aug * ti) @ z0)[:n] for ti in t])


def _simulate_linear(method, **kw):
    A, B, C, K = _linear_loop()
    return simulate_closed_loop(lambda t, x, u: A @ x + B @ u, K, x0=[0.3, 0.0], t_final=5.0,
                                output=lambda t, x: C @ x, controller_input=tracking_error([1.0]),
                                method=method, **kw)


def _pd_controller(kp=50.0, kd=20.0, tau=0.02):
    """Per-joint PD with filtered derivative, K = kp + kd s / (tau s + 1)."""
    k = control.ss(kp + kd * S / (tau * S + 1))
    return control.append(k, k)


def _smooth_reference(t):
    """First-order pre-filtered step to (30 deg, 60 deg), time constant 0.1 s."""
    return TARGET * (1.0 - np.exp(-t / 0.1))


def _manipulator_run(method, controller=None, reference=_smooth_reference, t_final=10.0, **kw):
    arm = TwoLinkManipulator()
    return simulate_closed_loop(lambda t, x, u: arm.vector_field(x, u),
                                controller if controller is not None else _pd_controller(),
                                x0=np.zeros(4), t_final=t_final,
                                output=lambda t, x: x[:2],
                                controller_input=tracking_error(reference),
                                method=method, **kw)


# ---------------------------------------------------------------------------
# linear plant + LTI controller against the exact solution
# ---------------------------------------------------------------------------
def test_linear_loop_both_integrators_match_matrix_exponential():
    A, B, C, K = _linear_loop()
    trap = _simulate_linear("trapezoidal", dt=1e-3, tol=1e-13)
    ivp = _simulate_linear("scipy", dt=1e-3, rtol=1e-11, atol=1e-13)
    exact = _linear_exact(A, B, C, K, 1.0, np.array([0.3, 0.0]), trap.t)
    assert trap.t.shape == (5001,) and trap.x.shape == (2, 5001) and trap.xk.shape == (1, 5001)
    np.testing.assert_array_equal(trap.t, ivp.t)
    # O(dt^2) truncation error: 8.9e-7 and 2.2e-6 measured
    assert np.max(np.abs(trap.x - exact[:2])) < 2e-6
    assert np.max(np.abs(trap.xk - exact[2:])) < 5e-6
    assert np.max(np.abs(ivp.x - exact[:2])) < 1e-9
    assert np.max(np.abs(ivp.xk - exact[2:])) < 1e-9
    # recomputed signals are consistent with the states
    np.testing.assert_allclose(trap.y, C @ trap.x, atol=1e-15)
    np.testing.assert_allclose(trap.e, 1.0 - trap.y, atol=1e-15)
    u_exact = K.C @ exact[2:] + K.D @ (1.0 - C @ exact[:2])
    assert np.max(np.abs(ivp.u - u_exact)) < 1e-8
    # the loop settles at the static gain K(0) P(0) / (1 + K(0) P(0)) = 0.5 / 1.5
    assert abs(exact[0, -1] - 1.0 / 3.0) < 3e-2 and abs(ivp.x[0, -1] - exact[0, -1]) < 1e-9


def test_linear_loop_matches_python_control_forced_response():
    A, B, C, K = _linear_loop()
    cl = control.feedback(control.ss(A, B, C, 0) * K, 1)   # r -> y, zero initial state
    t = np.linspace(0.0, 5.0, 501)
    ref = control.forced_response(cl, T=t, U=np.ones_like(t)).outputs
    res = simulate_closed_loop(lambda t, x, u: A @ x + B @ u, K, x0=[0.0, 0.0], t_final=5.0,
                               output=lambda t, x: C @ x, controller_input=tracking_error([1.0]),
                               dt=1e-3, output_times=t, tol=1e-13)
    assert np.max(np.abs(res.y[0] - ref)) < 2e-7


def test_trapezoidal_rule_is_second_order():
    A, B, C, K = _linear_loop()
    t_out = np.linspace(0.0, 5.0, 11)
    exact = _linear_exact(A, B, C, K, 1.0, np.array([0.3, 0.0]), t_out)
    errors = []
    for dt in (0.04, 0.02, 0.01, 0.005):
        res = _simulate_linear("trapezoidal", dt=dt, tol=1e-14, output_times=t_out)
        errors.append(np.max(np.abs(np.vstack([res.x, res.xk]) - exact)))
    ratios = np.array(errors[:-1]) / np.array(errors[1:])
    assert np.all((ratios > 3.8) & (ratios < 4.2)), ratios


def test_previous_and_euler_initial_guess_agree_within_tolerance():
    a = _simulate_linear("trapezoidal", dt=1e-2, initial_guess="previous")
    b = _simulate_linear("trapezoidal", dt=1e-2, initial_guess="euler")
    assert np.max(np.abs(a.x - b.x)) < 1e-8
    assert a.stats.mean_iterations > b.stats.mean_iterations   # the predictor saves iterations


def test_hermite_output_times_between_grid_points():
    A, B, C, K = _linear_loop()
    t_out = np.array([0.0, 0.0123, 1.23456, 4.99])
    res = _simulate_linear("trapezoidal", dt=1e-3, tol=1e-13, output_times=t_out)
    exact = _linear_exact(A, B, C, K, 1.0, np.array([0.3, 0.0]), t_out)
    np.testing.assert_array_equal(res.t, t_out)
    assert np.max(np.abs(res.x - exact[:2])) < 2e-6      # as accurate as on the grid


# ---------------------------------------------------------------------------
# nonlinear manipulator with a PD-like LTI controller
# ---------------------------------------------------------------------------
def test_manipulator_pd_trapezoidal_agrees_with_radau_and_reaches_target():
    trap = _manipulator_run("trapezoidal", dt=1e-3)
    ivp = _manipulator_run("scipy", dt=1e-3)
    assert trap.stats.dt == pytest.approx(1e-3) and trap.stats.n_steps == 10000
    assert trap.x.shape == ivp.x.shape == (4, 10001)
    diff = np.max(np.abs(trap.x[:2] - ivp.x[:2]))
    assert diff < 1e-4, diff
    # the arm reaches the commanded (30 deg, 60 deg) from (0, 0) and stops there
    for res in (trap, ivp):
        np.testing.assert_allclose(res.x[:2, -1], TARGET, atol=1e-6)
        assert np.max(np.abs(res.x[2:, -1])) < 1e-5
        assert np.max(np.abs(res.e[:, -1])) < 1e-6
    # the transient is genuine: the arm moves, the torque is not trivial
    assert np.max(np.abs(trap.x[3])) > 1.0 and np.max(np.abs(trap.u)) > 10.0
    assert trap.stats.max_iterations < 15


def test_manipulator_step_reference_error_shrinks_fourfold_when_halving_dt():
    # a raw step gives a derivative kick (torque ~ 1000 N m); the trapezoidal error vs a
    # tight Radau run is then larger but still second order
    ref = _manipulator_run("scipy", reference=TARGET, t_final=2.0, rtol=1e-10, atol=1e-12,
                           output_times=np.linspace(0.0, 2.0, 201))
    errors = []
    for dt in (2e-3, 1e-3):
        res = _manipulator_run("trapezoidal", reference=TARGET, t_final=2.0, dt=dt,
                               output_times=ref.t)
        errors.append(np.max(np.abs(res.x[:2] - ref.x[:2])))
    assert errors[1] < 1e-3
    assert 3.5 < errors[0] / errors[1] < 4.5, errors


# ---------------------------------------------------------------------------
# non-convergence of the fixed-point iteration, Newton option
# ---------------------------------------------------------------------------
def _stiff_loop(iteration, method="trapezoidal", **kw):
    # controller pole at -1e4 1/s: with dt = 1e-3, dt*L/2 ~ 5 > 1
    A, B, C, _ = _linear_loop()
    K = control.ss(2.0 / (1e-4 * S + 1))
    return simulate_closed_loop(lambda t, x, u: A @ x + B @ u, K, x0=[0.3, 0.0], t_final=1.0,
                                output=lambda t, x: C @ x, controller_input=tracking_error([1.0]),
                                method=method, dt=1e-3, iteration=iteration, **kw)


def test_fixed_point_non_convergence_raises_helpful_error():
    with pytest.raises(SimulationError) as info:
        _stiff_loop("fixed-point")
    msg = str(info.value)
    assert "did not converge" in msg
    assert "t = 0 s" in msg                     # fails at the first step
    assert "dt = 0.001" in msg
    assert "smaller dt" in msg or "dt below" in msg
    assert "newton" in msg
    # the suggested step is of the order of 2 / L with L ~ 1e4
    suggested = float(msg.split("use dt below about ")[1].split(" s")[0])
    assert 5e-5 < suggested < 5e-4


def test_newton_iteration_handles_the_stiff_loop():
    newton = _stiff_loop("newton", output_times=np.linspace(0, 1, 101))
    ivp = _stiff_loop("fixed-point", method="scipy", output_times=np.linspace(0, 1, 101),
                      rtol=1e-10, atol=1e-12)
    # the stiff mode is not resolved by dt = 1e-3 but the slow plant states are accurate
    assert np.max(np.abs(newton.x - ivp.x)) < 1e-4
    assert newton.stats.max_iterations <= 5 and newton.stats.n_lu >= 1
    # a small enough step also makes the fixed-point iteration converge
    A, B, C, _ = _linear_loop()
    fine = simulate_closed_loop(lambda t, x, u: A @ x + B @ u,
                                control.ss(2.0 / (1e-4 * S + 1)), x0=[0.3, 0.0], t_final=1.0,
                                output=lambda t, x: C @ x, controller_input=tracking_error([1.0]),
                                dt=5e-5, output_times=ivp.t)
    assert np.max(np.abs(fine.x - ivp.x)) < 1e-6


def test_newton_with_supplied_jacobian_matches_finite_differences():
    A, B, C, K = _linear_loop()
    Ak, Bk, Ck, Dk = (np.atleast_2d(M) for M in (K.A, K.B, K.C, K.D))
    J = np.block([[A - B @ Dk @ C, B @ Ck], [-Bk @ C, Ak]])
    a = _simulate_linear("trapezoidal", dt=1e-2, iteration="newton", jacobian=lambda t, z: J)
    b = _simulate_linear("trapezoidal", dt=1e-2, iteration="newton")
    c = _simulate_linear("trapezoidal", dt=1e-2)
    assert np.max(np.abs(a.x - b.x)) < 1e-9 and np.max(np.abs(a.x - c.x)) < 1e-8
    assert a.stats.n_fev < b.stats.n_fev          # no finite-difference evaluations
    # for a linear loop the exact Jacobian solves (2.5.1) in one correction; the second
    # correction (~ round-off) confirms convergence
    assert a.stats.max_iterations == 2


# ---------------------------------------------------------------------------
# scheduled controllers
# ---------------------------------------------------------------------------
def test_constant_schedule_equals_lti_controller():
    arm = TwoLinkManipulator()
    K = LTIController(_pd_controller())
    lo, hi = -1.2, 1.2                    # range of p1 = m1(q2) = a3 cos q2 + a4 sin q2

    def vertex_blend(p):
        # polytopic interpolation between two (identical) vertex controllers
        lam = float(np.clip((p[0] - lo) / (hi - lo), 0.0, 1.0))
        return tuple((1.0 - lam) * M + lam * M for M in (K.A, K.B, K.C, K.D))

    calls = []

    def schedule(t, x, y):
        calls.append(t)
        return arm.scheduling_parameters(x)

    sched = ScheduledController(vertex_blend, schedule)
    kw = dict(dt=1e-3, t_final=3.0, record=lambda t, x, y: arm.scheduling_parameters(x))
    a = _manipulator_run("trapezoidal", controller=K, **kw)
    b = _manipulator_run("trapezoidal", controller=sched, **kw)
    assert len(calls) > 6000                 # the schedule really is evaluated along the way
    for name in ("x", "xk", "u", "y", "e", "recorded"):
        np.testing.assert_allclose(getattr(b, name), getattr(a, name), rtol=0, atol=1e-12,
                                   err_msg=name)
    assert a.stats.n_fev == b.stats.n_fev
    np.testing.assert_allclose(a.recorded[0], arm.m1_term(a.x[1]), atol=1e-14)
    c = _manipulator_run("scipy", controller=K, **kw)
    d = _manipulator_run("scipy", controller=sched, **kw)
    np.testing.assert_allclose(d.x, c.x, rtol=0, atol=1e-10)


def test_state_scheduled_controller_matches_hand_written_closed_loop():
    # PD whose gains are scheduled by p1 = m1(q2): K(p1) = (1 + 0.3 p1) (kp + kd s/(tau s + 1))
    arm = TwoLinkManipulator()
    base = LTIController(_pd_controller())

    def gains(p):
        c = 1.0 + 0.3 * p[0]
        return base.A, base.B, c * base.C, c * base.D

    sched = ScheduledController(gains, lambda t, x, y: arm.scheduling_parameters(x))

    def closed_loop(t, z):                                # written out by hand
        x, xk = z[:4], z[4:]
        e = _smooth_reference(t) - x[:2]
        A, B, C, D = gains(arm.scheduling_parameters(x))
        return np.concatenate([arm.vector_field(x, C @ xk + D @ e), A @ xk + B @ e])

    t = np.linspace(0.0, 3.0, 301)
    ref = scipy.integrate.solve_ivp(closed_loop, (0, 3.0), np.zeros(6), method="Radau", t_eval=t,
                                    rtol=1e-11, atol=1e-13)
    trap = _manipulator_run("trapezoidal", controller=sched, t_final=3.0, dt=1e-3, output_times=t)
    ivp = _manipulator_run("scipy", controller=sched, t_final=3.0, output_times=t)
    assert np.max(np.abs(ivp.x - ref.y[:4])) < 1e-6
    assert np.max(np.abs(trap.x[:2] - ref.y[:2])) < 1e-4
    assert np.max(np.abs(trap.xk - ref.y[4:])) < 1e-3
    # u is recomputed with the scheduled matrices
    p1 = arm.m1_term(ivp.x[1])
    u_manual = (1 + 0.3 * p1) * (base.C @ ivp.xk + base.D @ ivp.e)
    np.testing.assert_allclose(ivp.u, u_manual, atol=1e-12)


def test_missile_exogenously_scheduled_controller():
    # missile with controller inputs [r - a_zv, q] and a PI + rate gain scheduled by (Z(t), M(t))
    missile = MissileModel()
    Z = lambda t: 1.0 + 0.5 * np.sin(t)                    # noqa: E731
    M = lambda t: 20.0 + 10.0 * np.cos(0.5 * t)            # noqa: E731

    def matrices(rho):
        z_alpha, m_alpha = rho
        ki, kp, kq = -30.0 - 0.1 * m_alpha, -10.0, 4.0 + z_alpha
        # xk' = e1 (integral of the tracking error), delta_m = ki xk + kp e1 - kq q
        return (np.zeros((1, 1)), np.array([[1.0, 0.0]]), np.array([[ki]]),
                np.array([[kp, -kq]]))

    sched = ScheduledController(matrices, lambda t, x, y: (Z(t), M(t)), name="missile")
    r = 1.0
    g = lambda t, y: np.array([r - y[0], y[1]])             # noqa: E731

    def closed_loop(t, z):
        x, xk = z[:2], z[2:]
        y = missile.C @ x
        e = g(t, y)
        A, B, C, D = matrices((Z(t), M(t)))
        return np.concatenate([missile.vector_field(x, C @ xk + D @ e, (Z(t), M(t))),
                               A @ xk + B @ e])

    t = np.linspace(0.0, 8.0, 81)
    ref = scipy.integrate.solve_ivp(closed_loop, (0, 8.0), np.zeros(3), method="Radau", t_eval=t,
                                    rtol=1e-11, atol=1e-13)
    kw = dict(output=lambda t, x: missile.C @ x, controller_input=g, output_times=t,
              record=lambda t, x, y: [Z(t), M(t)],
              admissible=lambda t, x, y: missile.contains(Z(t), M(t)))
    plant = lambda t, x, u: missile.vector_field(x, u, (Z(t), M(t)))  # noqa: E731
    trap = simulate_closed_loop(plant, sched, np.zeros(2), 8.0, dt=1e-3, **kw)
    ivp = simulate_closed_loop(plant, sched, np.zeros(2), 8.0, method="scipy", **kw)
    assert np.max(np.abs(ivp.x - ref.y[:2])) < 1e-7
    assert np.max(np.abs(trap.x - ref.y[:2])) < 1e-5
    # a_zv = -alpha follows r = 1 (the parameters keep varying, so it never settles exactly)
    assert np.max(np.abs(trap.y[0, t >= 4.0] - r)) < 0.25 and abs(np.mean(trap.y[0, t >= 4.0]) - r) < 0.1
    np.testing.assert_allclose(trap.recorded[1], M(t), atol=1e-14)
    assert trap.admissible.all() and trap.first_violation is None


# ---------------------------------------------------------------------------
# plant-input map (RTAC), admissibility reporting
# ---------------------------------------------------------------------------
def _rtac_controller():
    """Observer-based LQG controller from the measured [theta, z] to the torque N."""
    lin = RTAC().linearize(0.0)
    A, B, C = lin.A, lin.B, lin.C
    Bn = B[:, 1:]
    # closed-loop poles: state feedback -188, -10.2, -1.46 +- 11.1j; observer -11.7 +- 21.1j, -23.5, -1
    Kx, _, _ = control.lqr(A, Bn, np.diag([10.0, 1e5, 0.1, 10.0]), np.array([[10.0]]))
    L, _, _ = control.lqe(A, np.eye(4), C, np.eye(4), 1e-2 * np.eye(2))
    # xk' = (A - Bn Kx - L C) xk + L y,  N = -Kx xk  (inputs e = y = [theta, z])
    return control.ss(A - Bn @ Kx - L @ C, L, -Kx, np.zeros((1, 2)))


def test_rtac_plant_input_map_and_recorded_scheduling_parameters():
    rtac = RTAC()
    # disturbance force F: 2.5 periods of a sine, continuous (a jump at t > 0 would make the
    # trapezoidal rule first order on the step containing it)
    d = lambda t: 0.2 * np.sin(3.0 * t) if t < 5 * np.pi / 3 else 0.0   # noqa: E731
    box = (np.cos(0.8), 5.0)                                   # p1 = cos theta >= box[0], |p2| <= box[1]
    kw = dict(output=lambda t, x: x[:2], plant_input=lambda t, u: np.array([d(t), u[0]]),
              record=lambda t, x, y: rtac.scheduling_parameters(x),
              admissible=lambda t, x, y: (np.cos(x[0]) >= box[0]) and abs(x[2] * np.sin(x[0])) <= box[1],
              output_times=np.linspace(0.0, 10.0, 1001))
    plant = lambda t, x, v: rtac.vector_field(x, v)         # noqa: E731
    x0 = np.array([0.0, 0.02, 0.0, 0.0])
    trap = simulate_closed_loop(plant, _rtac_controller(), x0, 10.0, dt=1e-3, **kw)
    ivp = simulate_closed_loop(plant, _rtac_controller(), x0, 10.0, method="scipy",
                               max_step=0.05, **kw)
    assert trap.plant_input.shape == (2, 1001) and trap.u.shape == (1, 1001)
    np.testing.assert_allclose(trap.plant_input[0], [d(t) for t in trap.t], atol=1e-15)
    np.testing.assert_array_equal(trap.plant_input[1], trap.u[0])
    # O(dt^2) error measured: 5.0e-5 rad (theta), 7.0e-4 rad/s (theta_dot, peak ~10 rad/s)
    assert np.max(np.abs(trap.x[:2] - ivp.x[:2])) < 1e-4
    assert np.max(np.abs(trap.x[2:] - ivp.x[2:])) < 2e-3
    assert np.max(np.abs(trap.x[1, -200:])) < 0.3 * np.max(np.abs(trap.x[1]))   # regulated
    np.testing.assert_allclose(trap.recorded[0], np.cos(trap.x[0]), atol=1e-14)
    assert trap.recorded.shape == (2, 1001)
    expected = (trap.recorded[0] >= box[0]) & (np.abs(trap.recorded[1]) <= box[1])
    np.testing.assert_array_equal(trap.admissible, expected)
    assert 0 < trap.violation_times.size < 1001           # theta swings beyond 0.8 rad briefly


def test_admissibility_violations_are_reported_and_optionally_raised():
    arm = TwoLinkManipulator()
    # a design box q2 in [-10 deg, 45 deg] (e.g. the range over which p1 = m1(q2) was gridded):
    # left when the arm passes 45 deg on its way to 60 deg
    box = np.deg2rad([-10.0, 45.0])
    inside = lambda t, x, y: box[0] <= x[1] <= box[1]                      # noqa: E731
    res = _manipulator_run("trapezoidal", dt=1e-3, t_final=2.0, admissible=inside)
    assert res.admissible[0] and not res.admissible.all()
    k = int(np.argmax(~res.admissible))
    assert res.first_violation == res.t[k]
    assert res.x[1, k] > box[1] >= res.x[1, k - 1]
    np.testing.assert_array_equal(res.violation_times, res.t[~res.admissible])
    np.testing.assert_array_equal(res.admissible, (res.x[1] >= box[0]) & (res.x[1] <= box[1]))
    with pytest.raises(SimulationError, match="admissibility condition violated at t = "):
        _manipulator_run("trapezoidal", dt=1e-3, t_final=2.0, admissible=inside,
                         raise_on_violation=True)


# ---------------------------------------------------------------------------
# plumbing
# ---------------------------------------------------------------------------
def test_static_gain_controller_and_result_type():
    A, B, C, _ = _linear_loop()
    res = simulate_closed_loop(lambda t, x, u: A @ x + B @ u, np.array([[3.0]]), x0=[0.0, 0.0],
                               t_final=2.0, output=lambda t, x: C @ x,
                               controller_input=tracking_error([1.0]), dt=1e-3, tol=1e-13)
    assert isinstance(res, SimulationResult) and res.xk.shape == (0, 2001)
    Acl = A - 3.0 * B @ C
    x_ss = np.linalg.solve(-Acl, 3.0 * B[:, 0])
    exact = np.column_stack([x_ss + scipy.linalg.expm(Acl * ti) @ (-x_ss) for ti in res.t])
    assert np.max(np.abs(res.x - exact)) < 5e-6          # 1.2e-6 measured
    np.testing.assert_allclose(res.u[0], 3.0 * (1.0 - res.x[0]), atol=1e-15)


def test_bad_options_raise_config_error():
    with pytest.raises(ConfigError, match="method"):
        _simulate_linear("euler")
    with pytest.raises(ConfigError, match="iteration"):
        _simulate_linear("trapezoidal", iteration="picard")
    with pytest.raises(ConfigError, match="dt"):
        _simulate_linear("trapezoidal", dt=-1.0)
    with pytest.raises(ConfigError, match="output_times"):
        _simulate_linear("trapezoidal", output_times=[0.0, 7.0])
    with pytest.raises(ConfigError, match="controller has 1 inputs"):
        A, B, C, K = _linear_loop()
        simulate_closed_loop(lambda t, x, u: A @ x + B @ u, K, x0=[0.0, 0.0], t_final=1.0)
    with pytest.raises(ConfigError, match="xk0"):
        _simulate_linear("trapezoidal", xk0=[0.0, 0.0])


@pytest.mark.parametrize("options", [dict(), dict(iteration="newton"), dict(method="scipy")])
def test_unstable_loop_raises_simulation_error(options):
    # x'' = x^3 (no control): finite escape time about 1.3 s from x = x' = 1
    with np.errstate(over="ignore", invalid="ignore"):
        with pytest.raises(SimulationError) as info:
            simulate_closed_loop(lambda t, x, u: np.array([x[1], x[0] ** 3 + u[0]]),
                                 np.array([[0.0]]), x0=[1.0, 1.0], t_final=10.0, dt=1e-2,
                                 output=lambda t, x: x[:1], **options)
    failure_time = float(str(info.value).split("t = ")[1].split(" s")[0])
    assert 1.0 < failure_time < 1.4
