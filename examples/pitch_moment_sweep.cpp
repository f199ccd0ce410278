// Example: pitching moment against forward speed at several wing-plane angles
// (the reference paper's Fig. 3, a prescribed-motion study).
//
// The hawkmoth Macroglossum stellatarum is tethered at its hover body angle
// (40° nose up) and flaps its hover stroke (planar path, Φ = 115°) with the
// stroke plane tilted forward by γ = 0, 10, 20, 30° from the horizontal.
// Forward flight at v = 0 … 4 m/s in still air is a wind of −v along world x.
// The quasi-steady model gives the cycle-averaged aerodynamic force and the
// pitching moment about the body CoM (nose up positive). The paper reports
// that this induced pitch-up moment grows almost linearly with speed at every
// plane angle; the summary line per plane angle gives the slope of a
// least-squares line through moment vs speed and its R².
// Writes pitch_moment_sweep.csv into the output folder
// (plot it with scripts/plot_sweep.py).
//
// Usage: pitch_moment_sweep [out_dir] [--frequency-hz F]
#include <flapfsi/sim/pitch_sweep.hpp>

#include <flapfsi/core/core.hpp>
#include <flapfsi/kinematics/morphology.hpp>

#include <fmt/format.h>
#include <fmt/os.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

using namespace flapfsi;

namespace {

constexpr const char* usage =
    "usage: pitch_moment_sweep [out_dir] [--frequency-hz F]\n"
    "  out_dir          folder for pitch_moment_sweep.csv (default out/pitch_moment_sweep)\n"
    "  --frequency-hz F wingbeat frequency in Hz, 0 < F <= 1000 (default: the preset's 70 Hz)\n";

struct Args {
  std::filesystem::path out = "out/pitch_moment_sweep";
  std::optional<double> frequency_hz;
};

/// Thrown for bad command lines: main prints the message and the usage, exit 2.
struct UsageError {
  std::string message;
};

double parse_frequency(const std::string& text) {
  std::size_t used = 0;
  double f = 0.0;
  try {
    f = std::stod(text, &used);
  } catch (const std::exception&) {
    throw UsageError{fmt::format("--frequency-hz needs a number, got '{}'", text)};
  }
  if (used != text.size()) {
    throw UsageError{fmt::format("--frequency-hz needs a number, got '{}'", text)};
  }
  if (!std::isfinite(f) || f <= 0.0 || f > 1000.0) {
    throw UsageError{fmt::format("--frequency-hz must be in (0, 1000] Hz, got {}", text)};
  }
  return f;
}

Args parse_args(int argc, char** argv) {
  Args a;
  bool have_out = false;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    const std::string key = "--frequency-hz";
    if (arg == key) {
      if (i + 1 >= argc) throw UsageError{"--frequency-hz needs a value"};
      a.frequency_hz = parse_frequency(argv[++i]);
    } else if (arg.rfind(key + "=", 0) == 0) {
      a.frequency_hz = parse_frequency(arg.substr(key.size() + 1));
    } else if (arg.size() > 1 && arg[0] == '-') {
      throw UsageError{fmt::format("unknown option '{}'", arg)};
    } else if (!have_out) {
      a.out = arg;
      have_out = true;
    } else {
      throw UsageError{fmt::format("unexpected argument '{}' (only one out_dir)", arg)};
    }
  }
  return a;
}

}  // namespace

int main(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "-h" || arg == "--help") {
      fmt::print("{}", usage);
      return 0;
    }
  }
  try {
    const Args args = parse_args(argc, argv);
    auto morph = kinematics::macroglossum_stellatarum();
    if (args.frequency_hz) morph.frequency_hz = *args.frequency_hz;

    const std::vector<double> plane_angles_deg{0.0, 10.0, 20.0, 30.0};
    std::vector<double> speeds;
    for (int i = 0; i <= 8; ++i) speeds.push_back(0.5 * i);
    std::vector<double> plane_angles_rad;
    for (double g : plane_angles_deg) plane_angles_rad.push_back(deg_to_rad(g));

    const auto sweep = sim::pitch_moment_sweep(morph, plane_angles_rad, speeds);

    std::filesystem::create_directories(args.out);
    const std::filesystem::path csv = args.out / "pitch_moment_sweep.csv";
    {
      auto f = fmt::output_file(csv.string());
      f.print("plane_angle_deg,speed_mps,pitch_up_moment_Nm,Fx_N,Fz_N\n");
      for (const auto& p : sweep) {
        f.print("{:.6g},{:.6g},{:.9e},{:.9e},{:.9e}\n", rad_to_deg(p.plane_angle_rad), p.speed_mps,
                p.pitch_up_moment_Nm, p.force_W.x(), p.force_W.z());
      }
    }

    const double weight = morph.total_mass() * standard_gravity_mps2;
    fmt::print("hawkmoth at {} Hz, body angle {:.1f} deg, weight {:.4e} N; pitch-up moment about "
               "the body CoM vs forward speed 0-{} m/s:\n",
               morph.frequency_hz, rad_to_deg(morph.body_angle_hover_rad), weight, speeds.back());
    for (std::size_t k = 0; k < plane_angles_deg.size(); ++k) {
      std::vector<double> m;
      for (std::size_t i = 0; i < speeds.size(); ++i) {
        m.push_back(sweep[k * speeds.size() + i].pitch_up_moment_Nm);
      }
      const auto fit = sim::fit_line(speeds, m);
      fmt::print("  plane angle {:4.1f} deg: M(0) = {:+.4e} N m, M({}) = {:+.4e} N m, slope "
                 "{:+.4e} N m/(m/s), R^2 = {:.4f}, mean Fz/W at 0 m/s = {:.3f}\n",
                 plane_angles_deg[k], m.front(), speeds.back(), m.back(), fit.slope, fit.r_squared,
                 sweep[k * speeds.size()].force_W.z() / weight);
    }
    fmt::print("wrote {}\n", csv.string());
    return 0;
  } catch (const UsageError& e) {
    fmt::print(stderr, "pitch_moment_sweep: {}\n{}", e.message, usage);
    return 2;
  } catch (const std::exception& e) {
    fmt::print(stderr, "pitch_moment_sweep: {}\n", e.what());
    return 2;
  }
}
