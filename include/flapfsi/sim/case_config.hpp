// Case files: every parameter of a simulation as a plain struct, loadable
// from TOML. SI units, marked in the key names (_m, _kg, _hz, _mps, _deg, ...);
// missing keys keep the documented defaults (docs/user-guide.md), unknown keys
// and out-of-range values are rejected with the file, the key and the reason.
#pragma once

#include "flapfsi/core/error.hpp"

#include <map>
#include <string>
#include <vector>

namespace flapfsi::sim {

/// A case-file error: carries the source (file name or "--set") and the key.
class CaseError : public ConfigError {
 public:
  /// What is wrong (the Python bindings map these to KeyError, TypeError, ...).
  enum class Kind { bad_value, unknown_key, wrong_type, syntax, io };
  CaseError(const std::string& source, const std::string& key, const std::string& reason,
            const char* file, int line, Kind kind = Kind::bad_value);
  const std::string& source() const { return source_; }
  const std::string& key() const { return key_; }
  Kind kind() const { return kind_; }

 private:
  std::string source_, key_;
  Kind kind_;
};

struct CaseConfig {
  struct Flyer {
    std::string preset = "macroglossum_stellatarum";
    double total_mass_kg = 0.21e-3;       ///< body + wings (shape and proportions kept)
    double wing_mass_ratio = 0.0466;      ///< both wings over total mass
    double frequency_hz = 70.0;
    double body_angle_deg = 40.0;         ///< initial nose-up body angle (trim start)
    double stroke_plane_angle_deg = 40.0; ///< β relative to the body
  } flyer;
  struct Kinematics {
    double stroke_amplitude_deg = 115.0;
    double stroke_mean_deg = 0.0;
    double elevation_mean_deg = 0.0;
    double elevation_amplitude_deg = 0.0;
    std::string path = "planar";          ///< planar, oval, u_shaped, figure_eight
    double twist_mean_deg = 90.0;
    double twist_amplitude_deg = 45.0;
    double response_time_beats = 0.1;
  } kinematics;
  struct Dynamics {
    std::string dofs = "longitudinal";    ///< free, longitudinal, fixed, or a list
    double gravity_mps2 = 9.80665;
    int steps_per_beat = 200;
    double duration_beats = 30.0;
  } dynamics;
  struct Initial {
    double velocity_x_mps = 0.0;
    double velocity_z_mps = 0.0;
  } initial;
  struct Trim {
    bool enabled = true;                  ///< start from trimmed hover
    double tolerance = 1e-8;              ///< of the weight
    int max_iterations = 40;
  } trim;
  struct Aero {
    std::string model = "quasi_steady";
    std::string coefficients = "dickinson1999";
    int strips_per_wing = 20;
    double air_density_kgpm3 = 1.225;
    bool rotational_force = true;
    bool added_mass = true;
    double body_drag_coefficient = 0.5;
    double wind_x_mps = 0.0;
    double wind_z_mps = 0.0;
  } aero;
  struct Controller {
    std::string type = "none";            ///< none, forward_pitch
    double pitch_down_amplitude_deg = 10.0;
    double target_body_angle_deg = 20.0;
    double max_pitch_down_beats = 3.0;
    double k_up_deg_per_mps = 0.0;
    double k_down_deg_per_mps = 0.0;
    double max_amplitude_deg = 30.0;
  } controller;
  struct Output {
    int every_steps = 4;
    bool wingtips = true;
  } output;

  /// Range checks across the whole case (CaseError naming the key).
  void validate(const std::string& source = "case") const;
};

/// "section.key" = TOML value text, e.g. {"flyer.wing_mass_ratio", "0"}.
using Overrides = std::vector<std::pair<std::string, std::string>>;
/// Parses "key=value" strings as given to --set.
Overrides parse_overrides(const std::vector<std::string>& assignments);

/// Loads a TOML case file, applies overrides, validates.
CaseConfig load_case(const std::string& path, const Overrides& overrides = {});
/// Same from text (source names it in errors).
CaseConfig parse_case(const std::string& text, const std::string& source,
                      const Overrides& overrides = {});
/// The case with every value filled in, as TOML.
std::string to_toml(const CaseConfig& c);

}  // namespace flapfsi::sim
