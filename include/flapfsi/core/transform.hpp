// Rigid transforms X_AB = (R_AB, p_AB): the pose of frame B in frame A.
// A point with coordinates p_B in B has coordinates p_A = R_AB p_B + p_AB in A.
#pragma once

#include "flapfsi/core/types.hpp"

namespace flapfsi {

class RigidTransform {
 public:
  /// Identity.
  RigidTransform() : R_(Mat3::Identity()), p_(Vec3::Zero()) {}
  /// From the rotation R_AB (must be orthonormal) and the origin of B in A.
  RigidTransform(const Mat3& R_AB, const Vec3& p_AB);

  static RigidTransform identity() { return {}; }

  const Mat3& rotation() const { return R_; }
  const Vec3& translation() const { return p_; }

  /// X_AC = X_AB * X_BC.
  RigidTransform operator*(const RigidTransform& X_BC) const {
    return RigidTransform(R_ * X_BC.R_, R_ * X_BC.p_ + p_, unchecked{});
  }
  /// X_BA.
  RigidTransform inverse() const {
    const Mat3 Rt = R_.transpose();
    return RigidTransform(Rt, -(Rt * p_), unchecked{});
  }
  /// p_A from p_B (a point: rotated and translated).
  Vec3 transform_point(const Vec3& p_B) const { return R_ * p_B + p_; }
  /// v_A from v_B (a free vector: rotated only).
  Vec3 transform_vector(const Vec3& v_B) const { return R_ * v_B; }

  /// 4x4 homogeneous matrix.
  Eigen::Matrix4d matrix() const;

 private:
  struct unchecked {};
  RigidTransform(const Mat3& R, const Vec3& p, unchecked) : R_(R), p_(p) {}

  Mat3 R_;
  Vec3 p_;
};

}  // namespace flapfsi
