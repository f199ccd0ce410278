// Time integration of the flyer: explicit RK4 for stand-alone use, and the
// predictor/corrector steps the FSI loop iterates (trapezoidal rule, the
// same second order as the flow solver's Crank–Nicolson) with relaxation.
#pragma once

#include "flapfsi/dynamics/multibody.hpp"

#include <memory>

namespace flapfsi::dynamics {

/// One classical fourth-order Runge–Kutta step of size dt (s); loads from
/// `model` (nullptr: gravity only). The quaternion is renormalised.
/// With all six DOFs free it integrates the momentum form of paper eq. (3)
/// — system CoM, linear momentum, orientation, angular momentum about the
/// CoM — so that momenta and the CoM motion are exact to round-off when the
/// loads vanish; with constraints it integrates the body velocities.
BodyState rk4_step(const MultibodyFlyer& flyer, LoadModel* model, const BodyState& s, double dt);

/// Relaxation of the FSI iterates: v_{k+1} = v_k + ω_k (ṽ_{k+1} − v_k).
class Relaxation {
 public:
  virtual ~Relaxation() = default;
  /// Called at the start of every time step.
  virtual void reset() {}
  /// ω_k from the residual r_k = ṽ_{k+1} − v_k (k = 0, 1, ...).
  virtual double factor(int k, const Vec6& residual) = 0;
};

/// Constant ω in (0, 1].
class ConstantRelaxation : public Relaxation {
 public:
  explicit ConstantRelaxation(double omega);
  double factor(int, const Vec6&) override { return omega_; }

 private:
  double omega_;
};

/// Aitken's dynamic relaxation (Irons & Tuck 1969; Küttler & Wall 2008):
/// ω_k = −ω_{k−1} r_{k−1}·(r_k − r_{k−1}) / |r_k − r_{k−1}|², first ω = omega0,
/// |ω| capped at omega_max.
class AitkenRelaxation : public Relaxation {
 public:
  explicit AitkenRelaxation(double omega0 = 0.5, double omega_max = 1.0);
  void reset() override { k_ = -1; }
  double factor(int k, const Vec6& residual) override;

 private:
  double omega0_, omega_max_, omega_ = 0.0;
  Vec6 previous_ = Vec6::Zero();
  int k_ = -1;
};

/// Predictor/corrector stepping for strongly coupled FSI:
///   begin_step(dt); predict();
///   repeat { loads = flow(iterate()); correct(loads); } until change() < tol;
///   accept();
/// The corrector is the trapezoidal rule v^{n+1} = v^n + dt/2 (a^n + a^{n+1}),
/// p^{n+1} = p^n + dt/2 (v^n + v^{n+1}), orientation by the mean body rate.
class CoupledStepper {
 public:
  CoupledStepper(const MultibodyFlyer& flyer, const BodyState& initial, const WrenchArray& initial_loads,
                 std::unique_ptr<Relaxation> relaxation = nullptr);

  void begin_step(double dt);
  /// Explicit predictor (second-order extrapolation of the accelerations).
  const BodyState& predict();
  /// New iterate from the loads evaluated on the current iterate; returns it.
  const BodyState& correct(const WrenchArray& loads);
  /// Scaled change of the last correction: |Δv|/v_scale + |Δw|/w_scale
  /// with the scales given to set_scales (default 1 m/s, 1 rad/s).
  double change() const { return change_; }
  int iterations() const { return iterations_; }
  void set_scales(double velocity_mps, double rate_radps);
  /// Makes the current iterate the accepted state.
  void accept();

  const BodyState& state() const { return state_; }
  const BodyState& iterate() const { return iterate_; }
  const MultibodyFlyer::Evaluation& last_evaluation() const { return eval_; }

 private:
  BodyState integrate_trapezoid(const Vec3& v1, const Vec3& w1) const;
  const MultibodyFlyer& flyer_;
  std::unique_ptr<Relaxation> relax_;
  BodyState state_, iterate_;
  MultibodyFlyer::Evaluation eval_;        // at the accepted state
  MultibodyFlyer::Evaluation eval_iter_;   // at the latest iterate
  Vec3 a_prev_ = Vec3::Zero(), dw_prev_ = Vec3::Zero();
  bool have_prev_ = false, in_step_ = false;
  double dt_ = 0.0, change_ = 0.0, v_scale_ = 1.0, w_scale_ = 1.0;
  int iterations_ = 0;
};

}  // namespace flapfsi::dynamics
