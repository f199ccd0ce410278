// Observed order of accuracy of the GFD gradient and Laplacian (method of manufactured
// solutions, f = sin cos exp) on jittered Cartesian nodes and on quasi-uniform random clouds,
// 2-D and 3-D, both Taylor bases; and of the 5- / 7-point central differences.
#include "catch.hpp"

#include "gfd_test_util.hpp"

#include "flapfsi/gfd/builder.hpp"
#include "flapfsi/gfd/cartesian.hpp"

#include <cmath>
#include <string>

using namespace flapfsi;
using namespace flapfsi::gfd;
using gfd_test::Manufactured;

namespace {

struct Errors {
  std::vector<double> h;
  std::vector<std::vector<double>> rms;  // per operator of node_operators(dim)
};

// RMS error of every node operator over the nodes of the central box [0.3, 0.7]^dim.
Errors measure(int dim, TaylorOrder order, double jitter, bool shuffle,
               const std::vector<Index>& ns) {
  const Manufactured m;
  const std::vector<Operator> ops = node_operators(dim);
  Errors out;
  out.rms.resize(ops.size());
  for (Index n : ns) {
    const std::vector<Vec3> pts = gfd_test::make_cloud(dim, n, jitter, shuffle, 1234u + static_cast<unsigned>(n));
    const NeighbourSearch cloud(pts, dim);
    StencilOptions opt;
    opt.fit.dim = dim;
    opt.fit.order = order;
    const std::vector<Index> nodes = gfd_test::inside(pts, dim, 0.3, 0.7);
    const StencilSet set = build_stencils(cloud, nodes, opt);
    VecX f(static_cast<Index>(pts.size()));
    for (std::size_t i = 0; i < pts.size(); ++i) f[static_cast<Index>(i)] = m.f(pts[i]);
    out.h.push_back(1.0 / static_cast<double>(n - 1));
    for (std::size_t o = 0; o < ops.size(); ++o) {
      const VecX approx = set.apply(ops[o], f);
      double sum = 0.0;
      for (Index r = 0; r < set.rows(); ++r) {
        const Vec3& x = pts[static_cast<std::size_t>(set.node(r))];
        const double exact = ops[o] == Operator::dx   ? m.dx(x)
                             : ops[o] == Operator::dy ? m.dy(x)
                             : ops[o] == Operator::dz ? m.dz(x)
                                                      : m.laplacian(x, dim);
        sum += (approx[r] - exact) * (approx[r] - exact);
      }
      out.rms[o].push_back(std::sqrt(sum / static_cast<double>(set.rows())));
    }
  }
  return out;
}

void check_orders(int dim, TaylorOrder order, double jitter, bool shuffle,
                  const std::vector<Index>& ns) {
  const Errors e = measure(dim, order, jitter, shuffle, ns);
  const std::vector<Operator> ops = node_operators(dim);
  const double formal_gradient = order == TaylorOrder::third ? 3.0 : 2.0;
  for (std::size_t o = 0; o < ops.size(); ++o) {
    const double p = gfd_test::observed_order(e.h, e.rms[o]);
    std::string errors;
    for (double x : e.rms[o]) errors += " " + std::to_string(x);
    INFO(dim << "-D, " << basis_terms(dim, order) << " terms, jitter " << jitter
             << (shuffle ? " shuffled" : "") << ", " << to_string(ops[o]) << ": errors"
             << errors << " -> observed order " << p);
    if (ops[o] == Operator::laplacian) {
      if (order == TaylorOrder::third) {
        CHECK(p >= 1.8);
      } else {
        CHECK(p >= 0.8);  // formal order 1 (2 only on symmetric stencils)
      }
    } else {
      CHECK(p >= formal_gradient - 0.2);
    }
    // Errors must also be small in absolute terms, so that a fast rate from a large error
    // cannot pass (the first-order Laplacian of the 2nd-order basis is looser).
    const bool loose = ops[o] == Operator::laplacian && order == TaylorOrder::second;
    CHECK(e.rms[o].back() < (loose ? 0.2 : 0.01));
  }
}

}  // namespace

TEST_CASE("2-D GFD: observed orders on jittered Cartesian nodes") {
  for (TaylorOrder order : {TaylorOrder::second, TaylorOrder::third}) {
    check_orders(2, order, 0.2, false, {21, 41, 81});
  }
}

TEST_CASE("2-D GFD: observed orders on random quasi-uniform clouds") {
  for (TaylorOrder order : {TaylorOrder::second, TaylorOrder::third}) {
    check_orders(2, order, 0.4, true, {21, 41, 81});
  }
}

TEST_CASE("3-D GFD: observed orders on jittered Cartesian nodes") {
  for (TaylorOrder order : {TaylorOrder::second, TaylorOrder::third}) {
    check_orders(3, order, 0.2, false, {17, 26, 40, 61});
  }
}

TEST_CASE("3-D GFD: observed orders on random quasi-uniform clouds") {
  for (TaylorOrder order : {TaylorOrder::second, TaylorOrder::third}) {
    check_orders(3, order, 0.4, true, {17, 26, 40, 61});
  }
}

TEST_CASE("5-point and 7-point central differences converge at second order") {
  const Manufactured m;
  for (int dim : {2, 3}) {
    std::vector<double> hs, e_lap, e_dx;
    for (Index n : (dim == 2 ? std::vector<Index>{21, 41, 81} : std::vector<Index>{11, 21, 41})) {
      CartesianLattice lat;
      lat.dim = dim;
      lat.n = {n, n, dim == 3 ? n : 1};
      lat.h = 1.0 / static_cast<double>(n - 1);
      const std::vector<Index> nodes = interior_nodes(lat);
      const StencilSet set = central_difference_stencils(lat, nodes);
      REQUIRE(set.rows() == static_cast<Index>(nodes.size()));
      REQUIRE(set.row_size(0) == 1 + 2 * dim);
      VecX f(lat.size());
      for (Index i = 0; i < lat.size(); ++i) f[i] = m.f(lat.position(i));
      const VecX lap = set.apply(Operator::laplacian, f);
      const VecX dx = set.apply(Operator::dx, f);
      // RMS over the nodes of the fixed central box [0.3, 0.7]^dim.
      double s_lap = 0, s_dx = 0;
      Index count = 0;
      for (Index r = 0; r < set.rows(); ++r) {
        const Vec3 x = lat.position(set.node(r));
        if ((x.head(dim).array() < 0.3 - 1e-12).any() || (x.head(dim).array() > 0.7 + 1e-12).any()) continue;
        s_lap += std::pow(lap[r] - m.laplacian(x, dim), 2);
        s_dx += std::pow(dx[r] - m.dx(x), 2);
        ++count;
      }
      hs.push_back(lat.h);
      e_lap.push_back(std::sqrt(s_lap / static_cast<double>(count)));
      e_dx.push_back(std::sqrt(s_dx / static_cast<double>(count)));
    }
    const double p_lap = gfd_test::observed_order(hs, e_lap);
    const double p_dx = gfd_test::observed_order(hs, e_dx);
    INFO(dim << "-D central differences: laplacian order " << p_lap << ", dx order " << p_dx);
    CHECK(p_lap == Approx(2.0).margin(0.1));
    CHECK(p_dx == Approx(2.0).margin(0.1));
  }
}
