// Flapping kinematics with critically damped (C¹) parameter updates.
#include "flapfsi/kinematics/flapping.hpp"

#include "flapfsi/core/error.hpp"
#include "flapfsi/core/rotation.hpp"
#include "flapfsi/core/units.hpp"

#include <algorithm>
#include <cmath>

namespace flapfsi::kinematics {
namespace {
int side_index(WingSide s) { return s == WingSide::left ? 0 : 1; }
}  // namespace

void FlappingKinematics::Tracked::values(double s, double inv_T, VecX& c, VecX& dc,
                                         VecX& ddc) const {
  if (inv_T == 0.0) {
    c = target;
    dc.setZero(target.size());
    ddc.setZero(target.size());
    return;
  }
  const double e = std::exp(-s * inv_T);
  const VecX lin = A + s * B;
  c = target + e * lin;
  dc = e * (B - inv_T * lin);
  ddc = e * (-2.0 * inv_T * B + inv_T * inv_T * lin);
}

FlappingKinematics::FlappingKinematics(const FlappingConfig& config, const WingAngleLaw& left,
                                       std::optional<WingAngleLaw> right)
    : config_(config) {
  FLAPFSI_CHECK(std::isfinite(config.frequency_hz) && config.frequency_hz > 0.0, ConfigError,
                "flapping frequency_hz must be > 0, got {}; give the wingbeat frequency in Hz",
                config.frequency_hz);
  FLAPFSI_CHECK(std::isfinite(config.stroke_plane_angle_rad), ConfigError,
                "stroke_plane_angle must be finite, got {}", config.stroke_plane_angle_rad);
  FLAPFSI_CHECK(config.p_BH_left.allFinite(), ConfigError, "left hinge position must be finite");
  FLAPFSI_CHECK(std::isfinite(config.response_time_beats) && config.response_time_beats >= 0.0,
                ConfigError,
                "response_time_beats must be >= 0 (0: instantaneous updates), got {}",
                config.response_time_beats);
  inv_T_ = config.response_time_beats > 0.0
               ? config.frequency_hz / config.response_time_beats
               : 0.0;
  const WingAngleLaw& r = right ? *right : left;
  order_ = std::max({left.stroke.order(), left.elevation.order(), left.twist.order(),
                     r.stroke.order(), r.elevation.order(), r.twist.order()});
  wings_[0].target = flatten(left);
  wings_[1].target = flatten(r);
  for (auto& w : wings_) {
    w.A.setZero(w.target.size());
    w.B.setZero(w.target.size());
  }
  f_target_ = config.frequency_hz;
}

VecX FlappingKinematics::flatten(const WingAngleLaw& law) const {
  // Per angle: mean, cos_1..cos_n, sin_1..sin_n.
  const int per = 1 + 2 * order_;
  VecX c = VecX::Zero(n_angles * per);
  const FourierSeries* series[3] = {&law.stroke, &law.elevation, &law.twist};
  for (int a = 0; a < n_angles; ++a) {
    const FourierSeries& s = *series[a];
    c(a * per) = s.mean();
    for (int k = 0; k < s.order(); ++k) {
      c(a * per + 1 + k) = s.cos_coeffs()[static_cast<std::size_t>(k)];
      c(a * per + 1 + order_ + k) = s.sin_coeffs()[static_cast<std::size_t>(k)];
    }
  }
  return c;
}

void FlappingKinematics::ensure_order(int order) {
  if (order <= order_) return;
  const int old_per = 1 + 2 * order_, per = 1 + 2 * order;
  auto grow = [&](const VecX& v) {
    VecX g = VecX::Zero(n_angles * per);
    for (int a = 0; a < n_angles; ++a) {
      g(a * per) = v(a * old_per);
      for (int k = 0; k < order_; ++k) {
        g(a * per + 1 + k) = v(a * old_per + 1 + k);
        g(a * per + 1 + order + k) = v(a * old_per + 1 + order_ + k);
      }
    }
    return g;
  };
  for (auto& w : wings_) {
    w.target = grow(w.target);
    w.A = grow(w.A);
    w.B = grow(w.B);
  }
  order_ = order;
}

void FlappingKinematics::check_time(double t_s, const char* what) const {
  FLAPFSI_CHECK(std::isfinite(t_s) && t_s >= t_update_ - 1e-12, ConfigError,
                "{} at t = {} s, before the last kinematics update at t = {} s; updates must come "
                "in time order and the kinematics cannot be evaluated before the latest one",
                what, t_s, t_update_);
}

void FlappingKinematics::frequency_state(double s, double& f, double& df) const {
  f = f_target_;
  df = 0.0;
  if (inv_T_ == 0.0) return;
  const double e = std::exp(-s * inv_T_), lin = f_A_ + f_B_ * s;
  f = f_target_ + e * lin;
  df = e * (f_B_ - inv_T_ * lin);
}

void FlappingKinematics::rebase_frequency(double t_s, double new_target_hz) {
  // Call after retargeting the wings: they need the old reference time.
  const double tau = phase(t_s);
  double f = 0.0, df = 0.0;
  frequency_state(t_s - t_update_, f, df);
  f_target_ = new_target_hz;
  f_A_ = f - f_target_;
  f_B_ = df + inv_T_ * f_A_;
  tau0_ = tau;
  t_update_ = t_s;
}

double FlappingKinematics::frequency(double t_s) const {
  check_time(t_s, "frequency requested");
  double f = 0.0, df = 0.0;
  frequency_state(t_s - t_update_, f, df);
  return f;
}

double FlappingKinematics::phase(double t_s) const {
  check_time(t_s, "phase requested");
  const double s = t_s - t_update_;
  double tau = tau0_ + f_target_ * s;
  if (inv_T_ != 0.0) {
    const double T = 1.0 / inv_T_, e = std::exp(-s * inv_T_);
    tau += f_A_ * T * (1.0 - e) + f_B_ * T * T * (1.0 - e * (1.0 + s * inv_T_));
  }
  return tau;
}

WingAngles FlappingKinematics::angles(WingSide side, double t_s) const {
  check_time(t_s, "wing angles requested");
  const double s = t_s - t_update_;
  const double tau = phase(t_s);
  double f = 0.0, df = 0.0;
  frequency_state(s, f, df);
  VecX c, dc, ddc;
  wings_[static_cast<std::size_t>(side_index(side))].values(s, inv_T_, c, dc, ddc);
  const int per = 1 + 2 * order_;
  WingAngles out;
  for (int a = 0; a < n_angles; ++a) {
    // angle = Σ c_j g_j(τ(t)); d/dt = Σ ċ g + c g' f; d²/dt² = Σ c̈ g + 2 ċ g' f + c (g'' f² + g' ḟ).
    double v = c(a * per), d1 = dc(a * per), d2 = ddc(a * per);
    for (int k = 0; k < order_; ++k) {
      const double w = two_pi * (k + 1);
      const double cs = std::cos(w * tau), sn = std::sin(w * tau);
      const int ic = a * per + 1 + k, is = a * per + 1 + order_ + k;
      const double g[2] = {cs, sn}, gp[2] = {-w * sn, w * cs}, gpp[2] = {-w * w * cs, -w * w * sn};
      const int idx[2] = {ic, is};
      for (int j = 0; j < 2; ++j) {
        v += c(idx[j]) * g[j];
        d1 += dc(idx[j]) * g[j] + c(idx[j]) * gp[j] * f;
        d2 += ddc(idx[j]) * g[j] + 2.0 * dc(idx[j]) * gp[j] * f +
              c(idx[j]) * (gpp[j] * f * f + gp[j] * df);
      }
    }
    out.angles[a] = v;
    out.rates[a] = d1;
    out.accels[a] = d2;
  }
  return out;
}

Vec3 FlappingKinematics::hinge_B(WingSide side) const {
  if (side == WingSide::left) return config_.p_BH_left;
  return config_.p_BH_right ? *config_.p_BH_right : Vec3(mirror_y() * config_.p_BH_left);
}

WingMotion FlappingKinematics::motion(WingSide side, double t_s) const {
  WingMotion m;
  m.angles = angles(side, t_s);
  Mat3 R_SW;
  Vec3 w_S, dw_S;
  left_wing_rotation(m.angles, R_SW, w_S, dw_S);
  const Mat3 R_BS = rot_y(config_.stroke_plane_angle_rad);
  m.R_BW = R_BS * R_SW;
  m.w_BW_B = R_BS * w_S;
  m.dw_BW_B = R_BS * dw_S;
  if (side == WingSide::right) {
    // Mirror image: R -> M R M; angular velocity is a pseudovector, w -> -M w.
    const Mat3 M = mirror_y();
    m.R_BW = M * m.R_BW * M;
    m.w_BW_B = -(M * m.w_BW_B);
    m.dw_BW_B = -(M * m.dw_BW_B);
  }
  m.p_BH = hinge_B(side);
  return m;
}

Vec3 FlappingKinematics::point_B(WingSide side, double t_s, const Vec3& p_W) const {
  const WingMotion m = motion(side, t_s);
  return m.p_BH + m.R_BW * p_W;
}

Vec3 FlappingKinematics::point_velocity_B(WingSide side, double t_s, const Vec3& p_W) const {
  const WingMotion m = motion(side, t_s);
  return m.w_BW_B.cross(m.R_BW * p_W);
}

void FlappingKinematics::retarget(Tracked& tr, const VecX& target, double t_s) {
  VecX c, dc, ddc;
  tr.values(t_s - t_update_, inv_T_, c, dc, ddc);
  tr.target = target;
  tr.A = c - target;
  tr.B = dc + inv_T_ * tr.A;
}

void FlappingKinematics::set_law(const WingAngleLaw& target, double t_s,
                                 std::optional<WingSide> side) {
  check_time(t_s, "kinematics update");
  ensure_order(std::max({target.stroke.order(), target.elevation.order(), target.twist.order()}));
  const VecX flat = flatten(target);
  for (int i = 0; i < 2; ++i) {
    Tracked& w = wings_[static_cast<std::size_t>(i)];
    const bool change = !side || side_index(*side) == i;
    retarget(w, change ? flat : w.target, t_s);
  }
  rebase_frequency(t_s, f_target_);
}

void FlappingKinematics::set_parameters(const StrokeParameters& target, double t_s,
                                        std::optional<WingSide> side) {
  set_law(make_law(target), t_s, side);
  remember_parameters(target, side);
}

void FlappingKinematics::remember_parameters(const StrokeParameters& p,
                                             std::optional<WingSide> side) {
  for (int i = 0; i < 2; ++i) {
    if (!side || side_index(*side) == i) params_[static_cast<std::size_t>(i)] = p;
  }
}

const std::optional<StrokeParameters>& FlappingKinematics::parameters(WingSide side) const {
  return params_[static_cast<std::size_t>(side_index(side))];
}

void FlappingKinematics::set_frequency(double frequency_hz, double t_s) {
  FLAPFSI_CHECK(std::isfinite(frequency_hz) && frequency_hz > 0.0, ConfigError,
                "flapping frequency_hz must be > 0, got {}", frequency_hz);
  check_time(t_s, "frequency update");
  for (auto& w : wings_) retarget(w, w.target, t_s);
  rebase_frequency(t_s, frequency_hz);
}

}  // namespace flapfsi::kinematics
