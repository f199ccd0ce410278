// Lattice differences with one-sided rows on the boundary: exact on quadratics (first
// derivatives and Laplacian) everywhere, second order on a smooth function.
#include "catch.hpp"

#include "flapfsi/core/error.hpp"
#include "flapfsi/gfd/cartesian.hpp"

#include <cmath>

using namespace flapfsi;
using namespace flapfsi::gfd;

namespace {
CartesianLattice lattice(int dim, Index n, double h) {
  CartesianLattice lat;
  lat.dim = dim;
  lat.n = {n, n, dim == 3 ? n : 1};
  lat.origin = Vec3(0.1, -0.2, dim == 3 ? 0.3 : 0.0);
  lat.h = h;
  return lat;
}
std::vector<Index> all(const CartesianLattice& lat) {
  std::vector<Index> v(static_cast<std::size_t>(lat.size()));
  for (Index i = 0; i < lat.size(); ++i) v[static_cast<std::size_t>(i)] = i;
  return v;
}
}  // namespace

TEST_CASE("lattice_difference_stencils: quadratics exactly, interior rows equal central differences") {
  for (int dim : {2, 3}) {
    const CartesianLattice lat = lattice(dim, 6, 0.3);
    const StencilSet s = lattice_difference_stencils(lat, all(lat));
    VecX f(lat.size());
    for (Index i = 0; i < lat.size(); ++i) {
      const Vec3 x = lat.position(i);
      f[i] = 1.0 + 2.0 * x.x() - x.y() + 0.5 * x.x() * x.x() + 1.5 * x.y() * x.y() - x.x() * x.y() +
             (dim == 3 ? 0.7 * x.z() * x.z() + x.y() * x.z() : 0.0);
    }
    const VecX dx = s.apply(Operator::dx, f), dy = s.apply(Operator::dy, f), lap = s.apply(Operator::laplacian, f);
    double err = 0.0;
    for (Index i = 0; i < lat.size(); ++i) {
      const Vec3 x = lat.position(i);
      err = std::max(err, std::abs(dx[i] - (2.0 + x.x() - x.y())));
      err = std::max(err, std::abs(dy[i] - (-1.0 + 3.0 * x.y() - x.x() + (dim == 3 ? x.z() : 0.0))));
      err = std::max(err, std::abs(lap[i] - (1.0 + 3.0 + (dim == 3 ? 1.4 : 0.0))));
    }
    CHECK(err < 1e-10);
    const auto inner = interior_nodes(lat);
    const StencilSet c = central_difference_stencils(lat, inner);
    for (Index r = 0; r < c.rows(); ++r) {
      const Index node = c.node(r);
      CHECK(std::abs(c.apply(r, Operator::laplacian, f) - s.apply(node, Operator::laplacian, f)) < 1e-10);
    }
  }
}

TEST_CASE("lattice_difference_stencils: second order on the boundary rows, and input checks") {
  std::vector<double> err;
  for (Index n : {9, 17, 33}) {
    const CartesianLattice lat = lattice(2, n, 1.0 / static_cast<double>(n - 1));
    const StencilSet s = lattice_difference_stencils(lat, all(lat));
    VecX f(lat.size());
    for (Index i = 0; i < lat.size(); ++i) f[i] = std::sin(2.0 * lat.position(i).x()) * std::exp(lat.position(i).y());
    const VecX lap = s.apply(Operator::laplacian, f);
    double e = 0.0;
    for (Index i = 0; i < lat.size(); ++i) {
      const Vec3 x = lat.position(i);
      e = std::max(e, std::abs(lap[i] - (-4.0 + 1.0) * std::sin(2.0 * x.x()) * std::exp(x.y())));
    }
    err.push_back(e);
  }
  const double p = std::log(err[1] / err[2]) / std::log(2.0);
  CHECK(p >= 1.8);
  CartesianLattice tiny = lattice(2, 3, 0.1);
  CHECK_THROWS_AS(lattice_difference_stencils(tiny, {0}), ConfigError);
  CartesianLattice ok = lattice(2, 5, 0.1);
  CHECK_THROWS_AS(lattice_difference_stencils(ok, {25}), ConfigError);
}
