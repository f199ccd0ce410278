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

namespace {
// Differences of u_x between successive halvings of dt (16 ... 128 steps to t = 0.4) on the
// patch grid with `cells` cells.
std::vector<double> patch_dt_differences(const TaylorGreen& tg, Index cells, const FlowParams& prm) {
  const FlowGrid g = patch_grid(tg, cells);
  std::vector<FlowState> s(4);
  const int steps[4] = {16, 32, 64, 128};
  for (int k = 0; k < 4; ++k) flapfsi_test::taylor_green_error(g, tg, 0.4, steps[k], prm, &s[static_cast<std::size_t>(k)]);
  std::vector<double> d;
  for (std::size_t k = 0; k + 1 < 4; ++k) d.push_back((s[k].u[0] - s[k + 1].u[0]).cwiseAbs().maxCoeff());
  return d;
}
}  // namespace

TEST_CASE("Taylor-Green with a meshless patch: second order in time (relaxed total form)") {
  // The default on grids with GFD nodes: the Poisson source D(u* − uⁿ)/Δt + D(uⁿ + u^{n+1})/(2τ)
  // makes a step Crank–Nicolson for one fixed semi-discrete system, the GFD filter included
  // (its strength is a rate), so the dt error is O(dt²) on every grid and for any τ.
  const TaylorGreen tg;
  for (double tau : {0.0, 0.05}) {  // 0: h_min / U
    FlowParams prm = tight_params();
    prm.divergence_relaxation_time = tau;
    for (Index cells : {32, 64}) {
      const std::vector<double> d = patch_dt_differences(tg, cells, prm);
      std::printf("TG meshless time, relaxed (tau %s, %ld cells): differences %.3e %.3e %.3e, orders %.2f %.2f\n",
                  tau > 0.0 ? "0.05" : "h_min/U", static_cast<long>(cells), d[0], d[1], d[2], order(d[0], d[1]),
                  order(d[1], d[2]));
      CHECK(order(d[0], d[1]) >= 1.8);
      CHECK(order(d[1], d[2]) >= 1.8);
    }
  }
}

TEST_CASE("Taylor-Green with a meshless patch: the per-step total form is first order in time") {
  // pressure_form = "total" removes all of D uⁿ every step; with the approximate projection
  // (DG ≠ ∇² on GFD rows) that ties a splitting error C dt h² to the step: first order at fixed
  // h, 4-5x smaller per halving of h (why "relaxed" is the default; docs/method.md).
  const TaylorGreen tg;
  FlowParams prm = tight_params();
  prm.pressure_form = "total";
  prm.gfd_filter = 0.0;
  const std::vector<double> d32 = patch_dt_differences(tg, 32, prm), d64 = patch_dt_differences(tg, 64, prm);
  std::printf("TG meshless time, total: 32 cells differences %.3e %.3e, 64 cells %.3e %.3e (orders %.2f, %.2f)\n",
              d32[0], d32[1], d64[0], d64[1], order(d32[0], d32[1]), order(d64[0], d64[1]));
  CHECK(order(d64[0], d64[1]) < 1.3);
  CHECK(d32[0] / d64[0] >= 3.0);
}

TEST_CASE("a relaxed-form iteration that cannot converge names the relaxation time") {
  // Δt = 40 τ: the projection iteration amplifies divergence modes by about Δt/(2τ) λ.
  const TaylorGreen tg;
  FlowParams prm = tight_params();
  prm.max_iterations = 30;
  prm.divergence_relaxation_time = 0.0025;
  prm.reynolds = 1.0 / tg.nu;
  prm.dt = 0.1;
  ProjectionSolver s(patch_grid(tg, 32), prm);
  s.initialise([&](const Vec3& x, double t) { return tg.u(x, t); });
  try {
    s.step();
    FAIL("expected the projection iteration to fail");
  } catch (const FlowDivergence& e) {
    CHECK((e.reason() == "projection" || e.reason() == "momentum"));  // (a run-away iterate breaks BiCGStab)
    CHECK_THAT(std::string(e.what()), flapfsi_test::contains("is 40 times the divergence relaxation time 0.0025: reduce dt or raise divergence_relaxation_time"));
  }
  CHECK(s.state().step == 0);
}

TEST_CASE("the first iterate's extrapolation: error of order degree + 1 in dt, fewer iterations, the same steps") {
  // FlowParams::extrapolation_order: the first iterate is the last steps' u and q extrapolated
  // in time; on a smooth flow its distance from the step's solution (the first iteration's
  // change, StepReport::first_change) falls as dt^(degree + 1). The fixed point is not
  // touched: the end states agree to the iteration tolerance. Both pressure forms: the
  // Cartesian box (incremental, φ extrapolated) and the meshless patch (relaxed, q itself).
  const TaylorGreen tg;
  const double T = 0.4;
  for (const bool patch : {false, true}) {
    const FlowGrid grid = patch ? patch_grid(tg, 32) : make_box_grid(flapfsi_test::taylor_green_box(tg, 32));
    double first[3][3] = {};  // [degree][dt]: the last step's first change
    int iterations[3] = {0, 0, 0};  // at the finest dt
    FlowState end[3];
    const int steps[3] = {8, 16, 32};
    for (int degree = 0; degree < 3; ++degree)
      for (int k = 0; k < 3; ++k) {
        FlowParams prm = tight_params();
        prm.extrapolation_order = degree;
        prm.reynolds = 1.0 / tg.nu;
        prm.dt = T / steps[k];
        ProjectionSolver s(grid, prm);
        s.initialise([&](const Vec3& x, double t) { return tg.u(x, t); },
                     [&](const Vec3& x, double t) { return tg.p(x, t); });
        StepReport r;
        for (int step = 0; step < steps[k]; ++step) {
          r = s.step();
          if (k == 2) iterations[degree] += r.iterations;
        }
        first[degree][k] = r.first_change;
        if (k == 2) end[degree] = s.state();
      }
    for (int degree = 0; degree < 3; ++degree) {
      const double p1 = order(first[degree][0], first[degree][1]), p2 = order(first[degree][1], first[degree][2]);
      std::printf("TG %s, first iterate of degree %d: first change %.3e %.3e %.3e, orders %.2f %.2f; "
                  "%d projection iterations in %d steps\n",
                  patch ? "meshless patch" : "Cartesian", degree, first[degree][0], first[degree][1], first[degree][2],
                  p1, p2, iterations[degree], steps[2]);
      CHECK(p2 >= degree + 1 - 0.25);  // the expected order, less a quarter
      double du = 0.0;
      for (int c = 0; c < 2; ++c)
        du = std::max(du, (end[degree].u[static_cast<std::size_t>(c)] - end[0].u[static_cast<std::size_t>(c)]).cwiseAbs().maxCoeff());
      CHECK(du < 1e-8);  // the same steps: 100 x the iteration tolerance over 32 steps
    }
    CHECK(iterations[2] < iterations[1]);
    CHECK(iterations[1] < iterations[0]);
  }
}
