#include "flapfsi/core/error.hpp"
#include "flapfsi/linalg/solver.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>

namespace flapfsi::linalg {
namespace {
void check_name(const char* field, const std::string& value, const std::vector<std::string>& valid) {
  FLAPFSI_CHECK(std::find(valid.begin(), valid.end(), value) != valid.end(), ConfigError,
                "SolverParams: unknown {} \"{}\"; valid values are {}", field, value,
                fmt::join(valid, ", "));
}
}  // namespace

const std::vector<std::string>& solver_types() {
  static const std::vector<std::string> v{"cg", "bicgstab", "gmres", "umfpack", "cholmod"};
  return v;
}
const std::vector<std::string>& preconditioner_types() {
  static const std::vector<std::string> v{"none", "jacobi", "multigrid"};
  return v;
}
const std::vector<std::string>& null_space_modes() {
  static const std::vector<std::string> v{"auto", "constant", "none"};
  return v;
}

void detail::check_tolerances(double rtol, double atol) {
  FLAPFSI_CHECK(std::isfinite(rtol) && std::isfinite(atol) && rtol >= 0.0 && atol >= 0.0 && (rtol > 0.0 || atol > 0.0),
                ConfigError,
                "SolverParams: expected finite rtol >= 0 and atol >= 0, not both zero; got rtol = {}, "
                "atol = {}",
                rtol, atol);
}

void SolverParams::validate() const {
  check_name("solver type", type, solver_types());
  check_name("preconditioner", preconditioner, preconditioner_types());
  check_name("null_space mode", null_space, null_space_modes());
  detail::check_tolerances(rtol, atol);
  FLAPFSI_CHECK(max_iterations >= 0, ConfigError,
                "SolverParams: expected max_iterations >= 0, got {}", max_iterations);
  FLAPFSI_CHECK(restart >= 1, ConfigError, "SolverParams: expected restart >= 1 (GMRES(m)), got {}",
                restart);
  FLAPFSI_CHECK(null_space_tol > 0.0 && breakdown_tol >= 0.0, ConfigError,
                "SolverParams: expected null_space_tol > 0 and breakdown_tol >= 0, got {} and {}",
                null_space_tol, breakdown_tol);
  FLAPFSI_CHECK(mg_max_levels >= 0 && mg_pre_sweeps >= 0 && mg_post_sweeps >= 0 &&
                    mg_coarse_sweeps >= 1,
                ConfigError,
                "SolverParams: expected mg_max_levels, mg_pre_sweeps, mg_post_sweeps >= 0 and "
                "mg_coarse_sweeps >= 1, got {}, {}, {}, {}",
                mg_max_levels, mg_pre_sweeps, mg_post_sweeps, mg_coarse_sweeps);
  FLAPFSI_CHECK(mg_coarse_direct_min >= 0, ConfigError,
                "SolverParams: expected mg_coarse_direct_min >= 0 (0: the coarsest level by sweeps), got {}",
                mg_coarse_direct_min);
  FLAPFSI_CHECK(mg_assembled_sweeps >= 0 && mg_assembled_omega > 0.0 && mg_assembled_omega <= 1.0, ConfigError,
                "SolverParams: expected mg_assembled_sweeps >= 0 and 0 < mg_assembled_omega <= 1, got {} and {}",
                mg_assembled_sweeps, mg_assembled_omega);
  FLAPFSI_CHECK(mg_block_factor == "lu" || mg_block_factor == "ilut", ConfigError,
                "SolverParams: unknown mg_block_factor '{}'; expected \"lu\" (exact) or \"ilut\" (incomplete)",
                mg_block_factor);
  FLAPFSI_CHECK(mg_block_ilut_fill >= 1 && mg_block_ilut_droptol >= 0.0, ConfigError,
                "SolverParams: expected mg_block_ilut_fill >= 1 and mg_block_ilut_droptol >= 0, got {} and {}",
                mg_block_ilut_fill, mg_block_ilut_droptol);
  FLAPFSI_CHECK(!is_direct() || preconditioner == "none", ConfigError,
                "SolverParams: the direct solver \"{}\" takes no preconditioner, got \"{}\"; set "
                "preconditioner = \"none\"",
                type, preconditioner);
}

namespace detail {
void throw_incompatible_rhs(double mean_fraction, double tol, double mean) {
  FLAPFSI_THROW(NumericalError,
                "incompatible right-hand side for a system with a constant null space: its mean "
                "component |sum b|/sqrt(n) is {:.3e} of ||b|| (mean {:.3e}), expected at most {:.1e}; "
                "the singular system has no solution. Balance the sources and boundary fluxes (the "
                "right-hand side must sum to zero), or project b to zero mean yourself",
                mean_fraction, mean, tol);
}
void throw_not_converged(const std::string& solver, int iterations, double residual, double target) {
  FLAPFSI_THROW(NumericalError,
                "{}: not converged after {} iterations: ||b - A x|| = {:.3e}, expected <= {:.3e}; "
                "raise max_iterations, loosen rtol/atol or use a stronger preconditioner",
                solver, iterations, residual, target);
}
void check_sizes(const std::string& solver, Index rows, size_t b, size_t x) {
  FLAPFSI_CHECK(static_cast<size_t>(rows) == b && static_cast<size_t>(rows) == x, DimensionError,
                "{}: expected b and x of size {} (the operator's rows), got {} and {}", solver, rows,
                b, x);
}
}  // namespace detail

}  // namespace flapfsi::linalg
