// The Simulation: flyer + kinematics + controllers + aerodynamic model +
// dynamics + observers, composed by a builder (or from a case file) and
// advanced step by step.
//
//   auto sim = flapfsi::sim::Simulation::builder()
//                  .flyer(kinematics::macroglossum_stellatarum())
//                  .stroke(stroke).dofs(dynamics::DofMask::longitudinal())
//                  .aero(std::make_shared<aero::QuasiSteadyModel>(...))
//                  .trim_hover(true).duration_beats(30).build();
//   sim.run();
#pragma once

#include "flapfsi/aero/aero_model.hpp"
#include "flapfsi/dynamics/controllers.hpp"
#include "flapfsi/dynamics/multibody.hpp"
#include "flapfsi/kinematics/morphology.hpp"
#include "flapfsi/sim/case_config.hpp"
#include "flapfsi/sim/trim.hpp"

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace flapfsi::sim {

/// What one output step records (SI; angles as named).
struct StepRecord {
  long step = 0;
  double t_s = 0.0, t_beats = 0.0;
  dynamics::BodyState state;
  double body_angle_rad = 0.0;       ///< nose-up
  Vec3 aero_force_W = Vec3::Zero();  ///< total aerodynamic force
  double aero_moment_y = 0.0;        ///< about the body CoM, world y (positive = nose down)
  kinematics::StrokeParameters stroke;  ///< current targets
  std::array<Vec3, 2> tip_B{};       ///< wing tips in the body frame (left, right)
  std::array<Vec3, 2> tip_W{};       ///< and in the world
  std::array<Vec3, 2> hinge_B{};
};

struct RunSummary {
  std::string status = "completed";  ///< completed, diverged, interrupted
  std::string message;
  long steps = 0;
  double t_end_s = 0.0, t_end_beats = 0.0;
  double final_forward_speed_mps = 0.0;
  double peak_forward_speed_mps = 0.0;
  double mean_body_angle_last_beats_deg = 0.0;  ///< over the last 3 beats
  double wall_time_s = 0.0;
  std::optional<TrimResult> trim;
};

class Simulation {
 public:
  class Builder {
   public:
    Builder& flyer(const kinematics::FlyerMorphology& f);
    Builder& stroke(const kinematics::StrokeParameters& s);
    Builder& response_time_beats(double beats);
    Builder& dofs(const dynamics::DofMask& m);
    Builder& gravity_mps2(double g);
    Builder& aero(std::shared_ptr<aero::AeroModel> model);
    Builder& controller(std::shared_ptr<dynamics::Controller> c);
    /// Body angle (nose up) and velocities to start from; with trim on, the
    /// trimmed body angle replaces the angle given here.
    Builder& initial_body_angle_rad(double chi);
    Builder& initial_velocity_W(const Vec3& v);
    Builder& trim_hover(bool enabled, const TrimOptions& options = {});
    Builder& steps_per_beat(int n);
    Builder& duration_beats(double beats);
    Builder& record_every(int steps);
    /// Called with every recorded step (also the initial state).
    Builder& observer(std::function<void(const StepRecord&)> obs);
    Simulation build() const;

   private:
    friend class Simulation;
    std::optional<kinematics::FlyerMorphology> flyer_;
    std::optional<kinematics::StrokeParameters> stroke_;
    double response_beats_ = 0.1;
    dynamics::DofMask dofs_ = dynamics::DofMask::longitudinal();
    double g_ = 9.80665;
    std::shared_ptr<aero::AeroModel> aero_;
    std::vector<std::shared_ptr<dynamics::Controller>> controllers_;
    std::optional<double> chi0_;
    Vec3 v0_ = Vec3::Zero();
    bool trim_ = false;
    TrimOptions trim_options_;
    int steps_per_beat_ = 200;
    double duration_beats_ = 10.0;
    int record_every_ = 1;
    std::vector<std::function<void(const StepRecord&)>> observers_;
  };

  static Builder builder();
  /// The same simulation a case file describes (its controllers and aero model).
  static Simulation from_case(const CaseConfig& c);

  /// Advances one time step; returns true while the run is not finished.
  bool step();
  /// Runs to the end. `progress(fraction)` is called every
  /// `progress_interval_steps`; returning false from it stops the run cleanly
  /// at a step boundary (status "interrupted"); run() again continues.
  RunSummary run(const std::function<bool(double)>& progress = {}, int progress_interval_steps = 50);

  const dynamics::BodyState& state() const { return state_; }
  const kinematics::FlyerMorphology& flyer() const { return morph_; }
  const dynamics::MultibodyFlyer& dynamics() const { return *flyer_; }
  const kinematics::FlappingKinematics& kinematics() const { return *kin_; }
  const std::optional<TrimResult>& trim() const { return trim_; }
  long steps_done() const { return step_; }
  long total_steps() const { return total_steps_; }
  double time_step_s() const { return dt_; }
  StepRecord record() const;
  void add_observer(std::function<void(const StepRecord&)> obs) { observers_.push_back(std::move(obs)); }

 private:
  Simulation() = default;
  void notify();
  kinematics::FlyerMorphology morph_ = kinematics::macroglossum_stellatarum();
  std::shared_ptr<kinematics::FlappingKinematics> kin_;
  std::shared_ptr<dynamics::MultibodyFlyer> flyer_;
  std::shared_ptr<aero::AeroModel> aero_;
  std::vector<std::shared_ptr<dynamics::Controller>> controllers_;
  std::vector<std::function<void(const StepRecord&)>> observers_;
  std::optional<TrimResult> trim_;
  dynamics::BodyState state_;
  double dt_ = 0.0;
  long step_ = 0, total_steps_ = 0;
  int record_every_ = 1;
};

}  // namespace flapfsi::sim
