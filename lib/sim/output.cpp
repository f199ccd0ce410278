// Output folder: CSV histories written as the run goes, summary at the end,
// atomically renamed from DIR.partial to DIR.
#include "flapfsi/sim/output.hpp"

#include "flapfsi/core/error.hpp"
#include "flapfsi/core/units.hpp"
#include "flapfsi/core/version.hpp"

#include <filesystem>
#include <fstream>

namespace flapfsi::sim {

namespace fs = std::filesystem;

namespace {
// One place for the history columns: name, value, number format.
struct Column {
  const char* name;
  const char* format;
};
constexpr Column history_cols[] = {
    {"t_beats", "{:.6f}"},       {"t_s", "{:.8e}"},          {"x_m", "{:.8e}"},
    {"z_m", "{:.8e}"},           {"pitch_deg", "{:.6f}"},    {"u_mps", "{:.8e}"},
    {"w_mps", "{:.8e}"},         {"pitch_rate_degps", "{:.6f}"}, {"Fx_N", "{:.6e}"},
    {"Fz_N", "{:.6e}"},          {"My_Nm", "{:.6e}"},        {"theta_a_deg", "{:.6f}"},
    {"stroke_amplitude_deg", "{:.6f}"}, {"stroke_mean_deg", "{:.6f}"}};
}  // namespace

std::vector<std::string> history_columns() {
  std::vector<std::string> n;
  for (const Column& c : history_cols) n.emplace_back(c.name);
  return n;
}

std::vector<double> history_values(const StepRecord& r) {
  const auto& s = r.state;
  return {r.t_beats, r.t_s, s.p_WB.x(), s.p_WB.z(), rad_to_deg(r.body_angle_rad), s.v_WB_W.x(),
          s.v_WB_W.z(), rad_to_deg(-s.w_WB_B.y()), r.aero_force_W.x(), r.aero_force_W.z(),
          r.aero_moment_y, rad_to_deg(r.stroke.elevation_amplitude),
          rad_to_deg(r.stroke.stroke_amplitude), rad_to_deg(r.stroke.stroke_mean)};
}

std::string history_header() {
  std::string h;
  for (const Column& c : history_cols) h += (h.empty() ? "" : ",") + std::string(c.name);
  return h + "\n";
}

std::string history_row(const StepRecord& r) {
  const std::vector<double> v = history_values(r);
  std::string row;
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (i > 0) row += ',';
    row += fmt::format(fmt::runtime(history_cols[i].format), v[i]);
  }
  return row + "\n";
}

std::vector<std::string> wingtips_columns() {
  std::vector<std::string> n{"t_beats"};
  for (const char* w : {"left", "right"}) {
    for (const char* f : {"B", "W", "rel_B"}) {
      for (const char* a : {"x", "y", "z"}) n.push_back(fmt::format("{}_{}_{}_m", w, a, f));
    }
  }
  return n;
}

std::vector<double> wingtips_values(const StepRecord& r) {
  std::vector<double> v{r.t_beats};
  for (std::size_t i = 0; i < 2; ++i) {
    const Vec3 rel = r.tip_B[i] - r.hinge_B[i];  // relative to the wing root
    for (const Vec3& p : {r.tip_B[i], r.tip_W[i], rel}) {
      v.insert(v.end(), {p.x(), p.y(), p.z()});
    }
  }
  return v;
}

std::string wingtips_header() {
  std::string h;
  for (const std::string& c : wingtips_columns()) h += (h.empty() ? "" : ",") + c;
  return h + "\n";
}

std::string wingtips_row(const StepRecord& r) {
  const std::vector<double> v = wingtips_values(r);
  std::string row = fmt::format("{:.6f}", v[0]);
  for (std::size_t i = 1; i < v.size(); ++i) row += fmt::format(",{:.8e}", v[i]);
  return row + "\n";
}

OutputDirectory::OutputDirectory(std::string dir, bool wingtips)
    : dir_(std::move(dir)), partial_(dir_ + ".partial") {
  FLAPFSI_CHECK(!dir_.empty(), ConfigError, "output directory name is empty");
  std::error_code ec;
  fs::remove_all(partial_, ec);
  fs::create_directories(partial_, ec);
  FLAPFSI_CHECK(!ec, ConfigError, "cannot create output folder {}: {}", partial_, ec.message());
  history_ = std::fopen((fs::path(partial_) / "history.csv").c_str(), "w");
  FLAPFSI_CHECK(history_ != nullptr, ConfigError, "cannot write {}/history.csv", partial_);
  std::fputs(history_header().c_str(), history_);
  if (wingtips) {
    tips_ = std::fopen((fs::path(partial_) / "wingtips.csv").c_str(), "w");
    FLAPFSI_CHECK(tips_ != nullptr, ConfigError, "cannot write {}/wingtips.csv", partial_);
    std::fputs(wingtips_header().c_str(), tips_);
  }
}

OutputDirectory::~OutputDirectory() {
  if (history_) std::fclose(history_);
  if (tips_) std::fclose(tips_);
  if (!done_) {
    std::error_code ec;
    fs::remove_all(partial_, ec);
  }
}

void OutputDirectory::write(const StepRecord& r) {
  std::fputs(history_row(r).c_str(), history_);
  if (tips_) std::fputs(wingtips_row(r).c_str(), tips_);
}

void OutputDirectory::discard() {
  if (history_) std::fclose(history_);
  if (tips_) std::fclose(tips_);
  history_ = tips_ = nullptr;
  std::error_code ec;
  fs::remove_all(partial_, ec);
  done_ = true;
}

std::string json_escape(const std::string& s) {
  std::string out;
  for (char ch : s) {
    if (ch == '"' || ch == '\\') out += '\\';
    if (ch != '\n') out += ch;
  }
  return out;
}

std::string summary_json(const RunSummary& s, const std::string& settings_json) {
  std::string trim = "null";
  if (s.trim) {
    trim = fmt::format(
        "{{\"stroke_amplitude_deg\": {:.6f}, \"stroke_mean_deg\": {:.6f}, \"body_angle_deg\": {:.6f}, "
        "\"iterations\": {}, \"residual_over_weight\": {:.3e}}}",
        rad_to_deg(s.trim->stroke.stroke_amplitude), rad_to_deg(s.trim->stroke.stroke_mean),
        rad_to_deg(s.trim->body_angle_rad), s.trim->iterations, s.trim->residual_norm());
  }
  const std::string msg = json_escape(s.message);
  return fmt::format(
      "{{\n  \"flapfsi_version\": \"{}\",\n  \"status\": \"{}\",\n  \"message\": \"{}\",\n"
      "  \"steps\": {},\n  \"t_end_s\": {:.8e},\n  \"t_end_beats\": {:.6f},\n"
      "  \"final_forward_speed_mps\": {:.8e},\n  \"peak_forward_speed_mps\": {:.8e},\n"
      "  \"mean_body_angle_last_3_beats_deg\": {:.6f},\n  \"run_time_s\": {:.4f},\n"
      "  \"trim\": {},\n  \"settings\": {}\n}}\n",
      version(), s.status, msg, s.steps, s.t_end_s, s.t_end_beats, s.final_forward_speed_mps,
      s.peak_forward_speed_mps, s.mean_body_angle_last_beats_deg, s.wall_time_s, trim,
      settings_json.empty() ? "{}" : settings_json);
}

std::string settings_json(const CaseConfig& c) {
  return fmt::format(
      "{{\"wing_mass_ratio\": {}, \"total_mass_kg\": {}, \"frequency_hz\": {}, \"dofs\": \"{}\", "
      "\"aero_model\": \"{}\", \"coefficients\": \"{}\", \"strips_per_wing\": {}, \"controller\": "
      "\"{}\", \"steps_per_beat\": {}, \"duration_beats\": {}, \"trim\": {}}}",
      c.flyer.wing_mass_ratio, c.flyer.total_mass_kg, c.flyer.frequency_hz, c.dynamics.dofs,
      c.aero.model, c.aero.coefficients, c.aero.strips_per_wing, c.controller.type,
      c.dynamics.steps_per_beat, c.dynamics.duration_beats, c.trim.enabled ? "true" : "false");
}

RunSummary run_to_directory(Simulation& sim, const CaseConfig& c, const std::string& dir,
                            const std::function<bool(double)>& progress, int interval) {
  OutputDirectory out(dir, c.output.wingtips);
  // Only this run's rows go to this folder.
  bool active = true;
  sim.add_observer([&out, &active](const StepRecord& r) {
    if (active) out.write(r);
  });
  RunSummary s;
  try {
    s = sim.run(progress, interval);
  } catch (...) {
    active = false;
    throw;  // ~OutputDirectory removes DIR.partial
  }
  active = false;
  out.finish(s, to_toml(c), settings_json(c));
  return s;
}

void OutputDirectory::finish(const RunSummary& summary, const std::string& case_toml,
                             const std::string& settings_json) {
  std::fclose(history_);
  history_ = nullptr;
  if (tips_) std::fclose(tips_);
  tips_ = nullptr;
  {
    std::ofstream f(fs::path(partial_) / "summary.json");
    f << summary_json(summary, settings_json);
    std::ofstream c(fs::path(partial_) / "case.toml");
    c << case_toml;
    FLAPFSI_CHECK(f.good() && c.good(), ConfigError, "cannot write the summary into {}", partial_);
  }
  std::error_code ec;
  fs::remove_all(dir_, ec);
  fs::rename(partial_, dir_, ec);
  FLAPFSI_CHECK(!ec, ConfigError, "cannot move {} to {}: {}", partial_, dir_, ec.message());
  done_ = true;
}

}  // namespace flapfsi::sim
