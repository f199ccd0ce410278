// bench_flow: cost of the projection solver per node and time step, all inner iterations
// included, with the split into momentum (STEP 1), pressure (STEP 2) and correction (STEP 3).
//
//   bench_flow [n3d ...] [--sphere cells] [--developed N] [--only NAME] [--mg-sweeps PRE POST]
//              [--pressure-krylov bicgstab|gmres|cg] [--pressure-forcing F]
//       3-D lid-driven cavities with n³ cells, (n+1)³ nodes (default 24 48; multigrid wants n
//       divisible by a power of 2), and the Re = 100 sphere of examples/validation/sphere_re100
//       with `cells` intervals across its 8 D wide sides (default 32: 54 000 nodes; 112 gives
//       about 2.2·10⁶ nodes, the size); --only runs the cases whose name contains NAME (NAME$: exactly NAME);
//       --developed N also times the sphere's steps N+1..N+11 (row sphere3d_re100_<cells>_after_N_steps:
//       one cycle of the predictive convergence test, FlowParams::convergence_rate_steps + 1 steps);
//       --only may be given more than once (a case runs when its name matches one of them);
//       --mg-sweeps sets the multigrid's red-black sweeps before / after the coarse correction
//       on every level (SolverParams::mg_pre_sweeps / mg_post_sweeps; default 2 2);
//       --pressure-krylov the Krylov method of the 3-D pressure solves (default bicgstab);
//       --pressure-forcing FlowParams::pressure_forcing for every case (default 0.1)
//
// Prints JSON: {"cases": [{"case", "dim", "nodes", "gfd_nodes", "pressure_solver", "first_step" (the
// first timed step's number), "steps",
// "ns_per_node_step", "projection_iterations_per_step", "pressure_iterations_per_step",
// "momentum_iterations_per_step", "seconds_per_step", "momentum_fraction",
// "pressure_fraction", "correct_fraction", "rows_in_stencil_runs" (the fraction of stencil rows applied from shared run patterns),
// "copy_GBps" (a STREAM-style copy with all threads, 2 × 256 MB, best of 5, measured right after
// the row's steps: the memory bandwidth in the machine's state the row ran in), "step_in_field_copies"
// (seconds_per_step over the time of that copy for one field of `nodes` doubles: the step's cost in
// copies, comparable across machine states, which on the dev box move the step time by up to 1.4×
// within minutes)}], "target_ns_per_node_step": 400, "note": ...}.
// Cases: the 2-D cavity (Re 100, 128², cached LU), the 2-D cylinder cloud (Re 100, hybrid,
// implicit momentum), 3-D cavities (Re 100, BiCGStab pressure with multigrid on the hybrid
// operator, and with Jacobi on the assembled matrix) and the 3-D sphere (multigrid). The
// cylinder and the sphere start impulsively (u = U, no-slip on the body); their
// "_projected_start" rows repeat them with FlowParams::project_initial, the sphere's
// "_lagged_iterate_terms" row with FlowParams::relaxed_implicit_divergence off,
// gfd_filter_sweeps = 0 and momentum_forcing = pressure_forcing = 0 (the scheme before 2026-12-17),
// its "_measured_change_test" rows with FlowParams::convergence_rate_steps = 0 (the iteration
// stops on the measured change only, the rule before 2026-12-20). The "_block_*" rows
// compare the exact and the incomplete block solve of the cloud rows (SolverParams::
// mg_block_factor) on a finer sphere cloud.
#include "flapfsi/core/kokkos_runtime.hpp"
#include "flapfsi/flow/flow_grid.hpp"
#include "flapfsi/flow/projection.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <initializer_list>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

using namespace flapfsi;
using namespace flapfsi::flow;

namespace {

std::vector<std::string> only;  // --only (repeatable): run the cases whose name contains one of them
// (a trailing '$' asks for the exact name)
bool wanted(const std::string& name) {
  if (only.empty()) return true;
  return std::any_of(only.begin(), only.end(), [&](const std::string& o) {
    if (!o.empty() && o.back() == '$') return name == o.substr(0, o.size() - 1);
    return name.find(o) != std::string::npos;
  });
}
// A group of cases sharing one grid: the grid is built only when one of them is wanted.
bool wanted_any(std::initializer_list<std::string> names) {
  return std::any_of(names.begin(), names.end(), [](const std::string& n) { return wanted(n); });
}

// The bandwidth of a copy with all threads (GB/s, bytes read + written), arrays past any cache.
double copy_bandwidth_GBps() {
  const int len = 1 << 25;  // 256 MB per array
  Kokkos::View<double*> a("flapfsi::bench::copy_a", len), b("flapfsi::bench::copy_b", len);
  Kokkos::deep_copy(a, 1.0);
  Kokkos::deep_copy(b, 0.0);
  double best = 1e300;
  for (int r = 0; r < 5; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    Kokkos::parallel_for("flapfsi::bench::copy", Kokkos::RangePolicy<>(0, len), KOKKOS_LAMBDA(const int i) { b(i) = a(i); });
    Kokkos::fence();
    best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  return 2.0 * 8.0 * static_cast<double>(len) / best / 1e9;
}

// One row: `steps` timed steps of s (they continue from its current state).
std::string timed_row(const std::string& name, ProjectionSolver& s, const FlowParams& prm, int steps) {
  StepReport sum;
  const auto t0 = std::chrono::steady_clock::now();
  for (int k = 0; k < steps; ++k) {
    const StepReport r = s.step();
    sum.iterations += r.iterations;
    sum.pressure_iterations += r.pressure_iterations;
    sum.momentum_iterations += r.momentum_iterations;
    sum.seconds_momentum += r.seconds_momentum;
    sum.seconds_pressure += r.seconds_pressure;
    sum.seconds_correct += r.seconds_correct;
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double copy_gbps = copy_bandwidth_GBps();
  const double parts = sum.seconds_momentum + sum.seconds_pressure + sum.seconds_correct;
  const Index n = s.grid().size();
  const Index gfd = s.grid().count(NodeOrigin::meshless) + s.grid().count(NodeOrigin::meshless_surface) +
                    s.grid().count(NodeOrigin::cartesian_interface);
  return fmt::format(
      "    {{\"case\": \"{}\", \"dim\": {}, \"nodes\": {}, \"gfd_nodes\": {}, \"pressure_solver\": \"{}\", "
      "\"first_step\": {}, \"steps\": {}, \"ns_per_node_step\": {:.1f}, \"projection_iterations_per_step\": {:.2f}, "
      "\"pressure_iterations_per_step\": {:.1f}, \"momentum_iterations_per_step\": {:.1f}, "
      "\"seconds_per_step\": {:.4f}, \"momentum_fraction\": {:.3f}, \"pressure_fraction\": {:.3f}, "
      "\"correct_fraction\": {:.3f}, \"rows_in_stencil_runs\": {:.3f}, \"copy_GBps\": {:.2f}, "
      "\"step_in_field_copies\": {:.1f}}}",
      name, s.grid().dim, n, gfd, prm.pressure_solver == "direct" ? "umfpack (cached LU)" : prm.krylov.type + "+" + prm.krylov.preconditioner,
      s.state().step - steps + 1, steps, wall / steps / static_cast<double>(n) * 1e9,
      static_cast<double>(sum.iterations) / steps, static_cast<double>(sum.pressure_iterations) / steps,
      static_cast<double>(sum.momentum_iterations) / steps, wall / steps, sum.seconds_momentum / parts,
      sum.seconds_pressure / parts, sum.seconds_correct / parts,
      static_cast<double>(s.grid().stencils.rows_in_runs()) / static_cast<double>(n), copy_gbps,
      wall / steps / (16.0 * static_cast<double>(n) / (copy_gbps * 1e9)));
}

// `warm` untimed steps from u0, then `steps` timed ones. With developed > 0 the same solver
// goes on, untimed, to step `developed` and times `late_steps` more (default `steps`): a second
// row, NAME_after_N_steps (--developed: a start's first steps take more projection iterations
// than a developed flow's).
std::string run_case(const std::string& name, FlowGrid grid, FlowParams prm, const Vec3& u0, int warm, int steps,
                     long developed = 0, int late_steps = 0) {
  const std::string late = fmt::format("{}_after_{}_steps", name, developed);
  if (!wanted(name) && !(developed > 0 && wanted(late))) return {};
  ProjectionSolver s(std::move(grid), prm);
  s.initialise([u0](const Vec3&, double) { return u0; });
  for (int k = 0; k < warm; ++k) s.step();
  std::string rows = timed_row(name, s, prm, steps);
  if (developed > 0) {
    while (s.state().step < developed) s.step();
    rows += ",\n" + timed_row(late, s, prm, late_steps > 0 ? late_steps : steps);
  }
  return rows;
}

BoxSpec cavity(int dim, Index cells) {
  BoxSpec b;
  b.dim = dim;
  b.lo = Vec3::Zero();
  b.hi = Vec3(1.0, 1.0, dim == 3 ? 1.0 : 0.0);
  b.cells = cells;
  b.faces[3] = BoundaryCondition::moving_wall(Vec3(1.0, 0.0, 0.0));
  return b;
}

}  // namespace

// The sphere of examples/validation/sphere_re100.toml: D = 1 in [-4, 8] x [-4, 4]², inflow on
// five faces, outflow at x = 8, `cells` lattice intervals across the 8-wide sides; with the
// case's earlier cloud (surface spacing 0.6 h, 8 layers; the case now has 0.2 h, 14 layers),
// kept so that the figures compare across versions.
FlowGrid sphere_grid(Index cells, double surface_spacing_h = 0.6, int layers = 8) {
  const BoxSpec b = free_stream_box(3, Vec3(-4.0, -4.0, -4.0), Vec3(8.0, 4.0, 4.0), cells);
  SphereBody sphere;
  sphere.radius = 0.5;
  sphere.surface_spacing_h = surface_spacing_h;
  sphere.layers = layers;
  return make_box_grid(b, std::vector<SphereBody>{sphere}, default_flow_stencil_options(3));
}

int main(int argc, char** argv) {
  KokkosRuntime::ensure_initialized();
  std::vector<Index> sizes;
  Index sphere_cells = 32;
  long developed = 0;
  linalg::SolverParams defaults;
  int pre_sweeps = defaults.mg_pre_sweeps, post_sweeps = defaults.mg_post_sweeps;
  std::string pressure_krylov = "bicgstab";
  double pressure_forcing = FlowParams{}.pressure_forcing;
  for (int a = 1; a < argc; ++a) {
    if (std::string(argv[a]) == "--sphere" && a + 1 < argc) sphere_cells = std::atol(argv[++a]);
    else if (std::string(argv[a]) == "--developed" && a + 1 < argc) developed = std::atol(argv[++a]);
    else if (std::string(argv[a]) == "--only" && a + 1 < argc) only.emplace_back(argv[++a]);
    else if (std::string(argv[a]) == "--pressure-forcing" && a + 1 < argc) {
      char* end = nullptr;
      pressure_forcing = std::strtod(argv[++a], &end);
      if (*end != '\0' || !(pressure_forcing >= 0.0 && pressure_forcing <= 1.0)) {
        std::fprintf(stderr, "bench_flow: --pressure-forcing expects a number in [0, 1] (FlowParams::pressure_forcing), "
                             "got '%s'\n", argv[a]);
        return 2;
      }
    }
    else if (std::string(argv[a]) == "--pressure-krylov" && a + 1 < argc) {
      pressure_krylov = argv[++a];
      if (pressure_krylov != "bicgstab" && pressure_krylov != "gmres" && pressure_krylov != "cg") {
        std::fprintf(stderr, "bench_flow: --pressure-krylov expects bicgstab, gmres or cg, got '%s'\n",
                     pressure_krylov.c_str());
        return 2;
      }
    }
    else if (std::string(argv[a]) == "--mg-sweeps") {
      char* end0 = nullptr;
      char* end1 = nullptr;
      const long pre = a + 2 < argc ? std::strtol(argv[a + 1], &end0, 10) : -1;
      const long post = a + 2 < argc ? std::strtol(argv[a + 2], &end1, 10) : -1;
      if (pre < 0 || post < 0 || *end0 != '\0' || *end1 != '\0') {
        std::fprintf(stderr, "bench_flow: --mg-sweeps expects two non-negative integers PRE POST (e.g. "
                             "--mg-sweeps 2 2), got '%s %s'\n",
                     a + 1 < argc ? argv[a + 1] : "", a + 2 < argc ? argv[a + 2] : "");
        return 2;
      }
      pre_sweeps = static_cast<int>(pre);
      post_sweeps = static_cast<int>(post);
      a += 2;
    }
    else {
      char* end = nullptr;
      const long n = std::strtol(argv[a], &end, 10);
      if (n < 4 || *end != '\0') {
        std::fprintf(stderr, "bench_flow: expected a 3-D cavity size (an integer >= 4) or one of --sphere CELLS, "
                             "--developed N, --only NAME, --mg-sweeps PRE POST, --pressure-krylov TYPE, --pressure-forcing F; "
                             "got '%s' (see the comment at the "
                             "top of bench/bench_flow.cpp)\n", argv[a]);
        return 2;
      }
      sizes.push_back(n);
    }
  }
  if (sphere_cells < 4 || developed < 0) {
    std::fprintf(stderr, "bench_flow: --sphere expects an integer >= 4 and --developed one >= 0, got %ld and %ld\n",
                 static_cast<long>(sphere_cells), developed);
    return 2;
  }
  if (sizes.empty()) sizes = {24, 48};
  std::vector<std::string> rows;
  FlowParams prm;
  prm.reynolds = 100.0;
  prm.tolerance = 1e-6;
  prm.pressure_forcing = pressure_forcing;
  if (wanted("cavity2d_re100"))
    rows.push_back(run_case("cavity2d_re100", make_box_grid(cavity(2, 127)), prm, Vec3::Zero(), 20, 20));
  if (wanted_any({"cylinder2d_re100", "cylinder2d_re100_projected_start"})) {
    const BoxSpec b = free_stream_box(2, Vec3(-4.0, -4.0, 0.0), Vec3(12.0, 4.0, 0.0), 80);
    CircleBody body;
    body.radius = 0.5;
    body.layers = 10;
    const FlowGrid g = make_box_grid(b, std::vector<CircleBody>{body}, default_flow_stencil_options(2));
    rows.push_back(run_case("cylinder2d_re100", g, prm, Vec3(1.0, 0.0, 0.0), 10, 10));
    FlowParams pp = prm;
    pp.project_initial = true;
    rows.push_back(run_case("cylinder2d_re100_projected_start", g, pp, Vec3(1.0, 0.0, 0.0), 10, 10));
  }
  for (Index n : sizes)
    for (const char* pc : {"multigrid", "jacobi"}) {
      FlowParams p3 = prm;
      p3.pressure_solver = "krylov";
      p3.krylov.with_type(pressure_krylov).with_preconditioner(pc).with_rtol(1e-8).with_max_iterations(20000)
          .with_mg_sweeps(pre_sweeps, post_sweeps);
      const std::string name = fmt::format("cavity3d_re100_{}", n);
      if (wanted(name)) rows.push_back(run_case(name, make_box_grid(cavity(3, n)), p3, Vec3::Zero(), 3, 3));
    }
  if (wanted_any({fmt::format("sphere3d_re100_{}", sphere_cells),
                  developed > 0 ? fmt::format("sphere3d_re100_{}_after_{}_steps", sphere_cells, developed) : "",
                  fmt::format("sphere3d_re100_{}_projected_start", sphere_cells),
                  fmt::format("sphere3d_re100_{}_lagged_iterate_terms", sphere_cells),
                  fmt::format("sphere3d_re100_{}_measured_change_test", sphere_cells),
                  developed > 0 ? fmt::format("sphere3d_re100_{}_measured_change_test_after_{}_steps", sphere_cells, developed) : ""})) {
    FlowParams ps = prm;
    ps.pressure_solver = "krylov";
    ps.krylov.with_type(pressure_krylov).with_preconditioner("multigrid").with_rtol(1e-8).with_max_iterations(20000)
        .with_mg_sweeps(pre_sweeps, post_sweeps);
    const FlowGrid g = sphere_grid(sphere_cells);
    // The developed rows time convergence_rate_steps + 1 steps: one cycle of the predictive
    // convergence test (the steps that use a measured rate and the one that measures it again).
    const int late_steps = ps.convergence_rate_steps + 1;
    rows.push_back(run_case(fmt::format("sphere3d_re100_{}", sphere_cells), g, ps, Vec3(1.0, 0.0, 0.0), 2, 3,
                            developed, late_steps));
    FlowParams pm = ps;  // stop on the measured change only (the rule before 2026-12-20)
    pm.convergence_rate_steps = 0;
    rows.push_back(run_case(fmt::format("sphere3d_re100_{}_measured_change_test", sphere_cells), g, pm,
                            Vec3(1.0, 0.0, 0.0), 2, 3, developed, late_steps));
    FlowParams pl = ps;  // iterate terms lagged, exact inner solves (the scheme before 2026-12-17)
    pl.relaxed_implicit_divergence = false;
    pl.gfd_filter_sweeps = 0;
    pl.momentum_forcing = 0.0;
    pl.pressure_forcing = 0.0;
    rows.push_back(run_case(fmt::format("sphere3d_re100_{}_lagged_iterate_terms", sphere_cells), g, pl,
                            Vec3(1.0, 0.0, 0.0), 2, 3));
    ps.project_initial = true;
    rows.push_back(run_case(fmt::format("sphere3d_re100_{}_projected_start", sphere_cells), g, ps,
                            Vec3(1.0, 0.0, 0.0), 2, 3));
  }
  if (wanted_any({"sphere3d_re100_32_cloud_0.2h_block_lu", "sphere3d_re100_32_cloud_0.2h_block_ilut1",
                  "sphere3d_re100_32_cloud_0.2h_block_ilut3"})) {
    // The block solve of the cloud rows in the hybrid multigrid on a finer cloud (surface
    // spacing 0.2 h, 14 layers: 11 686 GFD nodes on the D/4 lattice, the cloud the grid study
    // of docs/validation.md converges with): exact LU against incomplete LU at two fills.
    FlowParams ps = prm;
    ps.pressure_solver = "krylov";
    ps.krylov.with_type(pressure_krylov).with_preconditioner("multigrid").with_rtol(1e-8).with_max_iterations(20000)
        .with_mg_sweeps(pre_sweeps, post_sweeps);
    const FlowGrid g = sphere_grid(32, 0.2, 14);
    rows.push_back(run_case("sphere3d_re100_32_cloud_0.2h_block_lu", g, ps, Vec3(1.0, 0.0, 0.0), 2, 3));
    for (const int fill : {1, 3}) {
      FlowParams pi = ps;
      pi.krylov.with_mg_block_factor("ilut").with_mg_block_ilut(fill, 1e-4);
      rows.push_back(run_case(fmt::format("sphere3d_re100_32_cloud_0.2h_block_ilut{}", fill), g, pi,
                              Vec3(1.0, 0.0, 0.0), 2, 3));
    }
  }
  rows.erase(std::remove(rows.begin(), rows.end(), std::string()), rows.end());
  fmt::print("{{\n  \"benchmark\": \"bench_flow\",\n  \"cases\": [\n");
  for (std::size_t k = 0; k < rows.size(); ++k) fmt::print("{}{}\n", rows[k], k + 1 < rows.size() ? "," : "");
  fmt::print("  ],\n  \"target_ns_per_node_step\": 400,\n  \"note\": \"host code (Eigen + Kokkos OpenMP Krylov); "
             "3-D pressure: BiCGStab with multigrid on the hybrid operator, and with Jacobi on the assembled matrix for comparison\"\n}}\n");
}
