// Wing kinematics: analytic derivatives against central differences (with the
// observed truncation order), smooth controller updates, presets, input checks.
#include "catch.hpp"

#include "flapfsi/core/error.hpp"
#include "flapfsi/core/rotation.hpp"
#include "flapfsi/core/units.hpp"
#include "flapfsi/kinematics/flapping.hpp"
#include "flapfsi/kinematics/fourier_series.hpp"
#include "flapfsi/kinematics/wing_kinematics.hpp"

#include <cmath>

using namespace flapfsi;
using namespace flapfsi::kinematics;

namespace {
FlappingKinematics make_kinematics(double response_beats = 0.1) {
  FlappingConfig c;
  c.frequency_hz = 70.0;
  c.stroke_plane_angle_rad = deg_to_rad(30.0);
  c.p_BH_left = Vec3(3e-3, 3e-3, 2e-3);
  c.response_time_beats = response_beats;
  return FlappingKinematics(c, paper_law(deg_to_rad(115.0), 0.05, 0.1, -0.2, 0.05, 0.03));
}

// Central-difference error of a derivative at step h and h/2; returns the
// observed order and requires the finer error below `tol`.
template <typename F, typename D>
double observed_order(F f, D exact, double t, double h, double tol) {
  const double e1 = ((f(t + h) - f(t - h)) / (2 * h) - exact(t)).norm();
  const double e2 = ((f(t + h / 2) - f(t - h / 2)) / h - exact(t)).norm();
  INFO("errors " << e1 << " -> " << e2);
  REQUIRE(e2 < tol);
  return std::log2(e1 / e2);
}
}  // namespace

TEST_CASE("Fourier series derivatives match central differences at second order") {
  const FourierSeries s(0.3, {0.5, -0.2, 0.1}, {0.1, 0.4, -0.05}, "test");
  for (double tau : {0.0, 0.13, 0.5, 0.77}) {
    auto v = [&](double t) { return Eigen::Matrix<double, 1, 1>(s.value(t)); };
    auto d1 = [&](double t) { return Eigen::Matrix<double, 1, 1>(s.evaluate(t).d1); };
    auto d2 = [&](double t) { return Eigen::Matrix<double, 1, 1>(s.evaluate(t).d2); };
    REQUIRE(observed_order(v, d1, tau, 1e-3, 1e-4) == Approx(2.0).margin(0.05));
    REQUIRE(observed_order(d1, d2, tau, 1e-3, 1e-3) == Approx(2.0).margin(0.05));
  }
  REQUIRE(s.value(0.25) == Approx(0.3 + 0.5 * 0.0 - 0.2 * -1.0 + 0.1 * 0.0 + 0.1 + 0.0 + 0.05).margin(1e-14));
}

TEST_CASE("wing angles, angular velocity and acceleration match finite differences") {
  FlappingKinematics k = make_kinematics();
  // Include a controller update so the transition terms are exercised too.
  StrokeParameters p;
  p.stroke_amplitude = deg_to_rad(100.0);
  p.elevation_amplitude = deg_to_rad(10.0);
  p.path = PathShape::oval;
  k.set_parameters(p, 0.004);
  k.set_frequency(75.0, 0.005);
  const double h = 1e-6;  // s; one beat is 14 ms
  for (WingSide side : {WingSide::left, WingSide::right}) {
    for (double t : {0.0052, 0.0071, 0.0123, 0.031}) {
      auto ang = [&](double s) { return k.angles(side, s).angles; };
      auto rate = [&](double s) { return k.angles(side, s).rates; };
      auto acc = [&](double s) { return k.angles(side, s).accels; };
      REQUIRE(observed_order(ang, rate, t, h, 1e-4) == Approx(2.0).margin(0.1));
      REQUIRE(observed_order(rate, acc, t, h, 1e-1) == Approx(2.0).margin(0.1));
      // Angular velocity from R^T dR/dt and its derivative.
      auto R = [&](double s) { return k.motion(side, s).R_BW; };
      const WingMotion m = k.motion(side, t);
      const Mat3 dR = (R(t + h) - R(t - h)) / (2 * h);
      const Vec3 w_fd = vee(dR * m.R_BW.transpose());
      REQUIRE((w_fd - m.w_BW_B).norm() < 1e-6 * m.w_BW_B.norm() + 1e-9);
      auto w = [&](double s) { return k.motion(side, s).w_BW_B; };
      auto dw = [&](double s) { return k.motion(side, s).dw_BW_B; };
      REQUIRE(observed_order(w, dw, t, h, 1e-5 * m.dw_BW_B.norm()) == Approx(2.0).margin(0.15));
      // Tip velocity relative to the body.
      const Vec3 tip_W(0.0, 20.2e-3, 0.0);
      auto tip = [&](double s) { return k.point_B(side, s, tip_W); };
      auto tip_v = [&](double s) { return k.point_velocity_B(side, s, tip_W); };
      REQUIRE(observed_order(tip, tip_v, t, h, 1e-6) == Approx(2.0).margin(0.1));
    }
  }
}

TEST_CASE("controller updates keep angles and rates continuous") {
  for (double response : {0.05, 0.1, 0.5}) {
    FlappingKinematics k = make_kinematics(response);
    const double t_up = 0.0101;
    const WingAngles before = k.angles(WingSide::left, t_up);
    StrokeParameters p;
    p.stroke_amplitude = deg_to_rad(140.0);
    p.stroke_mean = deg_to_rad(10.0);
    p.elevation_amplitude = deg_to_rad(15.0);
    p.path = PathShape::figure_eight;
    k.set_parameters(p, t_up);
    k.set_frequency(90.0, t_up);
    const WingAngles after = k.angles(WingSide::left, t_up);
    REQUIRE((after.angles - before.angles).norm() < 1e-12);
    REQUIRE((after.rates - before.rates).norm() < 1e-9 * before.rates.norm());
    // A second update in the middle of the first response: still continuous.
    const double t2 = t_up + 0.3 * response / 70.0;
    const WingAngles b2 = k.angles(WingSide::left, t2);
    p.stroke_amplitude = deg_to_rad(90.0);
    k.set_parameters(p, t2);
    const WingAngles a2 = k.angles(WingSide::left, t2);
    REQUIRE((a2.angles - b2.angles).norm() < 1e-12);
    REQUIRE((a2.rates - b2.rates).norm() < 1e-9 * b2.rates.norm());
    // Long after, the new law holds: frequency 90 Hz, the new stroke amplitude.
    const double t_late = t2 + 40.0 * response / 70.0 + 0.5;
    REQUIRE(k.frequency(t_late) == Approx(90.0).epsilon(1e-9));
    const double tau = k.phase(t_late);
    const WingAngles late = k.angles(WingSide::left, t_late);
    REQUIRE(late.angles[0] ==
            Approx(deg_to_rad(10.0) - 0.5 * deg_to_rad(90.0) * std::cos(two_pi * tau)).margin(1e-9));
  }
  FlappingKinematics k = make_kinematics();
  k.set_frequency(80.0, 0.01);
  REQUIRE_THROWS_WITH(k.angles(WingSide::left, 0.005), flapfsi_test::contains("before the last"));
  REQUIRE_THROWS_AS(k.set_frequency(80.0, 0.002), ConfigError);
}

TEST_CASE("presets follow the paper's conventions") {
  FlappingConfig c;
  c.frequency_hz = 1.0;  // t in s equals τ in beats
  c.stroke_plane_angle_rad = 0.0;
  StrokeParameters p;
  p.stroke_amplitude = deg_to_rad(115.0);
  p.elevation_amplitude = deg_to_rad(10.0);
  p.path = PathShape::oval;
  FlappingKinematics oval(c, make_law(p));
  const Vec3 tip(0.0, 1.0, 0.0);
  // Downstroke (first half-beat): tip sweeps forward and passes below the stroke plane (eq. 7).
  REQUIRE(oval.angles(WingSide::left, 0.25).rates[0] > 0.0);
  REQUIRE(oval.point_velocity_B(WingSide::left, 0.25, tip).x() > 0.0);
  REQUIRE(oval.point_B(WingSide::left, 0.25, tip).z() < -0.15);
  REQUIRE(oval.point_B(WingSide::left, 0.75, tip).z() > 0.15);
  // Mid-downstroke twist ψ = π/4 raises the leading edge (chord x_W has +z).
  const WingMotion mid = oval.motion(WingSide::left, 0.25);
  REQUIRE(mid.angles.angles[2] == Approx(pi / 4));
  REQUIRE((mid.R_BW * Vec3::UnitX()).z() > 0.6);
  // Right wing is the mirror image of the left.
  const Vec3 l = oval.point_B(WingSide::left, 0.37, tip), r = oval.point_B(WingSide::right, 0.37, -tip);
  REQUIRE((r - mirror_y() * l).norm() < 1e-14);
  // U-shaped: both stroke ends higher than mid-stroke; figure-eight: crosses mid-stroke.
  p.path = PathShape::u_shaped;
  FlappingKinematics u(c, make_law(p));
  REQUIRE(u.point_B(WingSide::left, 0.0, tip).z() > u.point_B(WingSide::left, 0.25, tip).z() + 0.2);
  REQUIRE(u.point_B(WingSide::left, 0.5, tip).z() > u.point_B(WingSide::left, 0.75, tip).z() + 0.2);
  p.path = PathShape::figure_eight;
  FlappingKinematics eight(c, make_law(p));
  REQUIRE(eight.point_B(WingSide::left, 0.25, tip).z() == Approx(0.0).margin(1e-12));
  REQUIRE(eight.point_B(WingSide::left, 0.125, tip).z() * eight.point_B(WingSide::left, 0.375, tip).z() < 0.0);
  // The paper's law is eq. (1): φ = −Φ/2 cos 2πt, ψ = π/2 − π/4 sin 2πt.
  const WingAngleLaw pl = paper_law(deg_to_rad(115.0), 0.0, 0.0, deg_to_rad(10.0), 0.0, 0.0);
  REQUIRE(pl.stroke.value(0.0) == Approx(-deg_to_rad(57.5)));
  REQUIRE(pl.twist.value(0.25) == Approx(pi / 4));
  REQUIRE(pl.elevation.value(0.25) == Approx(oval.angles(WingSide::left, 0.25).angles[1]));
}

TEST_CASE("bad kinematics input is rejected with the parameter named") {
  REQUIRE_THROWS_WITH(FourierSeries(0.0, {1.0, 2.0}, {1.0}, "left.elevation"),
                      flapfsi_test::contains("left.elevation: cosine coefficients (2 values) and "
                                             "sine coefficients (1 values)"));
  FlappingConfig c;
  c.frequency_hz = 0.0;
  REQUIRE_THROWS_WITH(FlappingKinematics(c, paper_law(1.0, 0, 0, 0, 0, 0)),
                      flapfsi_test::contains("frequency_hz must be > 0, got 0"));
  StrokeParameters p;
  p.stroke_amplitude = -0.1;
  REQUIRE_THROWS_WITH(make_law(p), flapfsi_test::contains("stroke_amplitude"));
  REQUIRE_THROWS_WITH(parse_path_shape("circle"), flapfsi_test::contains("oval"));
  REQUIRE(parse_path_shape("figure_eight") == PathShape::figure_eight);
}
