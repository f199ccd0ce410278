// The one aerodynamics interface: given the time and the motion of every part
// (pose, velocity, acceleration), return the aerodynamic wrench on each part.
// The quasi-steady model implements it now; the CFD solver will too, which is
// why it is told about time steps and re-iterations of a step.
#pragma once

#include "flapfsi/dynamics/multibody.hpp"

#include <string>

namespace flapfsi::aero {

struct AeroInput {
  double t_s = 0.0;
  /// Poses, velocities and accelerations of body, left and right wing. The
  /// accelerations are those of the prescribed wing motion with the body's
  /// own acceleration taken as zero (see MultibodyFlyer::part_kinematics).
  const dynamics::PartArray* parts = nullptr;
  /// True when the FSI loop evaluates the same time step again.
  bool reiteration = false;
};

class AeroModel : public dynamics::LoadModel {
 public:
  /// Wrench on each part: force and couple in world axes about the given point.
  virtual dynamics::WrenchArray compute(const AeroInput& in) = 0;
  /// A new time step [t, t + dt] starts / was accepted (CFD keeps state).
  virtual void begin_step(double /*t_s*/, double /*dt_s*/) {}
  virtual void accept_step() {}
  virtual std::string name() const = 0;

  dynamics::WrenchArray loads(double t_s, const dynamics::PartArray& parts) override {
    return compute({t_s, &parts, false});
  }
};

}  // namespace flapfsi::aero
