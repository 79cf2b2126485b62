"""Plant models of chapters 5-7 against independent computations."""
import numpy as np
import pytest

from lmicontrol.errors import ConfigError
from lmicontrol.models import (ManipulatorParameters, TwoLinkManipulator, RTAC, RTACParameters,
                               MissileModel)


def numerical_jacobian(f, x0, eps=1e-6):
    x0 = np.asarray(x0, float)
    f0 = f(x0)
    J = np.zeros((f0.size, x0.size))
    for i in range(x0.size):
        dx = np.zeros_like(x0)
        dx[i] = eps
        J[:, i] = (f(x0 + dx) - f(x0 - dx)) / (2 * eps)
    return J


@pytest.fixture(scope="module")
def robot():
    return TwoLinkManipulator()


def test_inertia_constants_table_5_1(robot):
    # (5.2.6)-(5.2.9) with Table 5.1, computed by hand
    a1, a2, a3, a4 = robot.params.inertia_constants
    assert a1 == pytest.approx(0.12 + 0.25 + 0.25 + 2 * 0.36 + 2.0)
    assert a2 == pytest.approx(0.97)
    assert a3 == pytest.approx(1.2 * np.cos(np.pi / 6))
    assert a4 == pytest.approx(0.6)


@pytest.mark.parametrize("q1,q2", [(0.0, 0.0), (0.3, np.pi), (-1.0, np.deg2rad(60)), (2.0, np.deg2rad(250))])
def test_linearization_matches_finite_difference_jacobian(robot, q1, q2):
    lin = robot.linearize(q1, q2)
    x0, u0 = np.array([q1, q2, 0.0, 0.0]), np.zeros(2)
    A_fd = numerical_jacobian(lambda x: robot.vector_field(x, u0), x0)
    B_fd = numerical_jacobian(lambda u: robot.vector_field(x0, u), u0)
    np.testing.assert_allclose(lin.A, A_fd, atol=1e-8)
    np.testing.assert_allclose(lin.B, B_fd, atol=1e-8)
    np.testing.assert_allclose(lin.B[2:], np.linalg.inv(robot.inertia_matrix(q2)), rtol=1e-12)


def test_vector_field_matches_equations_5_2_11_to_5_2_14(robot):
    rng = np.random.default_rng(1)
    for _ in range(5):
        x, u = rng.normal(size=4), rng.normal(size=2)
        xdot = robot.vector_field(x, u)
        h11, h12 = robot.inertia_matrix(x[1])[0]
        h22 = robot.a2
        h = robot.coriolis_coefficient(x[1])
        # residuals of (5.2.11) and (5.2.12)
        r1 = h11 * xdot[2] + h12 * xdot[3] - h * x[3] * x[2] - h * (x[2] + x[3]) * x[3] - u[0]
        r2 = h12 * xdot[2] + h22 * xdot[3] + h * x[2] ** 2 - u[1]
        assert abs(r1) < 1e-12 and abs(r2) < 1e-12
        np.testing.assert_allclose(xdot[:2], x[2:])


def test_descriptor_and_quasi_lpv_forms_reproduce_the_nonlinear_model(robot):
    d = robot.descriptor_matrices()
    for q2 in np.linspace(0, 2 * np.pi, 7):
        E = d["E0"] + np.cos(q2) * d["E1"] + np.sin(q2) * d["E2"]
        np.testing.assert_allclose(E[2:, 2:], robot.inertia_matrix(q2), atol=1e-14)
    rng = np.random.default_rng(2)
    for _ in range(5):
        x, u = rng.normal(size=4), rng.normal(size=2)
        np.testing.assert_allclose(robot.quasi_lpv_vector_field(x, u), robot.vector_field(x, u), atol=1e-12)


def test_prefiltered_quasi_lpv_model_5_4_20(robot):
    T = 1e-3
    pre = robot.prefiltered_quasi_lpv(robot.quasi_lpv_matrices(), T)
    assert pre["E0"].shape == (6, 6)
    x = np.array([0.1, 0.4, 0.2, -0.3])
    u_tilde, u = np.array([0.5, -0.2]), np.array([1.0, 2.0])
    p = robot.scheduling_parameters(x)
    E = pre["E0"] + p[0] * pre["Ep1"]
    A = pre["A0"] + p[1] * pre["Ap2"] + p[2] * pre["Ap3"]
    xdot = np.linalg.solve(E, A @ np.concatenate([x, u_tilde]) + pre["B"] @ u)
    np.testing.assert_allclose(xdot[:4], robot.vector_field(x, u_tilde), atol=1e-12)
    np.testing.assert_allclose(xdot[4:], (u - u_tilde) / T)
    with pytest.raises(ConfigError, match="time constant"):
        robot.prefiltered_quasi_lpv(robot.quasi_lpv_matrices(), 0.0)


def test_inertia_determinant_stays_positive_appendix_B(robot):
    q2 = np.linspace(0, 2 * np.pi, 20001)
    det = robot.inertia_determinant(q2)
    np.testing.assert_allclose(det[::1000], [np.linalg.det(robot.inertia_matrix(q)) for q in q2[::1000]],
                               rtol=1e-12)
    assert det.min() > 0
    assert det.min() == pytest.approx(0.8589, abs=1e-4)  # thesis Figure B.1: min about 0.859


def test_negative_mass_is_rejected():
    with pytest.raises(ConfigError, match="me = -2.0 must be > 0"):
        ManipulatorParameters(me=-2.0)
    with pytest.raises(ConfigError, match="k = -1"):
        RTACParameters(k=-1)


def test_rtac_vector_field_solves_6_2_1_and_6_2_2():
    rtac = RTAC()
    P = rtac.params
    rng = np.random.default_rng(3)
    for _ in range(5):
        x, u = rng.normal(size=4), rng.normal(size=2)
        th, z, dth, dz = x
        xdot = rtac.vector_field(x, u)
        ddth, ddz = xdot[2], xdot[3]
        r1 = (P.M + P.m) * ddz + P.k * z + P.m * P.e * (ddth * np.cos(th) - dth ** 2 * np.sin(th)) - u[0]
        r2 = (P.I + P.m * P.e ** 2) * ddth + P.m * P.e * ddz * np.cos(th) - u[1]
        assert abs(r1) < 1e-10 and abs(r2) < 1e-12


@pytest.mark.parametrize("theta0", [0.0, np.pi / 4, -1.0])
def test_rtac_linearization_matches_finite_difference(theta0):
    rtac = RTAC()
    lin = rtac.linearize(theta0)
    x0 = np.array([theta0, 0.0, 0.0, 0.0])
    np.testing.assert_allclose(lin.A, numerical_jacobian(lambda x: rtac.vector_field(x, np.zeros(2)), x0),
                               atol=1e-6)
    np.testing.assert_allclose(lin.B, numerical_jacobian(lambda u: rtac.vector_field(x0, u), np.zeros(2)),
                               atol=1e-8)


def test_rtac_coupling_parameter_table_6_1():
    assert RTACParameters().coupling == pytest.approx(0.200, abs=1e-3)


def test_rtac_resonance_near_uncoupled_spring_frequency():
    lin = RTAC().linearize(np.pi / 4)
    resonance = np.max(np.abs(np.linalg.eigvals(lin.A).imag))
    P = RTACParameters()
    assert resonance == pytest.approx(np.sqrt(P.k / (P.M + P.m)), rel=0.02)
    assert resonance == pytest.approx(11.4234, abs=1e-3)


def test_missile_characteristic_polynomial_and_bounds():
    missile = MissileModel()
    for Z, M in [(0.5, 0.0), (4.0, 106.0), (2.25, 50.0)]:
        np.testing.assert_allclose(np.poly(missile.state_matrix(Z, M)), [1.0, Z, M], atol=1e-12)
    sys = missile.state_space(1.0, 10.0)
    np.testing.assert_allclose(sys.C, [[-1, 0], [0, 1]])
    assert missile.contains(2.0, 50.0) and not missile.contains(5.0, 50.0)
    with pytest.raises(ConfigError, match="inverted"):
        MissileModel(z_alpha_bounds=(4.0, 0.5))
