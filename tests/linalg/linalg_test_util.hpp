// Helpers of the linalg tests: host <-> View copies, deterministic vectors,
// the upwinded convection–diffusion matrix.
#pragma once

#include "flapfsi/linalg/linalg.hpp"

#include <cmath>
#include <vector>

namespace linalg_test {

using namespace flapfsi;
using namespace flapfsi::linalg;

template <class Space>
Vector<Space> to_view(const std::vector<double>& v) {
  Vector<Space> d("test_vector", v.size());
  auto h = Kokkos::create_mirror_view(d);
  for (size_t i = 0; i < v.size(); ++i) h(i) = v[i];
  Kokkos::deep_copy(d, h);
  return d;
}

template <class View>
std::vector<double> to_host(const View& d) {
  auto h = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), d);
  return std::vector<double>(h.data(), h.data() + h.extent(0));
}

/// Smooth-plus-rough deterministic right-hand side.
inline std::vector<double> make_rhs(Index n, double phase = 0.0) {
  std::vector<double> b(static_cast<size_t>(n));
  for (Index i = 0; i < n; ++i)
    b[i] = std::sin(0.37 * i + phase) + 0.5 * std::cos(0.011 * i * i + 1.3 * phase) + 0.2;
  return b;
}

inline std::vector<double> zero_mean(std::vector<double> v) {
  double s = 0.0;
  for (double x : v) s += x;
  for (double& x : v) x -= s / static_cast<double>(v.size());
  return v;
}

inline double rel_diff(const std::vector<double>& a, const std::vector<double>& b) {
  double d = 0.0, n = 0.0;
  for (size_t i = 0; i < a.size(); ++i) {
    d += (a[i] - b[i]) * (a[i] - b[i]);
    n += b[i] * b[i];
  }
  return std::sqrt(d / n);
}

/// −Δu + (a·∇)u on the unit square, n × n interior nodes, Dirichlet 0,
/// first-order upwind convection (non-symmetric, M-matrix).
inline HostCsr convection_diffusion(int n, double ax, double ay) {
  const double h = 1.0 / (n + 1);
  std::vector<Triplet> t;
  auto id = [n](int i, int j) { return static_cast<Index>(i + n * j); };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const Index r = id(i, j);
      double diag = 4.0 / (h * h) + (std::abs(ax) + std::abs(ay)) / h;
      t.push_back({r, r, diag});
      const double wxm = -1.0 / (h * h) - (ax > 0 ? ax / h : 0.0);
      const double wxp = -1.0 / (h * h) + (ax < 0 ? ax / h : 0.0);
      const double wym = -1.0 / (h * h) - (ay > 0 ? ay / h : 0.0);
      const double wyp = -1.0 / (h * h) + (ay < 0 ? ay / h : 0.0);
      if (i > 0) t.push_back({r, id(i - 1, j), wxm});
      if (i < n - 1) t.push_back({r, id(i + 1, j), wxp});
      if (j > 0) t.push_back({r, id(i, j - 1), wym});
      if (j < n - 1) t.push_back({r, id(i, j + 1), wyp});
    }
  return csr_from_triplets(static_cast<Index>(n) * n, static_cast<Index>(n) * n, t);
}

}  // namespace linalg_test
