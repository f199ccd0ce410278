// Forward-flight pitch controller of the reference paper and a PID controller.
#include "flapfsi/dynamics/controllers.hpp"

#include "flapfsi/core/error.hpp"
#include "flapfsi/core/units.hpp"

#include <algorithm>
#include <cmath>

namespace flapfsi::dynamics {

using kinematics::PathShape;
using kinematics::StrokeParameters;
using kinematics::WingSide;

namespace {
StrokeParameters current(const kinematics::FlappingKinematics& kin, const char* who) {
  const auto& p = kin.parameters(WingSide::left);
  FLAPFSI_CHECK(p.has_value(), ConfigError,
                "the {} controller changes stroke parameters, but these kinematics were not "
                "built from StrokeParameters; call FlappingKinematics::remember_parameters() or "
                "set_parameters() first",
                who);
  return *p;
}
}  // namespace

ForwardPitchController::ForwardPitchController(const Params& p) : p_(p) {
  FLAPFSI_CHECK(p.k_up_rad_per_mps >= p.k_down_rad_per_mps && p.k_down_rad_per_mps >= 0.0,
                ConfigError,
                "forward pitch controller: need k_up >= k_down >= 0 (rad per m/s), got k_up = {} "
                "and k_down = {}",
                p.k_up_rad_per_mps, p.k_down_rad_per_mps);
  FLAPFSI_CHECK(p.max_amplitude_rad > 0.0 && p.pitch_down_amplitude_rad <= p.max_amplitude_rad,
                ConfigError,
                "forward pitch controller: pitch-down amplitude {} deg must not exceed the limit "
                "{} deg",
                rad_to_deg(p.pitch_down_amplitude_rad), rad_to_deg(p.max_amplitude_rad));
  FLAPFSI_CHECK(p.max_pitch_down_beats > 0.0, ConfigError,
                "forward pitch controller: max_pitch_down_beats must be > 0, got {}",
                p.max_pitch_down_beats);
}

void ForwardPitchController::update(const BodyState& s, kinematics::FlappingKinematics& kin) {
  StrokeParameters sp = current(kin, "forward_pitch");
  if (!started_) {
    started_ = true;
    t_start_ = s.t_s;
  }
  const double beats = (s.t_s - t_start_) * kin.frequency(s.t_s);
  if (stage_ == Stage::pitch_down &&
      (s.nose_up_angle() <= p_.target_body_angle_rad || beats >= p_.max_pitch_down_beats)) {
    stage_ = Stage::speed_tracking;
  }
  if (stage_ == Stage::pitch_down) {
    theta_a_ = p_.pitch_down_amplitude_rad;
    k_ = 0.0;
    saturated_ = false;
  } else {
    // Nose-up pitch rate about body y is −w_y (positive pitch is nose down).
    const double nose_up_rate = -s.w_WB_B.y();
    k_ = nose_up_rate > 0.0 ? p_.k_up_rad_per_mps : p_.k_down_rad_per_mps;
    const double v = s.v_WB_W.x();
    const double raw = k_ * v;
    theta_a_ = std::clamp(raw, -p_.max_amplitude_rad, p_.max_amplitude_rad);
    saturated_ = theta_a_ != raw;
  }
  sp.path = PathShape::oval;
  sp.elevation_amplitude = theta_a_;
  kin.set_parameters(sp, s.t_s);
}

Measurement parse_measurement(const std::string& n) {
  if (n == "altitude") return Measurement::altitude_m;
  if (n == "nose_up_angle") return Measurement::nose_up_angle_rad;
  if (n == "forward_speed") return Measurement::forward_speed_mps;
  if (n == "vertical_speed") return Measurement::vertical_speed_mps;
  FLAPFSI_THROW(ConfigError,
                "unknown controller measurement '{}'; expected altitude, nose_up_angle, "
                "forward_speed or vertical_speed",
                n);
}

Actuator parse_actuator(const std::string& n) {
  if (n == "stroke_amplitude") return Actuator::stroke_amplitude;
  if (n == "stroke_mean") return Actuator::stroke_mean;
  if (n == "elevation_mean") return Actuator::elevation_mean;
  if (n == "elevation_amplitude") return Actuator::elevation_amplitude;
  FLAPFSI_THROW(ConfigError,
                "unknown controller actuator '{}'; expected stroke_amplitude, stroke_mean, "
                "elevation_mean or elevation_amplitude",
                n);
}

PidController::PidController(const Params& p) : p_(p) {
  FLAPFSI_CHECK(p.output_min < p.output_max, ConfigError,
                "PID controller: output_min ({}) must be below output_max ({})", p.output_min,
                p.output_max);
  FLAPFSI_CHECK(std::isfinite(p.kp) && std::isfinite(p.ki) && std::isfinite(p.kd), ConfigError,
                "PID controller gains must be finite");
}

double PidController::measure(Measurement m, const BodyState& s) {
  switch (m) {
    case Measurement::altitude_m: return s.p_WB.z();
    case Measurement::nose_up_angle_rad: return s.nose_up_angle();
    case Measurement::forward_speed_mps: return s.v_WB_W.x();
    case Measurement::vertical_speed_mps: return s.v_WB_W.z();
  }
  return 0.0;
}

void PidController::update(const BodyState& s, kinematics::FlappingKinematics& kin) {
  StrokeParameters sp = current(kin, "pid");
  double* field = nullptr;
  switch (p_.actuator) {
    case Actuator::stroke_amplitude: field = &sp.stroke_amplitude; break;
    case Actuator::stroke_mean: field = &sp.stroke_mean; break;
    case Actuator::elevation_mean: field = &sp.elevation_mean; break;
    case Actuator::elevation_amplitude: field = &sp.elevation_amplitude; break;
  }
  const double y = measure(p_.measurement, s);
  const double e = p_.setpoint - y;
  if (!started_) {
    started_ = true;
    u0_ = *field;
    y_prev_ = y;
    t_prev_ = s.t_s;
  }
  const double dt = s.t_s - t_prev_;
  const double dy = dt > 0.0 ? (y - y_prev_) / dt : 0.0;
  const double trial_integral = integral_ + e * dt;
  const double raw = u0_ + p_.kp * e + p_.ki * trial_integral - p_.kd * dy;
  u_ = std::clamp(raw, p_.output_min, p_.output_max);
  saturated_ = u_ != raw;
  if (!saturated_) integral_ = trial_integral;
  y_prev_ = y;
  t_prev_ = s.t_s;
  *field = u_;
  kin.set_parameters(sp, s.t_s);
}

}  // namespace flapfsi::dynamics
