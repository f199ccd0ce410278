// Taylor–Green vortex imposed through its exact solution on a bounded box (velocity on the
// faces, pressure by the momentum-equation Neumann condition): observed orders in space and
// time, with and without a meshless patch inside.
#include "catch.hpp"
#include "flow_test_util.hpp"

#include <cmath>
#include <cstdio>

using namespace flapfsi;
using namespace flapfsi::flow;
using flapfsi_test::TaylorGreen;

namespace {
double order(double e_coarse, double e_fine, double ratio = 2.0) {
  return std::log(e_coarse / e_fine) / std::log(ratio);
}

FlowParams tight_params() {
  FlowParams prm;
  prm.tolerance = 1e-10;
  prm.max_iterations = 100;
  return prm;
}

// The box with one meshless patch of radius 0.8 in its middle.
FlowGrid patch_grid(const TaylorGreen& tg, Index cells) {
  MeshlessPatch patch;
  patch.centre = Vec3(0.3 + 0.5 * M_PI, 0.3 + 0.5 * M_PI, 0.0);
  patch.radius = 0.8;
  return make_box_grid(flapfsi_test::taylor_green_box(tg, cells), std::vector<MeshlessPatch>{patch},
                       default_flow_stencil_options(2));
}

// Errors at t = 0.4 on 16, 32 and 64 cells with dt proportional to h (cells / 4 steps): the
// time error then falls at least as fast as the space error.
template <class MakeGrid>
std::vector<double> space_study(const TaylorGreen& tg, MakeGrid make_grid, std::vector<Index>* gfd_nodes = nullptr) {
  std::vector<double> e;
  for (Index cells : {16, 32, 64}) {
    FlowGrid g = make_grid(cells);
    if (gfd_nodes) gfd_nodes->push_back(g.count(NodeOrigin::meshless) + g.count(NodeOrigin::cartesian_interface));
    e.push_back(flapfsi_test::taylor_green_error(std::move(g), tg, 0.4, static_cast<int>(cells / 4), tight_params()));
  }
  return e;
}
}  // namespace

TEST_CASE("Taylor-Green on Cartesian nodes: second order in space") {
  const TaylorGreen tg;
  const std::vector<double> e =
      space_study(tg, [&](Index cells) { return make_box_grid(flapfsi_test::taylor_green_box(tg, cells)); });
  const double p1 = order(e[0], e[1]), p2 = order(e[1], e[2]);
  std::printf("TG Cartesian space: errors %.3e %.3e %.3e, orders %.2f %.2f\n", e[0], e[1], e[2], p1, p2);
  CHECK(p1 >= 1.8);
  CHECK(p2 >= 1.8);
  CHECK(e[2] < 1e-3);
}

TEST_CASE("Taylor-Green on Cartesian nodes: second order in time (Crank-Nicolson)") {
  const TaylorGreen tg;
  const double T = 0.4;
  FlowParams prm;
  prm.tolerance = 1e-12;
  const FlowGrid grid = make_box_grid(flapfsi_test::taylor_green_box(tg, 32));
  // Self-convergence on one grid: differences between successive halvings of dt (from 32
  // steps on: below that the start-up transient of the extrapolations still shows).
  std::vector<FlowState> s(4);
  const int steps[4] = {32, 64, 128, 256};
  for (int k = 0; k < 4; ++k) flapfsi_test::taylor_green_error(grid, tg, T, steps[k], prm, &s[static_cast<std::size_t>(k)]);
  auto diff = [&](int a, int b) {
    return std::max((s[static_cast<std::size_t>(a)].u[0] - s[static_cast<std::size_t>(b)].u[0]).cwiseAbs().maxCoeff(),
                    (s[static_cast<std::size_t>(a)].u[1] - s[static_cast<std::size_t>(b)].u[1]).cwiseAbs().maxCoeff());
  };
  const double d1 = diff(0, 1), d2 = diff(1, 2), d3 = diff(2, 3);
  std::printf("TG time: differences %.3e %.3e %.3e, orders %.2f %.2f\n", d1, d2, d3, order(d1, d2), order(d2, d3));
  CHECK(order(d1, d2) >= 1.8);
  CHECK(order(d2, d3) >= 1.8);
}

TEST_CASE("Taylor-Green with a meshless patch inside: second order in space") {
  const TaylorGreen tg;
  std::vector<Index> meshless;
  const std::vector<double> e = space_study(tg, [&](Index cells) { return patch_grid(tg, cells); }, &meshless);
  const double p1 = order(e[0], e[1]), p2 = order(e[1], e[2]);
  std::printf("TG meshless patch: GFD nodes %ld %ld %ld, errors %.3e %.3e %.3e, orders %.2f %.2f\n",
              static_cast<long>(meshless[0]), static_cast<long>(meshless[1]), static_cast<long>(meshless[2]),
              e[0], e[1], e[2], p1, p2);
  CHECK(meshless[0] > 20);
  CHECK(p1 >= 1.8);
  CHECK(p2 >= 1.8);
}

TEST_CASE("Taylor-Green with a meshless patch: time error of order dt h^2 (total pressure form)") {
  // On grids with GFD fluid nodes the solver uses the total pressure form (stable there; the
  // incremental form is not, see docs/method.md). Its approximate projection leaves a time
  // error C dt h^2: first order in dt at fixed h, falling like h^2 under refinement.
  const TaylorGreen tg;
  const double T = 0.4;
  FlowParams prm;
  prm.tolerance = 1e-11;
  prm.max_iterations = 100;
  // The biharmonic filter acts once per step (it damps the per-step growth of the approximate
  // projection), so its error grows like alpha h^4 T / dt and would mask the splitting error in
  // a time-refinement study; it is off here (stable over this short horizon).
  prm.gfd_filter = 0.0;
  double first_diff[2] = {0.0, 0.0};
  int level = 0;
  for (Index cells : {32, 64}) {
    const FlowGrid g = patch_grid(tg, cells);
    std::vector<FlowState> s(3);
    const int steps[3] = {16, 32, 64};
    for (int k = 0; k < 3; ++k) flapfsi_test::taylor_green_error(g, tg, T, steps[k], prm, &s[static_cast<std::size_t>(k)]);
    auto diff = [&](int a, int b) {
      return (s[static_cast<std::size_t>(a)].u[0] - s[static_cast<std::size_t>(b)].u[0]).cwiseAbs().maxCoeff();
    };
    const double d1 = diff(0, 1), d2 = diff(1, 2);
    std::printf("TG meshless time (%ld cells): differences %.3e %.3e, order %.2f\n", static_cast<long>(cells), d1, d2, order(d1, d2));
    // On the coarse level the O(dt^2) and O(dt h^2) parts are of similar size (measured order
    // 0.4); the fine level shows the first-order O(dt h^2) term.
    if (cells == 64) CHECK(order(d1, d2) >= 0.8);
    first_diff[level++] = d1;
  }
  std::printf("TG meshless time: h -> h/2 reduces the dt error by %.2f\n", first_diff[0] / first_diff[1]);
  CHECK(first_diff[0] / first_diff[1] >= 3.0);
}
