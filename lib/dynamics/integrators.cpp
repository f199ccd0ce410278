// RK4 and the FSI predictor/corrector with relaxation.
#include "flapfsi/dynamics/integrators.hpp"

#include "flapfsi/core/error.hpp"

#include <cmath>

namespace flapfsi::dynamics {
namespace {

struct Rate {
  Vec3 dp;
  Eigen::Vector4d dq;
  Vec3 dv;
  Vec3 dw;
};

Eigen::Vector4d quat_rate(const Eigen::Vector4d& q, const Vec3& w_B) {
  // dq/dt = ½ q ⊗ (0, w_B); coefficients (x, y, z, w) as Eigen stores them.
  const Quat qq(q(3), q(0), q(1), q(2));
  const Quat r = qq * Quat(0.0, w_B.x(), w_B.y(), w_B.z());
  return 0.5 * r.coeffs();
}

BodyState advance(const BodyState& s, const Rate& k, double h) {
  BodyState o = s;
  o.t_s = s.t_s + h;
  o.p_WB = s.p_WB + h * k.dp;
  o.q_WB.coeffs() = s.q_WB.coeffs() + h * k.dq;
  o.v_WB_W = s.v_WB_W + h * k.dv;
  o.w_WB_B = s.w_WB_B + h * k.dw;
  return o;
}

Rate rate(const MultibodyFlyer& flyer, LoadModel* model, const BodyState& s) {
  const MultibodyFlyer::Evaluation e = flyer.evaluate(s, model);
  return {s.v_WB_W, quat_rate(s.q_WB.coeffs(), s.w_WB_B), e.a_WB_W, e.dw_WB_B};
}

// Momentum form for free flight: Y = (x_cm, P, q, H_cm), world axes.
struct MomentumState {
  double t;
  Vec3 x_cm, P;
  Eigen::Vector4d q;
  Vec3 H;
};

BodyState to_body(const MultibodyFlyer& f, const MomentumState& y) {
  const MultibodyFlyer::Composite c = f.composite(y.t);
  BodyState s;
  s.t_s = y.t;
  s.q_WB.coeffs() = y.q;
  const Mat3 R = s.q_WB.normalized().toRotationMatrix();
  s.w_WB_B = c.inertia_B.ldlt().solve(R.transpose() * y.H - c.h_rel_B);
  s.v_WB_W = y.P / f.total_mass() - R * (s.w_WB_B.cross(c.com_B) + c.com_rate_B);
  s.p_WB = y.x_cm - R * c.com_B;
  return s;
}

MomentumState momentum_rate(const MultibodyFlyer& f, LoadModel* model, const MomentumState& y,
                            const BodyState& s) {
  MomentumState d;
  d.t = 1.0;
  d.x_cm = y.P / f.total_mass();
  d.P = Vec3(0.0, 0.0, -f.gravity() * f.total_mass());
  d.H = Vec3::Zero();  // gravity acts at the CoM: no moment about it
  if (model != nullptr) {
    const WrenchArray w = model->loads(s.t_s, f.part_kinematics(s));
    for (const Wrench& wi : w) {
      d.P += wi.force_W;
      d.H += wi.torque_about(y.x_cm);
    }
  }
  d.q = quat_rate(y.q, s.w_WB_B);
  return d;
}

MomentumState add(const MomentumState& y, const MomentumState& k, double h) {
  return {y.t + h * k.t, y.x_cm + h * k.x_cm, y.P + h * k.P, y.q + h * k.q, y.H + h * k.H};
}

BodyState rk4_momentum(const MultibodyFlyer& f, LoadModel* model, const BodyState& s0, double dt) {
  MomentumState y{s0.t_s, f.system_com_W(s0), f.linear_momentum_W(s0), s0.q_WB.coeffs(),
                  f.angular_momentum_about_com_W(s0)};
  const MomentumState k1 = momentum_rate(f, model, y, s0);
  const MomentumState y2 = add(y, k1, 0.5 * dt);
  const MomentumState k2 = momentum_rate(f, model, y2, to_body(f, y2));
  const MomentumState y3 = add(y, k2, 0.5 * dt);
  const MomentumState k3 = momentum_rate(f, model, y3, to_body(f, y3));
  const MomentumState y4 = add(y, k3, dt);
  const MomentumState k4 = momentum_rate(f, model, y4, to_body(f, y4));
  MomentumState out;
  out.t = s0.t_s + dt;
  out.x_cm = y.x_cm + dt / 6.0 * (k1.x_cm + 2.0 * k2.x_cm + 2.0 * k3.x_cm + k4.x_cm);
  out.P = y.P + dt / 6.0 * (k1.P + 2.0 * k2.P + 2.0 * k3.P + k4.P);
  out.q = y.q + dt / 6.0 * (k1.q + 2.0 * k2.q + 2.0 * k3.q + k4.q);
  out.q.normalize();
  out.H = y.H + dt / 6.0 * (k1.H + 2.0 * k2.H + 2.0 * k3.H + k4.H);
  return to_body(f, out);
}

}  // namespace

BodyState rk4_step(const MultibodyFlyer& flyer, LoadModel* model, const BodyState& s, double dt) {
  FLAPFSI_CHECK(std::isfinite(dt) && dt > 0.0, ConfigError, "time step dt must be > 0 s, got {}", dt);
  if (flyer.mask().count_free() == 6) return rk4_momentum(flyer, model, s, dt);
  const Rate k1 = rate(flyer, model, s);
  const Rate k2 = rate(flyer, model, advance(s, k1, 0.5 * dt));
  const Rate k3 = rate(flyer, model, advance(s, k2, 0.5 * dt));
  const Rate k4 = rate(flyer, model, advance(s, k3, dt));
  Rate k;
  k.dp = (k1.dp + 2.0 * k2.dp + 2.0 * k3.dp + k4.dp) / 6.0;
  k.dq = (k1.dq + 2.0 * k2.dq + 2.0 * k3.dq + k4.dq) / 6.0;
  k.dv = (k1.dv + 2.0 * k2.dv + 2.0 * k3.dv + k4.dv) / 6.0;
  k.dw = (k1.dw + 2.0 * k2.dw + 2.0 * k3.dw + k4.dw) / 6.0;
  BodyState out = advance(s, k, dt);
  out.q_WB.normalize();
  return out;
}

ConstantRelaxation::ConstantRelaxation(double omega) : omega_(omega) {
  FLAPFSI_CHECK(omega > 0.0 && omega <= 1.0, ConfigError,
                "relaxation factor must be in (0, 1], got {}", omega);
}

AitkenRelaxation::AitkenRelaxation(double omega0, double omega_max)
    : omega0_(omega0), omega_max_(omega_max) {
  FLAPFSI_CHECK(omega0 > 0.0 && omega0 <= 1.0, ConfigError,
                "Aitken initial relaxation factor must be in (0, 1], got {}", omega0);
  FLAPFSI_CHECK(omega_max >= omega0, ConfigError,
                "Aitken omega_max ({}) must be >= omega0 ({})", omega_max, omega0);
}

double AitkenRelaxation::factor(int k, const Vec6& r) {
  if (k == 0 || k_ < 0) {
    omega_ = omega0_;
  } else {
    const Vec6 dr = r - previous_;
    const double denom = dr.squaredNorm();
    if (denom > 0.0) omega_ = -omega_ * previous_.dot(dr) / denom;
    omega_ = std::clamp(omega_, -omega_max_, omega_max_);
  }
  previous_ = r;
  k_ = k;
  return omega_;
}

CoupledStepper::CoupledStepper(const MultibodyFlyer& flyer, const BodyState& initial,
                               const WrenchArray& initial_loads,
                               std::unique_ptr<Relaxation> relaxation)
    : flyer_(flyer), relax_(std::move(relaxation)), state_(initial), iterate_(initial) {
  flyer_.check_state(initial);
  if (!relax_) relax_ = std::make_unique<ConstantRelaxation>(1.0);
  eval_ = flyer_.evaluate(state_, initial_loads);
  eval_iter_ = eval_;
}

void CoupledStepper::set_scales(double v, double w) {
  FLAPFSI_CHECK(v > 0.0 && w > 0.0, ConfigError, "FSI convergence scales must be > 0, got {} and {}", v, w);
  v_scale_ = v;
  w_scale_ = w;
}

void CoupledStepper::begin_step(double dt) {
  FLAPFSI_CHECK(std::isfinite(dt) && dt > 0.0, ConfigError, "time step dt must be > 0 s, got {}", dt);
  dt_ = dt;
  iterations_ = 0;
  change_ = 0.0;
  relax_->reset();
  in_step_ = true;
}

BodyState CoupledStepper::integrate_trapezoid(const Vec3& v1, const Vec3& w1) const {
  BodyState s = state_;
  s.t_s = state_.t_s + dt_;
  s.v_WB_W = v1;
  s.w_WB_B = w1;
  s.p_WB = state_.p_WB + 0.5 * dt_ * (state_.v_WB_W + v1);
  s.q_WB = integrate_quaternion(state_.q_WB, 0.5 * (state_.w_WB_B + w1), dt_);
  return s;
}

const BodyState& CoupledStepper::predict() {
  FLAPFSI_CHECK(in_step_, ConfigError, "CoupledStepper::predict() called before begin_step(dt)");
  // a^{n+1} ≈ 2 a^n − a^{n−1} (constant acceleration on the first step).
  const Vec3 a1 = have_prev_ ? Vec3(2.0 * eval_.a_WB_W - a_prev_) : eval_.a_WB_W;
  const Vec3 dw1 = have_prev_ ? Vec3(2.0 * eval_.dw_WB_B - dw_prev_) : eval_.dw_WB_B;
  iterate_ = integrate_trapezoid(state_.v_WB_W + 0.5 * dt_ * (eval_.a_WB_W + a1),
                                 state_.w_WB_B + 0.5 * dt_ * (eval_.dw_WB_B + dw1));
  return iterate_;
}

const BodyState& CoupledStepper::correct(const WrenchArray& loads) {
  FLAPFSI_CHECK(in_step_, ConfigError, "CoupledStepper::correct() called before begin_step(dt)");
  eval_iter_ = flyer_.evaluate(iterate_, loads);
  const Vec3 v_new = state_.v_WB_W + 0.5 * dt_ * (eval_.a_WB_W + eval_iter_.a_WB_W);
  const Vec3 w_new = state_.w_WB_B + 0.5 * dt_ * (eval_.dw_WB_B + eval_iter_.dw_WB_B);
  Vec6 r;
  r.head<3>() = v_new - iterate_.v_WB_W;
  r.tail<3>() = w_new - iterate_.w_WB_B;
  const double omega = relax_->factor(iterations_, r);
  change_ = std::abs(omega) * (r.head<3>().norm() / v_scale_ + r.tail<3>().norm() / w_scale_);
  iterate_ = integrate_trapezoid(iterate_.v_WB_W + omega * r.head<3>(),
                                 iterate_.w_WB_B + omega * r.tail<3>());
  ++iterations_;
  FLAPFSI_CHECK(std::isfinite(change_), NumericalError,
                "FSI iteration {} at t = {} s produced a non-finite state", iterations_, iterate_.t_s);
  return iterate_;
}

void CoupledStepper::accept() {
  FLAPFSI_CHECK(in_step_ && iterations_ > 0, ConfigError,
                "CoupledStepper::accept() needs at least one correct() after begin_step()");
  a_prev_ = eval_.a_WB_W;
  dw_prev_ = eval_.dw_WB_B;
  have_prev_ = true;
  state_ = iterate_;
  // The accepted accelerations are those at the accepted iterate (the last
  // evaluation was at the iterate before the final relaxation update).
  eval_ = eval_iter_;
  in_step_ = false;
}

}  // namespace flapfsi::dynamics
