// Flow solver contracts: bad input rejected with a clear error, a diverging step stops with a
// FlowDivergence and keeps the last good state, Krylov (Jacobi on the assembled matrix,
// multigrid on the hybrid operator) and direct pressure solves agree, the
// singular all-Neumann pressure has zero mean, field output is a readable VTK file, wall
// tractions of exact fields converge.
#include "catch.hpp"
#include "flow_cavity_util.hpp"
#include "flow_test_util.hpp"

#include "flapfsi/flow/output.hpp"

#include <fmt/format.h>

#include <cstdio>
#include <functional>
#include <fstream>
#include <sstream>

using namespace flapfsi;
using namespace flapfsi::flow;
using flapfsi_test::contains;

TEST_CASE("bad flow input gets a clear error") {
  BoxSpec box = flapfsi_test::cavity_box(8);
  box.faces[0].type = "slip";
  try {
    make_box_grid(box);
    FAIL("expected ConfigError");
  } catch (const ConfigError& e) {
    CHECK_THAT(std::string(e.what()), contains("unknown type \"slip\""));
    CHECK_THAT(std::string(e.what()), contains("no_slip, moving_wall, velocity, outflow, far_field"));
  }
  BoxSpec odd = flapfsi_test::cavity_box(8);
  odd.hi = Vec3(1.05, 1.0, 0.0);
  CHECK_THROWS_AS(make_box_grid(odd), ConfigError);
  FlowParams p;
  p.reynolds = -1.0;
  CHECK_THROWS_AS(p.validate(), ConfigError);
  p = FlowParams{};
  p.pressure_solver = "cg_magic";
  CHECK_THROWS_AS(p.validate(), ConfigError);
  p = FlowParams{};
  p.momentum_forcing = 1.5;
  CHECK_THROWS_WITH(p.validate(), contains("momentum_forcing must lie in [0, 1]"));
  p = FlowParams{};
  p.pressure_forcing = -0.1;
  CHECK_THROWS_WITH(p.validate(), contains("pressure_forcing must lie in [0, 1]"));
  p = FlowParams{};
  p.gfd_filter_sweeps = -1;
  CHECK_THROWS_WITH(p.validate(), contains("gfd_filter_sweeps must lie in [0, 50]"));
  p = FlowParams{};
  p.extrapolation_order = 3;
  CHECK_THROWS_WITH(p.validate(), contains("extrapolation_order must be 0, 1 or 2"));
  p = FlowParams{};
  p.convergence_rate_steps = -1;
  CHECK_THROWS_WITH(p.validate(), contains("convergence_rate_steps must be >= 0"));
  MeshlessPatch near_wall;
  near_wall.centre = Vec3(0.1, 0.5, 0.0);
  near_wall.radius = 0.3;
  CHECK_THROWS_AS(make_box_grid(flapfsi_test::cavity_box(16), std::vector<MeshlessPatch>{near_wall},
                                default_flow_stencil_options(2)),
                  ConfigError);
}

TEST_CASE("a diverging step stops with FlowDivergence and keeps the last good state") {
  // Far too large a step for the fixed-point iteration: the lid moves 20 cells per step.
  FlowParams bad;
  bad.reynolds = 1e4;
  bad.dt = 0.6;
  bad.max_iterations = 8;
  bad.cfl_max = 1e9;
  ProjectionSolver t(make_box_grid(flapfsi_test::cavity_box(32)), bad);
  t.initialise([](const Vec3&, double) { return Vec3::Zero(); });
  long good_steps = 0;
  bool threw = false;
  try {
    for (int k = 0; k < 20; ++k) {
      t.step();
      ++good_steps;
    }
  } catch (const FlowDivergence& e) {
    threw = true;
    CHECK((e.reason() == "projection" || e.reason() == "nan" || e.reason() == "cfl"));
    CHECK_THAT(std::string(e.what()), contains(fmt::format("at step {}", good_steps + 1)));
    CHECK_THAT(std::string(e.what()), contains("at node"));
  }
  REQUIRE(threw);
  // The state is the last accepted step: its step count and time, finite fields.
  CHECK(t.state().step == good_steps);
  CHECK(t.state().t == Approx(good_steps * bad.dt));
  CHECK(std::isfinite(t.state().u[0].cwiseAbs().maxCoeff()));
  CHECK(std::isfinite(t.state().p.cwiseAbs().maxCoeff()));
  // The CFL guard.
  FlowParams prm;
  prm.reynolds = 1e4;
  FlowParams cfl = prm;
  cfl.dt = 0.2;
  cfl.cfl_max = 1.0;
  cfl.max_iterations = 200;
  ProjectionSolver c(make_box_grid(flapfsi_test::cavity_box(16)), cfl);
  c.initialise([](const Vec3&, double) { return Vec3::Zero(); });
  const long before = c.state().step;
  try {
    c.step();
    FAIL("expected a CFL stop");
  } catch (const FlowDivergence& e) {
    CHECK(e.reason() == "cfl");
    CHECK_THAT(std::string(e.what()), contains("exceeds cfl_max"));
  }
  CHECK(c.state().step == before);
}

TEST_CASE("Krylov and direct pressure solves agree; the singular pressure has zero mean") {
  const flapfsi_test::TaylorGreen tg;
  FlowParams prm;
  prm.tolerance = 1e-12;
  prm.max_iterations = 100;
  MeshlessPatch patch;
  patch.centre = Vec3(0.3 + 0.5 * M_PI, 0.3 + 0.5 * M_PI, 0.0);
  patch.radius = 0.8;
  const FlowGrid g = make_box_grid(flapfsi_test::taylor_green_box(tg, 16), std::vector<MeshlessPatch>{patch},
                                   default_flow_stencil_options(2));
  FlowState direct, krylov;
  flapfsi_test::taylor_green_error(g, tg, 0.2, 4, prm, &direct);
  FlowParams kp = prm;
  kp.pressure_solver = "krylov";
  kp.krylov.with_type("gmres").with_restart(80).with_rtol(1e-13).with_max_iterations(4000);
  flapfsi_test::taylor_green_error(g, tg, 0.2, 4, kp, &krylov);
  const double du = (direct.u[0] - krylov.u[0]).cwiseAbs().maxCoeff();
  const double dp = (direct.p - krylov.p).cwiseAbs().maxCoeff();
  std::printf("krylov vs direct: max |du| %.2e, max |dp| %.2e\n", du, dp);
  CHECK(du < 1e-8);
  CHECK(dp < 1e-7);
  CHECK(std::abs(direct.p.mean()) < 1e-12);
}

namespace {
// Runs `steps` steps of the grid with the given parameters; returns the final state and the
// most pressure iterations of any step divided by its projection iterations.
FlowState run_steps(const FlowGrid& g, const FlowParams& prm, const Vec3& u0, int steps,
                    double* pressure_its_per_solve = nullptr) {
  ProjectionSolver s(g, prm);
  s.initialise([&](const Vec3&, double) { return u0; }, {});
  double worst = 0.0;
  for (int k = 0; k < steps; ++k) {
    const StepReport r = s.step();
    worst = std::max(worst, static_cast<double>(r.pressure_iterations) / r.iterations);
  }
  if (pressure_its_per_solve) *pressure_its_per_solve = worst;
  return s.state();
}
}  // namespace

TEST_CASE("multigrid on the hybrid pressure operator agrees with the direct solve") {
  FlowParams prm;
  prm.reynolds = 100.0;
  prm.tolerance = 1e-10;
  prm.max_iterations = 100;
  FlowParams mg = prm;
  mg.pressure_solver = "krylov";
  mg.krylov.with_type("bicgstab").with_preconditioner("multigrid").with_rtol(1e-12).with_max_iterations(500);
  struct Case {
    const char* name;
    FlowGrid grid;
    Vec3 u0;
    double max_its;  // pressure iterations per solve
  };
  std::vector<Case> cases;
  {  // 3-D lid-driven cavity, 16³ cells: all Cartesian, singular all-Neumann pressure
    BoxSpec b = flapfsi_test::cavity_box(16);
    b.dim = 3;
    b.hi = Vec3(1.0, 1.0, 1.0);
    cases.push_back({"3-D cavity 16^3", make_box_grid(b), Vec3::Zero(), 10.0});
  }
  {  // 2-D cylinder: inflow, outflow (p = 0 face), a layered cloud around the body
    const BoxSpec b = free_stream_box(2, Vec3(-4.0, -4.0, 0.0), Vec3(12.0, 4.0, 0.0), 32);
    CircleBody body;
    body.radius = 0.5;
    body.layers = 6;
    // (33.5 per solve with Jacobi on the cloud rows, 4.5 with the exact block solve: measured)
    cases.push_back({"2-D cylinder", make_box_grid(b, std::vector<CircleBody>{body}, default_flow_stencil_options(2)),
                     Vec3(1.0, 0.0, 0.0), 10.0});
  }
  for (const Case& c : cases) {
    const FlowState d = run_steps(c.grid, prm, c.u0, 3);
    double its = 0.0;
    const FlowState k = run_steps(c.grid, mg, c.u0, 3, &its);
    double du = 0.0;
    for (int comp = 0; comp < c.grid.dim; ++comp)
      du = std::max(du, (d.u[static_cast<std::size_t>(comp)] - k.u[static_cast<std::size_t>(comp)]).cwiseAbs().maxCoeff());
    const double dp = (d.p - k.p).cwiseAbs().maxCoeff() / std::max(1e-300, d.p.cwiseAbs().maxCoeff());
    std::printf("%s: multigrid vs direct max |du| %.2e, max |dp|/max|p| %.2e, <= %.1f pressure iterations per solve\n",
                c.name, du, dp, its);
    CHECK(du < 1e-8);
    CHECK(dp < 1e-7);
    CHECK(its <= c.max_its);
  }
}

TEST_CASE("a sphere's layered cloud: surface quadrature, validation, multigrid vs direct pressure") {
  const BoxSpec b = free_stream_box(3, Vec3(-2.5, -2.5, -2.5), Vec3(2.5, 2.5, 2.5), 20);
  SphereBody sphere;
  sphere.radius = 0.5;
  sphere.layers = 4;
  const FlowGrid g = make_box_grid(b, std::vector<SphereBody>{sphere}, default_flow_stencil_options(3));
  const Index surface = g.count(NodeOrigin::meshless_surface), cloud = g.count(NodeOrigin::meshless);
  std::printf("sphere grid: %ld nodes, %ld surface, %ld cloud, %ld interface, h_min %.3f\n",
              static_cast<long>(g.size()), static_cast<long>(surface), static_cast<long>(cloud),
              static_cast<long>(g.count(NodeOrigin::cartesian_interface)), g.h_min);
  CHECK(surface >= 100);
  CHECK(cloud > 2 * surface);
  double area = 0.0;
  for (Index i = 0; i < g.size(); ++i) area += g.surface_weight[static_cast<std::size_t>(i)];
  CHECK(std::abs(area - M_PI) < 1e-12);  // 4 pi r², r = 1/2
  // Surface quadrature: p = x exerts F = −∫ ∇p dV = −(4/3) pi r³ e_x on the body; a uniform
  // pressure exerts none.
  FlowParams prm;
  prm.reynolds = 100.0;
  prm.tolerance = 1e-9;
  prm.max_iterations = 60;
  {
    ProjectionSolver s(g, prm);
    s.initialise([](const Vec3&, double) { return Vec3::Zero(); }, [](const Vec3& x, double) { return x.x() + 2.0; });
    const PartLoad l = s.loads(Vec3::Zero()).at(0);
    const double volume = 4.0 / 3.0 * M_PI * 0.125;
    std::printf("sphere: force of p = x + 2: (%.5f, %.2e, %.2e), expected (%.5f, 0, 0)\n", l.force.x(), l.force.y(),
                l.force.z(), -volume);
    CHECK(std::abs(l.force.x() + volume) < 0.01 * volume);
    CHECK(std::abs(l.force.y()) < 0.01 * volume);
    CHECK(std::abs(l.force.z()) < 0.01 * volume);
  }
  // Two steps of the impulsively started sphere: multigrid-preconditioned BiCGStab on the hybrid
  // operator (lattice multigrid, Jacobi on the cloud) equals the direct solve.
  FlowParams mg = prm;
  mg.pressure_solver = "krylov";
  mg.krylov.with_type("bicgstab").with_preconditioner("multigrid").with_rtol(1e-12).with_max_iterations(2000);
  const FlowState d = run_steps(g, prm, Vec3(1.0, 0.0, 0.0), 2);
  double its = 0.0;
  const FlowState k = run_steps(g, mg, Vec3(1.0, 0.0, 0.0), 2, &its);
  double du = 0.0;
  for (int c = 0; c < 3; ++c)
    du = std::max(du, (d.u[static_cast<std::size_t>(c)] - k.u[static_cast<std::size_t>(c)]).cwiseAbs().maxCoeff());
  std::printf("sphere: multigrid vs direct max |du| %.2e, <= %.1f pressure iterations per solve\n", du, its);
  CHECK(du < 1e-8);
  CHECK(its <= 10.0);  // 24.3 with Jacobi on the cloud rows, 5.8 with the block solve (measured)
  CHECK(d.u[0].allFinite());
}

namespace {
// The loads of an exact field set on a grid, and the x-force of the flow's own strain,
// ν(G + Gᵀ)n from the grid's (2nd-order) gradient rows with its normal part kept (the
// traction before 2026-12-17).
struct WallTraction {
  PartLoad load;
  double strain_force_x = 0.0;
};
WallTraction wall_traction(FlowGrid grid, double radius, const std::function<Vec3(const Vec3&)>& u,
                           const std::function<double(const Vec3&)>& p) {
  FlowParams prm;
  prm.reynolds = 100.0;
  prm.pressure_solver = "krylov";
  prm.krylov.with_type("bicgstab").with_preconditioner("jacobi");
  ProjectionSolver s(std::move(grid), prm);
  const auto inside = [&](const Vec3& x) { return x.norm() < radius - 1e-9; };
  s.initialise([&](const Vec3& x, double) { return inside(x) ? Vec3::Zero().eval() : u(x); },
               [&](const Vec3& x, double) { return inside(x) ? 0.0 : p(x); });
  WallTraction out;
  out.load = s.loads().at(0);
  const FlowGrid& g = s.grid();
  const auto ops = gfd::node_operators(g.dim);
  for (Index i = 0; i < g.size(); ++i) {
    const auto si = static_cast<std::size_t>(i);
    if (g.part[si] < 0) continue;
    Mat3 G = Mat3::Zero();
    for (int a = 0; a < g.dim; ++a)
      for (int c = 0; c < g.dim; ++c)
        G(a, c) = g.stencils.apply(i, ops[static_cast<std::size_t>(c)], s.state().u[static_cast<std::size_t>(a)]);
    out.strain_force_x += ((G + G.transpose()) * (-g.normal[si])).x() / prm.reynolds * g.surface_weight[si];
  }
  return out;
}
// The sphere case's cloud shape (0.2 h surface spacing, 14 layers) around r = 1/2 at lattice
// spacing 7/cells in [−3.5, 3.5]³.
FlowGrid traction_sphere_grid(Index cells) {
  SphereBody sphere;
  sphere.radius = 0.5;
  sphere.layers = 14;
  sphere.surface_spacing_h = 0.2;
  return make_box_grid(free_stream_box(3, Vec3(-3.5, -3.5, -3.5), Vec3(3.5, 3.5, 3.5), cells),
                       std::vector<SphereBody>{sphere}, default_flow_stencil_options(3));
}
// The cylinder case's cloud (default 0.5 h surface spacing, 10 layers) at spacing 4/cells in
// [−2, 2]².
FlowGrid traction_circle_grid(Index cells) {
  CircleBody body;
  body.radius = 0.5;
  body.layers = 10;
  return make_box_grid(free_stream_box(2, Vec3(-2.0, -2.0, 0.0), Vec3(2.0, 2.0, 0.0), cells),
                       std::vector<CircleBody>{body}, default_flow_stencil_options(2));
}
}  // namespace

TEST_CASE("wall tractions converge on a boundary-layer profile and on Stokes flow past a sphere") {
  // (1) A boundary-layer-like no-slip field around the sphere, u = (1 − e^{−(r−a)/δ}) (eₓ −
  // (eₓ·r̂) r̂), δ = 0.07 (about √(νa/U) at Re = 100): wall traction ν/δ (eₓ − nₓ n), exact
  // x-force ν/δ · (8/3) π a². (2) Stokes flow past the sphere (U = eₓ, μ = ν = 0.01): viscous
  // 4πμaU, pressure 2πμaU (Stokes 1851), the normal viscous stress zero on the wall.
  const double a = 0.5, nu = 0.01, delta = 0.07;
  const auto bl = [&](const Vec3& x) {
    const double r = x.norm();
    const Vec3 rh = x / r;
    return ((1.0 - std::exp(-(r - a) / delta)) * (Vec3::UnitX() - rh.x() * rh)).eval();
  };
  const auto stokes_u = [&](const Vec3& x) {
    const double r = x.norm(), r3 = r * r * r;
    const Vec3 U = Vec3::UnitX();
    return (U - 0.75 * a * (U / r + U.dot(x) * x / r3) - 0.25 * a * a * a * (U / r3 - 3.0 * U.dot(x) * x / (r3 * r * r))).eval();
  };
  const auto stokes_p = [&](const Vec3& x) { return -1.5 * nu * a * x.x() / std::pow(x.norm(), 3); };
  const double bl_exact = nu / delta * 8.0 / 3.0 * M_PI * a * a;
  const double stokes_v = 4.0 * M_PI * nu * a, stokes_p_exact = 2.0 * M_PI * nu * a;
  double bl_err[2], stokes_err[2];
  const Index cells[2] = {28, 42};  // h = D/4, D/6
  for (int k = 0; k < 2; ++k) {
    const WallTraction w = wall_traction(traction_sphere_grid(cells[k]), a, bl, [](const Vec3&) { return 0.0; });
    bl_err[k] = w.load.force_viscous.x() / bl_exact - 1.0;
    const double strain_err = w.strain_force_x / bl_exact - 1.0;
    const WallTraction st = wall_traction(traction_sphere_grid(cells[k]), a, stokes_u, stokes_p);
    stokes_err[k] = st.load.force_viscous.x() / stokes_v - 1.0;
    const double p_err = st.load.force_pressure.x() / stokes_p_exact - 1.0;
    std::printf("h = D/%d: boundary layer: loads %+.2f %% (the flow's 2nd-order strain, normal part kept: "
                "%+.2f %%); Stokes: viscous %+.2f %%, pressure %+.2f %%, |F_y|, |F_z| %.1e\n",
                2 * (k + 2), 100 * bl_err[k], 100 * strain_err, 100 * stokes_err[k], 100 * p_err,
                std::max(std::abs(st.load.force.y()), std::abs(st.load.force.z())));
    // Measured: boundary layer −6.7 / −2.8 % (2nd-order strain −15.5 / −8.1 %), Stokes −2.5 /
    // −1.0 %, pressure below 1e-5 (the surface quadrature is exact for p linear in n).
    CHECK(std::abs(bl_err[k]) < 0.5 * std::abs(strain_err));
    CHECK(std::abs(p_err) < 1e-3);
    CHECK(std::max(std::abs(st.load.force.y()), std::abs(st.load.force.z())) < 1e-3 * stokes_v);
  }
  const double bl_order = std::log(bl_err[0] / bl_err[1]) / std::log(1.5);
  const double stokes_order = std::log(stokes_err[0] / stokes_err[1]) / std::log(1.5);
  std::printf("observed orders of the wall traction: boundary layer %.2f, Stokes %.2f\n", bl_order, stokes_order);
  CHECK(std::abs(bl_err[1]) < 0.035);
  CHECK(std::abs(stokes_err[1]) < 0.015);
  CHECK(bl_order >= 1.8);
  CHECK(stokes_order >= 1.8);
  // (3) The 2-D profile around the cylinder's cloud at h = D/10 (the shipped case) and D/15:
  // exact x-force ν/δ · π a.
  double circle_err[2];
  const Index circle_cells[2] = {40, 60};
  for (int k = 0; k < 2; ++k) {
    const WallTraction w = wall_traction(traction_circle_grid(circle_cells[k]), a, bl, [](const Vec3&) { return 0.0; });
    const double exact = nu / delta * M_PI * a;
    circle_err[k] = w.load.force_viscous.x() / exact - 1.0;
    const double strain_err = w.strain_force_x / exact - 1.0;
    std::printf("cylinder, h = D/%d: boundary layer: loads %+.2f %% (2nd-order strain, normal part kept: %+.2f %%)\n",
                10 * (k + 2) / 2, 100 * circle_err[k], 100 * strain_err);
    // Measured: −7.6 / −3.2 % (2nd-order strain −12.5 / −6.5 %).
    CHECK(std::abs(circle_err[k]) < 0.65 * std::abs(strain_err));
    CHECK(std::abs(circle_err[k]) < (k == 0 ? 0.09 : 0.04));
  }
  const double circle_order = std::log(circle_err[0] / circle_err[1]) / std::log(1.5);
  std::printf("observed order of the cylinder's wall traction: %.2f\n", circle_order);
  CHECK(circle_order >= 1.8);
}

namespace {
// A 2-D cylinder (D = 1, 6 cloud layers) in a 16 x 8 box at 32 cells: the impulsive-start grid
// of the iteration tests below.
FlowGrid cylinder_start_grid() {
  const BoxSpec b = free_stream_box(2, Vec3(-4.0, -4.0, 0.0), Vec3(12.0, 4.0, 0.0), 32);
  CircleBody body;
  body.radius = 0.5;
  body.layers = 6;
  return make_box_grid(b, std::vector<CircleBody>{body}, default_flow_stencil_options(2));
}
}  // namespace

TEST_CASE("the GFD filter per each node's own CFL step is wired and keeps the impulsive start finite") {
  // FlowParams::gfd_filter_local_step (the default) scales the filter on node i by h_min/hᵢ
  // (the same on the finest layer, weaker outwards). Its effect on a developed wake is measured
  // on the sphere (docs/validation.md: recirculation length 0.35 → 0.65 D at D/4); here, ten
  // steps of the cylinder's impulsive start with each scaling: both finite, the results different.
  const FlowGrid g = cylinder_start_grid();
  FlowParams prm;
  prm.reynolds = 100.0;
  prm.tolerance = 1e-8;
  prm.max_iterations = 100;
  FlowParams global = prm, local = prm;
  global.gfd_filter_local_step = false;
  CHECK(local.gfd_filter_local_step);  // the default
  const FlowState a = run_steps(g, global, Vec3(1.0, 0.0, 0.0), 10);
  const FlowState b = run_steps(g, local, Vec3(1.0, 0.0, 0.0), 10);
  double du = 0.0;
  for (int c = 0; c < 2; ++c)
    du = std::max(du, (a.u[static_cast<std::size_t>(c)] - b.u[static_cast<std::size_t>(c)]).cwiseAbs().maxCoeff());
  std::printf("filter per node's step: max |du| %.3e against the global scaling after 10 steps\n", du);
  CHECK(a.u[0].allFinite());
  CHECK(b.u[0].allFinite());
  CHECK(b.u[1].allFinite());
  CHECK(du > 1e-6);  // measured 0.21
}

TEST_CASE("projecting the initial velocity of an impulsive start removes part of its divergence") {
  // 2-D cylinder in a uniform stream: u0 = U with no-slip on the surface has ∇·u ~ U/h on the
  // first cloud layers. project_initial removes part of it — not all: the projection is
  // approximate (D G ≠ L) and the no-slip values set again afterwards leave the wall's vortex
  // sheet on the first layer (measured: max 5.30 -> 2.48, L2 19.4 -> 9.1). With the iterate
  // terms lagged (the scheme before 2026-12-17) the first three steps then need fewer
  // projection iterations (measured 64 -> 57); with the default implicit iterate terms the
  // iteration converges fast enough that the saving is gone (measured 38 -> 39), printed only.
  const FlowGrid g = cylinder_start_grid();
  auto max_fluid_div = [&](const ProjectionSolver& s) {
    const VecX d = s.divergence();
    double m = 0.0;
    for (Index i = 0; i < g.size(); ++i)
      if (g.role[static_cast<std::size_t>(i)] == NodeRole::fluid) m = std::max(m, std::abs(d[i]));
    return m;
  };
  double div[2] = {0.0, 0.0}, its[2] = {0.0, 0.0}, its_default[2] = {0.0, 0.0};
  for (int k = 0; k < 2; ++k) {
    FlowParams prm;
    prm.reynolds = 100.0;
    prm.project_initial = k == 1;
    for (const bool lagged : {true, false}) {
      FlowParams p = prm;
      if (lagged) {
        p.relaxed_implicit_divergence = false;
        p.gfd_filter_sweeps = 0;
      }
      ProjectionSolver s(g, p);
      s.initialise([](const Vec3&, double) { return Vec3(1.0, 0.0, 0.0); });
      div[k] = max_fluid_div(s);
      for (int step = 0; step < 3; ++step) (lagged ? its : its_default)[k] += s.step().iterations;
      CHECK(s.state().u[0].allFinite());
    }
  }
  std::printf("initial projection: max |div u| on fluid nodes %.3g -> %.3g; projection iterations in 3 steps %g -> %g "
              "(iterate terms lagged), %g -> %g (default)\n",
              div[0], div[1], its[0], its[1], its_default[0], its_default[1]);
  CHECK(div[0] > 0.5);             // the impulsive start's divergence (O(U/h))
  CHECK(div[1] < 0.6 * div[0]);
  CHECK(its[1] < its[0]);
}

TEST_CASE("implicit iterate terms and inexact inner solves keep the step's result and cut the iterations") {
  // The relaxed form's iterate divergence and the filter's iterate half, lagged by one
  // projection iteration, limit its contraction (FlowParams::relaxed_implicit_divergence,
  // gfd_filter_sweeps); the momentum and pressure solves need not be exact while the iterate
  // is far from the fixed point (momentum_forcing, pressure_forcing). None of this changes the
  // fixed point: the steps' velocities agree to the iteration tolerance, in fewer iterations.
  const FlowGrid g = cylinder_start_grid();
  FlowState end[2];
  int its[2] = {0, 0}, inner[2] = {0, 0};
  for (int k = 0; k < 2; ++k) {
    FlowParams prm;
    prm.reynolds = 100.0;
    prm.tolerance = 1e-9;
    if (k == 0) {  // the scheme before 2026-12-17
      prm.convergence_rate_steps = 0;
      prm.relaxed_implicit_divergence = false;
      prm.gfd_filter_sweeps = 0;
      prm.momentum_forcing = 0.0;
      prm.pressure_forcing = 0.0;
    }
    ProjectionSolver s(g, prm);
    s.initialise([](const Vec3&, double) { return Vec3(1.0, 0.0, 0.0); });
    for (int step = 0; step < 6; ++step) {
      const StepReport r = s.step();
      its[k] += r.iterations;
      inner[k] += r.momentum_iterations;
    }
    end[k] = s.state();
  }
  double du = 0.0;
  for (int c = 0; c < 2; ++c)
    du = std::max(du, (end[0].u[static_cast<std::size_t>(c)] - end[1].u[static_cast<std::size_t>(c)]).cwiseAbs().maxCoeff());
  std::printf("implicit iterate terms, inexact solves: max |du| after 6 steps %.2e; projection iterations %d -> %d, "
              "momentum BiCGStab iterations %d -> %d\n", du, its[0], its[1], inner[0], inner[1]);
  CHECK(du < 2e-8);  // 20 x the iteration tolerance, over 6 steps (measured 3.3e-9)
  CHECK(its[1] < 0.75 * its[0]);  // measured 136 -> 81
  CHECK(inner[1] < inner[0] / 2);
  CHECK(end[1].u[0].allFinite());
}

TEST_CASE("the predictive convergence test stops earlier and keeps the converged steps") {
  // FlowParams::convergence_rate_steps: the iteration also stops when min(1, R) · Δ, the change
  // predicted for the next iteration from the measured contraction rate R, is below the
  // tolerance. Thirty steps of the cylinder's impulsive start with the predictive test and
  // with the measured change only, against a run converged to 1e-13: fewer iterations, and
  // the predictive run stays as close to the converged one as the tolerance allows.
  const FlowGrid g = cylinder_start_grid();
  const int steps = 30;
  FlowState end[3];
  int its[3] = {0, 0, 0};
  double max_rate = 0.0;
  REQUIRE(FlowParams{}.convergence_rate_steps == 10);  // run 1 is the default
  for (int k = 0; k < 3; ++k) {  // 0: measured change only, 1: predictive (the default), 2: reference
    FlowParams prm;
    prm.reynolds = 100.0;
    prm.max_iterations = 200;
    if (k == 0) prm.convergence_rate_steps = 0;
    if (k == 2) {
      prm.convergence_rate_steps = 0;
      prm.tolerance = 1e-13;
    }
    ProjectionSolver s(g, prm);
    s.initialise([](const Vec3&, double) { return Vec3(1.0, 0.0, 0.0); });
    for (int step = 0; step < steps; ++step) {
      const StepReport r = s.step();
      its[k] += r.iterations;
      if (k == 0 || k == 2) CHECK(r.rate == 1.0);
      if (k == 1) max_rate = std::max(max_rate, r.rate);
    }
    end[k] = s.state();
  }
  double du[2] = {0.0, 0.0};
  for (int k = 0; k < 2; ++k)
    for (int c = 0; c < 2; ++c)
      du[k] = std::max(du[k], (end[k].u[static_cast<std::size_t>(c)] - end[2].u[static_cast<std::size_t>(c)]).cwiseAbs().maxCoeff());
  const double tol = FlowParams{}.tolerance;
  std::printf("predictive convergence test: projection iterations %d (measured change) -> %d (predictive), "
              "%d at tolerance 1e-13; max |u - u_converged| after %d steps %.2e -> %.2e (tolerance %.0e), "
              "largest rate used %.3g\n", its[0], its[1], its[2], steps, du[0], du[1], tol, max_rate);
  CHECK(its[1] < its[0]);
  CHECK(max_rate < 1.0);                // a contraction was measured and used
  CHECK(du[1] < steps * tol);           // each step's accepted iterate within the tolerance
  CHECK(du[1] < 10.0 * du[0] + tol);    // and not far from the measured-change rule's
  CHECK(end[1].u[0].allFinite());
}

TEST_CASE("velocity probes: GFD point fits reproduce a cubic field, the wake's reversed length, bad points refused") {
  // u = (r² − a²) (x − 1, 0.5 + 0.2 y): cubic, zero on the cylinder (a = 1/2), prescribed on
  // every box face; behind the body (x > a on the axis) u_x < 0 until x = 1: a reversed
  // region of length exactly 1/2 from the rear point.
  const double a = 0.5;
  const auto field = [a](const Vec3& x, double) {
    const double q = x.x() * x.x() + x.y() * x.y() - a * a;
    return Vec3(q * (x.x() - 1.0), q * (0.5 + 0.2 * x.y()), 0.0);
  };
  BoxSpec b = free_stream_box(2, Vec3(-2.0, -2.0, 0.0), Vec3(2.0, 2.0, 0.0), 40);
  for (auto& f : b.faces) f = BoundaryCondition::prescribed(field, [](const Vec3&, double) { return Vec3::Zero().eval(); });
  CircleBody body;
  body.radius = a;
  body.layers = 10;
  FlowParams prm;
  prm.pressure_solver = "krylov";
  prm.krylov.with_type("bicgstab").with_preconditioner("jacobi");
  ProjectionSolver s(make_box_grid(b, std::vector<CircleBody>{body}, default_flow_stencil_options(2)), prm);
  s.initialise(field);
  std::vector<Vec3> pts;
  for (int k = 0; k < 40; ++k) {  // cloud, interface and lattice points, the surface's fluid side
    const double r = a + 1e-3 + 1.4 * k / 39.0, th = 0.37 + 0.61 * k;
    pts.emplace_back(r * std::cos(th), r * std::sin(th), 0.0);
  }
  const std::vector<Vec3> u = sample_velocity(s, pts);
  double err = 0.0;
  for (std::size_t k = 0; k < pts.size(); ++k) err = std::max(err, (u[k] - field(pts[k], 0.0)).norm());
  std::vector<std::pair<double, double>> profile;
  const std::optional<double> reversed = recirculation_length(s, Vec3(a, 0.0, 0.0), Vec3::UnitX(), 1.0, 0.01, &profile);
  REQUIRE(reversed.has_value());
  const double length = *reversed;
  std::printf("probes: max error on the cubic field %.2e; reversed length %.6f (exact 0.5), %zu samples\n", err,
              length, profile.size());
  CHECK(err < 1e-9);
  CHECK(std::abs(length - 0.5) < 1e-9);
  CHECK(profile.size() == 101);
  CHECK_THROWS_WITH(sample_velocity(s, {Vec3(0.1, 0.1, 0.0)}), contains("inside body part 0"));
  CHECK_THROWS_WITH(sample_velocity(s, {Vec3(2.5, 0.0, 0.0)}), contains("outside the box"));
  CHECK_FALSE(recirculation_length(s, Vec3(a, 0.0, 0.0), Vec3::UnitX(), 0.3, 0.01).has_value());  // still reversed at 0.3
  CHECK_THROWS_WITH(recirculation_length(s, Vec3(a, 0.0, 0.0), Vec3::UnitX(), 2.0, 0.01), contains("outside the box"));
  CHECK_THROWS_WITH(recirculation_length(s, Vec3(a, 0.0, 0.0), Vec3(2.0, 0.0, 0.0), 1.0, 0.01), contains("unit direction"));
}

TEST_CASE("field output: a VTK unstructured grid with velocity, pressure and node type") {
  ProjectionSolver s(make_box_grid(flapfsi_test::cavity_box(8)), FlowParams{});
  s.initialise([](const Vec3&, double) { return Vec3::Zero(); });
  s.step();
  const std::string path = "test_flow_field.vtu";
  write_vtu(path, s);
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  const std::string text = ss.str();
  CHECK_THAT(std::string(text), contains("NumberOfPoints=\"81\""));
  CHECK_THAT(std::string(text), contains("Name=\"velocity\""));
  CHECK_THAT(std::string(text), contains("Name=\"node_type\""));
  CHECK_THAT(std::string(text), contains("</VTKFile>"));
  std::remove(path.c_str());
  PvdWriter pvd("test_flow.pvd");
  pvd.add(0.5, "a.vtu");
  std::ifstream g("test_flow.pvd");
  std::stringstream gs;
  gs << g.rdbuf();
  CHECK_THAT(std::string(gs.str()), contains("timestep=\"0.5\" file=\"a.vtu\""));
  std::remove("test_flow.pvd");
}
