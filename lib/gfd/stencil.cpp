// Compressed-row stencil storage.
#include "flapfsi/gfd/stencil.hpp"

#include "flapfsi/core/error.hpp"

#include <algorithm>

namespace flapfsi::gfd {

std::string to_string(Operator op) {
  switch (op) {
    case Operator::value: return "value";
    case Operator::dx: return "dx";
    case Operator::dy: return "dy";
    case Operator::dz: return "dz";
    case Operator::laplacian: return "laplacian";
  }
  return "unknown";
}

std::vector<Operator> node_operators(int dim) {
  if (dim == 2) return {Operator::dx, Operator::dy, Operator::laplacian};
  return {Operator::dx, Operator::dy, Operator::dz, Operator::laplacian};
}

std::vector<Operator> point_operators(int dim) {
  std::vector<Operator> ops = node_operators(dim);
  ops.insert(ops.begin(), Operator::value);
  return ops;
}

StencilSet::StencilSet(int dim) : dim_(dim) {
  FLAPFSI_CHECK(dim == 2 || dim == 3, ConfigError,
                "StencilSet: dimension must be 2 or 3, got {}", dim);
  weights_.resize(node_operators(dim).size());
}

int StencilSet::op_slot(Operator op) const {
  switch (op) {
    case Operator::dx: return 0;
    case Operator::dy: return 1;
    case Operator::dz: return dim_ == 3 ? 2 : -1;
    case Operator::laplacian: return dim_ == 3 ? 3 : 2;
    case Operator::value: return -1;
  }
  return -1;
}

bool StencilSet::has(Operator op) const { return op_slot(op) >= 0; }

Index StencilSet::row_size(Index row) const {
  FLAPFSI_ASSERT(row >= 0 && row < rows(), "row {} of {}", row, rows());
  const auto r = static_cast<std::size_t>(row);
  return offsets_[r + 1] - offsets_[r];
}

const Index* StencilSet::neighbours(Index row) const {
  FLAPFSI_ASSERT(row >= 0 && row < rows(), "row {} of {}", row, rows());
  return cols_.data() + offsets_[static_cast<std::size_t>(row)];
}

const double* StencilSet::weights(Index row, Operator op) const {
  const int slot = op_slot(op);
  FLAPFSI_CHECK(slot >= 0, ConfigError,
                "StencilSet::weights: a {}-D node stencil has no '{}' operator; use dx, dy{}, "
                "laplacian (interpolation lives in PointStencil)",
                dim_, to_string(op), dim_ == 3 ? ", dz" : "");
  FLAPFSI_CHECK(row >= 0 && row < rows(), DimensionError,
                "StencilSet::weights: row {} requested, the set has {} rows", row, rows());
  return weights_[static_cast<std::size_t>(slot)].data() + offsets_[static_cast<std::size_t>(row)];
}

double* StencilSet::mutable_weights(Index row, Operator op) {
  return const_cast<double*>(static_cast<const StencilSet&>(*this).weights(row, op));
}

std::vector<StencilEntry> StencilSet::row_entries(Index row, Operator op) const {
  const double* w = weights(row, op);
  const Index* c = neighbours(row);
  std::vector<StencilEntry> out(static_cast<std::size_t>(row_size(row)));
  for (std::size_t j = 0; j < out.size(); ++j) out[j] = {c[j], w[j]};
  return out;
}

double StencilSet::apply(Index row, Operator op, const VecX& f) const {
  FLAPFSI_CHECK(max_col_ < f.size(), DimensionError,
                "StencilSet::apply: the stencils refer to node {}, the field has only {} values",
                max_col_, f.size());
  const double* w = weights(row, op);
  const Index* c = neighbours(row);
  const Index n = row_size(row);
  double s = 0.0;
  for (Index j = 0; j < n; ++j) s += w[j] * f[c[j]];
  return s;
}

VecX StencilSet::apply(Operator op, const VecX& f) const {
  FLAPFSI_CHECK(max_col_ < f.size(), DimensionError,
                "StencilSet::apply: the stencils refer to node {}, the field has only {} values",
                max_col_, f.size());
  const int slot = op_slot(op);
  FLAPFSI_CHECK(slot >= 0, ConfigError,
                "StencilSet::apply: a {}-D node stencil has no '{}' operator", dim_,
                to_string(op));
  const std::vector<double>& w = weights_[static_cast<std::size_t>(slot)];
  VecX out(rows());
  // Rows are independent: OpenMP threads over rows (the flow solver's convective, viscous,
  // gradient and divergence terms all come through here).
  const Index nrows = rows();
#pragma omp parallel for schedule(static) if (nrows > 8192)
  for (Index r = 0; r < nrows; ++r) {
    double s = 0.0;
    for (Index j = offsets_[static_cast<std::size_t>(r)]; j < offsets_[static_cast<std::size_t>(r) + 1]; ++j) {
      s += w[static_cast<std::size_t>(j)] * f[cols_[static_cast<std::size_t>(j)]];
    }
    out[r] = s;
  }
  return out;
}

void StencilSet::add_row(Index node, const std::vector<Index>& neighbours, const MatX& weights,
                         double condition) {
  const Index nops = static_cast<Index>(weights_.size());
  FLAPFSI_CHECK(weights.rows() == nops && weights.cols() == static_cast<Index>(neighbours.size()),
                DimensionError,
                "StencilSet::add_row: expected a {} x {} weight matrix (operators x neighbours), "
                "got {} x {}",
                nops, neighbours.size(), weights.rows(), weights.cols());
  for (Index c : neighbours) {
    FLAPFSI_CHECK(c >= 0, DimensionError, "StencilSet::add_row: negative neighbour index {}", c);
    max_col_ = std::max(max_col_, c);
  }
  nodes_.push_back(node);
  cols_.insert(cols_.end(), neighbours.begin(), neighbours.end());
  for (Index o = 0; o < nops; ++o) {
    auto& w = weights_[static_cast<std::size_t>(o)];
    for (Index j = 0; j < weights.cols(); ++j) w.push_back(weights(o, j));
  }
  offsets_.push_back(static_cast<Index>(cols_.size()));
  condition_.push_back(condition);
}

void StencilSet::add_row(Index node, const Index* neighbours, Index n, const double* weights,
                         double condition) {
  FLAPFSI_CHECK(n >= 0, DimensionError, "StencilSet::add_row: negative neighbour count {}", n);
  for (Index j = 0; j < n; ++j) {
    FLAPFSI_CHECK(neighbours[j] >= 0, DimensionError,
                  "StencilSet::add_row: negative neighbour index {}", neighbours[j]);
    max_col_ = std::max(max_col_, neighbours[j]);
  }
  nodes_.push_back(node);
  cols_.insert(cols_.end(), neighbours, neighbours + n);
  for (std::size_t o = 0; o < weights_.size(); ++o) {
    const double* wo = weights + static_cast<Index>(o) * n;
    weights_[o].insert(weights_[o].end(), wo, wo + n);
  }
  offsets_.push_back(static_cast<Index>(cols_.size()));
  condition_.push_back(condition);
}

void StencilSet::append(const StencilSet& other) {
  FLAPFSI_CHECK(other.dim_ == dim_, DimensionError,
                "StencilSet::append: cannot append {}-D stencils to a {}-D set", other.dim_, dim_);
  const Index base = static_cast<Index>(cols_.size());
  nodes_.insert(nodes_.end(), other.nodes_.begin(), other.nodes_.end());
  cols_.insert(cols_.end(), other.cols_.begin(), other.cols_.end());
  for (std::size_t o = 0; o < weights_.size(); ++o) {
    weights_[o].insert(weights_[o].end(), other.weights_[o].begin(), other.weights_[o].end());
  }
  for (std::size_t r = 1; r < other.offsets_.size(); ++r) offsets_.push_back(base + other.offsets_[r]);
  condition_.insert(condition_.end(), other.condition_.begin(), other.condition_.end());
  max_col_ = std::max(max_col_, other.max_col_);
}

void StencilSet::reserve(Index rows, Index entries) {
  nodes_.reserve(static_cast<std::size_t>(rows));
  offsets_.reserve(static_cast<std::size_t>(rows) + 1);
  condition_.reserve(static_cast<std::size_t>(rows));
  cols_.reserve(static_cast<std::size_t>(entries));
  for (auto& w : weights_) w.reserve(static_cast<std::size_t>(entries));
}

StencilSet StencilSet::subset(const std::vector<Index>& rows, const std::vector<Index>& map) const {
  const auto renumber = [&](Index i) {
    if (map.empty()) return i;
    FLAPFSI_CHECK(i >= 0 && i < static_cast<Index>(map.size()), DimensionError,
                  "StencilSet::subset: index {} is outside the renumbering map of {} entries", i,
                  map.size());
    const Index j = map[static_cast<std::size_t>(i)];
    FLAPFSI_CHECK(j >= 0, DimensionError,
                  "StencilSet::subset: index {} is mapped to {}; every index the rows use needs "
                  "a new one",
                  i, j);
    return j;
  };
  StencilSet out(dim_);
  Index entries = 0;
  for (Index r : rows) {
    FLAPFSI_CHECK(r >= 0 && r < this->rows(), DimensionError,
                  "StencilSet::subset: row {} requested, the set has {} rows", r, this->rows());
    entries += row_size(r);
  }
  out.reserve(static_cast<Index>(rows.size()), entries);
  for (Index r : rows) {
    const auto rs = static_cast<std::size_t>(r);
    const Index b = offsets_[rs], e = offsets_[rs + 1];
    out.nodes_.push_back(renumber(nodes_[rs]));
    for (Index j = b; j < e; ++j) {
      const Index c = renumber(cols_[static_cast<std::size_t>(j)]);
      out.cols_.push_back(c);
      out.max_col_ = std::max(out.max_col_, c);
    }
    for (std::size_t o = 0; o < weights_.size(); ++o) {
      out.weights_[o].insert(out.weights_[o].end(), weights_[o].begin() + b, weights_[o].begin() + e);
    }
    out.offsets_.push_back(static_cast<Index>(out.cols_.size()));
    out.condition_.push_back(condition_[rs]);
  }
  return out;
}

std::size_t StencilSet::memory_bytes() const {
  std::size_t b = nodes_.capacity() * sizeof(Index) + offsets_.capacity() * sizeof(Index) +
                  cols_.capacity() * sizeof(Index) + condition_.capacity() * sizeof(double);
  for (const auto& w : weights_) b += w.capacity() * sizeof(double);
  return b;
}

}  // namespace flapfsi::gfd
