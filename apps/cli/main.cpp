// The flapfsi command: run or check a case file.
//
//   flapfsi run CASE [--output DIR] [--set key=value ...]
//   flapfsi check CASE [--set key=value ...]
//
// Exit codes: 0 success, 2 bad input (case file, options, missing file),
// 3 the run diverged or no hover trim exists (a diverged run keeps its
// history up to the last good step), 130 interrupted by Ctrl-C.
#include <flapfsi/core/core.hpp>
#include <flapfsi/sim/case_config.hpp>
#include <flapfsi/sim/flow_case.hpp>
#include <flapfsi/sim/output.hpp>
#include <flapfsi/sim/simulation.hpp>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

namespace {

std::atomic<bool> interrupted{false};
void on_sigint(int) { interrupted = true; }

// Progress bar with estimated time left, on stderr; plain lines when not a terminal.
class Progress {
 public:
  Progress() : tty_(isatty(fileno(stderr)) != 0), t0_(std::chrono::steady_clock::now()) {}
  bool operator()(double f) {
    const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
    const int pct = static_cast<int>(f * 100.0);
    if (tty_) {
      if (el - last_ < 0.1 && f < 1.0) return !interrupted;
      last_ = el;
      const int width = 30, filled = static_cast<int>(f * width);
      const double eta = f > 0.0 ? el * (1.0 - f) / f : 0.0;
      fmt::print(stderr, "\r[{}{}] {:3d}%  elapsed {:.1f} s, about {:.1f} s left ",
                 std::string(static_cast<std::size_t>(filled), '#'),
                 std::string(static_cast<std::size_t>(width - filled), '.'), pct, el, eta);
      if (f >= 1.0) fmt::print(stderr, "\n");
    } else if (pct / 10 > last_pct_ / 10 || f >= 1.0) {
      last_pct_ = pct;
      const double eta = f > 0.0 ? el * (1.0 - f) / f : 0.0;
      fmt::print(stderr, "progress {:3d}%  elapsed {:.1f} s, about {:.1f} s left\n", pct, el, eta);
    }
    return !interrupted;
  }

 private:
  bool tty_;
  std::chrono::steady_clock::time_point t0_;
  double last_ = -1.0;
  int last_pct_ = -10;
};

// The end of a run: where the results are, and the exit code of its status (3 diverged, 130
// interrupted, 0 otherwise).
int finish_run(const std::string& out, const std::string& status, const std::string& message) {
  fmt::print("  results in {}\n", out);
  if (status == "diverged") {
    fmt::print(stderr, "flapfsi: {}\n", message);
    return 3;
  }
  return status == "interrupted" ? 130 : 0;
}

// Flow cases (flow.enabled = true): the projection solver on fixed geometry.
int run_flow_case(const std::string& path, const flapfsi::sim::CaseConfig& c, std::string out, bool check_only) {
  using namespace flapfsi;
  std::optional<flow::FlowGrid> grid;
  try {
    grid.emplace(sim::make_flow_grid(c));
    (void)sim::make_flow_params(c);
  } catch (const ConfigError& e) {
    fmt::print(stderr, "flapfsi: {}: {}\n", path, e.message());
    return 2;
  }
  if (check_only) {
    fmt::print("flapfsi: {} is a valid flow case ({}-D, Re = {}, {} nodes of which {} GFD, t_end = {})\n", path,
               c.flow.dim, c.flow.reynolds, grid->size(),
               grid->count(flow::NodeOrigin::meshless) + grid->count(flow::NodeOrigin::meshless_surface) +
                   grid->count(flow::NodeOrigin::cartesian_interface),
               c.flow.t_end);
    return 0;
  }
  if (out.empty()) out = (std::filesystem::path("out") / std::filesystem::path(path).stem()).string();
  fmt::print(stderr, "flapfsi: running flow case {} -> {} ({} nodes, t_end = {})\n", path, out, grid->size(),
             c.flow.t_end);
  Progress progress;
  sim::FlowRunSummary s;
  try {
    s = sim::run_flow_to_directory(c, out, std::ref(progress));
  } catch (const ConfigError& e) {
    fmt::print(stderr, "flapfsi: {}\n", e.message());
    return 2;
  } catch (const NumericalError& e) {
    fmt::print(stderr, "flapfsi: {}\n", e.message());
    return 3;
  }
  fmt::print("flapfsi: {} at t = {:.4g} ({} steps of dt = {:.4g}) in {:.2f} s, {:.0f} ns per node and step, "
             "{:.1f} projection iterations per step\n",
             s.status, s.t_end, s.steps, s.dt, s.wall_time_s, s.ns_per_node_step, s.mean_iterations);
  if (s.has_body)
    fmt::print("  body: mean Cd {:.4f}, Cl amplitude {:.4f}, Strouhal {:.4f} (from {} periods)\n", s.mean_cd,
               s.cl_amplitude, s.strouhal, s.shedding_periods);
  return finish_run(out, s.status, s.message);
}

int run_case(const std::string& path, const std::vector<std::string>& sets, std::string out, bool check_only) {
  using namespace flapfsi;
  sim::CaseConfig c;
  try {
    c = sim::load_case(path, sim::parse_overrides(sets));
  } catch (const ConfigError& e) {
    fmt::print(stderr, "flapfsi: {}\n", e.message());
    return 2;
  }
  if (c.flow.enabled) return run_flow_case(path, c, out, check_only);
  if (check_only) {
    try {
      (void)dynamics::DofMask::parse(c.dynamics.dofs);
    } catch (const ConfigError& e) {
      fmt::print(stderr, "flapfsi: {}\n", e.message());
      return 2;
    }
    fmt::print("flapfsi: {} is valid ({} beats at {} Hz, {} steps per beat, dofs {}, controller {})\n", path,
               c.dynamics.duration_beats, c.flyer.frequency_hz, c.dynamics.steps_per_beat, c.dynamics.dofs,
               c.controller.type);
    return 0;
  }
  if (out.empty()) out = (std::filesystem::path("out") / std::filesystem::path(path).stem()).string();
  std::optional<sim::Simulation> simulation;
  try {
    simulation.emplace(sim::Simulation::from_case(c));
  } catch (const ConfigError& e) {
    fmt::print(stderr, "flapfsi: {}: {}\n", path, e.message());
    return 2;
  } catch (const NumericalError& e) {
    fmt::print(stderr, "flapfsi: {}: {}\n", path, e.message());
    return 3;
  }
  fmt::print(stderr, "flapfsi: running {} -> {} ({} steps)\n", path, out, simulation->total_steps());
  Progress progress;
  sim::RunSummary s;
  try {
    s = sim::run_to_directory(*simulation, c, out, std::ref(progress));
  } catch (const ConfigError& e) {
    fmt::print(stderr, "flapfsi: {}\n", e.message());
    return 2;
  }
  fmt::print("flapfsi: {} after {:.2f} beats ({} steps) in {:.2f} s\n", s.status, s.t_end_beats, s.steps,
             s.wall_time_s);
  if (s.trim) {
    fmt::print("  hover trim: stroke amplitude {:.2f} deg, stroke mean {:.2f} deg, body angle {:.2f} deg\n",
               rad_to_deg(s.trim->stroke.stroke_amplitude), rad_to_deg(s.trim->stroke.stroke_mean),
               rad_to_deg(s.trim->body_angle_rad));
  }
  fmt::print("  forward speed: final {:.3f} m/s, peak {:.3f} m/s; mean body angle over the last 3 beats {:.2f} deg\n",
             s.final_forward_speed_mps, s.peak_forward_speed_mps, s.mean_body_angle_last_beats_deg);
  return finish_run(out, s.status, s.message);
}

}  // namespace

int main(int argc, char** argv) {
  // Ctrl-C from the start (the hover trim can take a while): the run stops at
  // the next step boundary and keeps complete output.
  std::signal(SIGINT, on_sigint);
  CLI::App app{
      "flapfsi: simulate flapping-wing flight. Case files are TOML in SI units (keys name their "
      "units, angles in degrees); see docs/user-guide.md for every key and its default."};
  app.set_version_flag("--version", std::string("flapfsi ") + flapfsi::version());
  app.require_subcommand(1);
  std::string case_path, out;
  std::vector<std::string> sets;

  CLI::App* run = app.add_subcommand("run", "run a case and write history.csv, wingtips.csv, summary.json and the resolved case.toml");
  run->add_option("case", case_path, "case file (TOML)")->required();
  run->add_option("-o,--output", out, "output folder (default out/<case name>); replaced when the run ends");
  run->add_option("--set", sets, "override a case key, e.g. --set flyer.wing_mass_ratio=0 (repeatable)");

  CLI::App* check = app.add_subcommand("check", "validate a case file without running it");
  check->add_option("case", case_path, "case file (TOML)")->required();
  check->add_option("--set", sets, "override a case key (repeatable)");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }
  try {
    return run_case(case_path, sets, out, check->parsed());
  } catch (const flapfsi::Error& e) {
    fmt::print(stderr, "flapfsi: {}\n", e.what());
    return 3;
  }
}
