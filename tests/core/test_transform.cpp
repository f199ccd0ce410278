// Rigid transforms: composition, inverse, input checks.
#include "catch.hpp"

#include "flapfsi/core/error.hpp"
#include "flapfsi/core/rotation.hpp"
#include "flapfsi/core/transform.hpp"

using namespace flapfsi;

TEST_CASE("composition and inverse of rigid transforms") {
  const RigidTransform X_AB(rotation_from_euler({0.3, -0.4, 1.2}), Vec3(1.0, -2.0, 0.5));
  const RigidTransform X_BC(rotation_from_euler({-0.7, 0.1, 0.2}), Vec3(0.1, 0.2, -0.3));
  const Vec3 p_C(0.4, -0.6, 0.9);
  const RigidTransform X_AC = X_AB * X_BC;
  REQUIRE((X_AC.transform_point(p_C) - X_AB.transform_point(X_BC.transform_point(p_C))).norm() <
          1e-14);
  const RigidTransform I = X_AB * X_AB.inverse();
  REQUIRE((I.rotation() - Mat3::Identity()).norm() < 1e-14);
  REQUIRE(I.translation().norm() < 1e-14);
  REQUIRE((X_AB.transform_vector(Vec3::UnitX()) - X_AB.rotation().col(0)).norm() < 1e-15);
  REQUIRE((X_AB.matrix() * Eigen::Vector4d(p_C.x(), p_C.y(), p_C.z(), 1.0)).head<3>().isApprox(
      X_AB.transform_point(p_C), 1e-14));
}

TEST_CASE("a transform rejects a matrix that is not a rotation") {
  Mat3 reflect = Mat3::Identity();
  reflect(2, 2) = -1.0;
  REQUIRE_THROWS_AS(RigidTransform(reflect, Vec3::Zero()), ConfigError);
  REQUIRE_THROWS_AS(RigidTransform(2.0 * Mat3::Identity(), Vec3::Zero()), ConfigError);
  REQUIRE_THROWS_WITH(RigidTransform(2.0 * Mat3::Identity(), Vec3::Zero()),
                      flapfsi_test::contains("orthonormalize"));
}
