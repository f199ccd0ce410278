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

TEST_CASE("runs of equal rows: applied from a shared pattern, bitwise as row by row") {
  // A lattice's interior rows along each line share one pattern (neighbour offsets from the row
  // and weights); StencilSet::apply reads the pattern instead of each row's indices and weights.
  // Every row's sum keeps its terms' order, so the products must agree bitwise.
  for (int dim : {2, 3}) {
    const Index n = 9;
    const CartesianLattice lat = lattice(dim, n, 0.1);
    StencilSet set = lattice_difference_stencils(lat, all(lat));
    const Index interior = dim == 3 ? (n - 2) * (n - 2) * (n - 2) : (n - 2) * (n - 2);
    const Index lines = dim == 3 ? (n - 2) * (n - 2) : n - 2;
    CHECK(set.rows_in_runs() >= interior);
    CHECK(set.run_count() >= lines);
    CHECK(set.rows_in_runs() < set.rows());  // the x-faces' rows differ from their neighbours
    VecX f(set.rows());
    for (Index i = 0; i < f.size(); ++i) f[i] = std::sin(0.7 * static_cast<double>(i)) + 1e-3 * static_cast<double>(i % 13);
    auto bitwise_rows = [&](const StencilSet& s, const VecX& g) {
      Index differ = 0;
      for (Operator op : node_operators(dim)) {
        const VecX all_rows = s.apply(op, g);
        for (Index r = 0; r < s.rows(); ++r)
          if (all_rows[r] != s.apply(r, op, g)) ++differ;
      }
      return differ;
    };
    CHECK(bitwise_rows(set, f) == 0);
    // A row changed in place leaves its run and is applied from its new weights.
    const Index mid = dim == 3 ? lat.index(4, 4, 4) : lat.index(4, 4);
    const Index before = set.rows_in_runs();
    set.mutable_weights(mid, Operator::laplacian)[0] *= 2.0;
    CHECK(set.rows_in_runs() == before - 1);
    CHECK(bitwise_rows(set, f) == 0);
    CHECK(set.apply(Operator::laplacian, f)[mid] == set.apply(mid, Operator::laplacian, f));
    CHECK(set.apply(Operator::laplacian, f)[mid] != lattice_difference_stencils(lat, {mid}).apply(0, Operator::laplacian, f));
    // Appended and subset rows are filed into runs again, with their new row numbers.
    StencilSet twice = set;
    twice.append(set);
    CHECK(twice.rows_in_runs() == 2 * set.rows_in_runs());
    VecX f2(twice.rows());
    f2 << f, f;
    CHECK(bitwise_rows(twice, f2) == 0);
    std::vector<Index> first_half;
    for (Index r = 0; r < set.rows() / 2; ++r) first_half.push_back(r);
    const StencilSet half = set.subset(first_half);
    CHECK(half.rows_in_runs() > 0);
    const VecX half_dx = half.apply(Operator::dx, f);
    Index differ = 0;
    for (Index r = 0; r < half.rows(); ++r) differ += half_dx[r] != set.apply(r, Operator::dx, f) ? 1 : 0;
    CHECK(differ == 0);
  }
  // Long runs come in pieces of at most 1024 rows (for the threads), with the same results.
  CartesianLattice lat = lattice(2, 4, 0.01);
  lat.n = {1100, 4, 1};
  const StencilSet wide = lattice_difference_stencils(lat, all(lat));
  CHECK(wide.run_count() >= 2 * 2);  // the two interior lines: 1098 rows each, two pieces
  const VecX f = VecX::LinSpaced(wide.rows(), -1.0, 2.0).array().sin();
  const VecX lap = wide.apply(Operator::laplacian, f);
  Index differ = 0;
  for (Index r = 0; r < wide.rows(); ++r) differ += lap[r] != wide.apply(r, Operator::laplacian, f) ? 1 : 0;
  CHECK(differ == 0);
  for (const StencilSet::Span& sp : wide.spans()) CHECK(sp.end - sp.begin <= 1024);
}
