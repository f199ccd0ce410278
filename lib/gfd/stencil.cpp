// Compressed-row stencil storage.
#include "flapfsi/gfd/stencil.hpp"

#include "flapfsi/core/error.hpp"

#include <algorithm>
#include <cstring>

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

namespace {
// out[r] = Σ_j w[j] f[r + (cols[j] − begin)] for the rows of one run (cols: its first row's
// neighbours), j in order (as the row-by-row sum).
template <int M>
void apply_run(Index begin, Index end, const Index* cols, const double* w, const double* f, double* out) {
  Index o[M];
  double c[M];
  for (int j = 0; j < M; ++j) {
    o[j] = cols[j] - begin;
    c[j] = w[j];
  }
  for (Index r = begin; r < end; ++r) {
    double s = 0.0;
    for (int j = 0; j < M; ++j) s += c[j] * f[r + o[j]];
    out[r] = s;
  }
}

// Asks for the cache lines of [begin, end) of each array ahead of their use (a hint only).
inline void prefetch_range(const Index* cols, const double* w, Index begin, Index end) {
#if defined(__GNUC__)
  constexpr Index per_line = 64 / sizeof(double);
  static_assert(sizeof(Index) == sizeof(double), "one stride for both arrays");
  for (Index j = begin; j < end; j += per_line) {
    __builtin_prefetch(cols + j);
    __builtin_prefetch(w + j);
  }
#else
  (void)cols, (void)w, (void)begin, (void)end;
#endif
}
}  // namespace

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
  double* w = const_cast<double*>(static_cast<const StencilSet&>(*this).weights(row, op));
  // The row leaves its run: [begin, row) and [row + 1, end) keep the pattern, the row alone
  // is applied from its own weights.
  auto it = std::upper_bound(segments_.begin(), segments_.end(), row,
                             [](Index r, const Span& sp) { return r < sp.begin; });
  --it;
  if (it->shared) {
    const Span sp = *it;
    std::vector<Span> pieces;  // each piece's pattern is its own first row's: still equal
    if (row > sp.begin) pieces.push_back({sp.begin, row, true});
    pieces.push_back({row, row + 1, false});
    if (row + 1 < sp.end) pieces.push_back({row + 1, sp.end, true});
    it = segments_.erase(it);
    segments_.insert(it, pieces.begin(), pieces.end());
  }
  return w;
}

bool StencilSet::same_pattern(Index a, Index b) const {
  const Index m = row_size(a);
  if (row_size(b) != m) return false;
  const Index* ca = neighbours(a);
  const Index* cb = neighbours(b);
  for (Index j = 0; j < m; ++j)
    if (ca[j] - a != cb[j] - b) return false;
  const auto oa = static_cast<std::size_t>(offsets_[static_cast<std::size_t>(a)]);
  const auto ob = static_cast<std::size_t>(offsets_[static_cast<std::size_t>(b)]);
  for (const auto& w : weights_)  // bitwise: the run's sums must be the rows' own
    if (std::memcmp(w.data() + oa, w.data() + ob, static_cast<std::size_t>(m) * sizeof(double)) != 0) return false;
  return true;
}

namespace {
// Segment lengths are capped so that apply's threads share the rows evenly.
constexpr Index kMaxRunRows = 1024;
constexpr Index kMaxOwnRows = 256;
}  // namespace

void StencilSet::index_row(Index row) {
  // A run's rows all equal its first row, so comparing with the previous row decides.
  if (!segments_.empty()) {
    Span& last = segments_.back();
    const bool repeats = row >= 1 && same_pattern(row - 1, row);
    if (last.shared && repeats) {
      if (last.end - last.begin < kMaxRunRows) ++last.end;
      else segments_.push_back({row, row + 1, true});  // the same run, a new piece
      return;
    }
    if (!last.shared && repeats) {  // rows row − 1 and row start a run
      if (--last.end == last.begin) segments_.pop_back();
      segments_.push_back({row - 1, row + 1, true});
      return;
    }
    if (!last.shared && last.end - last.begin < kMaxOwnRows) {
      ++last.end;
      return;
    }
  }
  segments_.push_back({row, row + 1, false});
}

Index StencilSet::run_count() const {
  // (pieces of one run split by the length cap or by mutable_weights count separately)
  return static_cast<Index>(std::count_if(segments_.begin(), segments_.end(), [](const Span& sp) { return sp.shared; }));
}

Index StencilSet::rows_in_runs() const {
  Index n = 0;
  for (const Span& sp : segments_)
    if (sp.shared) n += sp.end - sp.begin;
  return n;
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
  const double* fp = f.data();
  double* op_out = out.data();
  // Rows are independent: OpenMP threads over segments (the flow solver's convective,
  // viscous, gradient and divergence terms all come through here). A run's rows read only
  // the field: the pattern's offsets and weights stay in cache, and with the pattern's size
  // known at compile time the loop over the run's rows vectorises.
  const auto nseg = static_cast<Index>(segments_.size());
  const Index nrows = rows();
#pragma omp parallel for schedule(dynamic, 16) if (nrows > 8192)
  for (Index k = 0; k < nseg; ++k) {
    const Span& g = segments_[static_cast<std::size_t>(k)];
    // The next segment's own rows, if it has them: their indices and weights lie between
    // other runs' rows, so each such segment starts a new stream from memory; asked for now,
    // they arrive while this segment is computed (a whole product on bench_flow's 2.2e6-node
    // sphere grid, 1 thread: 0.85x the time, docs/benchmarks.md).
    if (k + 1 < nseg && !segments_[static_cast<std::size_t>(k) + 1].shared) {
      const Span& nx = segments_[static_cast<std::size_t>(k) + 1];
      prefetch_range(cols_.data(), w.data(), offsets_[static_cast<std::size_t>(nx.begin)],
                     offsets_[static_cast<std::size_t>(nx.end)]);
    }
    if (!g.shared) {
      for (Index r = g.begin; r < g.end; ++r) {
        double s = 0.0;
        for (Index j = offsets_[static_cast<std::size_t>(r)]; j < offsets_[static_cast<std::size_t>(r) + 1]; ++j)
          s += w[static_cast<std::size_t>(j)] * fp[cols_[static_cast<std::size_t>(j)]];
        op_out[r] = s;
      }
      continue;
    }
    // the run's pattern: its first row's offsets from the row and weights
    const auto o = static_cast<std::size_t>(offsets_[static_cast<std::size_t>(g.begin)]);
    const Index size = offsets_[static_cast<std::size_t>(g.begin) + 1] - offsets_[static_cast<std::size_t>(g.begin)];
    const Index* cols = cols_.data() + o;
    const double* pwk = w.data() + o;
    switch (size) {
      case 5: apply_run<5>(g.begin, g.end, cols, pwk, fp, op_out); break;
      case 7: apply_run<7>(g.begin, g.end, cols, pwk, fp, op_out); break;
      default:
        for (Index r = g.begin; r < g.end; ++r) {
          double s = 0.0;
          for (Index j = 0; j < size; ++j) s += pwk[j] * fp[r + (cols[j] - g.begin)];
          op_out[r] = s;
        }
    }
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
  index_row(rows() - 1);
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
  index_row(rows() - 1);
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
  const Index first = rows() - other.rows();
  for (std::size_t r = 1; r < other.offsets_.size(); ++r) offsets_.push_back(base + other.offsets_[r]);
  condition_.insert(condition_.end(), other.condition_.begin(), other.condition_.end());
  max_col_ = std::max(max_col_, other.max_col_);
  for (Index r = first; r < rows(); ++r) index_row(r);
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
    out.index_row(out.rows() - 1);
  }
  return out;
}

std::size_t StencilSet::memory_bytes() const {
  std::size_t b = nodes_.capacity() * sizeof(Index) + offsets_.capacity() * sizeof(Index) +
                  cols_.capacity() * sizeof(Index) + condition_.capacity() * sizeof(double);
  for (const auto& w : weights_) b += w.capacity() * sizeof(double);
  b += segments_.capacity() * sizeof(Span);
  return b;
}

}  // namespace flapfsi::gfd
