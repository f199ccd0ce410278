// Neighbour search in a point cloud (k-d tree, nanoflann behind the interface) and the
// direction-balanced selection of supporting nodes for GFD stencils.
#pragma once

#include "flapfsi/core/types.hpp"

#include <memory>
#include <vector>

namespace flapfsi::gfd {

/// A k-d tree over a fixed set of points (2-D: the z coordinate is ignored). Owns a copy of
/// the points. Queries are const and may run concurrently from several threads.
class NeighbourSearch {
 public:
  /// ConfigError for dim other than 2 or 3, an empty cloud or non-finite coordinates.
  NeighbourSearch(std::vector<Vec3> points, int dim);
  ~NeighbourSearch();
  NeighbourSearch(NeighbourSearch&&) noexcept;
  NeighbourSearch& operator=(NeighbourSearch&&) noexcept;
  NeighbourSearch(const NeighbourSearch&) = delete;
  NeighbourSearch& operator=(const NeighbourSearch&) = delete;

  int dim() const { return dim_; }
  Index size() const { return static_cast<Index>(points_.size()); }
  const Vec3& position(Index i) const { return points_[static_cast<std::size_t>(i)]; }
  const std::vector<Vec3>& points() const { return points_; }

  /// The min(k, size()) points nearest to q, nearest first (a point at q itself included).
  /// ids and squared distances are resized to the count found.
  void nearest(const Vec3& q, Index k, std::vector<Index>& ids,
               std::vector<double>& distances_squared) const;

 private:
  struct Tree;
  std::vector<Vec3> points_;
  int dim_;
  std::unique_ptr<Tree> tree_;
};

/// Picks `count` supports out of candidates (given nearest first) so that every direction
/// around x0 is represented: the candidates are sorted into the 2^dim orthants of
/// (x - x0) and taken round-robin over the orthants, each orthant giving its nearest unused
/// candidate, until `count` are chosen (orthants that run out are skipped). Returns indices
/// into `candidates`, in the order chosen. ConfigError when fewer than `count` candidates.
std::vector<Index> select_supports(const Vec3& x0, const std::vector<Vec3>& candidates,
                                   Index count, int dim);

}  // namespace flapfsi::gfd
