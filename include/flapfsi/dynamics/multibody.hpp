// Multibody free-flight dynamics: a 6-DOF body (the root) with two wings
// whose motion relative to the body is prescribed by the kinematics. Newton–
// Euler for all parts together gives one 6x6 system per evaluation for the
// body's accelerations, with every inertial coupling from wing mass. With
// massless wings it is the reference paper's eq. (3a–d).
//
// Frames: W world (x forward, y left, z up, gravity -z), B body (origin at
// the body's own centre of mass). Body translations are world-axis DOFs,
// rotations body-axis DOFs (roll about x_B, pitch about y_B, yaw about z_B).
#pragma once

#include "flapfsi/core/rotation.hpp"
#include "flapfsi/core/types.hpp"
#include "flapfsi/core/units.hpp"
#include "flapfsi/kinematics/flapping.hpp"
#include "flapfsi/kinematics/morphology.hpp"

#include <array>
#include <memory>
#include <string>

namespace flapfsi::dynamics {

/// Which body degrees of freedom move; the others are held by a constraint
/// (a tether) whose wrench is reported.
class DofMask {
 public:
  enum Dof { x = 0, y, z, roll, pitch, yaw };
  static DofMask free6();
  /// x, z and pitch: the reference paper's longitudinal setting.
  static DofMask longitudinal();
  /// Nothing moves (tethered, prescribed-motion studies).
  static DofMask fixed();
  /// Comma-separated names among x, y, z, roll, pitch, yaw, or one of
  /// "free", "longitudinal", "fixed"; ConfigError otherwise.
  static DofMask parse(const std::string& spec);

  bool is_free(int dof) const { return free_[static_cast<std::size_t>(dof)]; }
  int count_free() const;
  DofMask& set(int dof, bool free);
  std::string describe() const;
  static const char* name(int dof);

 private:
  std::array<bool, 6> free_{};
};

/// State of the root body. p_WB and v_WB_W refer to the body's centre of mass.
struct BodyState {
  double t_s = 0.0;
  Vec3 p_WB = Vec3::Zero();    ///< m
  Quat q_WB = Quat::Identity();
  Vec3 v_WB_W = Vec3::Zero();  ///< m/s
  Vec3 w_WB_B = Vec3::Zero();  ///< rad/s

  Mat3 R_WB() const { return q_WB.toRotationMatrix(); }
  EulerAngles euler() const { return euler_from_quaternion(q_WB); }
  /// Body angle above the horizontal, nose up positive (= -pitch for roll = yaw = 0).
  double nose_up_angle() const;
};

/// A force through point_W plus a couple (torque_W), world axes, SI.
struct Wrench {
  Vec3 force_W = Vec3::Zero();
  Vec3 torque_W = Vec3::Zero();
  Vec3 point_W = Vec3::Zero();
  /// The same load as a force and torque about another point.
  Vec3 torque_about(const Vec3& q_W) const { return torque_W + (point_W - q_W).cross(force_W); }
};

enum class Part { body = 0, left_wing = 1, right_wing = 2 };
inline constexpr int num_parts = 3;

/// World-frame motion of one part (what aerodynamic models need).
struct PartKinematics {
  Mat3 R_WP = Mat3::Identity();  ///< part frame (B for the body, the wing frame for wings)
  Vec3 p_WP = Vec3::Zero();      ///< part frame origin (body CoM, or the hinge)
  Vec3 com_W = Vec3::Zero();
  Vec3 v_com_W = Vec3::Zero();
  Vec3 w_WP_W = Vec3::Zero();
  Vec3 a_com_W = Vec3::Zero();   ///< complete after evaluate(); see part_kinematics()
  Vec3 dw_WP_W = Vec3::Zero();
  /// Velocity of a point of the part.
  Vec3 velocity_of(const Vec3& q_W) const { return v_com_W + w_WP_W.cross(q_W - com_W); }
};
using PartArray = std::array<PartKinematics, num_parts>;
using WrenchArray = std::array<Wrench, num_parts>;

/// External loads other than gravity (aerodynamics plugs in here).
class LoadModel {
 public:
  virtual ~LoadModel() = default;
  /// Wrench on each part at time t for the parts' poses and velocities
  /// (accelerations in `parts` exclude the body's own, not yet known).
  virtual WrenchArray loads(double t_s, const PartArray& parts) = 0;
};

class MultibodyFlyer {
 public:
  struct Evaluation {
    Vec3 a_WB_W = Vec3::Zero();   ///< body CoM acceleration
    Vec3 dw_WB_B = Vec3::Zero();  ///< body angular acceleration (body axes)
    PartArray parts;              ///< with accelerations
    /// Wrench the constraints apply to the body (force world axes, torque
    /// about the body CoM in world axes); zero for free DOFs.
    Wrench constraint;
    /// Inertial wrench the wings exert on the body through the hinges
    /// (−Σ d/dt momentum of the wings), about the body CoM, world axes.
    Wrench wing_inertial;
  };

  /// From a morphology; wings of zero mass are allowed (paper eq. 3).
  MultibodyFlyer(const kinematics::FlyerMorphology& morphology,
                 std::shared_ptr<kinematics::FlappingKinematics> kinematics, DofMask mask,
                 double gravity_mps2 = standard_gravity_mps2);
  /// From mass properties: the body's about its CoM in B, each wing's in its
  /// own wing frame.
  MultibodyFlyer(const kinematics::MassProperties& body, const kinematics::MassProperties& left_wing,
                 const kinematics::MassProperties& right_wing,
                 std::shared_ptr<kinematics::FlappingKinematics> kinematics, DofMask mask,
                 double gravity_mps2 = standard_gravity_mps2);

  /// Poses and velocities of all parts; accelerations are those of the
  /// prescribed wing motion with the body's own acceleration taken as zero
  /// (what load models get: the body acceleration is not yet known then).
  PartArray part_kinematics(const BodyState& s) const;
  /// Body accelerations for the given external loads (gravity added here).
  Evaluation evaluate(const BodyState& s, const WrenchArray& loads) const;
  /// Convenience: loads from a model (nullptr: gravity only).
  Evaluation evaluate(const BodyState& s, LoadModel* model) const;

  /// The whole flyer seen from the body at time t, body axes: system CoM
  /// c̄ (relative to the body CoM) and its rate, inertia about c̄, and the
  /// angular momentum of the wings' motion relative to the body about c̄.
  struct Composite {
    Vec3 com_B = Vec3::Zero();
    Vec3 com_rate_B = Vec3::Zero();
    Mat3 inertia_B = Mat3::Zero();
    Vec3 h_rel_B = Vec3::Zero();
  };
  Composite composite(double t_s) const;

  double total_mass() const { return total_mass_; }
  Vec3 system_com_W(const BodyState& s) const;
  Vec3 linear_momentum_W(const BodyState& s) const;
  Vec3 angular_momentum_about_com_W(const BodyState& s) const;
  double kinetic_energy(const BodyState& s) const;
  /// Position and velocity of a point fixed in a wing (wing frame) in W.
  Vec3 wing_point_W(kinematics::WingSide side, const BodyState& s, const Vec3& p_W) const;
  Vec3 wing_point_velocity_W(kinematics::WingSide side, const BodyState& s, const Vec3& p_W) const;

  const DofMask& mask() const { return mask_; }
  double gravity() const { return g_; }
  kinematics::FlappingKinematics& kinematics() { return *kin_; }
  const kinematics::FlappingKinematics& kinematics() const { return *kin_; }
  /// Throws ConfigError when a constrained DOF has a non-zero velocity.
  void check_state(const BodyState& s) const;

 private:
  struct PartMotion;  // per-evaluation scratch (defined in the .cpp)
  void init();
  kinematics::MassProperties parts_[num_parts];
  std::shared_ptr<kinematics::FlappingKinematics> kin_;
  DofMask mask_;
  double g_ = standard_gravity_mps2;
  double total_mass_ = 0.0;
};

}  // namespace flapfsi::dynamics
