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

  // ---- Flow cases (flapfsi::flow on fixed geometry). Nondimensional: lengths in the
  // reference length, velocities in the reference velocity, Re = U L / nu. A case with
  // flow.enabled = true is a flow case: the flight sections are ignored.
  struct Flow {
    bool enabled = false;
    int dim = 2;
    double reynolds = 100.0;
    double x_min = 0.0, x_max = 1.0, y_min = 0.0, y_max = 1.0, z_min = 0.0, z_max = 1.0;
    int cells = 64;                       ///< lattice intervals along the shortest side
    double dt = 0.0;                      ///< 0: from cfl
    double cfl = 0.5;
    double cfl_max = 2.0;
    double t_end = 10.0;
    double steady_tolerance = 0.0;        ///< stop when max|du|/dt falls below (0: run to t_end)
    double tolerance = 1e-7;              ///< projection iteration
    int max_iterations = 50;
    int momentum_sweeps = 2;
    std::string pressure_solver = "direct";  ///< direct, bicgstab, gmres
    /// Krylov pressure solves: multigrid (on the hybrid operator's lattice), jacobi, none
    std::string pressure_preconditioner = "multigrid";
    double pressure_rtol = 1e-10;         ///< Krylov pressure solves: relative residual target
    int pressure_max_iterations = 5000;   ///< Krylov pressure solves: iteration cap (GMRES: inner steps)
    int pressure_gmres_restart = 30;      ///< GMRES(m) restart length
    /// Multigrid on a grid with a cloud: how the cloud's block is solved after each V-cycle,
    /// lu (exact), ilut (incomplete LU, pressure_block_fill) or none (Jacobi only)
    std::string pressure_block_solve = "lu";
    int pressure_block_fill = 3;          ///< ilut: fill factor (L and U rows keep fill · nnz/n + 1)
    double gfd_filter = 0.01;
    int gfd_filter_sweeps = 3;            ///< the filter's iterate half, implicit (FlowParams::gfd_filter_sweeps)
    int extrapolation_order = 2;          ///< the first iterate's degree in time (FlowParams::extrapolation_order)
    int convergence_rate_steps = 10;      ///< predictive convergence test (FlowParams::convergence_rate_steps)
    bool relaxed_implicit_divergence = true;  ///< FlowParams::relaxed_implicit_divergence
    bool gfd_filter_local_step = true;        ///< FlowParams::gfd_filter_local_step
    double momentum_forcing = 0.1;        ///< inexact momentum solves (FlowParams::momentum_forcing)
    double pressure_forcing = 0.1;        ///< inexact Krylov pressure solves (FlowParams::pressure_forcing)
    std::string pressure_form = "auto";       ///< auto, incremental, total, relaxed (flow::FlowParams)
    double divergence_relaxation_time = 0.0;  ///< relaxed form's τ (0: h_min / U)
    bool project_initial = false;         ///< project the initial velocity (FlowParams::project_initial)
    double initial_velocity_x = 0.0, initial_velocity_y = 0.0, initial_velocity_z = 0.0;
  } flow;
  struct FlowBoundary {
    std::string x_lo = "no_slip", x_hi = "no_slip", y_lo = "no_slip", y_hi = "no_slip",
                z_lo = "no_slip", z_hi = "no_slip";  ///< no_slip, moving_wall, inflow, outflow, far_field
    double wall_velocity_x = 0.0, wall_velocity_y = 0.0, wall_velocity_z = 0.0;
    double inflow_velocity_x = 1.0, inflow_velocity_y = 0.0, inflow_velocity_z = 0.0;
  } flow_boundary;
  struct FlowBody {
    std::string shape = "none";           ///< none, circle (2-D), sphere (3-D)
    double centre_x = 0.0, centre_y = 0.0, centre_z = 0.0, radius = 0.5;
    int layers = 8;
    int surface_nodes = 0;                ///< 0: from surface_spacing_h
    double surface_spacing_h = 0.0;       ///< surface node spacing / h (0: circle 0.5, sphere 0.6)
    double first_layer = 0.0;             ///< 0: 0.8 of the surface node spacing (>= 0.7 required)
  } flow_body;
  struct FlowOutput {
    double fields_every = 0.0;            ///< time between VTK field files (0: first and last only)
    int history_every_steps = 1;
    bool centrelines = false;             ///< centreline_u.csv / centreline_v.csv (cavities)
  } flow_output;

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
