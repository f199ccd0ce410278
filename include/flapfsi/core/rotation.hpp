// Rotations: elementary rotations, the body's Euler angles Θ (paper eq. 3b)
// with the rate matrix K(Θ), quaternions and the SO(3) exponential map.
//
// Frames: W is the world frame (x forward, y left, z up; gravity along -z),
// B the body frame. R_WB maps body coordinates to world coordinates.
// Body Euler angles are the aerospace z-y-x sequence:
//   R_WB = Rz(yaw) * Ry(pitch) * Rx(roll),
// i.e. yaw about world z, then pitch about the new y, then roll about body x.
// With y to the left, a positive `pitch` turns the nose DOWN; quantities that
// report a nose-up body angle say so in their name.
#pragma once

#include "flapfsi/core/types.hpp"

namespace flapfsi {

/// Rotation by `angle_rad` about the x, y or z axis (right-handed, active).
Mat3 rot_x(double angle_rad);
Mat3 rot_y(double angle_rad);
Mat3 rot_z(double angle_rad);

/// The body orientation vector Θ of the reference paper (radians).
struct EulerAngles {
  double roll = 0.0;   ///< about body x, rad
  double pitch = 0.0;  ///< about the intermediate y axis, rad (positive nose down)
  double yaw = 0.0;    ///< about world z, rad

  Vec3 as_vector() const { return {roll, pitch, yaw}; }
  static EulerAngles from_vector(const Vec3& v) { return {v.x(), v.y(), v.z()}; }
};

/// R_WB = Rz(yaw) Ry(pitch) Rx(roll).
Mat3 rotation_from_euler(const EulerAngles& theta_WB);

/// Inverse of rotation_from_euler with pitch in [-pi/2, pi/2], roll and yaw in
/// (-pi, pi]. At gimbal lock (|cos pitch| < 1e-12) roll is set to 0 and yaw
/// carries the whole rotation about the vertical.
EulerAngles euler_from_rotation(const Mat3& R_WB);

/// Default |cos(pitch)| below which K(Θ) is treated as singular.
inline constexpr double euler_singularity_tolerance = 1e-6;

/// K(Θ) of paper eq. (3b): dΘ/dt = K(Θ) * w_WB_B, with w_WB_B the body's
/// angular velocity in W expressed in B. Throws NumericalError at the
/// gimbal-lock singularity |cos(pitch)| < tol (pitch = ±90°), naming the angle.
Mat3 euler_rate_matrix(const EulerAngles& theta_WB, double tol = euler_singularity_tolerance);

/// K(Θ)^-1: w_WB_B = K^-1(Θ) * dΘ/dt. Defined for every Θ.
Mat3 euler_rate_matrix_inverse(const EulerAngles& theta_WB);

/// True when |cos(pitch)| < tol, i.e. K(Θ) does not exist.
bool euler_rates_singular(const EulerAngles& theta_WB, double tol = euler_singularity_tolerance);

/// Unit quaternion of rotation_from_euler(theta_WB).
Quat quaternion_from_euler(const EulerAngles& theta_WB);
EulerAngles euler_from_quaternion(const Quat& q_WB);

/// exp: rotation vector (axis * angle, rad) -> rotation matrix (Rodrigues).
Mat3 so3_exp(const Vec3& rotation_vector);
/// log: rotation matrix -> rotation vector with angle in [0, pi].
Vec3 so3_log(const Mat3& R);

/// Advances q_WB by a constant body angular velocity w_WB_B over dt:
/// q(t+dt) = q(t) * exp(w dt / 2). Exact for constant w; the result is unit.
Quat integrate_quaternion(const Quat& q_WB, const Vec3& w_WB_B, double dt);

/// Re-orthonormalises a nearly orthogonal matrix (polar decomposition via SVD).
Mat3 orthonormalize(const Mat3& R);

}  // namespace flapfsi
