// Hover trim: stroke amplitude Φ, mean stroke angle φ0 and body angle χ such
// that the cycle-averaged aerodynamic force balances the weight (no mean
// horizontal force) and the cycle-averaged pitching moment about the body CoM
// vanishes. Newton iteration with a finite-difference Jacobian, evaluated on
// the tethered flyer (wing inertia averages to zero over a periodic beat).
#pragma once

#include "flapfsi/aero/aero_model.hpp"
#include "flapfsi/kinematics/morphology.hpp"

#include <functional>
#include <memory>

namespace flapfsi::sim {

struct TrimOptions {
  double tolerance = 1e-8;      ///< on |residual| in units of the weight (and weight × L)
  int max_iterations = 40;
  int samples_per_beat = 200;   ///< for the cycle averages
  double max_stroke_amplitude_rad = 3.141592653589793;  ///< search range upper bound for Φ
  /// After the tethered trim, find the periodic free-flight hover orbit
  /// (see trim_hover_periodic); needs x, z and pitch free.
  bool periodic = true;
  int steps_per_beat = 200;     ///< RK4 steps for the periodic orbit
};

struct TrimResult {
  kinematics::StrokeParameters stroke;
  double body_angle_rad = 0.0;  ///< nose-up
  /// Mean aerodynamic force / weight − (0, 0, 1) (x, z) and mean pitching
  /// moment / (weight · wing length), at the solution; on the periodic orbit
  /// (when `periodic`) the net mean force and moment on the free flyer.
  double residual_fx = 0.0, residual_fz = 0.0, residual_my = 0.0;
  int iterations = 0;
  double residual_norm() const;
  /// Periodic orbit (when found): the body state at the start of a beat
  /// that the free flyer returns to after one beat.
  bool periodic = false;
  Vec3 v0_W = Vec3::Zero();
  double pitch_rate0_B = 0.0;   ///< w_WB_B.y at the start, rad/s
  double periodic_residual = 0.0;  ///< scaled state mismatch after one beat
  int periodic_iterations = 0;
};

/// Cycle-averaged aerodynamic force (world) and moment about the body CoM
/// (world y component) of the tethered flyer at the given body angle.
struct CycleMean {
  Vec3 force_W = Vec3::Zero();
  double moment_y = 0.0;
};
CycleMean tethered_cycle_mean(const kinematics::FlyerMorphology& flyer,
                              const kinematics::StrokeParameters& stroke, double body_angle_rad,
                              aero::AeroModel& aero, int samples_per_beat);

/// Throws NumericalError, naming the residual and the parameters reached,
/// when no trim is found within the range (e.g. the wings cannot lift the weight).
TrimResult trim_hover(const kinematics::FlyerMorphology& flyer,
                      const kinematics::StrokeParameters& initial, double initial_body_angle_rad,
                      aero::AeroModel& aero, double gravity_mps2, const TrimOptions& options = {});

/// Periodic hover in free longitudinal flight (x, z, pitch): Newton on
/// (Φ, φ0, χ0, u0, w0, q0) so that after one beat position, velocities, body
/// angle and pitch rate return to their start values — the body then
/// oscillates within each beat but does not drift. Starts from `tethered`.
TrimResult trim_hover_periodic(const kinematics::FlyerMorphology& flyer, const TrimResult& tethered,
                               aero::AeroModel& aero, double gravity_mps2, const TrimOptions& options = {});

}  // namespace flapfsi::sim
