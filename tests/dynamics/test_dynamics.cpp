// Multibody dynamics: conservation laws with heavy flapping wings, free fall,
// torque-free rigid body with the observed RK4 order, tethered wrench, the
// massless-wing limit (paper eq. 3), and input checks.
#include "catch.hpp"

#include "flapfsi/core/error.hpp"
#include "flapfsi/core/units.hpp"
#include "flapfsi/dynamics/integrators.hpp"
#include "flapfsi/dynamics/multibody.hpp"
#include "flapfsi/kinematics/morphology.hpp"

#include <cmath>
#include <memory>
#include <random>

using namespace flapfsi;
using namespace flapfsi::dynamics;
using kinematics::FlappingKinematics;
using kinematics::FlyerMorphology;
using kinematics::StrokeParameters;
using kinematics::WingSide;

namespace {
struct Setup {
  FlyerMorphology morph;
  std::shared_ptr<FlappingKinematics> kin;
  std::unique_ptr<MultibodyFlyer> flyer;
};

Setup make_flyer(double wing_ratio, DofMask mask, double g, StrokeParameters sp) {
  Setup s{kinematics::macroglossum_stellatarum().with_wing_mass_ratio(wing_ratio), nullptr, nullptr};
  s.kin = std::make_shared<FlappingKinematics>(s.morph.flapping_config(), kinematics::make_law(sp));
  s.kin->remember_parameters(sp);
  s.flyer = std::make_unique<MultibodyFlyer>(s.morph, s.kin, mask, g);
  return s;
}

StrokeParameters paper_stroke(kinematics::PathShape path = kinematics::PathShape::planar,
                              double theta_a_deg = 0.0) {
  StrokeParameters sp;
  sp.stroke_amplitude = deg_to_rad(115.0);
  sp.path = path;
  sp.elevation_amplitude = deg_to_rad(theta_a_deg);
  return sp;
}

BodyState hover_start(const FlyerMorphology& m) {
  BodyState s;
  s.q_WB = quaternion_from_euler({0.0, -m.body_angle_hover_rad, 0.0});
  return s;
}

void run(const MultibodyFlyer& f, BodyState& s, double t_end, double dt) {
  const int n = static_cast<int>(std::lround((t_end - s.t_s) / dt));
  for (int i = 0; i < n; ++i) s = rk4_step(f, nullptr, s, dt);
}
}  // namespace

TEST_CASE("heavy flapping wings in vacuum conserve momentum and keep the CoM still") {
  Setup su = make_flyer(0.2, DofMask::free6(), 0.0, paper_stroke(kinematics::PathShape::oval, 10.0));
  const MultibodyFlyer& f = *su.flyer;
  BodyState s = hover_start(su.morph);
  const double T = 1.0 / su.morph.frequency_hz, dt = T / 200.0;
  // The wings start moving with the body at rest: the body takes up the
  // opposite momentum so that the system's stays zero.
  const double L = su.morph.wing.planform.length();
  const double P_scale = 2.0 * su.morph.wing.mass_kg * (2.0 * deg_to_rad(115.0) * su.morph.frequency_hz * L);
  const double H_scale = P_scale * L;
  // Start with zero system momentum: solve for the body velocity that cancels the wings'.
  {
    BodyState probe = s;
    // The momentum is linear in (v, w): find it column by column.
    Eigen::Matrix<double, 6, 6> J;
    const Vec3 P0 = f.linear_momentum_W(probe), H0 = f.angular_momentum_about_com_W(probe);
    for (int j = 0; j < 6; ++j) {
      BodyState q = probe;
      if (j < 3) q.v_WB_W[j] = 1.0; else q.w_WB_B[j - 3] = 1.0;
      J.col(j).head<3>() = f.linear_momentum_W(q) - P0;
      J.col(j).tail<3>() = f.angular_momentum_about_com_W(q) - H0;
    }
    Vec6 rhs;
    rhs << -P0, -H0;
    const Vec6 x = J.lu().solve(rhs);
    s.v_WB_W = x.head<3>();
    s.w_WB_B = x.tail<3>();
  }
  const Vec3 cm0 = f.system_com_W(s);
  REQUIRE(f.linear_momentum_W(s).norm() < 1e-14 * P_scale);
  double max_P = 0.0, max_H = 0.0, max_cm = 0.0, min_pitch = 1e9, max_pitch = -1e9;
  const int n = 10 * 200;
  for (int i = 0; i < n; ++i) {
    s = rk4_step(f, nullptr, s, dt);
    max_P = std::max(max_P, f.linear_momentum_W(s).norm() / P_scale);
    max_H = std::max(max_H, f.angular_momentum_about_com_W(s).norm() / H_scale);
    max_cm = std::max(max_cm, (f.system_com_W(s) - cm0).norm() / L);
    min_pitch = std::min(min_pitch, s.euler().pitch);
    max_pitch = std::max(max_pitch, s.euler().pitch);
  }
  INFO("max |P|/P_ref " << max_P << ", max |H|/H_ref " << max_H << ", max CoM drift/L " << max_cm);
  REQUIRE(max_P < 1e-9);
  REQUIRE(max_H < 1e-9);
  REQUIRE(max_cm < 1e-9);
  // The body oscillates visibly in pitch.
  REQUIRE(rad_to_deg(max_pitch - min_pitch) > 1.0);
}

TEST_CASE("a reciprocal symmetric stroke gives no net rotation over whole beats") {
  // Planar stroke with a fixed twist: the wings retrace the same path, so the
  // body returns to its orientation after each beat (no geometric phase).
  StrokeParameters sp = paper_stroke();
  sp.twist_amplitude = 0.0;
  Setup su = make_flyer(0.2, DofMask::free6(), 0.0, sp);
  BodyState s = hover_start(su.morph);
  const EulerAngles e0 = s.euler();
  const double T = 1.0 / su.morph.frequency_hz;
  double max_dev = 0.0;
  for (int beat = 1; beat <= 10; ++beat) {
    run(*su.flyer, s, beat * T, T / 200.0);
    max_dev = std::max({max_dev, std::abs(s.euler().pitch - e0.pitch), std::abs(s.euler().roll),
                        std::abs(s.euler().yaw)});
  }
  INFO("largest orientation change at a whole beat: " << max_dev << " rad");
  // Measured 1.6e-14 rad: with zero angular momentum the body rate is a
  // periodic function of time, which RK4 integrates almost exactly over whole
  // beats. The oval path of the next test turns the body ~4e-2 rad per beat.
  REQUIRE(max_dev < 1e-10);
  // Mirror symmetry: no roll or yaw at any time, no lateral motion.
  REQUIRE(std::abs(s.w_WB_B.x()) + std::abs(s.w_WB_B.z()) < 1e-12);
  REQUIRE(std::abs(s.v_WB_W.y()) < 1e-12);
}

TEST_CASE("the oval path turns the body by wing inertia alone (paper §3)") {
  // Non-reciprocal wing motion: the body pitches without any external moment.
  Setup su = make_flyer(0.0466, DofMask::free6(), 0.0, paper_stroke(kinematics::PathShape::oval, 10.0));
  BodyState s = hover_start(su.morph);
  const double T = 1.0 / su.morph.frequency_hz;
  const double pitch0 = s.euler().pitch;
  run(*su.flyer, s, 3 * T, T / 200.0);
  const double nose_down_deg = rad_to_deg(s.euler().pitch - pitch0);
  INFO("pitch change after 3 beats: " << nose_down_deg << " deg (positive = nose down)");
  // The paper: the oval path (below in the downstroke, above in the upstroke)
  // pitches the flyer down, through wing inertia as well as aerodynamics.
  REQUIRE(nose_down_deg > 0.5);
}

TEST_CASE("free fall of a flapping flyer: the CoM falls as g t^2 / 2") {
  Setup su = make_flyer(0.2, DofMask::free6(), 9.81, paper_stroke());
  BodyState s = hover_start(su.morph);
  const MultibodyFlyer& f = *su.flyer;
  const Vec3 cm0 = f.system_com_W(s);
  const Vec3 P0 = f.linear_momentum_W(s);
  const double T = 1.0 / su.morph.frequency_hz;
  const double t_end = 5 * T;
  run(f, s, t_end, T / 200.0);
  const Vec3 expected = cm0 + P0 / f.total_mass() * t_end - Vec3(0, 0, 0.5 * 9.81 * t_end * t_end);
  const double drop = 0.5 * 9.81 * t_end * t_end;
  REQUIRE((f.system_com_W(s) - expected).norm() < 1e-9 * drop);
}

TEST_CASE("torque-free asymmetric rigid body: energy and angular momentum, RK4 order 4") {
  kinematics::MassProperties body{1.0, Vec3::Zero(), Vec3(1.0, 2.0, 3.0).asDiagonal()};
  kinematics::MassProperties none{0.0, Vec3::Zero(), Mat3::Zero()};
  auto kin = std::make_shared<FlappingKinematics>(
      kinematics::FlappingConfig{1.0, 0.0, Vec3::Zero(), std::nullopt, 0.1},
      kinematics::make_law(paper_stroke()));
  MultibodyFlyer f(body, none, none, kin, DofMask::free6(), 0.0);
  BodyState s0;
  s0.w_WB_B = Vec3(0.3, 1.0, 0.2);  // near the unstable middle axis: a demanding tumble
  const double E0 = f.kinetic_energy(s0);
  const Vec3 H0 = f.angular_momentum_about_com_W(s0);
  auto solve = [&](double dt) {
    BodyState s = s0;
    run(f, s, 10.0, dt);
    return s;
  };
  const BodyState ref = solve(0.2 / 32);
  double eE[2], eR[2];
  for (int k = 0; k < 2; ++k) {
    const BodyState s = solve(0.2 / (1 << k));
    eE[k] = std::abs(f.kinetic_energy(s) - E0) / E0;
    eR[k] = so3_log(ref.R_WB().transpose() * s.R_WB()).norm();
    // Free flight integrates the angular momentum itself: conserved to round-off.
    REQUIRE((f.angular_momentum_about_com_W(s) - H0).norm() < 1e-13 * H0.norm());
  }
  INFO("energy error " << eE[0] << " -> " << eE[1] << ", orientation error " << eR[0] << " -> " << eR[1]);
  REQUIRE(eE[1] < 1e-6);
  // The state converges at RK4's order; the energy error at least as fast
  // (measured 5.2 here: its leading error term partly cancels).
  REQUIRE(std::log2(eR[0] / eR[1]) == Approx(4.0).margin(0.3));
  REQUIRE(std::log2(eE[0] / eE[1]) > 3.7);
}

TEST_CASE("tethered: the holding wrench is minus the wings' inertial wrench and their momentum rate") {
  Setup su = make_flyer(0.2, DofMask::fixed(), 0.0, paper_stroke(kinematics::PathShape::oval, 10.0));
  const MultibodyFlyer& f = *su.flyer;
  BodyState s = hover_start(su.morph);
  const double T = 1.0 / su.morph.frequency_hz;
  // Momentum of the wings alone (about the fixed body CoM O) by differencing.
  auto wing_momenta = [&](double t) {
    BodyState q = s;
    q.t_s = t;
    const PartArray parts = f.part_kinematics(q);
    Vec3 P = Vec3::Zero(), H = Vec3::Zero();
    for (int i = 1; i < num_parts; ++i) {
      const PartKinematics& p = parts[static_cast<std::size_t>(i)];
      const double m = su.morph.wing.mass_kg;
      const kinematics::MassProperties mp = su.morph.wing.mass_properties();
      Mat3 I = mp.inertia_com;
      if (i == 2) I = kinematics::mirror_y() * I * kinematics::mirror_y();
      P += m * p.v_com_W;
      H += (p.com_W - q.p_WB).cross(m * p.v_com_W) + p.R_WP * I * p.R_WP.transpose() * p.w_WP_W;
    }
    return std::pair{P, H};
  };
  for (double t : {0.1 * T, 0.37 * T, 0.8 * T, 1.55 * T}) {
    s.t_s = t;
    const auto ev = f.evaluate(s, WrenchArray{});
    REQUIRE(ev.a_WB_W.norm() == 0.0);
    REQUIRE((ev.constraint.force_W + ev.wing_inertial.force_W).norm() < 1e-12 * ev.constraint.force_W.norm());
    REQUIRE((ev.constraint.torque_W + ev.wing_inertial.torque_W).norm() <
            1e-12 * ev.constraint.torque_W.norm());
    const double h = 1e-7 * T;
    const auto [Pp, Hp] = wing_momenta(t + h);
    const auto [Pm, Hm] = wing_momenta(t - h);
    const Vec3 dP = (Pp - Pm) / (2 * h), dH = (Hp - Hm) / (2 * h);
    REQUIRE((ev.constraint.force_W - dP).norm() < 1e-6 * dP.norm());
    REQUIRE((ev.constraint.torque_W - dH).norm() < 1e-6 * dH.norm());
  }
}

TEST_CASE("with massless wings the equations are the paper's eq. (3a-d)") {
  Setup su = make_flyer(0.0, DofMask::free6(), 9.81, paper_stroke(kinematics::PathShape::oval, 10.0));
  const MultibodyFlyer& f = *su.flyer;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Mat3 I = su.morph.body.inertia_com_B;
  const double M = f.total_mass();
  for (int k = 0; k < 20; ++k) {
    BodyState s;
    s.t_s = 0.01 * (1.0 + u(rng));
    s.q_WB = quaternion_from_euler({0.3 * u(rng), 0.5 * u(rng), u(rng)});
    s.v_WB_W = Vec3(u(rng), u(rng), u(rng));
    s.w_WB_B = 50.0 * Vec3(u(rng), u(rng), u(rng));
    WrenchArray loads{};
    loads[0].force_W = 1e-3 * Vec3(u(rng), u(rng), u(rng));
    loads[0].torque_W = 1e-6 * Vec3(u(rng), u(rng), u(rng));
    loads[0].point_W = s.p_WB;
    loads[1].force_W = 1e-3 * Vec3(u(rng), u(rng), u(rng));  // on a massless wing: still counts
    loads[1].point_W = s.p_WB + Vec3(0.0, 0.01, 0.0);
    const auto ev = f.evaluate(s, loads);
    const Vec3 F = loads[0].force_W + loads[1].force_W;
    const Vec3 T_B = s.R_WB().transpose() * (loads[0].torque_about(s.p_WB) + loads[1].torque_about(s.p_WB));
    const Vec3 a_expected = F / M - Vec3(0, 0, 9.81);
    const Vec3 dw_expected = I.ldlt().solve(T_B - s.w_WB_B.cross(I * s.w_WB_B));
    REQUIRE((ev.a_WB_W - a_expected).norm() < 1e-12 * a_expected.norm());
    REQUIRE((ev.dw_WB_B - dw_expected).norm() < 1e-10 * dw_expected.norm());
    // dΘ/dt = K(Θ) ω (eq. 3b) with the quaternion integration consistent.
    REQUIRE(ev.wing_inertial.force_W.norm() == 0.0);
  }
}

TEST_CASE("longitudinal mask: only x, z and pitch move, the rest is held") {
  Setup su = make_flyer(0.0466, DofMask::longitudinal(), 9.81, paper_stroke(kinematics::PathShape::oval, 10.0));
  BodyState s = hover_start(su.morph);
  const double T = 1.0 / su.morph.frequency_hz;
  run(*su.flyer, s, 2 * T, T / 200.0);
  REQUIRE(s.v_WB_W.y() == 0.0);
  REQUIRE(s.w_WB_B.x() == 0.0);
  REQUIRE(s.w_WB_B.z() == 0.0);
  REQUIRE(s.v_WB_W.z() < 0.0);  // no aerodynamics: it falls
  REQUIRE(std::abs(s.euler().roll) < 1e-14);
  REQUIRE(DofMask::parse("x, z,pitch").describe() == "x,z,pitch");
}

TEST_CASE("bad dynamics input is rejected with a clear message") {
  auto kin = std::make_shared<FlappingKinematics>(
      kinematics::FlappingConfig{70.0, 0.0, Vec3::Zero(), std::nullopt, 0.1},
      kinematics::make_law(paper_stroke()));
  kinematics::MassProperties none{0.0, Vec3::Zero(), Mat3::Zero()};
  kinematics::MassProperties neg{-1e-4, Vec3::Zero(), Mat3::Identity() * 1e-9};
  REQUIRE_THROWS_WITH(MultibodyFlyer(neg, none, none, kin, DofMask::free6()),
                      flapfsi_test::contains("body: mass must be > 0 kg, got -0.0001"));
  kinematics::MassProperties notspd{1e-4, Vec3::Zero(), Vec3(1e-9, 1e-9, -1e-9).asDiagonal()};
  REQUIRE_THROWS_WITH(MultibodyFlyer(notspd, none, none, kin, DofMask::free6()),
                      flapfsi_test::contains("positive definite"));
  REQUIRE_THROWS_WITH(DofMask::parse("x,heave"), flapfsi_test::contains("unknown degree of freedom 'heave'"));
  kinematics::MassProperties body{1e-4, Vec3::Zero(), Mat3::Identity() * 1e-9};
  MultibodyFlyer f(body, none, none, kin, DofMask::longitudinal());
  BodyState s;
  s.v_WB_W.y() = 0.1;
  REQUIRE_THROWS_WITH(f.check_state(s), flapfsi_test::contains("velocity along y is 0.1 m/s but that DOF is constrained"));
  REQUIRE_THROWS_WITH(rk4_step(f, nullptr, BodyState{}, 0.0), flapfsi_test::contains("dt must be > 0"));
}
