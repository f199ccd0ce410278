// Taylor–Green vortex (validation/taylor_green.md) and helpers shared by the flow tests and
// bench_flow.
#pragma once

#include "flapfsi/flow/flow_grid.hpp"
#include "flapfsi/flow/projection.hpp"

#include <cmath>

namespace flapfsi_test {

using flapfsi::Vec3;

struct TaylorGreen {
  double nu = 0.1;
  Vec3 u(const Vec3& x, double t) const {
    const double e = std::exp(-2.0 * nu * t);
    return Vec3(std::cos(x.x()) * std::sin(x.y()) * e, -std::sin(x.x()) * std::cos(x.y()) * e, 0.0);
  }
  Vec3 dudt(const Vec3& x, double t) const { return -2.0 * nu * u(x, t); }
  double p(const Vec3& x, double t) const {
    return -(std::cos(2.0 * x.x()) + std::cos(2.0 * x.y())) / 4.0 * std::exp(-4.0 * nu * t);
  }
};

/// Box [0.3, 0.3 + pi]² with the exact velocity on every face.
inline flapfsi::flow::BoxSpec taylor_green_box(const TaylorGreen& tg, flapfsi::Index cells) {
  flapfsi::flow::BoxSpec box;
  box.dim = 2;
  box.lo = Vec3(0.3, 0.3, 0.0);
  box.hi = Vec3(0.3 + M_PI, 0.3 + M_PI, 0.0);
  box.cells = cells;
  for (auto& f : box.faces)
    f = flapfsi::flow::BoundaryCondition::prescribed(
        [tg](const Vec3& x, double t) { return tg.u(x, t); },
        [tg](const Vec3& x, double t) { return tg.dudt(x, t); });
  return box;
}

/// Runs to t_end with n_steps and returns the max velocity error against the exact solution.
inline double taylor_green_error(flapfsi::flow::FlowGrid grid, const TaylorGreen& tg, double t_end,
                                 int n_steps, flapfsi::flow::FlowParams params,
                                 flapfsi::flow::FlowState* final_state = nullptr) {
  params.reynolds = 1.0 / tg.nu;
  params.dt = t_end / n_steps;
  flapfsi::flow::ProjectionSolver s(std::move(grid), params);
  s.initialise([&](const Vec3& x, double t) { return tg.u(x, t); },
               [&](const Vec3& x, double t) { return tg.p(x, t); });
  for (int k = 0; k < n_steps; ++k) s.step();
  double err = 0.0;
  for (flapfsi::Index i = 0; i < s.grid().size(); ++i) {
    const Vec3 ue = tg.u(s.grid().x[static_cast<std::size_t>(i)], s.state().t);
    err = std::max(err, std::hypot(s.state().u[0][i] - ue.x(), s.state().u[1][i] - ue.y()));
  }
  if (final_state) *final_state = s.state();
  return err;
}

}  // namespace flapfsi_test
