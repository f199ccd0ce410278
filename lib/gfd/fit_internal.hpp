// Internal to flapfsi::gfd: the least-squares fit with a reusable workspace and status codes
// (the stencil builder repairs failed fits without going through exceptions).
#pragma once

#include "flapfsi/gfd/least_squares.hpp"

#include <Eigen/SVD>

#include <string>
#include <vector>

namespace flapfsi::gfd::detail {

enum class FitStatus {
  ok,
  too_few,              // fewer supports than unknowns
  non_finite,           // NaN / inf coordinate
  duplicate,            // a support on the centre or two supports on each other
  degenerate_geometry,  // supports collinear (2-D) / coplanar (3-D) through the centre
  ill_conditioned,      // condition number above max_condition
  cholesky_failed,      // FitMethod::normal_equations only
};

/// What went wrong, for the message.
struct FitDiagnostic {
  FitStatus status = FitStatus::ok;
  Index first = -1, second = -1;  // offending supports (duplicate / non-finite)
  Index unknowns = 0, supports = 0;
  double condition = 0.0;
  double flatness = 0.0;          // sqrt(lambda_min / lambda_max) of the support moments
  Vec3 normal = Vec3::Zero();     // of the plane / line the supports lie on
  bool ids_are_nodes = false;     // first / second are cloud node ids, not support positions
};

/// Scratch reused across fits of one thread.
struct FitWorkspace {
  MatX A;
  VecX omega, colscale;
  MatX C;
  Eigen::JacobiSVD<MatX> svd;
  std::vector<double> row;
  std::vector<Index> order;
  std::vector<double> dist;
};

/// The fit of least_squares.hpp; returns false (and fills diag) instead of throwing.
/// options must have been validated.
bool fit(const Vec3& x0, const Vec3* supports, Index n, const FitOptions& options,
         bool point_fit, LocalWeights& out, FitWorkspace& ws, FitDiagnostic& diag);

/// One sentence naming the failure (no position: callers add it).
std::string describe(const FitDiagnostic& diag, const FitOptions& options);

/// Whether adding supports may cure this failure.
inline bool repairable(FitStatus s) {
  return s == FitStatus::too_few || s == FitStatus::degenerate_geometry ||
         s == FitStatus::ill_conditioned || s == FitStatus::cholesky_failed;
}

/// Throws the error class documented for the failure (ConfigError / NumericalError) with
/// `where` in front of describe().
[[noreturn]] void throw_failure(const FitDiagnostic& diag, const FitOptions& options,
                                const std::string& where, const char* file, int line);

}  // namespace flapfsi::gfd::detail
