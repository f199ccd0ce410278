// Rigid transforms.
#include "flapfsi/core/transform.hpp"

#include "flapfsi/core/error.hpp"

#include <cmath>

namespace flapfsi {

RigidTransform::RigidTransform(const Mat3& R_AB, const Vec3& p_AB) : R_(R_AB), p_(p_AB) {
  const double orth_err = (R_AB.transpose() * R_AB - Mat3::Identity()).cwiseAbs().maxCoeff();
  FLAPFSI_CHECK(orth_err < 1e-9 && R_AB.determinant() > 0.0, ConfigError,
                "RigidTransform needs a proper rotation matrix (R^T R = I within 1e-9, det = +1); "
                "got |R^T R - I|max = {:.3e}, det = {:.6f}; re-orthonormalise with "
                "flapfsi::orthonormalize()",
                orth_err, R_AB.determinant());
  FLAPFSI_CHECK(p_AB.allFinite(), ConfigError,
                "RigidTransform translation must be finite; got ({}, {}, {})", p_AB.x(), p_AB.y(),
                p_AB.z());
}

Eigen::Matrix4d RigidTransform::matrix() const {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topLeftCorner<3, 3>() = R_;
  T.topRightCorner<3, 1>() = p_;
  return T;
}

}  // namespace flapfsi
