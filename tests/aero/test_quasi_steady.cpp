// Quasi-steady aerodynamics: strip sum against the analytic revolving-wing
// integral, U² scaling, mirror symmetry, coefficients at every angle, body drag.
#include "catch.hpp"

#include "flapfsi/aero/quasi_steady.hpp"
#include "flapfsi/core/error.hpp"
#include "flapfsi/core/units.hpp"
#include "flapfsi/dynamics/multibody.hpp"

#include <cmath>
#include <memory>

using namespace flapfsi;
using namespace flapfsi::aero;
using dynamics::PartKinematics;

namespace {
kinematics::FlyerMorphology rectangle_flyer(double R, double c) {
  auto f = kinematics::macroglossum_stellatarum();
  f.wing.planform = kinematics::WingPlanform::rectangle(R, c, 0.25);
  return f;
}

// A wing revolving about world z at rate Omega, span along +y at this instant,
// chord tilted by alpha0 about the span.
PartKinematics revolving_wing(double Omega, double alpha0, double R) {
  PartKinematics w;
  const Vec3 ex(-std::cos(alpha0), 0.0, std::sin(alpha0)), ey(0.0, 1.0, 0.0);
  w.R_WP.col(0) = ex;
  w.R_WP.col(1) = ey;
  w.R_WP.col(2) = ex.cross(ey);
  w.p_WP = Vec3::Zero();
  w.com_W = Vec3(0.0, 0.5 * R, 0.0);
  w.w_WP_W = Vec3(0.0, 0.0, Omega);
  w.v_com_W = w.w_WP_W.cross(w.com_W);
  w.a_com_W = w.w_WP_W.cross(w.v_com_W);
  return w;
}
}  // namespace

TEST_CASE("revolving rectangular wing: strip sum equals the analytic integral") {
  const double R = 0.02, c = 0.006, Omega = 300.0, rho = 1.2;
  QuasiSteadyParams p;
  p.air_density_kgpm3 = rho;
  p.added_mass = false;
  p.rotational_force = true;  // zero here: no rotation about the span
  for (auto model : {CoefficientModel::dickinson1999, CoefficientModel::wang2004}) {
    p.coefficients = model;
    for (int strips : {1, 5, 20}) {
      p.strips_per_wing = strips;
      QuasiSteadyModel qs(rectangle_flyer(R, c), p);
      for (double alpha0_deg : {10.0, 35.0, 60.0, 85.0}) {
        const PartKinematics w = revolving_wing(Omega, deg_to_rad(alpha0_deg), R);
        const dynamics::Wrench f = qs.wing_wrench(kinematics::WingSide::left, w);
        // The model sees α = −α0 here (the normal z_W points down); U(r) = Ω r.
        const ForceCoefficients cf = force_coefficients(model, -deg_to_rad(alpha0_deg));
        const double q_int = 0.5 * rho * c * Omega * Omega * R * R * R / 3.0;
        const Vec3 expected = q_int * Vec3(cf.drag, 0.0, -cf.lift);
        INFO("strips " << strips << " alpha0 " << alpha0_deg);
        REQUIRE((f.force_W - expected).norm() < 1e-6 * expected.norm());
        // Forces scale with the speed squared.
        const dynamics::Wrench f2 =
            qs.wing_wrench(kinematics::WingSide::left, revolving_wing(2.0 * Omega, deg_to_rad(alpha0_deg), R));
        REQUIRE((f2.force_W - 4.0 * f.force_W).norm() < 1e-12 * f2.force_W.norm());
      }
    }
  }
}

TEST_CASE("force coefficients: the published fits, defined at every angle") {
  const auto d45 = force_coefficients(CoefficientModel::dickinson1999, deg_to_rad(45.0));
  REQUIRE(d45.lift == Approx(0.225 + 1.58 * std::sin(deg_to_rad(2.13 * 45 - 7.2))).epsilon(1e-14));
  REQUIRE(d45.drag == Approx(1.92 - 1.55 * std::cos(deg_to_rad(2.04 * 45 - 9.82))).epsilon(1e-14));
  const auto w30 = force_coefficients(CoefficientModel::wang2004, deg_to_rad(30.0));
  REQUIRE(w30.lift == Approx(1.2 * std::sin(deg_to_rad(60.0))));
  for (auto model : {CoefficientModel::dickinson1999, CoefficientModel::wang2004}) {
    for (double a = -180.0; a <= 180.0; a += 0.25) {
      const auto cf = force_coefficients(model, deg_to_rad(a));
      REQUIRE(std::isfinite(cf.lift));
      REQUIRE(cf.drag > 0.0);
      // Lift is odd in α and the drag even; both π-symmetric.
      const auto neg = force_coefficients(model, deg_to_rad(-a));
      REQUIRE(neg.lift == Approx(-cf.lift).margin(1e-12));
      REQUIRE(neg.drag == Approx(cf.drag).margin(1e-12));
    }
  }
  // Trailing edge first (α beyond 90°) mirrors leading edge first.
  const auto te = force_coefficients(CoefficientModel::dickinson1999, deg_to_rad(135.0));
  REQUIRE(te.lift == Approx(-d45.lift));
  REQUIRE(te.drag == Approx(d45.drag));
  REQUIRE_THROWS_WITH(parse_coefficient_model("dickinson"), flapfsi_test::contains("dickinson1999 or wang2004"));
}

TEST_CASE("mirrored kinematics give no lateral force and no roll or yaw moment") {
  auto morph = kinematics::macroglossum_stellatarum();
  kinematics::StrokeParameters sp = morph.hover_stroke;
  sp.path = kinematics::PathShape::oval;
  sp.elevation_amplitude = deg_to_rad(10.0);
  auto kin = std::make_shared<kinematics::FlappingKinematics>(morph.flapping_config(), kinematics::make_law(sp));
  dynamics::MultibodyFlyer flyer(morph, kin, dynamics::DofMask::longitudinal());
  QuasiSteadyModel qs(morph, {});
  dynamics::BodyState s;
  s.q_WB = quaternion_from_euler({0.0, -deg_to_rad(30.0), 0.0});
  s.v_WB_W = Vec3(1.5, 0.0, -0.2);
  s.w_WB_B = Vec3(0.0, 3.0, 0.0);
  double max_rel_y = 0.0, max_rel_roll_yaw = 0.0;
  for (int i = 0; i < 50; ++i) {
    s.t_s = i / 50.0 / morph.frequency_hz;
    const auto parts = flyer.part_kinematics(s);
    const auto w = qs.compute({s.t_s, &parts, false});
    Vec3 F = Vec3::Zero(), T = Vec3::Zero();
    double scale_F = 0.0, scale_T = 0.0;
    for (const auto& wi : w) {
      F += wi.force_W;
      T += wi.torque_about(s.p_WB);
      scale_F += wi.force_W.norm();
      scale_T += wi.torque_about(s.p_WB).norm();
    }
    const Vec3 T_B = s.R_WB().transpose() * T;
    max_rel_y = std::max(max_rel_y, std::abs(F.y()) / scale_F);
    max_rel_roll_yaw = std::max(max_rel_roll_yaw, (std::abs(T_B.x()) + std::abs(T_B.z())) / scale_T);
  }
  INFO("max |Fy|/|F| " << max_rel_y << ", max roll+yaw / |T| " << max_rel_roll_yaw);
  REQUIRE(max_rel_y < 1e-14);
  REQUIRE(max_rel_roll_yaw < 1e-14);
}

TEST_CASE("a wing at rest in still air feels no force; body drag on the projected area") {
  auto morph = kinematics::macroglossum_stellatarum();
  QuasiSteadyParams p;
  p.body_drag_coefficient = 0.8;
  QuasiSteadyModel qs(morph, p);
  dynamics::PartArray parts{};
  parts[1].R_WP = parts[2].R_WP = Mat3::Identity();
  parts[0].v_com_W = Vec3(-2.0, 0.0, 0.0);  // body moving backwards along its axis
  const auto w = qs.compute({0.0, &parts, false});
  REQUIRE(w[1].force_W.norm() == 0.0);
  REQUIRE(w[2].force_W.norm() == 0.0);
  const Vec3 ax = morph.body.semi_axes_m;
  REQUIRE(w[0].force_W.x() == Approx(0.5 * 1.225 * 0.8 * pi * ax.y() * ax.z() * 4.0).epsilon(1e-12));
  QuasiSteadyParams bad;
  bad.strips_per_wing = 0;
  REQUIRE_THROWS_WITH(QuasiSteadyModel(morph, bad), flapfsi_test::contains("aero.strips_per_wing must be in 1..10000, got 0"));
}
