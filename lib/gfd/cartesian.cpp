// Central differences on uniform Cartesian nodes.
#include "flapfsi/gfd/cartesian.hpp"

#include "flapfsi/core/error.hpp"

#include <cmath>

namespace flapfsi::gfd {

void CartesianLattice::validate() const {
  FLAPFSI_CHECK(dim == 2 || dim == 3, ConfigError,
                "CartesianLattice: dim must be 2 or 3, got {}", dim);
  for (int d = 0; d < dim; ++d) {
    FLAPFSI_CHECK(n[static_cast<std::size_t>(d)] >= 3, ConfigError,
                  "CartesianLattice: need at least 3 nodes in direction {} for central "
                  "differences, got {}",
                  d, n[static_cast<std::size_t>(d)]);
  }
  FLAPFSI_CHECK(std::isfinite(h) && h > 0.0, ConfigError,
                "CartesianLattice: spacing h must be positive and finite, got {}", h);
}

std::array<Index, 3> CartesianLattice::ijk(Index node) const {
  const Index i = node % n[0];
  const Index j = (node / n[0]) % n[1];
  const Index k = node / (n[0] * n[1]);
  return {i, j, k};
}

Vec3 CartesianLattice::position(Index node) const {
  const auto c = ijk(node);
  return origin + h * Vec3(static_cast<double>(c[0]), static_cast<double>(c[1]),
                           static_cast<double>(c[2]));
}

std::vector<Index> interior_nodes(const CartesianLattice& lattice) {
  lattice.validate();
  std::vector<Index> out;
  const Index nk = lattice.dim == 3 ? lattice.n[2] : 1;
  for (Index k = (lattice.dim == 3 ? 1 : 0); k < (lattice.dim == 3 ? nk - 1 : 1); ++k) {
    for (Index j = 1; j < lattice.n[1] - 1; ++j) {
      for (Index i = 1; i < lattice.n[0] - 1; ++i) out.push_back(lattice.index(i, j, k));
    }
  }
  return out;
}

StencilSet central_difference_stencils(const CartesianLattice& lattice,
                                       const std::vector<Index>& nodes) {
  lattice.validate();
  const int dim = lattice.dim;
  const double h = lattice.h;
  StencilSet set(dim);
  const Index width = 1 + 2 * dim;
  set.reserve(static_cast<Index>(nodes.size()), width * static_cast<Index>(nodes.size()));
  // Weights are the same for every node: build them once.
  MatX w = MatX::Zero(dim + 1, width);
  for (int d = 0; d < dim; ++d) {
    w(d, 1 + 2 * d) = -0.5 / h;
    w(d, 2 + 2 * d) = 0.5 / h;
    w(dim, 1 + 2 * d) = 1.0 / (h * h);
    w(dim, 2 + 2 * d) = 1.0 / (h * h);
  }
  w(dim, 0) = -2.0 * dim / (h * h);
  std::vector<Index> nb(static_cast<std::size_t>(width));
  const Index stride[3] = {1, lattice.n[0], lattice.n[0] * lattice.n[1]};
  for (Index node : nodes) {
    FLAPFSI_CHECK(node >= 0 && node < lattice.size(), ConfigError,
                  "central_difference_stencils: node {} is outside the lattice of {} nodes", node,
                  lattice.size());
    const auto c = lattice.ijk(node);
    for (int d = 0; d < dim; ++d) {
      const Index cd = c[static_cast<std::size_t>(d)];
      FLAPFSI_CHECK(cd > 0 && cd < lattice.n[static_cast<std::size_t>(d)] - 1, ConfigError,
                    "central_difference_stencils: node {} (i, j, k) = ({}, {}, {}) lies on the "
                    "lattice boundary in direction {}; central differences need both neighbours "
                    "(use interior_nodes() or a GFD stencil there)",
                    node, c[0], c[1], c[2], d);
    }
    nb[0] = node;
    for (int d = 0; d < dim; ++d) {
      nb[static_cast<std::size_t>(1 + 2 * d)] = node - stride[d];
      nb[static_cast<std::size_t>(2 + 2 * d)] = node + stride[d];
    }
    set.add_row(node, nb, w, 1.0);
  }
  return set;
}

StencilSet lattice_difference_stencils(const CartesianLattice& lattice,
                                       const std::vector<Index>& nodes) {
  lattice.validate();
  const int dim = lattice.dim;
  const double h = lattice.h;
  for (int d = 0; d < dim; ++d) {
    FLAPFSI_CHECK(lattice.n[static_cast<std::size_t>(d)] >= 4, ConfigError,
                  "lattice_difference_stencils: one-sided second differences need at least 4 "
                  "nodes in direction {}, got {}",
                  d, lattice.n[static_cast<std::size_t>(d)]);
  }
  const Index stride[3] = {1, lattice.n[0], lattice.n[0] * lattice.n[1]};
  StencilSet set(dim);
  set.reserve(static_cast<Index>(nodes.size()), (1 + 3 * dim) * static_cast<Index>(nodes.size()));
  std::vector<Index> nb;
  MatX w;
  for (Index node : nodes) {
    FLAPFSI_CHECK(node >= 0 && node < lattice.size(), ConfigError,
                  "lattice_difference_stencils: node {} is outside the lattice of {} nodes", node,
                  lattice.size());
    const auto c = lattice.ijk(node);
    nb.assign(1, node);
    // offsets (in nodes along direction d) and their first/second-derivative weights
    w = MatX::Zero(dim + 1, 1 + 3 * dim);
    Index used = 1;
    for (int d = 0; d < dim; ++d) {
      const Index cd = c[static_cast<std::size_t>(d)];
      const Index nd = lattice.n[static_cast<std::size_t>(d)];
      int offs[3];
      double g[4], l[4];  // weights of centre, then the three offsets
      int m = 0;
      if (cd > 0 && cd < nd - 1) {
        offs[0] = -1; offs[1] = 1; m = 2;
        g[0] = 0.0; g[1] = -0.5 / h; g[2] = 0.5 / h;
        l[0] = -2.0 / (h * h); l[1] = 1.0 / (h * h); l[2] = 1.0 / (h * h);
      } else {
        const int s = cd == 0 ? 1 : -1;  // direction into the lattice
        offs[0] = s; offs[1] = 2 * s; offs[2] = 3 * s; m = 3;
        g[0] = s * -1.5 / h; g[1] = s * 2.0 / h; g[2] = s * -0.5 / h; g[3] = 0.0;
        l[0] = 2.0 / (h * h); l[1] = -5.0 / (h * h); l[2] = 4.0 / (h * h); l[3] = -1.0 / (h * h);
      }
      w(d, 0) += g[0];
      w(dim, 0) += l[0];
      for (int q = 0; q < m; ++q) {
        nb.push_back(node + offs[q] * stride[d]);
        w(d, used) = g[q + 1];
        w(dim, used) = l[q + 1];
        ++used;
      }
    }
    set.add_row(node, nb, w.leftCols(used), 1.0);
  }
  return set;
}

}  // namespace flapfsi::gfd
