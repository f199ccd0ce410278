// k-d tree neighbour search (nanoflann, kept private) and balanced support selection.
#include "flapfsi/gfd/neighbours.hpp"

#include "flapfsi/core/error.hpp"

#include <nanoflann.hpp>

#include <array>
#include <cstdint>
#include <limits>

namespace flapfsi::gfd {

namespace {
// nanoflann dataset adaptor over the owned points.
struct CloudAdaptor {
  const std::vector<Vec3>* points;
  std::size_t kdtree_get_point_count() const { return points->size(); }
  double kdtree_get_pt(std::size_t i, std::size_t d) const { return (*points)[i][static_cast<Index>(d)]; }
  template <class BBox>
  bool kdtree_get_bbox(BBox&) const {
    return false;
  }
};
template <int D>
using KdTree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, CloudAdaptor>,
                                                  CloudAdaptor, D, std::uint32_t>;
}  // namespace

struct NeighbourSearch::Tree {
  CloudAdaptor adaptor;
  std::unique_ptr<KdTree<2>> tree2;
  std::unique_ptr<KdTree<3>> tree3;
};

NeighbourSearch::NeighbourSearch(std::vector<Vec3> points, int dim)
    : points_(std::move(points)), dim_(dim) {
  FLAPFSI_CHECK(dim == 2 || dim == 3, ConfigError,
                "NeighbourSearch: dimension must be 2 or 3, got {}", dim);
  FLAPFSI_CHECK(!points_.empty(), ConfigError, "NeighbourSearch: the point cloud is empty");
  FLAPFSI_CHECK(points_.size() < static_cast<std::size_t>(std::numeric_limits<std::uint32_t>::max()),
                ConfigError, "NeighbourSearch: {} points exceed the 2^32 - 1 supported",
                points_.size());
  for (std::size_t i = 0; i < points_.size(); ++i) {
    FLAPFSI_CHECK(points_[i].head(dim).allFinite(), ConfigError,
                  "NeighbourSearch: point {} has a non-finite coordinate ({}, {}, {})", i,
                  points_[i].x(), points_[i].y(), points_[i].z());
  }
  tree_ = std::make_unique<Tree>();
  tree_->adaptor.points = &points_;
  const nanoflann::KDTreeSingleIndexAdaptorParams params(16);
  if (dim == 2) {
    tree_->tree2 = std::make_unique<KdTree<2>>(2, tree_->adaptor, params);
  } else {
    tree_->tree3 = std::make_unique<KdTree<3>>(3, tree_->adaptor, params);
  }
}

NeighbourSearch::~NeighbourSearch() = default;
// Moving a std::vector keeps its buffer, so the adaptor's pointer must follow the new owner.
NeighbourSearch::NeighbourSearch(NeighbourSearch&& o) noexcept
    : points_(std::move(o.points_)), dim_(o.dim_), tree_(std::move(o.tree_)) {
  if (tree_) tree_->adaptor.points = &points_;
}
NeighbourSearch& NeighbourSearch::operator=(NeighbourSearch&& o) noexcept {
  points_ = std::move(o.points_);
  dim_ = o.dim_;
  tree_ = std::move(o.tree_);
  if (tree_) tree_->adaptor.points = &points_;
  return *this;
}

void NeighbourSearch::nearest(const Vec3& q, Index k, std::vector<Index>& ids,
                              std::vector<double>& d2) const {
  FLAPFSI_CHECK(k >= 0, ConfigError, "NeighbourSearch::nearest: k must be >= 0, got {}", k);
  FLAPFSI_CHECK(q.head(dim_).allFinite(), ConfigError,
                "NeighbourSearch::nearest: query ({}, {}, {}) is not finite", q.x(), q.y(), q.z());
  const std::size_t want = static_cast<std::size_t>(std::min<Index>(k, size()));
  thread_local std::vector<std::uint32_t> idx;
  idx.resize(want);
  d2.resize(want);
  std::size_t found = 0;
  if (dim_ == 2) {
    const double p[2] = {q.x(), q.y()};
    found = tree_->tree2->knnSearch(p, want, idx.data(), d2.data());
  } else {
    const double p[3] = {q.x(), q.y(), q.z()};
    found = tree_->tree3->knnSearch(p, want, idx.data(), d2.data());
  }
  ids.resize(found);
  d2.resize(found);
  for (std::size_t i = 0; i < found; ++i) ids[i] = static_cast<Index>(idx[i]);
}

std::vector<Index> select_supports(const Vec3& x0, const std::vector<Vec3>& candidates,
                                   Index count, int dim) {
  FLAPFSI_CHECK(dim == 2 || dim == 3, ConfigError,
                "select_supports: dimension must be 2 or 3, got {}", dim);
  FLAPFSI_CHECK(count >= 0 && count <= static_cast<Index>(candidates.size()), ConfigError,
                "select_supports: asked for {} supports out of {} candidates; search more "
                "candidates or ask for fewer supports",
                count, candidates.size());
  const int orthants = 1 << dim;
  // Candidates of each orthant, nearest first (they arrive nearest first).
  std::array<std::vector<Index>, 8> bucket;
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    const Vec3 d = candidates[i] - x0;
    int o = 0;
    for (int k = 0; k < dim; ++k) o |= (d[k] >= 0.0 ? 1 : 0) << k;
    bucket[static_cast<std::size_t>(o)].push_back(static_cast<Index>(i));
  }
  std::array<std::size_t, 8> next{};
  std::vector<Index> chosen;
  chosen.reserve(static_cast<std::size_t>(count));
  while (static_cast<Index>(chosen.size()) < count) {
    for (int o = 0; o < orthants && static_cast<Index>(chosen.size()) < count; ++o) {
      const auto so = static_cast<std::size_t>(o);
      if (next[so] < bucket[so].size()) chosen.push_back(bucket[so][next[so]++]);
    }
  }
  return chosen;
}

}  // namespace flapfsi::gfd
