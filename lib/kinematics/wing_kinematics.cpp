// Wing angle laws, presets of the reference paper and exact wing rotations.
#include "flapfsi/kinematics/wing_kinematics.hpp"

#include "flapfsi/core/error.hpp"
#include "flapfsi/core/rotation.hpp"
#include "flapfsi/core/units.hpp"

#include <cmath>

namespace flapfsi::kinematics {

std::string_view to_string(WingSide side) { return side == WingSide::left ? "left" : "right"; }

std::string_view to_string(PathShape shape) {
  switch (shape) {
    case PathShape::planar: return "planar";
    case PathShape::oval: return "oval";
    case PathShape::u_shaped: return "u_shaped";
    case PathShape::figure_eight: return "figure_eight";
  }
  return "?";
}

PathShape parse_path_shape(std::string_view name) {
  for (PathShape s : {PathShape::planar, PathShape::oval, PathShape::u_shaped,
                      PathShape::figure_eight}) {
    if (to_string(s) == name) return s;
  }
  FLAPFSI_THROW(ConfigError,
                "unknown tip-path shape '{}'; expected one of planar, oval, u_shaped, figure_eight",
                name);
}

WingAngleLaw paper_law(double Phi, double theta0, double theta_a1, double theta_b1,
                       double theta_a2, double theta_b2) {
  FLAPFSI_CHECK(std::isfinite(Phi) && Phi > 0.0 && Phi <= pi, ConfigError,
                "stroke amplitude Φ must be in (0, 180] deg, got {} deg", rad_to_deg(Phi));
  WingAngleLaw law;
  law.stroke = FourierSeries(0.0, {-0.5 * Phi}, {0.0}, "stroke");
  law.elevation = FourierSeries(theta0, {theta_a1, theta_a2}, {theta_b1, theta_b2}, "elevation");
  law.twist = FourierSeries(0.5 * pi, {0.0}, {-0.25 * pi}, "twist");
  return law;
}

WingAngleLaw make_law(const StrokeParameters& p) {
  FLAPFSI_CHECK(std::isfinite(p.stroke_amplitude) && p.stroke_amplitude > 0.0 &&
                    p.stroke_amplitude <= pi,
                ConfigError, "stroke_amplitude must be in (0, 180] deg, got {} deg",
                rad_to_deg(p.stroke_amplitude));
  for (auto [name, v] : {std::pair{"stroke_mean", p.stroke_mean},
                         std::pair{"elevation_mean", p.elevation_mean},
                         std::pair{"elevation_amplitude", p.elevation_amplitude},
                         std::pair{"twist_mean", p.twist_mean},
                         std::pair{"twist_amplitude", p.twist_amplitude}}) {
    FLAPFSI_CHECK(std::isfinite(v) && std::abs(v) <= pi, ConfigError,
                  "{} must be a finite angle within ±180 deg, got {} deg", name, rad_to_deg(v));
  }
  double a1 = 0.0, b1 = 0.0, a2 = 0.0, b2 = 0.0;
  switch (p.path) {
    case PathShape::planar: break;
    case PathShape::oval: b1 = p.elevation_amplitude; break;
    case PathShape::u_shaped: a2 = -p.elevation_amplitude; break;
    case PathShape::figure_eight: b2 = p.elevation_amplitude; break;
  }
  WingAngleLaw law;
  law.stroke = FourierSeries(p.stroke_mean, {-0.5 * p.stroke_amplitude}, {0.0}, "stroke");
  law.elevation = FourierSeries(p.elevation_mean, {a1, a2}, {b1, b2}, "elevation");
  law.twist = FourierSeries(p.twist_mean, {0.0}, {-p.twist_amplitude}, "twist");
  return law;
}

void left_wing_rotation(const WingAngles& a, Mat3& R_SW, Vec3& w_SW_S, Vec3& dw_SW_S) {
  // R = R1(q1) R2(q2) R3(q3) with signed unit axes u_k (in the frame after
  // k-1 rotations): ω = Σ R_{<k} u_k q̇_k, α = Σ R_{<k} u_k q̈_k + ω_{<k} × R_{<k} u_k q̇_k.
  const double phi = a.angles[0], theta = a.angles[1], psi = a.angles[2];
  const Mat3 R1 = rot_z(-phi);
  const Mat3 R12 = R1 * rot_x(-theta);
  R_SW = R12 * rot_y(-psi);
  const Vec3 u1 = -Vec3::UnitZ();
  const Vec3 u2 = R1 * (-Vec3::UnitX());
  const Vec3 u3 = R12 * (-Vec3::UnitY());
  const Vec3 w1 = u1 * a.rates[0];
  const Vec3 w2 = w1 + u2 * a.rates[1];
  w_SW_S = w2 + u3 * a.rates[2];
  dw_SW_S = u1 * a.accels[0] + u2 * a.accels[1] + u3 * a.accels[2] + w1.cross(u2 * a.rates[1]) +
            w2.cross(u3 * a.rates[2]);
}

}  // namespace flapfsi::kinematics
