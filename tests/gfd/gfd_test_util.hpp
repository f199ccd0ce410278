// Helpers of the flapfsi::gfd tests and bench_gfd: node clouds, a manufactured solution,
// observed orders.
#pragma once

#include "flapfsi/core/types.hpp"
#include "flapfsi/gfd/stencil.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <vector>

namespace gfd_test {

using flapfsi::Index;
using flapfsi::Vec3;

/// Nodes of [0,1]^dim on a lattice of spacing h = 1/(n-1), each moved by a uniform random
/// offset of up to `jitter` * h per coordinate, optionally in shuffled order.
inline std::vector<Vec3> make_cloud(int dim, Index n, double jitter, bool shuffle,
                                    unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double h = 1.0 / static_cast<double>(n - 1);
  std::vector<Vec3> pts;
  const Index nk = dim == 3 ? n : 1;
  for (Index k = 0; k < nk; ++k) {
    for (Index j = 0; j < n; ++j) {
      for (Index i = 0; i < n; ++i) {
        Vec3 p(static_cast<double>(i) * h, static_cast<double>(j) * h,
               dim == 3 ? static_cast<double>(k) * h : 0.0);
        for (int d = 0; d < dim; ++d) p[d] += jitter * h * u(rng);
        pts.push_back(p);
      }
    }
  }
  if (shuffle) std::shuffle(pts.begin(), pts.end(), rng);
  return pts;
}

/// Ids of the points inside the box [lo, hi]^dim.
inline std::vector<Index> inside(const std::vector<Vec3>& pts, int dim, double lo, double hi) {
  std::vector<Index> ids;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    bool in = true;
    for (int d = 0; d < dim; ++d) in = in && pts[i][d] >= lo && pts[i][d] <= hi;
    if (in) ids.push_back(static_cast<Index>(i));
  }
  return ids;
}

/// Manufactured solution f = sin(a x + p) cos(b y + q) exp(c z) with its derivatives.
struct Manufactured {
  double a = 2.1, p = 0.3, b = 1.7, q = -0.2, c = 0.9;
  double f(const Vec3& x) const {
    return std::sin(a * x.x() + p) * std::cos(b * x.y() + q) * std::exp(c * x.z());
  }
  double dx(const Vec3& x) const {
    return a * std::cos(a * x.x() + p) * std::cos(b * x.y() + q) * std::exp(c * x.z());
  }
  double dy(const Vec3& x) const {
    return -b * std::sin(a * x.x() + p) * std::sin(b * x.y() + q) * std::exp(c * x.z());
  }
  double dz(const Vec3& x) const { return c * f(x); }
  double laplacian(const Vec3& x, int dim) const {
    return (-a * a - b * b + (dim == 3 ? c * c : 0.0)) * f(x);
  }
  /// The exact value of what operator `o` approximates.
  double op(flapfsi::gfd::Operator o, const Vec3& x, int dim) const {
    switch (o) {
      case flapfsi::gfd::Operator::dx: return dx(x);
      case flapfsi::gfd::Operator::dy: return dy(x);
      case flapfsi::gfd::Operator::dz: return dz(x);
      case flapfsi::gfd::Operator::laplacian: return laplacian(x, dim);
      case flapfsi::gfd::Operator::value: return f(x);
    }
    return 0.0;
  }
};

/// Least-squares slope of log(error) against log(h).
inline double observed_order(const std::vector<double>& h, const std::vector<double>& e) {
  const std::size_t n = h.size();
  double mx = 0, my = 0;
  for (std::size_t i = 0; i < n; ++i) {
    mx += std::log(h[i]) / static_cast<double>(n);
    my += std::log(e[i]) / static_cast<double>(n);
  }
  double sxy = 0, sxx = 0;
  for (std::size_t i = 0; i < n; ++i) {
    sxy += (std::log(h[i]) - mx) * (std::log(e[i]) - my);
    sxx += (std::log(h[i]) - mx) * (std::log(h[i]) - mx);
  }
  return sxy / sxx;
}

}  // namespace gfd_test
