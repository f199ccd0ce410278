// Controllers: read the flight state once per control step and change the
// kinematic parameters (the kinematics blends every change smoothly).
// Each controller edits only its own parameter of the current targets, so
// several controllers can act on one flyer.
#pragma once

#include "flapfsi/dynamics/multibody.hpp"
#include "flapfsi/kinematics/flapping.hpp"

#include <string>

namespace flapfsi::dynamics {

class Controller {
 public:
  virtual ~Controller() = default;
  /// Called after each accepted step with the new state.
  virtual void update(const BodyState& s, kinematics::FlappingKinematics& kin) = 0;
  virtual std::string name() const = 0;
};

/// The reference paper's forward-flight pitch control (§3, eq. 7–8):
/// stage 1 "pitch down": oval elevation θ = θa sin 2πτ with a fixed θa
/// (paper: 10°) until the nose-up body angle has come down to
/// `target_body_angle` (or `max_pitch_down_beats` have passed); stage 2:
/// θa = k_θ v with v the forward speed, k_θ = k_up (larger) while the body
/// pitches nose-up and k_down (smaller) while it pitches nose-down.
class ForwardPitchController : public Controller {
 public:
  struct Params {
    double pitch_down_amplitude_rad = 0.17453292519943295;  ///< 10°
    double target_body_angle_rad = 0.0;   ///< nose-up body angle ending stage 1
    double max_pitch_down_beats = 3.0;
    double k_up_rad_per_mps = 0.0;        ///< used while pitching nose-up
    double k_down_rad_per_mps = 0.0;      ///< used while pitching nose-down
    double max_amplitude_rad = 0.5235987755982988;  ///< θa saturation (30°)
  };
  enum class Stage { pitch_down, speed_tracking };

  explicit ForwardPitchController(const Params& p);
  void update(const BodyState& s, kinematics::FlappingKinematics& kin) override;
  std::string name() const override { return "forward_pitch"; }

  Stage stage() const { return stage_; }
  double theta_a() const { return theta_a_; }
  double k_theta() const { return k_; }
  bool saturated() const { return saturated_; }

 private:
  Params p_;
  Stage stage_ = Stage::pitch_down;
  double theta_a_ = 0.0, k_ = 0.0;
  bool saturated_ = false;
  bool started_ = false;
  double t_start_ = 0.0;
};

/// What a PID controller measures and what it moves.
enum class Measurement { altitude_m, nose_up_angle_rad, forward_speed_mps, vertical_speed_mps };
enum class Actuator { stroke_amplitude, stroke_mean, elevation_mean, elevation_amplitude };
Measurement parse_measurement(const std::string& name);
Actuator parse_actuator(const std::string& name);

/// u = u_0 + kp e + ki ∫e dt − kd dy/dt, e = setpoint − y, limited to
/// [output_min, output_max] with the integral frozen while limited (no
/// wind-up). u_0 is the actuator's value at the first update. The
/// derivative acts on the measurement, so setpoint changes give no kick.
class PidController : public Controller {
 public:
  struct Params {
    Measurement measurement = Measurement::altitude_m;
    Actuator actuator = Actuator::stroke_amplitude;
    double setpoint = 0.0;
    double kp = 0.0, ki = 0.0, kd = 0.0;
    double output_min = 0.0, output_max = 0.0;  ///< rad
  };
  explicit PidController(const Params& p);
  void update(const BodyState& s, kinematics::FlappingKinematics& kin) override;
  std::string name() const override { return "pid"; }
  double output() const { return u_; }
  bool saturated() const { return saturated_; }
  void set_setpoint(double v) { p_.setpoint = v; }

 private:
  static double measure(Measurement m, const BodyState& s);
  Params p_;
  bool started_ = false;
  double u0_ = 0.0, u_ = 0.0, integral_ = 0.0, y_prev_ = 0.0, t_prev_ = 0.0;
  bool saturated_ = false;
};

}  // namespace flapfsi::dynamics
