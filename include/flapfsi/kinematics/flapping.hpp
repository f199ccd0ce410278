// Time-dependent flapping kinematics of a pair of wings with smooth
// controller updates: angle laws, frequency, stroke plane and hinges.
//
// How updates stay smooth: every Fourier coefficient and the frequency follow
// their new target through a critically damped second-order response,
//   c(t) = c* + (A + B s) e^{-s/T},  s = t - t_update,
// with A, B chosen so that c and dc/dt are continuous at the update. Angles,
// angular velocities and tip velocities are therefore continuous (C¹) across
// any sequence of updates, and the response is 96 % complete after 5 T.
// T = response_time_beats / f0 (default 0.1 beat; 0 makes updates
// instantaneous, for tests and prescribed-motion studies only).
#pragma once

#include "flapfsi/core/types.hpp"
#include "flapfsi/kinematics/wing_kinematics.hpp"

#include <array>
#include <optional>
#include <vector>

namespace flapfsi::kinematics {

struct FlappingConfig {
  double frequency_hz = 0.0;             ///< f0, > 0
  double stroke_plane_angle_rad = 0.0;   ///< β (R_BS = Ry(β))
  Vec3 p_BH_left = Vec3::Zero();         ///< left hinge in the body frame, m
  std::optional<Vec3> p_BH_right;        ///< default: mirror of the left hinge
  double response_time_beats = 0.1;      ///< T·f0 of the update response (>= 0)
};

class FlappingKinematics {
 public:
  /// Both wings with `law` (mirrored) or independent laws.
  FlappingKinematics(const FlappingConfig& config, const WingAngleLaw& left,
                     std::optional<WingAngleLaw> right = std::nullopt);

  /// Phase τ(t) in wingbeats (∫ f dt) and the frequency f(t), Hz.
  double phase(double t_s) const;
  double frequency(double t_s) const;

  /// Euler angles of one wing and their time derivatives (per second).
  WingAngles angles(WingSide side, double t_s) const;
  /// Pose and motion of one wing relative to the body, in body axes.
  WingMotion motion(WingSide side, double t_s) const;

  /// A point fixed in the wing (p_W, wing frame) in the body frame, and its
  /// velocity relative to the body (in B).
  Vec3 point_B(WingSide side, double t_s, const Vec3& p_W) const;
  Vec3 point_velocity_B(WingSide side, double t_s, const Vec3& p_W) const;

  /// Controller updates, taking effect smoothly from time t_s (which must not
  /// precede the previous update). `side` empty means both wings.
  void set_law(const WingAngleLaw& target, double t_s, std::optional<WingSide> side = std::nullopt);
  void set_parameters(const StrokeParameters& target, double t_s,
                      std::optional<WingSide> side = std::nullopt);
  void set_frequency(double frequency_hz, double t_s);

  /// Last parameters given through set_parameters (or the constructor when
  /// built from parameters), if any.
  const std::optional<StrokeParameters>& parameters(WingSide side) const;
  void remember_parameters(const StrokeParameters& p, std::optional<WingSide> side = std::nullopt);

  const FlappingConfig& config() const { return config_; }
  double stroke_plane_angle() const { return config_.stroke_plane_angle_rad; }
  Vec3 hinge_B(WingSide side) const;
  /// Time of the last update, s (kinematics may not be evaluated before it).
  double last_update_time() const { return t_update_; }

 private:
  // Critically damped tracking of a coefficient vector.
  struct Tracked {
    VecX target, A, B;
    void values(double s, double inv_T, VecX& c, VecX& dc, VecX& ddc) const;
  };
  static constexpr int n_angles = 3;
  VecX flatten(const WingAngleLaw& law) const;
  void ensure_order(int order);
  void check_time(double t_s, const char* what) const;
  void retarget(Tracked& tr, const VecX& target, double t_s);
  void frequency_state(double s, double& f, double& df) const;
  void rebase_frequency(double t_s, double new_target_hz);

  FlappingConfig config_;
  double inv_T_ = 0.0;  // 1/T in 1/s; 0 when updates are instantaneous
  int order_ = 0;       // harmonics per angle
  std::array<Tracked, 2> wings_;
  // Frequency f(t) = f* + (A + B s)e^{-s/T}, phase τ = τ0 + ∫ f.
  double f_target_ = 0.0, f_A_ = 0.0, f_B_ = 0.0, tau0_ = 0.0;
  double t_update_ = 0.0;
  std::array<std::optional<StrokeParameters>, 2> params_;
};

}  // namespace flapfsi::kinematics
