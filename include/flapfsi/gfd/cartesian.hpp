// Central differences on uniform Cartesian nodes (5-point in 2-D, 7-point in 3-D) through the
// same StencilSet interface as the GFD stencils.
#pragma once

#include "flapfsi/core/types.hpp"
#include "flapfsi/gfd/stencil.hpp"

#include <array>
#include <vector>

namespace flapfsi::gfd {

/// A uniform lattice of nodes: node (i, j, k) sits at origin + h (i, j, k) and has index
/// i + n[0] (j + n[1] k). In 2-D, k = 0 and n[2] = 1.
struct CartesianLattice {
  int dim = 3;
  std::array<Index, 3> n{{0, 0, 0}};  ///< nodes per direction
  Vec3 origin = Vec3::Zero();
  double h = 1.0;                     ///< spacing

  Index size() const { return n[0] * n[1] * (dim == 3 ? n[2] : 1); }
  Index index(Index i, Index j, Index k = 0) const { return i + n[0] * (j + n[1] * k); }
  std::array<Index, 3> ijk(Index node) const;
  Vec3 position(Index node) const;
  /// ConfigError for a bad dimension, fewer than 3 nodes per direction or h <= 0.
  void validate() const;
};

/// Nodes with both neighbours present in every direction.
std::vector<Index> interior_nodes(const CartesianLattice& lattice);

/// Second-order central differences at the given interior nodes: d/dx = (f[i+1] - f[i-1]) /
/// (2h), laplacian = sum over directions of (f[i+1] - 2 f[i] + f[i-1]) / h^2. Rows in the
/// order of `nodes`, centre first, then -x, +x, -y, +y[, -z, +z]. ConfigError for a node on
/// the lattice boundary or outside it.
StencilSet central_difference_stencils(const CartesianLattice& lattice,
                                       const std::vector<Index>& nodes);

/// Second-order differences at any lattice node, boundary nodes included: central where both
/// neighbours exist in a direction, otherwise one-sided with three (first derivative,
/// (-3 f0 + 4 f1 - f2) / (2h)) or four (second derivative, (2 f0 - 5 f1 + 4 f2 - f3) / h^2)
/// nodes into the lattice. Interior rows equal central_difference_stencils. ConfigError for
/// fewer than 4 nodes in a direction or a node outside the lattice.
StencilSet lattice_difference_stencils(const CartesianLattice& lattice,
                                       const std::vector<Index>& nodes);

}  // namespace flapfsi::gfd
