// Rotations: round trips, K(Θ) against finite differences of R(Θ(t)),
// singularity detection, SO(3) exp/log and quaternion integration.
#include "catch.hpp"

#include "flapfsi/core/error.hpp"
#include "flapfsi/core/rotation.hpp"
#include "flapfsi/core/units.hpp"

#include <cmath>
#include <random>

using namespace flapfsi;

namespace {
double max_abs(const Mat3& m) { return m.cwiseAbs().maxCoeff(); }

// A smooth, non-trivial orientation history and its exact time derivative.
EulerAngles theta_of_t(double t) {
  return {0.1 + 0.3 * std::sin(t), 0.4 * std::cos(1.3 * t), 0.2 * t + 0.5 * std::sin(0.7 * t)};
}
Vec3 theta_dot_of_t(double t) {
  return {0.3 * std::cos(t), -0.52 * std::sin(1.3 * t), 0.2 + 0.35 * std::cos(0.7 * t)};
}
// w_WB_B from R^T dR/dt with dR/dt by a central difference of step h.
Vec3 body_rate_fd(double t, double h) {
  const Mat3 R = rotation_from_euler(theta_of_t(t));
  const Mat3 dR = (rotation_from_euler(theta_of_t(t + h)) - rotation_from_euler(theta_of_t(t - h))) /
                  (2.0 * h);
  return vee(R.transpose() * dR);
}
}  // namespace

TEST_CASE("Euler angles round-trip through rotation matrices and quaternions") {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> ang(-3.1, 3.1), pitch(-1.55, 1.55);
  for (int i = 0; i < 1000; ++i) {
    const EulerAngles t{ang(rng), pitch(rng), ang(rng)};
    const Mat3 R = rotation_from_euler(t);
    REQUIRE(max_abs(R.transpose() * R - Mat3::Identity()) < 1e-14);
    REQUIRE(R.determinant() == Approx(1.0).margin(1e-14));
    const EulerAngles back = euler_from_rotation(R);
    REQUIRE(back.roll == Approx(t.roll).margin(1e-10));
    REQUIRE(back.pitch == Approx(t.pitch).margin(1e-10));
    REQUIRE(back.yaw == Approx(t.yaw).margin(1e-10));
    const Quat q = quaternion_from_euler(t);
    REQUIRE(max_abs(q.toRotationMatrix() - R) < 1e-14);
    const EulerAngles from_q = euler_from_quaternion(q);
    REQUIRE(max_abs(rotation_from_euler(from_q) - R) < 1e-12);
  }
}

TEST_CASE("the Euler sequence is yaw about z, pitch about y, roll about x") {
  const EulerAngles t{0.3, -0.2, 1.1};
  REQUIRE(max_abs(rotation_from_euler(t) - rot_z(1.1) * rot_y(-0.2) * rot_x(0.3)) < 1e-15);
  // Positive pitch about y (left) turns the body x axis (nose) downwards.
  const Vec3 nose_W = rotation_from_euler({0.0, deg_to_rad(10.0), 0.0}) * Vec3::UnitX();
  REQUIRE(nose_W.z() < 0.0);
}

TEST_CASE("euler_from_rotation at gimbal lock reproduces the rotation") {
  for (double p : {pi / 2, -pi / 2}) {
    const Mat3 R = rotation_from_euler({0.3, p, 0.5});
    const EulerAngles back = euler_from_rotation(R);
    REQUIRE(back.roll == 0.0);
    REQUIRE(max_abs(rotation_from_euler(back) - R) < 1e-9);
  }
}

TEST_CASE("K(Θ) maps body angular velocity to Euler-angle rates (finite differences)") {
  for (double t : {0.0, 0.7, 1.9, 3.3, 5.0}) {
    const EulerAngles th = theta_of_t(t);
    const Vec3 w_fd = body_rate_fd(t, 1e-5);
    const Vec3 theta_dot = theta_dot_of_t(t);
    // Central differences with h = 1e-5: truncation ~1e-10, round-off ~1e-11.
    REQUIRE((euler_rate_matrix(th) * w_fd - theta_dot).norm() < 1e-8);
    REQUIRE((euler_rate_matrix_inverse(th) * theta_dot - w_fd).norm() < 1e-8);
    REQUIRE(max_abs(euler_rate_matrix(th) * euler_rate_matrix_inverse(th) - Mat3::Identity()) <
            1e-14);
  }
}

TEST_CASE("the finite-difference check of K^-1(Θ) converges at second order") {
  const double t = 1.234;
  const Vec3 w_exact = euler_rate_matrix_inverse(theta_of_t(t)) * theta_dot_of_t(t);
  const double e1 = (body_rate_fd(t, 2e-2) - w_exact).norm();
  const double e2 = (body_rate_fd(t, 1e-2) - w_exact).norm();
  const double order = std::log2(e1 / e2);
  INFO("errors " << e1 << " " << e2 << ", observed order " << order);
  REQUIRE(order == Approx(2.0).margin(0.1));
}

TEST_CASE("K(Θ) singularity is detected with a clear error") {
  REQUIRE(euler_rates_singular({0.1, pi / 2, 0.2}));
  REQUIRE_FALSE(euler_rates_singular({0.1, pi / 2 - 1e-3, 0.2}));
  REQUIRE_NOTHROW(euler_rate_matrix({0.1, pi / 2 - 1e-3, 0.2}));
  try {
    euler_rate_matrix({0.1, pi / 2, 0.2});
    FAIL("expected NumericalError");
  } catch (const NumericalError& e) {
    REQUIRE_THAT(e.message(), flapfsi_test::contains("gimbal lock"));
    REQUIRE_THAT(e.message(), flapfsi_test::contains("pitch = 90.000000 deg"));
  }
  // K^-1 exists everywhere.
  REQUIRE(euler_rate_matrix_inverse({0.1, pi / 2, 0.2}).allFinite());
}

TEST_CASE("SO(3) exp and log are inverse, including small and near-pi angles") {
  std::mt19937 rng(7);
  std::normal_distribution<double> n(0.0, 1.0);
  for (double angle : {1e-12, 1e-7, 1e-3, 0.5, 2.0, 3.0, pi - 1e-7, pi}) {
    for (int k = 0; k < 20; ++k) {
      const Vec3 axis = Vec3(n(rng), n(rng), n(rng)).normalized();
      const Vec3 rv = angle * axis;
      const Mat3 R = so3_exp(rv);
      REQUIRE(max_abs(R.transpose() * R - Mat3::Identity()) < 1e-14);
      REQUIRE(max_abs(R - Mat3(Eigen::AngleAxisd(angle, axis))) < 1e-14);
      REQUIRE(max_abs(so3_exp(so3_log(R)) - R) < 1e-9);
    }
  }
}

TEST_CASE("quaternion integration is exact for a constant body rate") {
  const Quat q0 = quaternion_from_euler({0.2, -0.3, 0.4});
  const Vec3 w_B(0.3, -1.2, 0.7);
  Quat q = q0;
  const int n = 1000;
  const double dt = 1e-3;
  for (int i = 0; i < n; ++i) q = integrate_quaternion(q, w_B, dt);
  const Mat3 expected = q0.toRotationMatrix() * so3_exp(w_B * (n * dt));
  REQUIRE(max_abs(q.toRotationMatrix() - expected) < 1e-12);
  REQUIRE(q.norm() == Approx(1.0).margin(1e-15));
}

TEST_CASE("orthonormalize repairs a perturbed rotation") {
  Mat3 R = rotation_from_euler({0.5, 0.2, -1.0});
  R(0, 1) += 1e-6;
  R(2, 2) -= 2e-6;
  const Mat3 Q = orthonormalize(R);
  REQUIRE(max_abs(Q.transpose() * Q - Mat3::Identity()) < 1e-14);
  REQUIRE(Q.determinant() == Approx(1.0).margin(1e-14));
  REQUIRE(max_abs(Q - R) < 1e-5);
}
