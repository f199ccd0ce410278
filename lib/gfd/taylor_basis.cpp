// Truncated Taylor bases of the GFD fits.
#include "flapfsi/gfd/taylor_basis.hpp"

#include "flapfsi/core/error.hpp"

namespace flapfsi::gfd {

int basis_terms(int dim, TaylorOrder order) {
  FLAPFSI_CHECK(dim == 2 || dim == 3, ConfigError, "basis_terms: dimension must be 2 or 3, got {}",
                dim);
  if (dim == 2) return order == TaylorOrder::second ? 5 : 9;
  return order == TaylorOrder::second ? 9 : 19;
}

TaylorBasis::TaylorBasis(int dim, TaylorOrder order) : dim_(dim), order_(order) {
  FLAPFSI_CHECK(dim == 2 || dim == 3, ConfigError,
                "TaylorBasis: dimension must be 2 or 3, got {}", dim);
  FLAPFSI_CHECK(order == TaylorOrder::second || order == TaylorOrder::third, ConfigError,
                "TaylorBasis: order must be TaylorOrder::second or ::third, got {}",
                static_cast<int>(order));
  // Fixed order per degree (see header); 2-D drops every term with a z exponent.
  const std::vector<std::array<int, 3>> all = {
      {1, 0, 0}, {0, 1, 0}, {0, 0, 1},                                      // degree 1
      {2, 0, 0}, {0, 2, 0}, {0, 0, 2}, {1, 1, 0}, {1, 0, 1}, {0, 1, 1},     // degree 2
      {3, 0, 0}, {0, 3, 0}, {0, 0, 3}, {2, 1, 0}, {2, 0, 1}, {1, 2, 0},     // degree 3
      {0, 2, 1}, {1, 0, 2}, {0, 1, 2}, {1, 1, 1}};
  const auto fact = [](int k) { return k == 3 ? 6.0 : (k == 2 ? 2.0 : 1.0); };
  for (const auto& e : all) {
    if (e[0] + e[1] + e[2] > degree()) continue;
    if (dim == 2 && e[2] != 0) continue;
    exponents_.push_back(e);
    inverse_factorial_.push_back(1.0 / (fact(e[0]) * fact(e[1]) * fact(e[2])));
  }
}

int TaylorBasis::term_index(int ex, int ey, int ez) const {
  for (int t = 0; t < terms(); ++t) {
    const auto& e = exponents_[static_cast<std::size_t>(t)];
    if (e[0] == ex && e[1] == ey && e[2] == ez) return t;
  }
  return -1;
}

void TaylorBasis::evaluate(const Vec3& xi, double* out) const {
  // Powers up to 3 of each coordinate, then one product per term.
  double p[3][4];
  for (int d = 0; d < 3; ++d) {
    p[d][0] = 1.0;
    p[d][1] = xi[d];
    p[d][2] = xi[d] * xi[d];
    p[d][3] = p[d][2] * xi[d];
  }
  const int n = terms();
  for (int t = 0; t < n; ++t) {
    const auto& e = exponents_[static_cast<std::size_t>(t)];
    out[t] = p[0][e[0]] * p[1][e[1]] * p[2][e[2]] * inverse_factorial_[static_cast<std::size_t>(t)];
  }
}

}  // namespace flapfsi::gfd
