// Stencils as sparse rows: for each centre node, a list of (neighbour index, weight) per
// differential operator. The same storage serves GFD (meshless) and central-difference
// (Cartesian) stencils, so a solver assembles both through one interface.
#pragma once

#include "flapfsi/core/types.hpp"

#include <cstddef>
#include <string>
#include <utility>
#include <vector>

namespace flapfsi::gfd {

/// The operators a stencil approximates. `value` (interpolation) exists only for fits at
/// arbitrary points (PointStencil); node stencils carry dx, dy, [dz], laplacian.
enum class Operator { value, dx, dy, dz, laplacian };

std::string to_string(Operator op);

/// Operators of a node stencil in `dim` dimensions, in storage order: dx, dy, [dz], laplacian.
std::vector<Operator> node_operators(int dim);
/// Operators of a point fit (interpolation): value, dx, dy, [dz], laplacian.
std::vector<Operator> point_operators(int dim);

/// One (neighbour, weight) pair of a stencil row.
struct StencilEntry {
  Index neighbour;
  double weight;
};

/// Stencils of many centre nodes in compressed-row form. Row r belongs to node(r); its
/// neighbours (the centre node first, then the supporting nodes) share one index list, and
/// each operator has its own weight array over that list, so that
///   (op f)(node(r)) ~= sum_j weight(r, op)[j] * f[neighbours(r)[j]].
class StencilSet {
 public:
  /// An empty set for `dim` = 2 or 3 (ConfigError otherwise).
  explicit StencilSet(int dim = 3);

  int dim() const { return dim_; }
  /// Number of rows (centre nodes).
  Index rows() const { return static_cast<Index>(nodes_.size()); }
  /// Total number of (row, neighbour) entries.
  Index entries() const { return static_cast<Index>(cols_.size()); }
  /// Whether this set holds weights for op (dz only in 3-D; never value).
  bool has(Operator op) const;

  Index node(Index row) const { return nodes_[static_cast<std::size_t>(row)]; }
  Index row_size(Index row) const;
  /// Pointer to the row's neighbour indices (row_size(row) of them, the centre first).
  const Index* neighbours(Index row) const;
  /// Pointer to the row's weights for op, aligned with neighbours(row).
  const double* weights(Index row, Operator op) const;
  /// The row's weights for op, writable (for updates in place, e.g. rotate_stencils). The row
  /// leaves its run, if it was in one: apply then reads its own weights.
  double* mutable_weights(Index row, Operator op);
  /// The row as (neighbour, weight) pairs for op.
  std::vector<StencilEntry> row_entries(Index row, Operator op) const;
  /// Condition number of the row's least-squares fit (1 for central differences).
  double condition(Index row) const { return condition_[static_cast<std::size_t>(row)]; }

  /// (op f) at node(row) for a field f indexed by node.
  double apply(Index row, Operator op, const VecX& f) const;
  /// (op f) at every row's node; the result has rows() entries. Runs of consecutive rows that
  /// share one pattern (run_count()) are applied from the pattern, without reading their
  /// indices and weights; every row's sum is formed term by term in the same order as
  /// apply(row, op, f), so the result is bitwise the same.
  VecX apply(Operator op, const VecX& f) const;
  /// Number of runs: sequences of at least two consecutive rows r with the same neighbour
  /// offsets (neighbours(r)[j] − r) and bitwise the same weights for every operator (the
  /// interior rows of a Cartesian lattice along each lattice line), in pieces of at most 1024
  /// rows.
  Index run_count() const;
  /// Rows that lie in runs.
  Index rows_in_runs() const;
  /// Rows [begin, end), in order and covering every row: a `shared` span is a run (each of its
  /// rows has the first row's neighbour offsets and, bitwise, its weights, so a loop over the
  /// span may read weights(begin, op) for all of them), the others rows of their own.
  struct Span {
    Index begin = 0, end = 0;
    bool shared = false;
  };
  const std::vector<Span>& spans() const { return segments_; }

  /// Appends a row (and extends or starts a run when it repeats the previous row's pattern).
  /// `weights` has one row per operator in node_operators(dim()) order and
  /// one column per neighbour.
  void add_row(Index node, const std::vector<Index>& neighbours, const MatX& weights,
               double condition);
  /// The same from raw arrays: n neighbours, weights operator-major (w[o * n + j]).
  void add_row(Index node, const Index* neighbours, Index n, const double* weights,
               double condition);
  /// Appends all rows of another set of the same dimension.
  void append(const StencilSet& other);
  void reserve(Index rows, Index entries);
  /// The given rows, in that order, with node and neighbour indices renumbered through `map`
  /// (new index = map[old]; an empty map keeps them). DimensionError for a row out of range,
  /// or an index outside the map or mapped to a negative value.
  StencilSet subset(const std::vector<Index>& rows, const std::vector<Index>& map = {}) const;

  /// Bytes held by the storage (indices, weights, offsets, condition numbers).
  std::size_t memory_bytes() const;

 private:
  int op_slot(Operator op) const;  // -1 when absent
  void index_row(Index row);  // files the row just appended into segments_
  bool same_pattern(Index a, Index b) const;

  int dim_;
  std::vector<Index> nodes_;
  std::vector<Index> offsets_{0};
  std::vector<Index> cols_;
  std::vector<std::vector<double>> weights_;  // one array per node operator
  std::vector<double> condition_;
  Index max_col_ = -1;
  std::vector<Span> segments_;  // cover rows 0 .. rows() − 1 in order; a run's pattern is its first row
};

}  // namespace flapfsi::gfd
