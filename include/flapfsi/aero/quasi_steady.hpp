// Quasi-steady blade-element aerodynamics of flapping wings: spanwise strips
// with translational lift and drag (Dickinson et al. 1999 fits or Wang 2004),
// rotational circulation (Sane & Dickinson 2002), added mass of a flat plate,
// and a simple body drag. Local velocities include flapping, body translation
// and rotation and a uniform wind. See docs/method.md for the equations.
#pragma once

#include "flapfsi/aero/aero_model.hpp"
#include "flapfsi/kinematics/morphology.hpp"

#include <limits>
#include <string>
#include <vector>

namespace flapfsi::aero {

/// Translational force coefficients as functions of the angle of attack.
enum class CoefficientModel {
  dickinson1999,  ///< C_L = 0.225 + 1.58 sin(2.13α − 7.20°), C_D = 1.92 − 1.55 cos(2.04α − 9.82°)
  wang2004,       ///< C_L = 1.2 sin 2α, C_D = 1.4 − cos 2α
};
CoefficientModel parse_coefficient_model(const std::string& name);
std::string to_string(CoefficientModel m);

/// C_L and C_D at a signed angle of attack α in (−π, π] (rad). The fits are
/// defined on [0°, 90°]; elsewhere the acute angle between wind and chord is
/// used and lift takes the sign of sin 2α, so the model is defined for every
/// α, including a wing moving trailing edge first.
struct ForceCoefficients {
  double lift = 0.0;
  double drag = 0.0;
};
ForceCoefficients force_coefficients(CoefficientModel model, double alpha_rad);

struct QuasiSteadyParams {
  double air_density_kgpm3 = 1.225;  ///< ISA sea level
  CoefficientModel coefficients = CoefficientModel::dickinson1999;
  int strips_per_wing = 20;
  /// Rotational force coefficient; NaN: Sane & Dickinson's π(0.75 − x̂0)
  /// from the twist-axis position x̂0 of the planform.
  double rotational_coefficient = std::numeric_limits<double>::quiet_NaN();
  bool rotational_force = true;
  bool added_mass = true;
  double body_drag_coefficient = 0.5;  ///< on the body's projected area
  Vec3 wind_W = Vec3::Zero();          ///< uniform air velocity, m/s
};

class QuasiSteadyModel : public AeroModel {
 public:
  QuasiSteadyModel(const kinematics::FlyerMorphology& flyer, const QuasiSteadyParams& params);

  dynamics::WrenchArray compute(const AeroInput& in) override;
  std::string name() const override { return "quasi_steady"; }

  /// Aerodynamic wrench of one wing alone (about its hinge, world axes), for tests.
  dynamics::Wrench wing_wrench(kinematics::WingSide side, const dynamics::PartKinematics& wing) const;
  const QuasiSteadyParams& params() const { return p_; }
  /// Number of strip (Gauss point) evaluations per wing and call.
  int evaluations_per_wing() const { return static_cast<int>(stations_.size()); }

 private:
  struct Station {
    double y_m, chord_m, x_le_m, weight_m;  // spanwise position, chord, LE x, quadrature weight
  };
  QuasiSteadyParams p_;
  std::vector<Station> stations_;
  Vec3 body_semi_axes_ = Vec3::Zero();
};

}  // namespace flapfsi::aero
