// Hover trim by Newton iteration on cycle averages of the tethered flyer.
#include "flapfsi/sim/trim.hpp"

#include "flapfsi/core/error.hpp"
#include "flapfsi/core/log.hpp"
#include "flapfsi/core/units.hpp"
#include "flapfsi/dynamics/integrators.hpp"
#include "flapfsi/dynamics/multibody.hpp"

#include <Eigen/LU>

#include <cmath>
#include <limits>

namespace flapfsi::sim {

double TrimResult::residual_norm() const {
  return std::sqrt(residual_fx * residual_fx + residual_fz * residual_fz + residual_my * residual_my);
}

CycleMean tethered_cycle_mean(const kinematics::FlyerMorphology& morph,
                              const kinematics::StrokeParameters& stroke, double body_angle,
                              aero::AeroModel& aero, int samples) {
  FLAPFSI_CHECK(samples >= 8, ConfigError, "trim samples_per_beat must be >= 8, got {}", samples);
  kinematics::FlappingConfig cfg = morph.flapping_config();
  cfg.response_time_beats = 0.0;
  auto kin = std::make_shared<kinematics::FlappingKinematics>(cfg, kinematics::make_law(stroke));
  dynamics::MultibodyFlyer flyer(morph, kin, dynamics::DofMask::fixed(), 0.0);
  dynamics::BodyState s;
  s.q_WB = quaternion_from_euler({0.0, -body_angle, 0.0});
  CycleMean m;
  const double T = 1.0 / morph.frequency_hz;
  for (int i = 0; i < samples; ++i) {
    // Midpoint samples of a periodic function: the mean converges spectrally.
    s.t_s = (i + 0.5) * T / samples;
    const dynamics::PartArray parts = flyer.part_kinematics(s);
    const dynamics::WrenchArray w = aero.compute({s.t_s, &parts, false});
    for (const auto& wi : w) {
      m.force_W += wi.force_W / samples;
      m.moment_y += wi.torque_about(s.p_WB).y() / samples;
    }
  }
  return m;
}

TrimResult trim_hover(const kinematics::FlyerMorphology& morph,
                      const kinematics::StrokeParameters& initial, double chi0,
                      aero::AeroModel& aero, double g, const TrimOptions& opt) {
  FLAPFSI_CHECK(g > 0.0, ConfigError, "hover trim needs gravity > 0 m/s², got {}", g);
  const double W = morph.total_mass() * g;
  const double L = morph.wing.planform.length();
  auto residual = [&](const Vec3& x) {
    kinematics::StrokeParameters sp = initial;
    sp.stroke_amplitude = x(0);
    sp.stroke_mean = x(1);
    const CycleMean m = tethered_cycle_mean(morph, sp, x(2), aero, opt.samples_per_beat);
    return Vec3(m.force_W.x() / W, m.force_W.z() / W - 1.0, m.moment_y / (W * L));
  };
  auto in_range = [&](const Vec3& x) {
    return x(0) > deg_to_rad(1.0) && x(0) <= opt.max_stroke_amplitude_rad &&
           std::abs(x(1)) < deg_to_rad(80.0) && std::abs(x(2)) < deg_to_rad(89.0);
  };
  Vec3 x(initial.stroke_amplitude, initial.stroke_mean, chi0);
  FLAPFSI_CHECK(in_range(x), ConfigError,
                "hover trim start is outside the search range: stroke amplitude {} deg (1..{}), "
                "stroke mean {} deg (|.| < 80), body angle {} deg (|.| < 89)",
                rad_to_deg(x(0)), rad_to_deg(opt.max_stroke_amplitude_rad), rad_to_deg(x(1)),
                rad_to_deg(x(2)));
  Vec3 r = residual(x);
  TrimResult out;
  for (int it = 0; it < opt.max_iterations && r.norm() > opt.tolerance; ++it) {
    Mat3 J;
    const double h = 1e-6;
    for (int j = 0; j < 3; ++j) {
      Vec3 xp = x, xm = x;
      xp(j) += h;
      xm(j) -= h;
      // One-sided at the upper bound of the stroke amplitude.
      if (j == 0 && xp(0) > opt.max_stroke_amplitude_rad) {
        J.col(j) = (r - residual(xm)) / h;
      } else {
        J.col(j) = (residual(xp) - residual(xm)) / (2.0 * h);
      }
    }
    const Eigen::FullPivLU<Mat3> lu(J);
    FLAPFSI_CHECK(lu.isInvertible(), NumericalError,
                  "hover trim: the residual does not depend on the trim parameters (singular "
                  "Jacobian) at stroke amplitude {} deg, stroke mean {} deg, body angle {} deg",
                  rad_to_deg(x(0)), rad_to_deg(x(1)), rad_to_deg(x(2)));
    const Vec3 dx = -lu.solve(r);
    // Backtracking: halve the step until the residual drops and x stays in range.
    double lambda = 1.0;
    Vec3 x_new = x + dx;
    Vec3 r_new = Vec3::Constant(std::numeric_limits<double>::infinity());
    for (int k = 0; k < 30; ++k) {
      x_new = x + lambda * dx;
      if (in_range(x_new)) {
        r_new = residual(x_new);
        if (r_new.norm() < r.norm()) break;
      }
      lambda *= 0.5;
    }
    FLAPFSI_CHECK(in_range(x_new) && r_new.norm() < r.norm(), NumericalError,
                  "hover trim failed after {} iterations: no parameters within range reduce the "
                  "residual (Fx/W = {:.3e}, Fz/W - 1 = {:.3e}, My/(W L) = {:.3e}) at stroke "
                  "amplitude {:.2f} deg, stroke mean {:.2f} deg, body angle {:.2f} deg; this flyer "
                  "cannot hover with these kinematics (e.g. too heavy for its wings at up to {} "
                  "deg stroke amplitude)",
                  it, r(0), r(1), r(2), rad_to_deg(x(0)), rad_to_deg(x(1)), rad_to_deg(x(2)),
                  rad_to_deg(opt.max_stroke_amplitude_rad));
    x = x_new;
    r = r_new;
    out.iterations = it + 1;
    log::debug("trim iteration {}: |residual| = {:.3e}", it + 1, r.norm());
  }
  FLAPFSI_CHECK(r.norm() <= opt.tolerance, NumericalError,
                "hover trim did not converge in {} iterations: |residual| = {:.3e} > tolerance {:.1e} "
                "(Fx/W = {:.3e}, Fz/W - 1 = {:.3e}, My/(W L) = {:.3e})",
                opt.max_iterations, r.norm(), opt.tolerance, r(0), r(1), r(2));
  out.stroke = initial;
  out.stroke.stroke_amplitude = x(0);
  out.stroke.stroke_mean = x(1);
  out.body_angle_rad = x(2);
  out.residual_fx = r(0);
  out.residual_fz = r(1);
  out.residual_my = r(2);
  return out;
}

TrimResult trim_hover_periodic(const kinematics::FlyerMorphology& morph, const TrimResult& start,
                               aero::AeroModel& aero, double g, const TrimOptions& opt) {
  FLAPFSI_CHECK(opt.steps_per_beat >= 20, ConfigError,
                "periodic trim needs steps_per_beat >= 20, got {}", opt.steps_per_beat);
  const double T = 1.0 / morph.frequency_hz;
  const double L = morph.wing.planform.length();
  const double U = 2.0 * start.stroke.stroke_amplitude * morph.frequency_hz * L;  // mean tip speed
  const double dt = T / opt.steps_per_beat;
  using Vec6 = Eigen::Matrix<double, 6, 1>;
  // x = (Φ, φ0, χ0, u0/U, w0/U, q0/f); residual scaled by L, U, 1 rad, f.
  auto residual = [&](const Vec6& x) {
    kinematics::StrokeParameters sp = start.stroke;
    sp.stroke_amplitude = x(0);
    sp.stroke_mean = x(1);
    kinematics::FlappingConfig cfg = morph.flapping_config();
    cfg.response_time_beats = 0.0;
    auto kin = std::make_shared<kinematics::FlappingKinematics>(cfg, kinematics::make_law(sp));
    dynamics::MultibodyFlyer flyer(morph, kin, dynamics::DofMask::longitudinal(), g);
    dynamics::BodyState s;
    s.q_WB = quaternion_from_euler({0.0, -x(2), 0.0});
    s.v_WB_W = Vec3(x(3) * U, 0.0, x(4) * U);
    s.w_WB_B = Vec3(0.0, x(5) * morph.frequency_hz, 0.0);
    const dynamics::BodyState s0 = s;
    for (int i = 0; i < opt.steps_per_beat; ++i) s = dynamics::rk4_step(flyer, &aero, s, dt);
    Vec6 r;
    r << (s.p_WB.x() - s0.p_WB.x()) / L, (s.p_WB.z() - s0.p_WB.z()) / L,
        (s.v_WB_W.x() - s0.v_WB_W.x()) / U, (s.v_WB_W.z() - s0.v_WB_W.z()) / U,
        s.nose_up_angle() - s0.nose_up_angle(), (s.w_WB_B.y() - s0.w_WB_B.y()) / morph.frequency_hz;
    return r;
  };
  Vec6 x;
  x << start.stroke.stroke_amplitude, start.stroke.stroke_mean, start.body_angle_rad, 0.0, 0.0, 0.0;
  Vec6 r = residual(x);
  TrimResult out = start;
  const double tol = opt.tolerance;
  int it = 0;
  for (; it < opt.max_iterations && r.norm() > tol; ++it) {
    Eigen::Matrix<double, 6, 6> J;
    for (int j = 0; j < 6; ++j) {
      const double h = 1e-6;
      Vec6 xp = x, xm = x;
      xp(j) += h;
      xm(j) -= h;
      J.col(j) = (residual(xp) - residual(xm)) / (2.0 * h);
    }
    const Eigen::FullPivLU<Eigen::Matrix<double, 6, 6>> lu(J);
    FLAPFSI_CHECK(lu.isInvertible(), NumericalError,
                  "periodic hover trim: singular Jacobian at iteration {}", it + 1);
    const Vec6 dx = -lu.solve(r);
    double lambda = 1.0;
    Vec6 x_new = x, r_new = r;
    bool improved = false;
    for (int k = 0; k < 30 && !improved; ++k, lambda *= 0.5) {
      x_new = x + lambda * dx;
      if (x_new(0) <= 0.0 || x_new(0) > opt.max_stroke_amplitude_rad) continue;
      r_new = residual(x_new);
      improved = r_new.norm() < r.norm();
    }
    FLAPFSI_CHECK(improved, NumericalError,
                  "periodic hover trim failed after {} iterations: the one-beat state mismatch "
                  "stays at {:.3e} (scaled); no periodic hover near the tethered trim",
                  it, r.norm());
    x = x_new;
    r = r_new;
    log::debug("periodic trim iteration {}: |residual| = {:.3e}", it + 1, r.norm());
  }
  FLAPFSI_CHECK(r.norm() <= tol, NumericalError,
                "periodic hover trim did not converge in {} iterations: scaled mismatch {:.3e} > {:.1e}",
                opt.max_iterations, r.norm(), tol);
  out.stroke.stroke_amplitude = x(0);
  out.stroke.stroke_mean = x(1);
  out.body_angle_rad = x(2);
  out.v0_W = Vec3(x(3) * U, 0.0, x(4) * U);
  out.pitch_rate0_B = x(5) * morph.frequency_hz;
  out.periodic = true;
  out.periodic_residual = r.norm();
  out.periodic_iterations = it;
  // Cycle-averaged net force and moment on the periodic orbit: the change of
  // the system's momentum and angular momentum (about its CoM) over the beat.
  {
    kinematics::FlappingConfig cfg = morph.flapping_config();
    cfg.response_time_beats = 0.0;
    auto kin = std::make_shared<kinematics::FlappingKinematics>(cfg, kinematics::make_law(out.stroke));
    dynamics::MultibodyFlyer flyer(morph, kin, dynamics::DofMask::longitudinal(), g);
    dynamics::BodyState s;
    s.q_WB = quaternion_from_euler({0.0, -out.body_angle_rad, 0.0});
    s.v_WB_W = out.v0_W;
    s.w_WB_B.y() = out.pitch_rate0_B;
    const Vec3 P0 = flyer.linear_momentum_W(s), H0 = flyer.angular_momentum_about_com_W(s);
    for (int i = 0; i < opt.steps_per_beat; ++i) s = dynamics::rk4_step(flyer, &aero, s, dt);
    const double W = morph.total_mass() * g;
    const Vec3 dP = (flyer.linear_momentum_W(s) - P0) / T, dH = (flyer.angular_momentum_about_com_W(s) - H0) / T;
    out.residual_fx = dP.x() / W;
    out.residual_fz = dP.z() / W;
    out.residual_my = dH.y() / (W * L);
  }
  return out;
}

}  // namespace flapfsi::sim
