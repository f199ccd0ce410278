// Flow cases: case file -> FlowGrid + FlowParams -> run with output files.
#include "flapfsi/sim/flow_case.hpp"

#include "flapfsi/core/log.hpp"
#include "flapfsi/core/units.hpp"
#include "flapfsi/core/version.hpp"
#include "flapfsi/flow/output.hpp"
#include "flapfsi/sim/output.hpp"

#include <fmt/format.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

namespace flapfsi::sim {

namespace fs = std::filesystem;

namespace {

flow::BoundaryCondition face_condition(const CaseConfig& c, const std::string& type) {
  const auto& b = c.flow_boundary;
  if (type == "moving_wall")
    return flow::BoundaryCondition::moving_wall(Vec3(b.wall_velocity_x, b.wall_velocity_y, b.wall_velocity_z));
  if (type == "inflow") {
    const Vec3 u(b.inflow_velocity_x, b.inflow_velocity_y, b.inflow_velocity_z);
    flow::BoundaryCondition bc = flow::BoundaryCondition::prescribed(
        [u](const Vec3&, double) { return u; }, [](const Vec3&, double) { return Vec3::Zero(); });
    return bc;
  }
  if (type == "outflow") return flow::BoundaryCondition::outflow();
  if (type == "far_field") return flow::BoundaryCondition::far_field();
  return flow::BoundaryCondition::no_slip();
}

}  // namespace

flow::FlowGrid make_flow_grid(const CaseConfig& c) {
  flow::BoxSpec box;
  box.dim = c.flow.dim;
  box.lo = Vec3(c.flow.x_min, c.flow.y_min, c.flow.dim == 3 ? c.flow.z_min : 0.0);
  box.hi = Vec3(c.flow.x_max, c.flow.y_max, c.flow.dim == 3 ? c.flow.z_max : 0.0);
  box.cells = c.flow.cells;
  const std::string faces[6] = {c.flow_boundary.x_lo, c.flow_boundary.x_hi, c.flow_boundary.y_lo,
                                c.flow_boundary.y_hi, c.flow_boundary.z_lo, c.flow_boundary.z_hi};
  for (int f = 0; f < 6; ++f) box.faces[static_cast<std::size_t>(f)] = face_condition(c, faces[f]);
  if (c.flow_body.shape == "circle") {
    flow::CircleBody body;
    body.centre = Vec3(c.flow_body.centre_x, c.flow_body.centre_y, 0.0);
    body.radius = c.flow_body.radius;
    body.layers = c.flow_body.layers;
    body.surface_nodes = c.flow_body.surface_nodes;
    if (c.flow_body.surface_spacing_h > 0.0) body.surface_spacing_h = c.flow_body.surface_spacing_h;
    body.first_layer = c.flow_body.first_layer;
    return flow::make_box_grid(box, std::vector<flow::CircleBody>{body}, flow::default_flow_stencil_options(box.dim));
  }
  if (c.flow_body.shape == "sphere") {
    flow::SphereBody body;
    body.centre = Vec3(c.flow_body.centre_x, c.flow_body.centre_y, c.flow_body.centre_z);
    body.radius = c.flow_body.radius;
    body.layers = c.flow_body.layers;
    body.surface_nodes = c.flow_body.surface_nodes;
    if (c.flow_body.surface_spacing_h > 0.0) body.surface_spacing_h = c.flow_body.surface_spacing_h;
    body.first_layer = c.flow_body.first_layer;
    return flow::make_box_grid(box, std::vector<flow::SphereBody>{body}, flow::default_flow_stencil_options(box.dim));
  }
  return flow::make_box_grid(box);
}

flow::FlowParams make_flow_params(const CaseConfig& c) {
  flow::FlowParams p;
  p.reynolds = c.flow.reynolds;
  p.dt = c.flow.dt;
  p.cfl = c.flow.cfl;
  p.cfl_max = c.flow.cfl_max;
  p.tolerance = c.flow.tolerance;
  p.max_iterations = c.flow.max_iterations;
  p.momentum_sweeps = c.flow.momentum_sweeps;
  p.gfd_filter = c.flow.gfd_filter;
  p.gfd_filter_sweeps = c.flow.gfd_filter_sweeps;
  p.extrapolation_order = c.flow.extrapolation_order;
  p.convergence_rate_steps = c.flow.convergence_rate_steps;
  p.relaxed_implicit_divergence = c.flow.relaxed_implicit_divergence;
  p.gfd_filter_local_step = c.flow.gfd_filter_local_step;
  p.momentum_forcing = c.flow.momentum_forcing;
  p.pressure_forcing = c.flow.pressure_forcing;
  p.pressure_form = c.flow.pressure_form;
  p.divergence_relaxation_time = c.flow.divergence_relaxation_time;
  p.project_initial = c.flow.project_initial;
  if (c.flow.pressure_solver != "direct") {
    p.pressure_solver = "krylov";
    p.krylov.type = c.flow.pressure_solver;
    p.krylov.preconditioner = c.flow.pressure_preconditioner;
    p.krylov.rtol = c.flow.pressure_rtol;
    p.krylov.max_iterations = c.flow.pressure_max_iterations;
    p.krylov.restart = c.flow.pressure_gmres_restart;
    p.krylov.mg_block_direct = c.flow.pressure_block_solve != "none";
    if (p.krylov.mg_block_direct) p.krylov.mg_block_factor = c.flow.pressure_block_solve;
    p.krylov.mg_block_ilut_fill = c.flow.pressure_block_fill;
  }
  p.validate();
  return p;
}

FlowRunSummary run_flow_to_directory(const CaseConfig& c, const std::string& dir,
                                     const std::function<bool(double)>& progress) {
  const auto t_wall = std::chrono::steady_clock::now();
  FLAPFSI_CHECK(c.flow.enabled, ConfigError,
                "run_flow_to_directory: the case has flow.enabled = false (a flight case)");
  const std::string partial = dir + ".partial";
  std::error_code ec;
  fs::remove_all(partial, ec);
  fs::create_directories(fs::path(partial) / "fields", ec);
  FLAPFSI_CHECK(!ec, ConfigError, "cannot create output folder {}: {}", partial, ec.message());

  flow::ProjectionSolver solver(make_flow_grid(c), make_flow_params(c));
  const Vec3 u_init(c.flow.initial_velocity_x, c.flow.initial_velocity_y, c.flow.initial_velocity_z);
  solver.initialise([u_init](const Vec3&, double) { return u_init; });
  const flow::FlowGrid& g = solver.grid();
  FlowRunSummary s;
  s.nodes = g.size();
  s.gfd_nodes = g.count(flow::NodeOrigin::meshless) + g.count(flow::NodeOrigin::cartesian_interface) +
                g.count(flow::NodeOrigin::meshless_surface);
  s.dt = solver.dt();
  s.memory_bytes = solver.memory_bytes();
  s.has_body = c.flow_body.shape != "none";
  // Reference size of the coefficients (U = 1): 2-D force per unit span over 0.5 U² D; 3-D
  // force over 0.5 U² (pi D² / 4), the frontal area.
  const double d_ref = 2.0 * c.flow_body.radius;
  const double a_ref = c.flow.dim == 3 ? 0.25 * pi * d_ref * d_ref : d_ref;

  std::ofstream hist(fs::path(partial) / "flow_history.csv");
  hist << "t,step,iterations,change,max_divergence,cfl,kinetic_energy,pressure_iterations\n";
  std::ofstream forces;
  if (s.has_body) {
    forces.open(fs::path(partial) / "forces.csv");
    forces << "part,t,Fx,Fy,Fz,Cd,Cl,Fx_pressure,Fx_viscous\n";
  }
  flow::PvdWriter pvd((fs::path(partial) / "fields.pvd").string());
  int field_no = 0;
  auto write_field = [&](const std::string& name) {
    const std::string rel = "fields/" + name + ".vtu";
    flow::write_vtu((fs::path(partial) / rel).string(), solver);
    pvd.add(solver.state().t, rel);
  };
  write_field(fmt::format("field_{:05d}", field_no++));
  double next_field = c.flow_output.fields_every > 0.0 ? c.flow_output.fields_every : 1e300;
  std::vector<std::pair<double, double>> cl_series, cd_series;
  long iterations = 0;
  double step_seconds = 0.0;
  try {
    while (solver.state().t < c.flow.t_end - 0.5 * solver.dt()) {
      std::array<VecX, 3> u_prev;  // only for the steady-state test
      if (c.flow.steady_tolerance > 0.0) u_prev = solver.state().u;
      const auto ts = std::chrono::steady_clock::now();
      const flow::StepReport r = solver.step();
      step_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - ts).count();
      iterations += r.iterations;
      s.max_divergence = r.max_divergence;
      const flow::FlowState& st = solver.state();
      if (st.step % c.flow_output.history_every_steps == 0) {
        double ke = 0.0;
        for (int a = 0; a < g.dim; ++a) ke += st.u[static_cast<std::size_t>(a)].squaredNorm();
        ke *= 0.5 * std::pow(g.h, g.dim);
        hist << fmt::format("{:.8g},{},{},{:.3e},{:.3e},{:.4f},{:.8e},{}\n", st.t, st.step, r.iterations, r.change,
                            r.max_divergence, r.cfl, ke, r.pressure_iterations);
      }
      if (s.has_body) {
        for (const auto& l : solver.loads()) {
          const double cd = l.force.x() / (0.5 * a_ref), cl = l.force.y() / (0.5 * a_ref);
          forces << fmt::format("{},{:.8g},{:.8e},{:.8e},{:.8e},{:.8e},{:.8e},{:.8e},{:.8e}\n", l.part, st.t,
                                l.force.x(), l.force.y(), l.force.z(), cd, cl, l.force_pressure.x(),
                                l.force_viscous.x());
          if (l.part == 0) {
            cd_series.emplace_back(st.t, cd);
            cl_series.emplace_back(st.t, cl);
          }
        }
      }
      if (st.t >= next_field - 1e-12) {
        write_field(fmt::format("field_{:05d}", field_no++));
        next_field += c.flow_output.fields_every;
      }
      if (c.flow.steady_tolerance > 0.0) {
        double rate = 0.0;
        for (int a = 0; a < g.dim; ++a)
          rate = std::max(rate, (st.u[static_cast<std::size_t>(a)] - u_prev[static_cast<std::size_t>(a)]).cwiseAbs().maxCoeff());
        rate /= solver.dt();
        if (rate < c.flow.steady_tolerance) {
          s.status = "steady";
          s.message = fmt::format("steady state: max|du|/dt = {:.3e} < {:.1e}", rate, c.flow.steady_tolerance);
          break;
        }
      }
      if (progress && !progress(st.t / c.flow.t_end)) {
        s.status = "interrupted";
        s.message = fmt::format("interrupted at t = {:.4g}", st.t);
        break;
      }
    }
  } catch (const flow::FlowDivergence& e) {
    s.status = "diverged";
    s.message = e.message();
  }
  if (progress && s.status != "interrupted") progress(1.0);
  write_field(s.status == "diverged" ? "field_last_good" : fmt::format("field_{:05d}", field_no++));
  s.steps = solver.state().step;
  s.t_end = solver.state().t;
  s.mean_iterations = s.steps > 0 ? static_cast<double>(iterations) / static_cast<double>(s.steps) : 0.0;
  s.ns_per_node_step = s.steps > 0 ? step_seconds / static_cast<double>(s.steps) / static_cast<double>(s.nodes) * 1e9 : 0.0;

  if (c.flow_output.centrelines) {
    const Vec3 mid(0.5 * (c.flow.x_min + c.flow.x_max), 0.5 * (c.flow.y_min + c.flow.y_max),
                   0.5 * (c.flow.z_min + c.flow.z_max));
    auto norm_line = [&](std::vector<std::pair<double, double>> line, double lo, double hi) {
      for (auto& e : line) e.first = (e.first - lo) / (hi - lo);
      return line;
    };
    flow::write_pairs_csv((fs::path(partial) / "centreline_u.csv").string(), "coord,value",
                          norm_line(flow::sample_line(solver, 1, mid, 0), c.flow.y_min, c.flow.y_max));
    flow::write_pairs_csv((fs::path(partial) / "centreline_v.csv").string(), "coord,value",
                          norm_line(flow::sample_line(solver, 0, mid, 1), c.flow.x_min, c.flow.x_max));
  }
  if (s.has_body && s.status != "diverged" && u_init.norm() > 0.0) {
    // The wake on the line from the body's rear point downstream along the free stream, at
    // the final time (for a steady wake: its recirculation length).
    const Vec3 dir = u_init.normalized();
    const Vec3 centre(c.flow_body.centre_x, c.flow_body.centre_y, c.flow.dim == 3 ? c.flow_body.centre_z : 0.0);
    const Vec3 rear = centre + c.flow_body.radius * dir;
    double reach = 1e300;  // to the box face the line leaves through, less one spacing
    const Vec3 lo(c.flow.x_min, c.flow.y_min, c.flow.z_min), hi(c.flow.x_max, c.flow.y_max, c.flow.z_max);
    for (int d = 0; d < c.flow.dim; ++d) {
      if (dir[d] > 1e-12) reach = std::min(reach, (hi[d] - rear[d]) / dir[d]);
      if (dir[d] < -1e-12) reach = std::min(reach, (lo[d] - rear[d]) / dir[d]);
    }
    reach -= g.h;
    if (reach > 0.0) {
      std::vector<std::pair<double, double>> line;
      const std::optional<double> length =
          flow::recirculation_length(solver, rear, dir, reach, std::min(0.01 * d_ref, reach), &line);
      s.recirculation_length = length ? *length / d_ref : -1.0;
      if (!length) log::warn("flow: the wake is reversed all the way to the box face ({:.3g} D behind the body)", reach / d_ref);
      for (auto& e : line) e.first /= d_ref;
      flow::write_pairs_csv((fs::path(partial) / "wake_axis.csv").string(), "coord,value", line);
    }
  }
  if (s.has_body && cl_series.size() > 4) {
    // Statistics over the second half of the run.
    const double t_half = 0.5 * s.t_end;
    double scd = 0.0, scl = 0.0;
    double cl_min = 1e300, cl_max = -1e300, cd_min = 1e300, cd_max = -1e300;
    int count = 0;
    for (std::size_t k = 0; k < cl_series.size(); ++k) {
      if (cl_series[k].first < t_half) continue;
      scd += cd_series[k].second;
      scl += cl_series[k].second;
      cl_min = std::min(cl_min, cl_series[k].second);
      cl_max = std::max(cl_max, cl_series[k].second);
      cd_min = std::min(cd_min, cd_series[k].second);
      cd_max = std::max(cd_max, cd_series[k].second);
      ++count;
    }
    if (count > 0) {
      s.mean_cd = scd / count;
      s.mean_cl = scl / count;
      s.cl_amplitude = 0.5 * (cl_max - cl_min);
      s.cd_amplitude = 0.5 * (cd_max - cd_min);
      // Upward zero crossings of Cl - mean (linear interpolation in time).
      std::vector<double> up;
      for (std::size_t k = 1; k < cl_series.size(); ++k) {
        if (cl_series[k - 1].first < t_half) continue;
        const double a = cl_series[k - 1].second - s.mean_cl, b = cl_series[k].second - s.mean_cl;
        if (a < 0.0 && b >= 0.0)
          up.push_back(cl_series[k - 1].first + (cl_series[k].first - cl_series[k - 1].first) * (-a) / (b - a));
      }
      if (up.size() >= 2 && s.cl_amplitude > 1e-3) {
        s.shedding_periods = static_cast<int>(up.size()) - 1;
        const double period = (up.back() - up.front()) / s.shedding_periods;
        s.strouhal = d_ref / period;  // f D / U with U = 1
      }
    }
  }
  s.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_wall).count();
  {
    std::ofstream sum(fs::path(partial) / "summary.json");
    sum << fmt::format(
        "{{\n  \"flapfsi_version\": \"{}\",\n  \"kind\": \"flow\",\n  \"status\": \"{}\",\n  \"message\": \"{}\",\n"
        "  \"steps\": {},\n  \"t_end\": {:.8e},\n  \"dt\": {:.6e},\n  \"reynolds\": {},\n  \"nodes\": {},\n"
        "  \"gfd_nodes\": {},\n  \"mean_projection_iterations\": {:.3f},\n  \"max_divergence\": {:.3e},\n"
        "  \"ns_per_node_step\": {:.1f},\n  \"memory_bytes\": {},\n  \"memory_bytes_per_node\": {:.0f},\n  \"run_time_s\": {:.3f},\n  \"mean_cd\": {:.6f},\n  \"mean_cl\": {:.6f},\n"
        "  \"cd_amplitude\": {:.6f},\n  \"cl_amplitude\": {:.6f},\n  \"strouhal\": {:.6f},\n  \"shedding_periods\": {},\n"
        "  \"recirculation_length\": {:.6f}\n}}\n",
        version(), s.status, json_escape(s.message), s.steps, s.t_end, s.dt, c.flow.reynolds, s.nodes, s.gfd_nodes,
        s.mean_iterations, s.max_divergence, s.ns_per_node_step, s.memory_bytes,
        static_cast<double>(s.memory_bytes) / static_cast<double>(s.nodes), s.wall_time_s, s.mean_cd, s.mean_cl, s.cd_amplitude,
        s.cl_amplitude, s.strouhal, s.shedding_periods, s.recirculation_length);
    std::ofstream cf(fs::path(partial) / "case.toml");
    cf << to_toml(c);
    FLAPFSI_CHECK(sum.good() && cf.good() && hist.good(), ConfigError, "cannot write the results into {}", partial);
  }
  hist.close();
  if (forces.is_open()) forces.close();
  fs::remove_all(dir, ec);
  fs::rename(partial, dir, ec);
  FLAPFSI_CHECK(!ec, ConfigError, "cannot move {} to {}: {}", partial, dir, ec.message());
  return s;
}

}  // namespace flapfsi::sim
