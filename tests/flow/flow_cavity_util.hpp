// Lid-driven cavity (Ghia, Ghia & Shin 1982) helpers shared by the cavity test and drivers.
#pragma once

#include "flapfsi/flow/flow_grid.hpp"

namespace flapfsi_test {

/// Unit square, lid u = (1, 0) on y = 1, no-slip elsewhere (the corners belong to the side walls).
inline flapfsi::flow::BoxSpec cavity_box(flapfsi::Index cells) {
  flapfsi::flow::BoxSpec box;
  box.dim = 2;
  box.lo = flapfsi::Vec3::Zero();
  box.hi = flapfsi::Vec3(1.0, 1.0, 0.0);
  box.cells = cells;
  box.faces[3] = flapfsi::flow::BoundaryCondition::moving_wall(flapfsi::Vec3(1.0, 0.0, 0.0));
  return box;
}

}  // namespace flapfsi_test
