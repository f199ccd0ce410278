// SVD-GFD least-squares weights (paper §2.3, eq. 5-6) for one centre on given supports.
//
// For supports x_i (i = 1..N) around a centre x0, with R = max_i |x_i - x0| (the support
// radius) and xi_i = (x_i - x0) / R, the rows of the fit are
//   omega_i * [ xi_i^e / e! ]_{terms e}                     (node fit: centre value known)
//   omega_i * [ 1, xi_i^e / e! ]                            (point fit: value unknown)
// against omega_i * (f_i - f0), resp. omega_i * f_i. The columns are scaled to unit norm
// (equilibration; it leaves the least-squares solution unchanged), the system is solved by
// the pseudo-inverse, and the coefficient of term e is R^{|e|} d^e f(x0). The weights of an
// operator are the matching rows of that pseudo-inverse, divided by R^{|e|}.
// docs/method.md "Generalized finite differences" gives the same in full.
#pragma once

#include "flapfsi/core/types.hpp"
#include "flapfsi/gfd/taylor_basis.hpp"

#include <vector>

namespace flapfsi::gfd {

/// Row weights omega_i of the least-squares fit, as a function of rho_i = |x_i - x0| / R.
/// The squared residual of support i is weighted by omega_i^2.
enum class Weighting {
  none,      ///< omega = 1 (the paper's plain pseudo-inverse)
  gaussian,  ///< omega = exp(-shape * rho^2): near supports count more (default)
};

/// How the least-squares system is solved.
enum class FitMethod {
  automatic,         ///< normal equations + Cholesky when well conditioned, else JacobiSVD
                     ///< (bases up to 20 unknowns; larger ones always use JacobiSVD)
  jacobi_svd,        ///< always Eigen::JacobiSVD (the paper's SVD; the reference)
  normal_equations,  ///< always Cholesky of A^T A (NumericalError if it fails)
};

/// Parameters of one least-squares fit. Defaults suit quasi-uniform clouds.
struct FitOptions {
  int dim = 3;                               ///< 2 or 3
  TaylorOrder order = TaylorOrder::third;    ///< basis degree (3: the paper's 19 terms in 3-D)
  Weighting weighting = Weighting::gaussian;
  double gaussian_shape = 2.0;               ///< omega = exp(-shape rho^2); farthest support: e^-2
  /// Singular values below cutoff * sigma_max are dropped from the pseudo-inverse.
  double singular_value_cutoff = 1e-12;
  /// Fits whose condition number (of the scaled, weighted, equilibrated matrix) exceeds
  /// this are refused with NumericalError (the stencil builder first repairs them).
  double max_condition = 1e6;
  /// The automatic method keeps the Cholesky result only while the estimated condition
  /// number stays below this; above it the fit is redone by JacobiSVD.
  double fast_path_max_condition = 1e3;
  FitMethod method = FitMethod::automatic;
  /// Supports closer than this * R to the centre or to each other are duplicates.
  double duplicate_tolerance = 1e-8;

  /// ConfigError for values out of range.
  void validate() const;
};

/// Result of one fit.
struct LocalWeights {
  /// One row per operator (node_operators(dim) for node fits, point_operators(dim) for point
  /// fits), one column per support, in the order the supports were given.
  MatX weights;
  /// Node fits: weight of the centre value f0 per operator (minus the row sum of weights);
  /// point fits: empty.
  VecX centre;
  double support_radius = 0.0;  ///< R
  /// 2-norm condition number of the fitted matrix (JacobiSVD: exact; normal equations: the
  /// bound sqrt(||G||_F ||G^-1||_F), G = A^T A, which lies between the exact value and
  /// sqrt(unknowns) times it).
  double condition = 0.0;
  int rank = 0;                             ///< singular values kept
  FitMethod method = FitMethod::jacobi_svd; ///< the method that produced the weights
};

/// Derivative weights (dx, dy, [dz], laplacian) at a node x0 whose value f0 is known, from
/// supports that do not include x0 itself. Errors:
///  - ConfigError: fewer supports than basis terms; a non-finite coordinate; a support that
///    coincides with x0 or with another support; all supports collinear (2-D) or coplanar
///    (3-D) through x0;
///  - NumericalError: condition number above options.max_condition (ill-conditioned
///    stencil), or a Cholesky failure with FitMethod::normal_equations.
/// The weights returned are always finite.
LocalWeights fit_node_weights(const Vec3& x0, const std::vector<Vec3>& supports,
                              const FitOptions& options);

/// Value (interpolation), derivative and Laplacian weights at an arbitrary point x (not a
/// node: the constant is an unknown of the fit, so one more support is needed). A support may
/// coincide with x. Same errors as fit_node_weights.
LocalWeights fit_point_weights(const Vec3& x, const std::vector<Vec3>& supports,
                               const FitOptions& options);

}  // namespace flapfsi::gfd
