// Rotations and the Euler-angle rate matrix K(Θ) of paper eq. (3b).
#include "flapfsi/core/rotation.hpp"

#include "flapfsi/core/error.hpp"
#include "flapfsi/core/units.hpp"

#include <Eigen/SVD>

#include <algorithm>
#include <cmath>

namespace flapfsi {

Mat3 rot_x(double a) {
  const double c = std::cos(a), s = std::sin(a);
  Mat3 R;
  R << 1, 0, 0, 0, c, -s, 0, s, c;
  return R;
}

Mat3 rot_y(double a) {
  const double c = std::cos(a), s = std::sin(a);
  Mat3 R;
  R << c, 0, s, 0, 1, 0, -s, 0, c;
  return R;
}

Mat3 rot_z(double a) {
  const double c = std::cos(a), s = std::sin(a);
  Mat3 R;
  R << c, -s, 0, s, c, 0, 0, 0, 1;
  return R;
}

Mat3 rotation_from_euler(const EulerAngles& t) {
  return rot_z(t.yaw) * rot_y(t.pitch) * rot_x(t.roll);
}

EulerAngles euler_from_rotation(const Mat3& R) {
  EulerAngles t;
  // asin's argument can leave [-1, 1] by round-off only.
  const double s_pitch = std::clamp(-R(2, 0), -1.0, 1.0);
  t.pitch = std::asin(s_pitch);
  const double c_pitch = std::sqrt(R(2, 1) * R(2, 1) + R(2, 2) * R(2, 2));
  if (c_pitch < 1e-12) {
    t.roll = 0.0;
    t.yaw = std::atan2(-R(0, 1), R(1, 1));
  } else {
    t.roll = std::atan2(R(2, 1), R(2, 2));
    t.yaw = std::atan2(R(1, 0), R(0, 0));
  }
  return t;
}

bool euler_rates_singular(const EulerAngles& t, double tol) {
  return std::abs(std::cos(t.pitch)) < tol;
}

Mat3 euler_rate_matrix(const EulerAngles& t, double tol) {
  const double c_pitch = std::cos(t.pitch);
  FLAPFSI_CHECK(std::abs(c_pitch) >= tol, NumericalError,
                "Euler-angle rate matrix K(Θ) is singular at pitch = {:.6f} deg (|cos pitch| = "
                "{:.3e} < {:.1e}, gimbal lock at ±90 deg); integrate the orientation as a "
                "quaternion or rotation matrix instead of Euler angles",
                rad_to_deg(t.pitch), std::abs(c_pitch), tol);
  const double sr = std::sin(t.roll), cr = std::cos(t.roll);
  const double tp = std::tan(t.pitch);
  Mat3 K;
  K << 1.0, sr * tp, cr * tp,  //
      0.0, cr, -sr,            //
      0.0, sr / c_pitch, cr / c_pitch;
  return K;
}

Mat3 euler_rate_matrix_inverse(const EulerAngles& t) {
  const double sr = std::sin(t.roll), cr = std::cos(t.roll);
  const double sp = std::sin(t.pitch), cp = std::cos(t.pitch);
  Mat3 Kinv;
  Kinv << 1.0, 0.0, -sp,  //
      0.0, cr, sr * cp,   //
      0.0, -sr, cr * cp;
  return Kinv;
}

Quat quaternion_from_euler(const EulerAngles& t) {
  Quat q = Quat(Eigen::AngleAxisd(t.yaw, Vec3::UnitZ())) *
           Quat(Eigen::AngleAxisd(t.pitch, Vec3::UnitY())) *
           Quat(Eigen::AngleAxisd(t.roll, Vec3::UnitX()));
  q.normalize();
  return q;
}

EulerAngles euler_from_quaternion(const Quat& q) {
  return euler_from_rotation(q.normalized().toRotationMatrix());
}

Mat3 so3_exp(const Vec3& v) {
  const double angle = v.norm();
  const Mat3 S = skew(v);
  if (angle < 1e-8) {
    // Taylor series to second order; error O(angle^3) is below round-off here.
    return Mat3::Identity() + S + 0.5 * S * S;
  }
  return Mat3::Identity() + (std::sin(angle) / angle) * S +
         ((1.0 - std::cos(angle)) / (angle * angle)) * S * S;
}

Vec3 so3_log(const Mat3& R) {
  // atan2 of (sin, cos) is well conditioned at every angle, unlike acos near pi.
  const Vec3 w = vee(R);  // sin(angle) * axis
  const double s = w.norm();
  const double c = 0.5 * (R.trace() - 1.0);
  const double angle = std::atan2(s, c);
  if (angle < 1e-8) {
    return w;  // angle/sin(angle) = 1 + O(angle^2), below round-off here
  }
  if (pi - angle < 1e-3) {
    // Near pi w vanishes; the symmetric part cos I + (1 - cos) a a^T gives a.
    const Mat3 aat = (0.5 * (R + R.transpose()) - c * Mat3::Identity()) / (1.0 - c);
    Index k = 0;
    aat.diagonal().maxCoeff(&k);
    Vec3 axis = aat.col(k) / std::sqrt(aat(k, k));
    axis.normalize();
    if (w.dot(axis) < 0.0) axis = -axis;
    return angle * axis;
  }
  return (angle / s) * w;
}

Quat integrate_quaternion(const Quat& q_WB, const Vec3& w_WB_B, double dt) {
  const Vec3 rv = w_WB_B * dt;
  const double angle = rv.norm();
  Quat dq = Quat::Identity();
  if (angle > 0.0) {
    dq = Quat(Eigen::AngleAxisd(angle, rv / angle));
  }
  Quat q = q_WB * dq;
  q.normalize();
  return q;
}

Mat3 orthonormalize(const Mat3& R) {
  Eigen::JacobiSVD<Mat3> svd(R, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Mat3 Q = svd.matrixU() * svd.matrixV().transpose();
  if (Q.determinant() < 0.0) {
    Mat3 U = svd.matrixU();
    U.col(2) *= -1.0;
    Q = U * svd.matrixV().transpose();
  }
  return Q;
}

}  // namespace flapfsi
