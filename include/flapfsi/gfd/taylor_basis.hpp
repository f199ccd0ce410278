// Truncated Taylor bases of the generalized finite-difference (GFD) fits (paper eq. 5):
// the unknowns of a fit are the derivatives of f at the centre, one per basis term.
#pragma once

#include "flapfsi/core/types.hpp"

#include <array>
#include <vector>

namespace flapfsi::gfd {

/// Highest total degree of the Taylor polynomial kept in a fit. `third` is the paper's
/// choice (n = 4 in eq. 5: 19 terms in 3-D); gradients are then O(h^3) and the Laplacian
/// O(h^2) accurate. `second` gives O(h^2) gradients and an O(h) Laplacian.
enum class TaylorOrder { second = 2, third = 3 };

/// Number of derivative terms (without the constant f(x0)): 2-D 5 / 9, 3-D 9 / 19.
int basis_terms(int dim, TaylorOrder order);

/// The derivative terms of a truncated Taylor series in `dim` = 2 or 3 dimensions.
///
/// Term t has exponents (e_x, e_y, e_z) with 1 <= e_x + e_y + e_z <= degree (e_z = 0 in 2-D)
/// and column value xi^e / e! (e! = e_x! e_y! e_z!), so that its coefficient is the
/// derivative d^{|e|} f / dx^{e_x} dy^{e_y} dz^{e_z} at the centre. Order of the terms:
/// by degree, then x, y, z, xx, yy, zz, xy, xz, yz, xxx, yyy, zzz, xxy, xxz, xyy, yyz, xzz,
/// yzz, xyz (the paper's S matrix order for the first six).
class TaylorBasis {
 public:
  /// Throws ConfigError for a dimension other than 2 or 3.
  TaylorBasis(int dim, TaylorOrder order);

  int dim() const { return dim_; }
  TaylorOrder order() const { return order_; }
  int degree() const { return static_cast<int>(order_); }
  /// Number of derivative terms (the constant is not one of them).
  int terms() const { return static_cast<int>(exponents_.size()); }
  const std::array<int, 3>& exponents(int t) const { return exponents_[static_cast<std::size_t>(t)]; }
  /// Index of the term with these exponents, or -1 when the basis does not contain it.
  int term_index(int ex, int ey, int ez) const;
  /// out[t] = xi^e_t / e_t! for every term (out must hold terms() values).
  void evaluate(const Vec3& xi, double* out) const;

 private:
  int dim_;
  TaylorOrder order_;
  std::vector<std::array<int, 3>> exponents_;
  std::vector<double> inverse_factorial_;
};

}  // namespace flapfsi::gfd
