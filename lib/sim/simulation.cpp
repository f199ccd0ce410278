// Simulation builder and time stepping (RK4 with the aerodynamic model as
// the load model; controllers after each accepted step).
#include "flapfsi/sim/simulation.hpp"

#include "flapfsi/aero/quasi_steady.hpp"
#include "flapfsi/core/error.hpp"
#include "flapfsi/core/log.hpp"
#include "flapfsi/core/units.hpp"
#include "flapfsi/dynamics/integrators.hpp"

#include <chrono>
#include <cmath>

namespace flapfsi::sim {

using Builder = Simulation::Builder;

Builder Simulation::builder() { return Builder(); }

Builder& Builder::flyer(const kinematics::FlyerMorphology& f) { flyer_ = f; return *this; }
Builder& Builder::stroke(const kinematics::StrokeParameters& s) { stroke_ = s; return *this; }
Builder& Builder::response_time_beats(double b) { response_beats_ = b; return *this; }
Builder& Builder::dofs(const dynamics::DofMask& m) { dofs_ = m; return *this; }
Builder& Builder::gravity_mps2(double g) { g_ = g; return *this; }
Builder& Builder::aero(std::shared_ptr<aero::AeroModel> m) { aero_ = std::move(m); return *this; }
Builder& Builder::controller(std::shared_ptr<dynamics::Controller> c) {
  FLAPFSI_CHECK(c != nullptr, ConfigError, "Simulation::Builder::controller() got a null controller");
  controllers_.push_back(std::move(c));
  return *this;
}
Builder& Builder::initial_body_angle_rad(double chi) { chi0_ = chi; return *this; }
Builder& Builder::initial_velocity_W(const Vec3& v) { v0_ = v; return *this; }
Builder& Builder::trim_hover(bool on, const TrimOptions& o) { trim_ = on; trim_options_ = o; return *this; }
Builder& Builder::steps_per_beat(int n) { steps_per_beat_ = n; return *this; }
Builder& Builder::duration_beats(double b) { duration_beats_ = b; return *this; }
Builder& Builder::record_every(int n) { record_every_ = n; return *this; }
Builder& Builder::observer(std::function<void(const StepRecord&)> o) {
  observers_.push_back(std::move(o));
  return *this;
}

Simulation Builder::build() const {
  FLAPFSI_CHECK(flyer_.has_value(), ConfigError,
                "Simulation::Builder: no flyer given; call .flyer(kinematics::macroglossum_stellatarum()) "
                "or another FlyerMorphology");
  FLAPFSI_CHECK(steps_per_beat_ >= 4, ConfigError, "steps_per_beat must be >= 4, got {}", steps_per_beat_);
  FLAPFSI_CHECK(std::isfinite(duration_beats_) && duration_beats_ > 0.0, ConfigError,
                "duration_beats must be > 0, got {}", duration_beats_);
  FLAPFSI_CHECK(record_every_ >= 1, ConfigError, "record_every must be >= 1 step, got {}", record_every_);
  Simulation sim;
  sim.morph_ = *flyer_;
  sim.morph_.validate();
  kinematics::StrokeParameters sp = stroke_ ? *stroke_ : sim.morph_.hover_stroke;
  sim.aero_ = aero_ ? aero_ : std::make_shared<aero::QuasiSteadyModel>(sim.morph_, aero::QuasiSteadyParams{});
  double chi = chi0_ ? *chi0_ : sim.morph_.body_angle_hover_rad;
  if (trim_) {
    TrimResult t = sim::trim_hover(sim.morph_, sp, chi, *sim.aero_, g_, trim_options_);
    const bool lon_free = dofs_.is_free(dynamics::DofMask::x) && dofs_.is_free(dynamics::DofMask::z) &&
                          dofs_.is_free(dynamics::DofMask::pitch);
    if (trim_options_.periodic && lon_free) {
      TrimOptions o = trim_options_;
      o.steps_per_beat = steps_per_beat_;
      t = sim::trim_hover_periodic(sim.morph_, t, *sim.aero_, g_, o);
      log::info("periodic hover: start velocity ({:.4f}, {:.4f}) m/s, pitch rate {:.3f} rad/s, "
                "one-beat mismatch {:.1e}",
                t.v0_W.x(), t.v0_W.z(), t.pitch_rate0_B, t.periodic_residual);
    }
    log::info("hover trim: stroke amplitude {:.3f} deg, stroke mean {:.3f} deg, body angle {:.3f} deg "
              "({} iterations, mean force/moment residual {:.1e} of the weight)",
              rad_to_deg(t.stroke.stroke_amplitude), rad_to_deg(t.stroke.stroke_mean),
              rad_to_deg(t.body_angle_rad), t.iterations + t.periodic_iterations, t.residual_norm());
    sp = t.stroke;
    chi = t.body_angle_rad;
    sim.trim_ = t;
  }
  kinematics::FlappingConfig cfg = sim.morph_.flapping_config();
  cfg.response_time_beats = response_beats_;
  sim.kin_ = std::make_shared<kinematics::FlappingKinematics>(cfg, kinematics::make_law(sp));
  sim.kin_->remember_parameters(sp);
  sim.flyer_ = std::make_shared<dynamics::MultibodyFlyer>(sim.morph_, sim.kin_, dofs_, g_);
  sim.controllers_ = controllers_;
  sim.observers_ = observers_;
  sim.state_.q_WB = quaternion_from_euler({0.0, -chi, 0.0});
  sim.state_.v_WB_W = v0_;
  if (sim.trim_ && sim.trim_->periodic) {
    sim.state_.v_WB_W += sim.trim_->v0_W;
    sim.state_.w_WB_B.y() = sim.trim_->pitch_rate0_B;
  }
  sim.flyer_->check_state(sim.state_);
  sim.dt_ = 1.0 / (sim.morph_.frequency_hz * steps_per_beat_);
  sim.total_steps_ = static_cast<long>(std::llround(duration_beats_ * steps_per_beat_));
  sim.record_every_ = record_every_;
  return sim;
}

Simulation Simulation::from_case(const CaseConfig& c) {
  c.validate();
  kinematics::FlyerMorphology m = kinematics::macroglossum_stellatarum();
  // Same shape and proportions at another total mass.
  const double scale = c.flyer.total_mass_kg / m.total_mass();
  m.body.mass_kg *= scale;
  m.body.inertia_com_B *= scale;
  m.wing.mass_kg *= scale;
  m = m.with_wing_mass_ratio(c.flyer.wing_mass_ratio);
  m.frequency_hz = c.flyer.frequency_hz;
  m.body_angle_hover_rad = deg_to_rad(c.flyer.body_angle_deg);
  m.stroke_plane_angle_rad = deg_to_rad(c.flyer.stroke_plane_angle_deg);

  kinematics::StrokeParameters sp;
  sp.stroke_amplitude = deg_to_rad(c.kinematics.stroke_amplitude_deg);
  sp.stroke_mean = deg_to_rad(c.kinematics.stroke_mean_deg);
  sp.elevation_mean = deg_to_rad(c.kinematics.elevation_mean_deg);
  sp.elevation_amplitude = deg_to_rad(c.kinematics.elevation_amplitude_deg);
  sp.path = kinematics::parse_path_shape(c.kinematics.path);
  sp.twist_mean = deg_to_rad(c.kinematics.twist_mean_deg);
  sp.twist_amplitude = deg_to_rad(c.kinematics.twist_amplitude_deg);
  m.hover_stroke = sp;

  aero::QuasiSteadyParams qp;
  qp.air_density_kgpm3 = c.aero.air_density_kgpm3;
  qp.coefficients = aero::parse_coefficient_model(c.aero.coefficients);
  qp.strips_per_wing = c.aero.strips_per_wing;
  qp.rotational_force = c.aero.rotational_force;
  qp.added_mass = c.aero.added_mass;
  qp.body_drag_coefficient = c.aero.body_drag_coefficient;
  qp.wind_W = Vec3(c.aero.wind_x_mps, 0.0, c.aero.wind_z_mps);

  TrimOptions topt;
  topt.tolerance = c.trim.tolerance;
  topt.max_iterations = c.trim.max_iterations;
  Builder b = builder();
  b.flyer(m)
      .stroke(sp)
      .response_time_beats(c.kinematics.response_time_beats)
      .dofs(dynamics::DofMask::parse(c.dynamics.dofs))
      .gravity_mps2(c.dynamics.gravity_mps2)
      .aero(std::make_shared<aero::QuasiSteadyModel>(m, qp))
      .initial_body_angle_rad(m.body_angle_hover_rad)
      .initial_velocity_W(Vec3(c.initial.velocity_x_mps, 0.0, c.initial.velocity_z_mps))
      .trim_hover(c.trim.enabled, topt)
      .steps_per_beat(c.dynamics.steps_per_beat)
      .duration_beats(c.dynamics.duration_beats)
      .record_every(c.output.every_steps);
  if (c.controller.type == "forward_pitch") {
    dynamics::ForwardPitchController::Params p;
    p.pitch_down_amplitude_rad = deg_to_rad(c.controller.pitch_down_amplitude_deg);
    p.target_body_angle_rad = deg_to_rad(c.controller.target_body_angle_deg);
    p.max_pitch_down_beats = c.controller.max_pitch_down_beats;
    p.k_up_rad_per_mps = deg_to_rad(c.controller.k_up_deg_per_mps);
    p.k_down_rad_per_mps = deg_to_rad(c.controller.k_down_deg_per_mps);
    p.max_amplitude_rad = deg_to_rad(c.controller.max_amplitude_deg);
    b.controller(std::make_shared<dynamics::ForwardPitchController>(p));
  }
  return b.build();
}

StepRecord Simulation::record() const {
  StepRecord r;
  r.step = step_;
  r.t_s = state_.t_s;
  r.t_beats = kin_->phase(state_.t_s);
  r.state = state_;
  r.body_angle_rad = state_.nose_up_angle();
  const dynamics::PartArray parts = flyer_->part_kinematics(state_);
  const dynamics::WrenchArray w = aero_->compute({state_.t_s, &parts, false});
  for (const auto& wi : w) {
    r.aero_force_W += wi.force_W;
    r.aero_moment_y += wi.torque_about(state_.p_WB).y();
  }
  r.stroke = *kin_->parameters(kinematics::WingSide::left);
  const double L = morph_.wing.planform.length();
  for (int i = 0; i < 2; ++i) {
    const auto side = i == 0 ? kinematics::WingSide::left : kinematics::WingSide::right;
    const Vec3 tip(0.0, i == 0 ? L : -L, 0.0);  // right wing: tip at local −y
    r.tip_B[static_cast<std::size_t>(i)] = kin_->point_B(side, state_.t_s, tip);
    r.tip_W[static_cast<std::size_t>(i)] = flyer_->wing_point_W(side, state_, tip);
    r.hinge_B[static_cast<std::size_t>(i)] = kin_->hinge_B(side);
  }
  return r;
}

void Simulation::notify() {
  if (observers_.empty()) return;
  const StepRecord r = record();
  for (auto& o : observers_) o(r);
}

bool Simulation::step() {
  if (step_ >= total_steps_) return false;
  if (step_ == 0) notify();
  aero_->begin_step(state_.t_s, dt_);
  dynamics::BodyState next;
  try {
    next = dynamics::rk4_step(*flyer_, aero_.get(), state_, dt_);
  } catch (const NumericalError& e) {
    FLAPFSI_THROW(NumericalError,
                  "the run diverged at step {} (t = {:.6f} s, {:.3f} beats): {}; the last good "
                  "state is at t = {:.6f} s",
                  step_ + 1, state_.t_s + dt_, (state_.t_s + dt_) * morph_.frequency_hz, e.message(),
                  state_.t_s);
  }
  FLAPFSI_CHECK(next.p_WB.allFinite() && next.v_WB_W.allFinite() && next.w_WB_B.allFinite() &&
                    next.q_WB.coeffs().allFinite(),
                NumericalError,
                "the run diverged at step {} (t = {:.6f} s, {:.3f} beats): the body state became "
                "non-finite; the last good state is at t = {:.6f} s",
                step_ + 1, next.t_s, next.t_s * morph_.frequency_hz, state_.t_s);
  aero_->accept_step();
  state_ = next;
  ++step_;
  for (auto& c : controllers_) c->update(state_, *kin_);
  if (step_ % record_every_ == 0 || step_ == total_steps_) notify();
  return step_ < total_steps_;
}

RunSummary Simulation::run(const std::function<bool(double)>& progress, int interval) {
  FLAPFSI_CHECK(interval >= 1, ConfigError, "progress interval must be >= 1 step, got {}", interval);
  RunSummary sum;
  sum.trim = trim_;
  const auto t0 = std::chrono::steady_clock::now();
  const double T = 1.0 / morph_.frequency_hz;
  double angle_sum = 0.0;
  long angle_n = 0;
  const double t_last = total_steps_ * dt_ - 3.0 * T;
  auto track = [&] {
    sum.peak_forward_speed_mps = std::max(sum.peak_forward_speed_mps, state_.v_WB_W.x());
    if (state_.t_s >= t_last - 1e-12) {
      angle_sum += state_.nose_up_angle();
      ++angle_n;
    }
  };
  track();
  try {
    while (step()) {
      track();
      if (progress && step_ % interval == 0 && !progress(static_cast<double>(step_) / total_steps_)) {
        sum.status = "interrupted";
        sum.message = fmt::format("stopped at step {} of {}", step_, total_steps_);
        break;
      }
    }
    if (sum.status == "completed") track();
  } catch (const NumericalError& e) {
    sum.status = "diverged";
    sum.message = e.message();
  }
  if (progress && sum.status == "completed") progress(1.0);
  sum.steps = step_;
  sum.t_end_s = state_.t_s;
  sum.t_end_beats = state_.t_s * morph_.frequency_hz;
  sum.final_forward_speed_mps = state_.v_WB_W.x();
  sum.mean_body_angle_last_beats_deg = angle_n > 0 ? rad_to_deg(angle_sum / angle_n) : 0.0;
  sum.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return sum;
}

}  // namespace flapfsi::sim
