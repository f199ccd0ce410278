// The main job's qualitative claims (reference paper §3), checked on the
// history.csv files of the two runs of examples/cases/hawkmoth_forward.toml.
#include "catch.hpp"

#include "flapfsi/sim/case_config.hpp"
#include "flapfsi/sim/output.hpp"
#include "flapfsi/sim/simulation.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

using namespace flapfsi;
using namespace flapfsi::sim;

namespace {
std::map<std::string, std::vector<double>> read_csv(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> names;
  std::stringstream hs(line);
  for (std::string n; std::getline(hs, n, ',');) names.push_back(n);
  std::map<std::string, std::vector<double>> cols;
  while (std::getline(in, line)) {
    std::stringstream ls(line);
    std::string v;
    for (std::size_t i = 0; std::getline(ls, v, ','); ++i) cols[names[i]].push_back(std::stod(v));
  }
  return cols;
}

std::string run(double ratio, const std::string& dir) {
  const CaseConfig c = load_case(FLAPFSI_SOURCE_DIR "/examples/cases/hawkmoth_forward.toml",
                                 {{"flyer.wing_mass_ratio", std::to_string(ratio)}});
  Simulation sim = Simulation::from_case(c);
  OutputDirectory out(dir, true);
  sim.add_observer([&](const StepRecord& r) { out.write(r); });
  const RunSummary s = sim.run();
  REQUIRE(s.status == "completed");
  out.finish(s, to_toml(c), "{}");
  return dir + "/history.csv";
}

// RMS of y minus its one-beat moving average, from beat 3.5 to one half-beat
// before the end: the cyclic (within-beat) oscillation.
double cyclic_rms(const std::vector<double>& t, const std::vector<double>& y) {
  double sum = 0.0;
  int n = 0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (t[i] < 3.5 || t[i] > t.back() - 0.5) continue;
    double m = 0.0;
    int k = 0;
    for (std::size_t j = 0; j < t.size(); ++j) {
      if (std::abs(t[j] - t[i]) <= 0.5) {
        m += y[j];
        ++k;
      }
    }
    sum += std::pow(y[i] - m / k, 2);
    ++n;
  }
  return std::sqrt(sum / n);
}

// First time (beats) at which the body angle has dropped by `by` degrees.
double time_to_drop(const std::vector<double>& t, const std::vector<double>& pitch, double by) {
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (pitch[i] <= pitch.front() - by) return t[i];
  }
  return 1e9;
}

double at(const std::vector<double>& t, const std::vector<double>& y, double tq) {
  std::size_t best = 0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (std::abs(t[i] - tq) < std::abs(t[best] - tq)) best = i;
  }
  return y[best];
}
}  // namespace

TEST_CASE("hawkmoth forward flight with and without wing mass: the paper's claims") {
  const auto tmp = std::filesystem::temp_directory_path() / "flapfsi_test_main_job";
  std::filesystem::remove_all(tmp);
  auto mass = read_csv(run(0.0466, (tmp / "wing_mass").string()));
  auto none = read_csv(run(0.0, (tmp / "massless").string()));
  const auto& tm = mass["t_beats"];
  const auto& tn = none["t_beats"];
  const double cyc_u_mass = cyclic_rms(tm, mass["u_mps"]), cyc_u_none = cyclic_rms(tn, none["u_mps"]);
  const double cyc_p_mass = cyclic_rms(tm, mass["pitch_deg"]), cyc_p_none = cyclic_rms(tn, none["pitch_deg"]);
  const double drop_mass = at(tm, mass["pitch_deg"], 3.0) - mass["pitch_deg"].front();
  const double drop_none = at(tn, none["pitch_deg"], 3.0) - none["pitch_deg"].front();
  INFO("cyclic u RMS: wing mass " << cyc_u_mass << ", massless " << cyc_u_none << " m/s");
  INFO("cyclic pitch RMS: wing mass " << cyc_p_mass << ", massless " << cyc_p_none << " deg");
  INFO("body angle change in the first 3 beats: wing mass " << drop_mass << ", massless " << drop_none << " deg");
 const double t10_mass = time_to_drop(tm, mass["pitch_deg"], 10.0);
  const double t10_none = time_to_drop(tn, none["pitch_deg"], 10.0);
  INFO("beats to pitch down by 10 deg: wing mass " << t10_mass << ", massless " << t10_none);
  INFO("final speed: wing mass " << mass["u_mps"].back() << ", massless " << none["u_mps"].back() << " m/s");
  // Claim 1 (reproduced): without wing mass the cyclic oscillation of the
  // forward speed is much smaller (paper Fig. 4).
  REQUIRE(cyc_u_none < 0.5 * cyc_u_mass);
  // Both runs pitch down from hover and gain forward speed.
  REQUIRE(drop_mass < -10.0);
  REQUIRE(drop_none < -10.0);
  REQUIRE(mass["u_mps"].back() > 0.5);
  REQUIRE(none["u_mps"].back() > 0.5);
  // Claim 2 (partly reproduced): with wing mass the flyer pitches down
  // faster at first (paper Fig. 6b) — it takes fewer beats to lose 10°...
  REQUIRE(t10_mass < t10_none);
  // ...but by beat 3 the massless flyer has pitched down further. Claims NOT
  // reproduced by the quasi-steady model are asserted as measured (and
  // reported in the issue note with these figures) so a model change shows:
  CHECK(drop_none < drop_mass);
  // - cyclic pitch oscillation smaller without wing mass (paper Fig. 6): here larger;
  CHECK(cyc_p_none > cyc_p_mass);
  std::filesystem::remove_all(tmp);
}
