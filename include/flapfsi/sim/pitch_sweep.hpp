// Pitching moment of a tethered flyer against forward speed at several
// stroke-plane ("wing-plane") angles: the prescribed-motion study behind the
// reference paper's Fig. 3 (examples/pitch_moment_sweep.cpp runs it).
//
// Definitions (frames as in docs/method.md):
// - The body is held at the flyer's nose-up hover body angle χ
//   (`body_angle_hover_rad`).
// - The plane angle γ is the stroke plane's inclination to the HORIZONTAL,
//   positive tilting forward (nose-down). Since R_WS = Ry(−χ) Ry(β), the
//   stroke-plane angle relative to the body is β = χ + γ; γ = 0 is the
//   preset's horizontal stroke plane.
// - Flight at forward speed v in still air is modelled as the tethered flyer
//   in a uniform wind −v along world x.
// - The pitch-up moment is −M_y about the body CoM (world y points left, so
//   a positive y moment turns the nose down).
#pragma once

#include <flapfsi/aero/quasi_steady.hpp>
#include <flapfsi/core/error.hpp>
#include <flapfsi/kinematics/morphology.hpp>
#include <flapfsi/sim/trim.hpp>

#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

namespace flapfsi::sim {

struct PitchSweepPoint {
  double plane_angle_rad = 0.0;  ///< stroke plane to the horizontal, forward tilt positive
  double speed_mps = 0.0;        ///< forward flight speed (wind −v along world x)
  double pitch_up_moment_Nm = 0.0;  ///< cycle mean, about the body CoM, nose up positive
  Vec3 force_W = Vec3::Zero();   ///< cycle-mean aerodynamic force, world axes
};

/// The flyer with its stroke plane tilted by `plane_angle_rad` from the
/// horizontal while the body stays at its hover body angle.
inline kinematics::FlyerMorphology with_plane_angle(const kinematics::FlyerMorphology& flyer,
                                                    double plane_angle_rad) {
  kinematics::FlyerMorphology f = flyer;
  f.stroke_plane_angle_rad = flyer.body_angle_hover_rad + plane_angle_rad;
  return f;
}

/// One tethered cycle mean: `stroke` at body angle `body_angle_hover_rad`,
/// plane angle γ, forward speed v. `aero_base` supplies everything but the wind.
inline PitchSweepPoint pitch_sweep_point(const kinematics::FlyerMorphology& flyer,
                                         const kinematics::StrokeParameters& stroke,
                                         double plane_angle_rad, double speed_mps,
                                         const aero::QuasiSteadyParams& aero_base,
                                         int samples_per_beat) {
  FLAPFSI_CHECK(std::isfinite(plane_angle_rad) && std::abs(plane_angle_rad) < 1.5707963267948966,
                ConfigError, "plane angle must be finite and within ±90 deg, got {} rad",
                plane_angle_rad);
  FLAPFSI_CHECK(std::isfinite(speed_mps) && speed_mps >= 0.0, ConfigError,
                "forward speed must be finite and >= 0 m/s, got {}", speed_mps);
  const kinematics::FlyerMorphology f = with_plane_angle(flyer, plane_angle_rad);
  aero::QuasiSteadyParams p = aero_base;
  p.wind_W = Vec3(-speed_mps, 0.0, 0.0);
  aero::QuasiSteadyModel model(f, p);
  const CycleMean m =
      tethered_cycle_mean(f, stroke, f.body_angle_hover_rad, model, samples_per_beat);
  PitchSweepPoint out;
  out.plane_angle_rad = plane_angle_rad;
  out.speed_mps = speed_mps;
  out.pitch_up_moment_Nm = -m.moment_y;
  out.force_W = m.force_W;
  return out;
}

/// Every (plane angle, speed) pair, plane angle outermost; the flyer's
/// `hover_stroke` (planar path) is flapped.
inline std::vector<PitchSweepPoint> pitch_moment_sweep(const kinematics::FlyerMorphology& flyer,
                                                       const std::vector<double>& plane_angles_rad,
                                                       const std::vector<double>& speeds_mps,
                                                       const aero::QuasiSteadyParams& aero_base = {},
                                                       int samples_per_beat = 200) {
  FLAPFSI_CHECK(!plane_angles_rad.empty() && !speeds_mps.empty(), ConfigError,
                "pitch moment sweep needs at least one plane angle and one speed, got {} and {}",
                plane_angles_rad.size(), speeds_mps.size());
  kinematics::StrokeParameters stroke = flyer.hover_stroke;
  stroke.path = kinematics::PathShape::planar;
  stroke.elevation_amplitude = 0.0;
  std::vector<PitchSweepPoint> out;
  out.reserve(plane_angles_rad.size() * speeds_mps.size());
  for (double gamma : plane_angles_rad) {
    for (double v : speeds_mps) {
      out.push_back(pitch_sweep_point(flyer, stroke, gamma, v, aero_base, samples_per_beat));
    }
  }
  return out;
}

/// Least-squares line y = intercept + slope x and its coefficient of
/// determination R² = 1 − SS_res / SS_tot (NaN when all y are equal).
struct LineFit {
  double slope = 0.0;
  double intercept = 0.0;
  double r_squared = 0.0;
};

inline LineFit fit_line(const std::vector<double>& x, const std::vector<double>& y) {
  FLAPFSI_CHECK(x.size() == y.size() && x.size() >= 2, DimensionError,
                "line fit needs two equally long series of >= 2 points, got {} and {}", x.size(),
                y.size());
  const double n = static_cast<double>(x.size());
  double mx = 0.0, my = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    mx += x[i] / n;
    my += y[i] / n;
  }
  double sxx = 0.0, sxy = 0.0, syy = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    sxx += (x[i] - mx) * (x[i] - mx);
    sxy += (x[i] - mx) * (y[i] - my);
    syy += (y[i] - my) * (y[i] - my);
  }
  FLAPFSI_CHECK(sxx > 0.0, NumericalError, "line fit needs at least two distinct x values");
  LineFit fit;
  fit.slope = sxy / sxx;
  fit.intercept = my - fit.slope * mx;
  double ss_res = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double r = y[i] - (fit.intercept + fit.slope * x[i]);
    ss_res += r * r;
  }
  fit.r_squared = syy > 0.0 ? 1.0 - ss_res / syy : std::numeric_limits<double>::quiet_NaN();
  return fit;
}

}  // namespace flapfsi::sim
