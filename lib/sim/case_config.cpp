// TOML case files mapped onto CaseConfig with strict key and range checks.
#include "flapfsi/sim/case_config.hpp"

#include "flapfsi/kinematics/wing_kinematics.hpp"
#include "flapfsi/aero/quasi_steady.hpp"
#include "flapfsi/dynamics/multibody.hpp"

#include <toml++/toml.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <variant>

namespace flapfsi::sim {

CaseError::CaseError(const std::string& source, const std::string& key, const std::string& reason,
                     const char* file, int line, Kind kind)
    : ConfigError(key.empty() ? fmt::format("{}: {}", source, reason)
                              : fmt::format("{}: key '{}': {}", source, key, reason),
                  file, line),
      source_(source),
      key_(key),
      kind_(kind) {}

#define CASE_FAIL(source, key, ...) \
  throw CaseError((source), (key), ::fmt::format(__VA_ARGS__), __FILE__, __LINE__)
#define CASE_CHECK(cond, source, key, ...) \
  do {                                     \
    if (!(cond)) CASE_FAIL(source, key, __VA_ARGS__); \
  } while (false)
#define CASE_CHECK_KIND(kind, cond, source, key, ...)                                        \
  do {                                                                                   \
    if (!(cond))                                                                         \
      throw CaseError((source), (key), ::fmt::format(__VA_ARGS__), __FILE__, __LINE__,   \
                      CaseError::Kind::kind);                                            \
  } while (false)

namespace {

using FieldPtr = std::variant<double*, int*, bool*, std::string*>;
struct Field {
  const char* key;
  FieldPtr ptr;
};
struct Section {
  const char* name;
  std::vector<Field> fields;
};

std::vector<Section> schema(CaseConfig& c) {
  return {
      {"flyer",
       {{"preset", &c.flyer.preset},
        {"total_mass_kg", &c.flyer.total_mass_kg},
        {"wing_mass_ratio", &c.flyer.wing_mass_ratio},
        {"frequency_hz", &c.flyer.frequency_hz},
        {"body_angle_deg", &c.flyer.body_angle_deg},
        {"stroke_plane_angle_deg", &c.flyer.stroke_plane_angle_deg}}},
      {"kinematics",
       {{"stroke_amplitude_deg", &c.kinematics.stroke_amplitude_deg},
        {"stroke_mean_deg", &c.kinematics.stroke_mean_deg},
        {"elevation_mean_deg", &c.kinematics.elevation_mean_deg},
        {"elevation_amplitude_deg", &c.kinematics.elevation_amplitude_deg},
        {"path", &c.kinematics.path},
        {"twist_mean_deg", &c.kinematics.twist_mean_deg},
        {"twist_amplitude_deg", &c.kinematics.twist_amplitude_deg},
        {"response_time_beats", &c.kinematics.response_time_beats}}},
      {"dynamics",
       {{"dofs", &c.dynamics.dofs},
        {"gravity_mps2", &c.dynamics.gravity_mps2},
        {"steps_per_beat", &c.dynamics.steps_per_beat},
        {"duration_beats", &c.dynamics.duration_beats}}},
      {"initial", {{"velocity_x_mps", &c.initial.velocity_x_mps}, {"velocity_z_mps", &c.initial.velocity_z_mps}}},
      {"trim",
       {{"enabled", &c.trim.enabled},
        {"tolerance", &c.trim.tolerance},
        {"max_iterations", &c.trim.max_iterations}}},
      {"aero",
       {{"model", &c.aero.model},
        {"coefficients", &c.aero.coefficients},
        {"strips_per_wing", &c.aero.strips_per_wing},
        {"air_density_kgpm3", &c.aero.air_density_kgpm3},
        {"rotational_force", &c.aero.rotational_force},
        {"added_mass", &c.aero.added_mass},
        {"body_drag_coefficient", &c.aero.body_drag_coefficient},
        {"wind_x_mps", &c.aero.wind_x_mps},
        {"wind_z_mps", &c.aero.wind_z_mps}}},
      {"controller",
       {{"type", &c.controller.type},
        {"pitch_down_amplitude_deg", &c.controller.pitch_down_amplitude_deg},
        {"target_body_angle_deg", &c.controller.target_body_angle_deg},
        {"max_pitch_down_beats", &c.controller.max_pitch_down_beats},
        {"k_up_deg_per_mps", &c.controller.k_up_deg_per_mps},
        {"k_down_deg_per_mps", &c.controller.k_down_deg_per_mps},
        {"max_amplitude_deg", &c.controller.max_amplitude_deg}}},
      {"output", {{"every_steps", &c.output.every_steps}, {"wingtips", &c.output.wingtips}}},
      {"flow",
       {{"enabled", &c.flow.enabled},
        {"dim", &c.flow.dim},
        {"reynolds", &c.flow.reynolds},
        {"x_min", &c.flow.x_min}, {"x_max", &c.flow.x_max},
        {"y_min", &c.flow.y_min}, {"y_max", &c.flow.y_max},
        {"z_min", &c.flow.z_min}, {"z_max", &c.flow.z_max},
        {"cells", &c.flow.cells},
        {"dt", &c.flow.dt},
        {"cfl", &c.flow.cfl},
        {"cfl_max", &c.flow.cfl_max},
        {"t_end", &c.flow.t_end},
        {"steady_tolerance", &c.flow.steady_tolerance},
        {"tolerance", &c.flow.tolerance},
        {"max_iterations", &c.flow.max_iterations},
        {"momentum_sweeps", &c.flow.momentum_sweeps},
        {"pressure_solver", &c.flow.pressure_solver},
        {"pressure_preconditioner", &c.flow.pressure_preconditioner},
        {"pressure_rtol", &c.flow.pressure_rtol},
        {"pressure_max_iterations", &c.flow.pressure_max_iterations},
        {"pressure_gmres_restart", &c.flow.pressure_gmres_restart},
        {"pressure_block_solve", &c.flow.pressure_block_solve},
        {"pressure_block_fill", &c.flow.pressure_block_fill},
        {"gfd_filter", &c.flow.gfd_filter},
        {"gfd_filter_sweeps", &c.flow.gfd_filter_sweeps},
        {"extrapolation_order", &c.flow.extrapolation_order},
        {"convergence_rate_steps", &c.flow.convergence_rate_steps},
        {"relaxed_implicit_divergence", &c.flow.relaxed_implicit_divergence},
        {"gfd_filter_local_step", &c.flow.gfd_filter_local_step},
        {"momentum_forcing", &c.flow.momentum_forcing},
        {"pressure_forcing", &c.flow.pressure_forcing},
        {"pressure_form", &c.flow.pressure_form},
        {"divergence_relaxation_time", &c.flow.divergence_relaxation_time},
        {"project_initial", &c.flow.project_initial},
        {"initial_velocity_x", &c.flow.initial_velocity_x},
        {"initial_velocity_y", &c.flow.initial_velocity_y},
        {"initial_velocity_z", &c.flow.initial_velocity_z}}},
      {"flow_boundary",
       {{"x_lo", &c.flow_boundary.x_lo}, {"x_hi", &c.flow_boundary.x_hi},
        {"y_lo", &c.flow_boundary.y_lo}, {"y_hi", &c.flow_boundary.y_hi},
        {"z_lo", &c.flow_boundary.z_lo}, {"z_hi", &c.flow_boundary.z_hi},
        {"wall_velocity_x", &c.flow_boundary.wall_velocity_x},
        {"wall_velocity_y", &c.flow_boundary.wall_velocity_y},
        {"wall_velocity_z", &c.flow_boundary.wall_velocity_z},
        {"inflow_velocity_x", &c.flow_boundary.inflow_velocity_x},
        {"inflow_velocity_y", &c.flow_boundary.inflow_velocity_y},
        {"inflow_velocity_z", &c.flow_boundary.inflow_velocity_z}}},
      {"flow_body",
       {{"shape", &c.flow_body.shape},
        {"centre_x", &c.flow_body.centre_x},
        {"centre_y", &c.flow_body.centre_y},
        {"centre_z", &c.flow_body.centre_z},
        {"radius", &c.flow_body.radius},
        {"layers", &c.flow_body.layers},
        {"surface_nodes", &c.flow_body.surface_nodes},
        {"surface_spacing_h", &c.flow_body.surface_spacing_h},
        {"first_layer", &c.flow_body.first_layer}}},
      {"flow_output",
       {{"fields_every", &c.flow_output.fields_every},
        {"history_every_steps", &c.flow_output.history_every_steps},
        {"centrelines", &c.flow_output.centrelines}}},
  };
}

std::string valid_keys(const Section& s) {
  std::string out;
  for (const Field& f : s.fields) out += (out.empty() ? "" : ", ") + std::string(f.key);
  return out;
}

std::string section_names(const std::vector<Section>& sch) {
  std::string out;
  for (const Section& s : sch) out += (out.empty() ? "" : ", ") + std::string(s.name);
  return out;
}

std::string where(const std::string& source, const toml::node& n) {
  const auto& r = n.source();
  return r.begin.line > 0 ? fmt::format("{}:{}", source, r.begin.line) : source;
}

const char* type_name(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::string: return "a string";
    case toml::node_type::integer: return "an integer";
    case toml::node_type::floating_point: return "a number";
    case toml::node_type::boolean: return "a boolean";
    case toml::node_type::table: return "a table";
    case toml::node_type::array: return "an array";
    default: return "a date/time";
  }
}

void assign(const Field& f, const toml::node& v, const std::string& src, const std::string& key) {
  std::visit(
      [&](auto* p) {
        using T = std::remove_pointer_t<decltype(p)>;
        if constexpr (std::is_same_v<T, double>) {
          CASE_CHECK_KIND(wrong_type, v.is_number(), src, key, "expected a number, got {}", type_name(v));
          *p = v.is_integer() ? static_cast<double>(*v.value<int64_t>()) : *v.value<double>();
          CASE_CHECK(std::isfinite(*p), src, key, "expected a finite number, got {}", *p);
        } else if constexpr (std::is_same_v<T, int>) {
          CASE_CHECK_KIND(wrong_type, v.is_integer(), src, key, "expected an integer, got {}", type_name(v));
          const int64_t x = *v.value<int64_t>();
          CASE_CHECK(x >= -2147483647 && x <= 2147483647, src, key, "integer {} is out of range", x);
          *p = static_cast<int>(x);
        } else if constexpr (std::is_same_v<T, bool>) {
          CASE_CHECK_KIND(wrong_type, v.is_boolean(), src, key, "expected true or false, got {}", type_name(v));
          *p = *v.value<bool>();
        } else {
          CASE_CHECK_KIND(wrong_type, v.is_string(), src, key, "expected a string, got {}", type_name(v));
          *p = *v.value<std::string>();
        }
      },
      f.ptr);
}

void apply_table(CaseConfig& c, const toml::table& root, const std::string& src) {
  auto sch = schema(c);
  for (auto&& [name, node] : root) {
    const std::string sec(name.str());
    const Section* s = nullptr;
    for (const Section& x : sch) {
      if (sec == x.name) s = &x;
    }
    CASE_CHECK_KIND(unknown_key, s != nullptr, where(src, node), sec, "unknown section; valid sections: {}", section_names(sch));
    CASE_CHECK_KIND(wrong_type, node.is_table(), where(src, node), sec, "expected a [{}] table, got {}", sec, type_name(node));
    for (auto&& [k, v] : *node.as_table()) {
      const std::string key = sec + "." + std::string(k.str());
      const Field* f = nullptr;
      for (const Field& x : s->fields) {
        if (k.str() == x.key) f = &x;
      }
      CASE_CHECK_KIND(unknown_key, f != nullptr, where(src, v), key, "unknown key; valid keys in [{}]: {}", sec, valid_keys(*s));
      assign(*f, v, where(src, v), key);
    }
  }
}

void apply_overrides(CaseConfig& c, const Overrides& ov) {
  for (const auto& [key, text] : ov) {
    const auto dot = key.find('.');
    CASE_CHECK(dot != std::string::npos && dot > 0 && dot + 1 < key.size(), "--set", key,
               "expected section.key=value, e.g. flyer.wing_mass_ratio=0");
    toml::table t;
    try {
      const std::string doc = "v = " + text;
      t = toml::parse(std::string_view(doc), std::string_view("--set"));
    } catch (const toml::parse_error&) {
      // Bare words are strings: --set controller.type=forward_pitch.
      t = toml::table{{"v", text}};
    }
    toml::table sec;
    sec.insert(key.substr(dot + 1), *t.get("v"));
    toml::table root;
    root.insert(key.substr(0, dot), sec);
    apply_table(c, root, "--set");
  }
}

}  // namespace

Overrides parse_overrides(const std::vector<std::string>& assignments) {
  Overrides out;
  for (const std::string& a : assignments) {
    const auto eq = a.find('=');
    CASE_CHECK(eq != std::string::npos && eq > 0, "--set", a,
               "expected key=value, e.g. --set flyer.wing_mass_ratio=0");
    out.emplace_back(a.substr(0, eq), a.substr(eq + 1));
  }
  return out;
}

CaseConfig parse_case(const std::string& text, const std::string& source, const Overrides& ov) {
  CaseConfig c;
  toml::table root;
  try {
    root = toml::parse(std::string_view(text), std::string_view(source));
  } catch (const toml::parse_error& e) {
    throw CaseError(fmt::format("{}:{}", source, e.source().begin.line), "",
                    fmt::format("not valid TOML: {}", e.description()), __FILE__, __LINE__,
                    CaseError::Kind::syntax);
  }
  apply_table(c, root, source);
  apply_overrides(c, ov);
  c.validate(source);
  return c;
}

CaseConfig load_case(const std::string& path, const Overrides& ov) {
  std::ifstream in(path);
  CASE_CHECK_KIND(io, in.good(), path, "", "cannot open the case file (does it exist and is it readable?)");
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_case(ss.str(), path, ov);
}

void CaseConfig::validate(const std::string& src) const {
  CASE_CHECK(flyer.preset == "macroglossum_stellatarum", src, "flyer.preset",
             "unknown preset '{}'; available: macroglossum_stellatarum", flyer.preset);
  CASE_CHECK(flyer.total_mass_kg > 0.0, src, "flyer.total_mass_kg", "must be > 0 kg, got {}", flyer.total_mass_kg);
  CASE_CHECK(flyer.wing_mass_ratio >= 0.0 && flyer.wing_mass_ratio < 1.0, src, "flyer.wing_mass_ratio",
             "must be in [0, 1) (mass of both wings over the total mass), got {}", flyer.wing_mass_ratio);
  CASE_CHECK(flyer.frequency_hz > 0.0, src, "flyer.frequency_hz", "must be > 0 Hz, got {}", flyer.frequency_hz);
  CASE_CHECK(std::abs(flyer.body_angle_deg) < 89.0, src, "flyer.body_angle_deg",
             "must be within ±89 deg, got {}", flyer.body_angle_deg);
  CASE_CHECK(std::abs(flyer.stroke_plane_angle_deg) <= 90.0, src, "flyer.stroke_plane_angle_deg",
             "must be within ±90 deg, got {}", flyer.stroke_plane_angle_deg);
  CASE_CHECK(kinematics.stroke_amplitude_deg > 0.0 && kinematics.stroke_amplitude_deg <= 180.0, src,
             "kinematics.stroke_amplitude_deg", "must be in (0, 180] deg, got {}", kinematics.stroke_amplitude_deg);
  try {
    kinematics::parse_path_shape(kinematics.path);
  } catch (const ConfigError& e) {
    CASE_FAIL(src, "kinematics.path", "{}", e.message());
  }
  for (auto [k, v] : {std::pair{"kinematics.stroke_mean_deg", kinematics.stroke_mean_deg},
                      std::pair{"kinematics.elevation_mean_deg", kinematics.elevation_mean_deg},
                      std::pair{"kinematics.elevation_amplitude_deg", kinematics.elevation_amplitude_deg},
                      std::pair{"kinematics.twist_mean_deg", kinematics.twist_mean_deg},
                      std::pair{"kinematics.twist_amplitude_deg", kinematics.twist_amplitude_deg}}) {
    CASE_CHECK(std::abs(v) <= 180.0, src, k, "must be within ±180 deg, got {}", v);
  }
  CASE_CHECK(kinematics.response_time_beats >= 0.0, src, "kinematics.response_time_beats",
             "must be >= 0 beats, got {}", kinematics.response_time_beats);
  try {
    dynamics::DofMask::parse(dynamics.dofs);
  } catch (const ConfigError& e) {
    CASE_FAIL(src, "dynamics.dofs", "{}", e.message());
  }
  CASE_CHECK(dynamics.gravity_mps2 >= 0.0, src, "dynamics.gravity_mps2", "must be >= 0 m/s², got {}", dynamics.gravity_mps2);
  CASE_CHECK(dynamics.steps_per_beat >= 4, src, "dynamics.steps_per_beat", "must be >= 4, got {}", dynamics.steps_per_beat);
  CASE_CHECK(dynamics.duration_beats > 0.0, src, "dynamics.duration_beats", "must be > 0, got {}", dynamics.duration_beats);
  CASE_CHECK(trim.tolerance > 0.0, src, "trim.tolerance", "must be > 0, got {}", trim.tolerance);
  CASE_CHECK(trim.max_iterations >= 1, src, "trim.max_iterations", "must be >= 1, got {}", trim.max_iterations);
  CASE_CHECK(!trim.enabled || dynamics.gravity_mps2 > 0.0, src, "trim.enabled",
             "hover trim needs gravity (dynamics.gravity_mps2 > 0); set trim.enabled = false");
  CASE_CHECK(aero.model == "quasi_steady", src, "aero.model",
             "unknown model '{}'; available in this build: quasi_steady", aero.model);
  try {
    aero::parse_coefficient_model(aero.coefficients);
  } catch (const ConfigError& e) {
    CASE_FAIL(src, "aero.coefficients", "{}", e.message());
  }
  CASE_CHECK(aero.strips_per_wing >= 1 && aero.strips_per_wing <= 10000, src, "aero.strips_per_wing",
             "must be in 1..10000, got {}", aero.strips_per_wing);
  CASE_CHECK(aero.air_density_kgpm3 > 0.0, src, "aero.air_density_kgpm3", "must be > 0 kg/m³, got {}", aero.air_density_kgpm3);
  CASE_CHECK(aero.body_drag_coefficient >= 0.0, src, "aero.body_drag_coefficient", "must be >= 0, got {}",
             aero.body_drag_coefficient);
  CASE_CHECK(controller.type == "none" || controller.type == "forward_pitch", src, "controller.type",
             "unknown controller '{}'; expected none or forward_pitch", controller.type);
  if (controller.type == "forward_pitch") {
    CASE_CHECK(dynamics::DofMask::parse(dynamics.dofs).count_free() > 0, src, "dynamics.dofs",
               "the forward_pitch controller flies the flyer, but dofs = '{}' frees nothing; use "
               "longitudinal or free (or controller.type = none for a tethered run)",
               dynamics.dofs);
    CASE_CHECK(controller.k_up_deg_per_mps >= controller.k_down_deg_per_mps && controller.k_down_deg_per_mps >= 0.0,
               src, "controller.k_up_deg_per_mps", "need k_up >= k_down >= 0, got k_up = {} and k_down = {}",
               controller.k_up_deg_per_mps, controller.k_down_deg_per_mps);
    CASE_CHECK(controller.max_amplitude_deg > 0.0 && controller.max_amplitude_deg <= 90.0, src,
               "controller.max_amplitude_deg", "must be in (0, 90] deg, got {}", controller.max_amplitude_deg);
    CASE_CHECK(controller.pitch_down_amplitude_deg <= controller.max_amplitude_deg, src,
               "controller.pitch_down_amplitude_deg", "must not exceed controller.max_amplitude_deg ({}), got {}",
               controller.max_amplitude_deg, controller.pitch_down_amplitude_deg);
    CASE_CHECK(controller.max_pitch_down_beats > 0.0, src, "controller.max_pitch_down_beats",
               "must be > 0, got {}", controller.max_pitch_down_beats);
  }
  CASE_CHECK(output.every_steps >= 1, src, "output.every_steps", "must be >= 1, got {}", output.every_steps);
  if (!flow.enabled) return;
  CASE_CHECK(flow.dim == 2 || flow.dim == 3, src, "flow.dim", "must be 2 or 3, got {}", flow.dim);
  CASE_CHECK(flow.reynolds > 0.0, src, "flow.reynolds", "must be > 0, got {}", flow.reynolds);
  CASE_CHECK(flow.x_max > flow.x_min, src, "flow.x_max", "must exceed flow.x_min ({}), got {}", flow.x_min, flow.x_max);
  CASE_CHECK(flow.y_max > flow.y_min, src, "flow.y_max", "must exceed flow.y_min ({}), got {}", flow.y_min, flow.y_max);
  CASE_CHECK(flow.dim == 2 || flow.z_max > flow.z_min, src, "flow.z_max", "must exceed flow.z_min ({}), got {}",
             flow.z_min, flow.z_max);
  CASE_CHECK(flow.cells >= 4, src, "flow.cells", "must be >= 4, got {}", flow.cells);
  CASE_CHECK(flow.dt >= 0.0, src, "flow.dt", "must be >= 0 (0 = from flow.cfl), got {}", flow.dt);
  CASE_CHECK(flow.cfl > 0.0 && flow.cfl_max > 0.0, src, "flow.cfl", "flow.cfl and flow.cfl_max must be > 0, got {} and {}",
             flow.cfl, flow.cfl_max);
  CASE_CHECK(flow.t_end > 0.0, src, "flow.t_end", "must be > 0, got {}", flow.t_end);
  CASE_CHECK(flow.steady_tolerance >= 0.0, src, "flow.steady_tolerance", "must be >= 0, got {}", flow.steady_tolerance);
  CASE_CHECK(flow.tolerance > 0.0, src, "flow.tolerance", "must be > 0, got {}", flow.tolerance);
  CASE_CHECK(flow.max_iterations >= 1 && flow.momentum_sweeps >= 1, src, "flow.max_iterations",
             "flow.max_iterations and flow.momentum_sweeps must be >= 1, got {} and {}", flow.max_iterations,
             flow.momentum_sweeps);
  CASE_CHECK(flow.pressure_solver == "direct" || flow.pressure_solver == "bicgstab" || flow.pressure_solver == "gmres",
             src, "flow.pressure_solver", "unknown solver '{}'; expected direct, bicgstab or gmres", flow.pressure_solver);
  CASE_CHECK(flow.pressure_preconditioner == "multigrid" || flow.pressure_preconditioner == "jacobi" ||
                 flow.pressure_preconditioner == "none",
             src, "flow.pressure_preconditioner", "unknown preconditioner '{}'; expected multigrid, jacobi or none",
             flow.pressure_preconditioner);
  CASE_CHECK(flow.pressure_rtol > 0.0 && flow.pressure_rtol < 1.0, src, "flow.pressure_rtol",
             "must be in (0, 1) (relative residual of the pressure solve), got {}", flow.pressure_rtol);
  CASE_CHECK(flow.pressure_max_iterations >= 1 && flow.pressure_gmres_restart >= 1, src, "flow.pressure_max_iterations",
             "flow.pressure_max_iterations and flow.pressure_gmres_restart must be >= 1, got {} and {}",
             flow.pressure_max_iterations, flow.pressure_gmres_restart);
  CASE_CHECK(flow.pressure_block_solve == "lu" || flow.pressure_block_solve == "ilut" ||
                 flow.pressure_block_solve == "none",
             src, "flow.pressure_block_solve", "unknown block solve '{}'; expected lu (exact), ilut (incomplete) or none",
             flow.pressure_block_solve);
  CASE_CHECK(flow.pressure_block_fill >= 1, src, "flow.pressure_block_fill",
             "must be >= 1 (the incomplete LU's fill factor), got {}", flow.pressure_block_fill);
  CASE_CHECK(flow.gfd_filter >= 0.0 && flow.gfd_filter <= 0.03, src, "flow.gfd_filter", "must be in [0, 0.03], got {}",
             flow.gfd_filter);
  for (auto [k, v] : {std::pair{"flow.momentum_forcing", flow.momentum_forcing},
                      std::pair{"flow.pressure_forcing", flow.pressure_forcing}})
    CASE_CHECK(std::isfinite(v) && v >= 0.0 && v <= 1.0, src, k,
               "must be in [0, 1] (0: every solve to its rtol), got {}", v);
  CASE_CHECK(flow.extrapolation_order >= 0 && flow.extrapolation_order <= 2, src, "flow.extrapolation_order",
             "must be 0, 1 or 2 (the degree in time of the first iterate's extrapolation), got {}",
             flow.extrapolation_order);
  CASE_CHECK(flow.convergence_rate_steps >= 0, src, "flow.convergence_rate_steps",
             "must be >= 0 (steps a measured contraction rate is used for; 0: stop on the measured change only), got {}",
             flow.convergence_rate_steps);
  CASE_CHECK(flow.gfd_filter_sweeps >= 0 && flow.gfd_filter_sweeps <= 50, src, "flow.gfd_filter_sweeps",
             "must be in [0, 50] (0: the filter's iterate half lagged), got {}", flow.gfd_filter_sweeps);
  CASE_CHECK(flow.pressure_form == "auto" || flow.pressure_form == "incremental" || flow.pressure_form == "total" ||
                 flow.pressure_form == "relaxed",
             src, "flow.pressure_form", "unknown form '{}'; expected auto, incremental, total or relaxed", flow.pressure_form);
  CASE_CHECK(flow.divergence_relaxation_time >= 0.0, src, "flow.divergence_relaxation_time",
             "must be >= 0 (0 = h_min / U), got {}", flow.divergence_relaxation_time);
  for (auto [k, v] : {std::pair{"flow_boundary.x_lo", flow_boundary.x_lo}, std::pair{"flow_boundary.x_hi", flow_boundary.x_hi},
                      std::pair{"flow_boundary.y_lo", flow_boundary.y_lo}, std::pair{"flow_boundary.y_hi", flow_boundary.y_hi},
                      std::pair{"flow_boundary.z_lo", flow_boundary.z_lo}, std::pair{"flow_boundary.z_hi", flow_boundary.z_hi}}) {
    CASE_CHECK(v == "no_slip" || v == "moving_wall" || v == "inflow" || v == "outflow" || v == "far_field", src, k,
               "unknown boundary condition '{}'; expected no_slip, moving_wall, inflow, outflow or far_field", v);
  }
  CASE_CHECK(flow_body.shape == "none" || flow_body.shape == "circle" || flow_body.shape == "sphere", src,
             "flow_body.shape", "unknown shape '{}'; expected none, circle (2-D) or sphere (3-D)", flow_body.shape);
  CASE_CHECK(flow_body.shape != "circle" || flow.dim == 2, src, "flow_body.shape",
             "a circle is a 2-D body; set flow.dim = 2 or use shape = \"sphere\" in 3-D");
  CASE_CHECK(flow_body.shape != "sphere" || flow.dim == 3, src, "flow_body.shape",
             "a sphere is a 3-D body; set flow.dim = 3 or use shape = \"circle\" in 2-D");
  CASE_CHECK(flow_body.radius > 0.0 && flow_body.layers >= 2 && flow_body.surface_nodes >= 0 && flow_body.first_layer >= 0.0,
             src, "flow_body.radius", "need radius > 0, layers >= 2, surface_nodes >= 0, first_layer >= 0; got {}, {}, {}, {}",
             flow_body.radius, flow_body.layers, flow_body.surface_nodes, flow_body.first_layer);
  CASE_CHECK(flow_body.surface_spacing_h == 0.0 || (flow_body.surface_spacing_h > 0.0 && flow_body.surface_spacing_h < 1.0),
             src, "flow_body.surface_spacing_h",
             "expected a surface node spacing in units of the Cartesian spacing h in (0, 1) (0: the "
             "shape's default, circle 0.5, sphere 0.6), got {}",
             flow_body.surface_spacing_h);
  CASE_CHECK(flow_body.surface_spacing_h == 0.0 || flow_body.surface_nodes == 0, src, "flow_body.surface_spacing_h",
             "surface_spacing_h = {} and surface_nodes = {} both set the surface node count; set one of "
             "them (surface_spacing_h keeps the cloud's shape in units of h when flow.cells changes)",
             flow_body.surface_spacing_h, flow_body.surface_nodes);
  CASE_CHECK(flow_output.fields_every >= 0.0 && flow_output.history_every_steps >= 1, src, "flow_output.fields_every",
             "need fields_every >= 0 and history_every_steps >= 1, got {} and {}", flow_output.fields_every,
             flow_output.history_every_steps);
}

std::string to_toml(const CaseConfig& c0) {
  CaseConfig c = c0;
  std::string out = "# flapfsi case, resolved: every value as used (SI units, angles in degrees)\n";
  for (const Section& s : schema(c)) {
    out += fmt::format("\n[{}]\n", s.name);
    for (const Field& f : s.fields) {
      std::visit(
          [&](auto* p) {
            using T = std::remove_pointer_t<decltype(p)>;
            if constexpr (std::is_same_v<T, double>) {
              out += fmt::format("{} = {}\n", f.key, *p);
            } else if constexpr (std::is_same_v<T, int>) {
              out += fmt::format("{} = {}\n", f.key, *p);
            } else if constexpr (std::is_same_v<T, bool>) {
              out += fmt::format("{} = {}\n", f.key, *p ? "true" : "false");
            } else {
              std::ostringstream q;
              q << toml::value<std::string>(*p);
              out += fmt::format("{} = {}\n", f.key, q.str());
            }
          },
          f.ptr);
    }
  }
  return out;
}

}  // namespace flapfsi::sim
