// The Picard momentum matrix of the implicit STEP 1 (ProjectionSolver::solve_momentum) as a
// linalg::LinearOperator on dim interleaved velocity components (A ⊗ I_dim, entry dim·i + a:
// component a at node i), with the rows of lattice runs applied without stored entries.
//
// A fluid row i with stencil weights wl (Laplacian) and wd_d (first derivatives) has the
// entries A_ij = δ_j0 − Δt/2 (ν wl_j − Σ_d a_d wd_dj), a = ũ − u^g at the row (ũ the projection
// iterate). Rows of a lattice run share one pattern (columns at fixed offsets from the row) and
// one set of weights, so their entries follow from a alone: a run row stores the dim values of
// a instead of its (2 dim + 1) entries and column indices — 24 bytes instead of 84 per 3-D
// row per product, and a refill that writes a instead of the entries (the CSR product, its
// refill and the Jacobi set-up reading the CSR diagonal were 11 % of a developed flow step on the
// 2.16·10⁶-node sphere, 98 % of whose rows are such). The other rows (GFD fluid rows, velocity
// and zero-gradient boundary rows) keep stored entries. Each entry is formed as picard_entries
// forms it and the products are summed in the pattern's order, so apply() gives the values the
// assembled CSR matrix gives, bitwise.
#pragma once

#include "flapfsi/core/error.hpp"
#include "flapfsi/core/types.hpp"
#include "flapfsi/linalg/operator.hpp"
#include "flapfsi/linalg/vector.hpp"

#include <fmt/format.h>

#include <cstdint>
#include <string>
#include <vector>

namespace flapfsi::flow {

/// The rows of a MomentumOperator, on the host.
struct MomentumRows {
  int dim = 3;
  Index n = 0;      ///< nodes (the operator has dim·n rows)
  double nu = 0.0;  ///< 1/Re
  double dt = 0.0;
  /// A run of consecutive rows [begin, end) applied from a, with pattern class `cls`.
  struct Run {
    Index begin = 0, end = 0;
    int cls = 0;
  };
  std::vector<Run> runs;
  /// Per class, M = 2 dim + 1 entries: the column offsets (column − row), entry 0 the row itself.
  std::vector<int> offsets;
  /// Per class, (1 + dim) M weights: the Laplacian's M, then each first derivative's M.
  std::vector<double> weights;
  /// The rows with stored entries: csr_row[k] is the node of row k of csr (csr.rows =
  /// csr_row.size(), csr.cols = n, columns are nodes; entry 0 of each row its diagonal).
  std::vector<int> csr_row;
  linalg::HostCsr csr;

  /// DimensionError naming what is inconsistent.
  void validate() const;
};

// The inner loops of the run rows' SIMD loop unrolled (GCC vectorises no loop whose body holds
// loops); host compilers only.
#if defined(__GNUC__) && !defined(__CUDACC__)
#define FLAPFSI_MOMENTUM_UNROLL _Pragma("GCC unroll 32")
#else
#define FLAPFSI_MOMENTUM_UNROLL
#endif

inline void MomentumRows::validate() const {
  FLAPFSI_CHECK(dim == 2 || dim == 3, DimensionError, "MomentumRows: expected dim 2 or 3, got {}", dim);
  const std::size_t m = static_cast<std::size_t>(2 * dim + 1);
  FLAPFSI_CHECK(offsets.size() % m == 0 && weights.size() == offsets.size() / m * (1 + dim) * m, DimensionError,
                "MomentumRows: expected {} offsets and {} weights per pattern class, got {} offsets and {} weights", m,
                (1 + dim) * m, offsets.size(), weights.size());
  const auto classes = static_cast<int>(offsets.size() / m);
  for (const Run& r : runs) {
    FLAPFSI_CHECK(r.begin >= 0 && r.begin <= r.end && r.end <= n && r.cls >= 0 && r.cls < classes, DimensionError,
                  "MomentumRows: run [{}, {}) of class {} lies outside {} nodes or {} classes", r.begin, r.end, r.cls, n,
                  classes);
    for (std::size_t j = 0; j < m; ++j) {
      const int o = offsets[static_cast<std::size_t>(r.cls) * m + j];
      FLAPFSI_CHECK(r.begin + o >= 0 && r.end - 1 + o < n && (j != 0 || o == 0), DimensionError,
                    "MomentumRows: run [{}, {}) reads column offset {} (entry {}) outside its {} nodes or off the diagonal",
                    r.begin, r.end, o, j, n);
    }
  }
  FLAPFSI_CHECK(csr.rows == static_cast<Index>(csr_row.size()) && csr.cols == n &&
                    csr.rowptr.size() == csr_row.size() + 1 && csr.values.size() == csr.colind.size(),
                DimensionError, "MomentumRows: the stored rows' matrix is {} x {} for {} rows of {} nodes", csr.rows,
                csr.cols, csr_row.size(), n);
  for (std::size_t k = 0; k < csr_row.size(); ++k)
    FLAPFSI_CHECK(csr.rowptr[k + 1] > csr.rowptr[k] && csr.colind[static_cast<std::size_t>(csr.rowptr[k])] == csr_row[k],
                  DimensionError, "MomentumRows: stored row {} (node {}) must start with its diagonal entry", k,
                  csr_row[k]);
}

namespace detail {
/// Entry j of a run row: δ_j0 − Δt/2 (ν wl_j − Σ_d a_d wd_dj), in picard_entries' order
/// (half_dt = 0.5 Δt, w the class's weights).
template <int Dim, class W>
KOKKOS_INLINE_FUNCTION double momentum_entry(int j, const double* a, const W& w, double nu, double half_dt) {
  constexpr int M = 2 * Dim + 1;
  double c = nu * w(j);
  FLAPFSI_MOMENTUM_UNROLL
  for (int d = 0; d < Dim; ++d) c -= a[d] * w((1 + d) * M + j);
  return (j == 0 ? 1.0 : 0.0) - half_dt * c;
}
/// s[c] += Σ_p values(p) x(K colind(p) + c) over stored row k, in the row's order.
template <int K, class IView, class DView, class XView>
KOKKOS_INLINE_FUNCTION void momentum_stored_sum(const IView& rowptr, const IView& colind, const DView& values, int k,
                                                const XView& x, double* s) {
  for (int p = rowptr(k); p < rowptr(k + 1); ++p) {
    const double e = values(p);
    const int col = K * colind(p);
    for (int c = 0; c < K; ++c) s[c] += e * x(col + c);
  }
}
}  // namespace detail

template <class Space = linalg::DefaultSpace>
class MomentumOperator final : public linalg::LinearOperator<Space> {
 public:
  using memory_space = typename Space::memory_space;
  using vector_type = linalg::Vector<Space>;

  explicit MomentumOperator(MomentumRows rows) : host_(std::move(rows)) {
    host_.validate();
    const int dim = host_.dim;
    const std::vector<int> cls = node_classes(host_);
    cls_ = linalg::copy_to_space<int, memory_space>("flapfsi::flow::momentum_class", cls);
    offsets_ = linalg::copy_to_space<int, memory_space>("flapfsi::flow::momentum_offsets", host_.offsets);
    weights_ = linalg::copy_to_space<double, memory_space>("flapfsi::flow::momentum_weights", host_.weights);
    csr_row_ = linalg::copy_to_space<int, memory_space>("flapfsi::flow::momentum_csr_row", host_.csr_row);
    rowptr_ = linalg::copy_to_space<int, memory_space>("flapfsi::flow::momentum_rowptr", host_.csr.rowptr);
    colind_ = linalg::copy_to_space<int, memory_space>("flapfsi::flow::momentum_colind", host_.csr.colind);
    values_ = linalg::copy_to_space<double, memory_space>("flapfsi::flow::momentum_values", host_.csr.values);
    a_ = vector_type("flapfsi::flow::momentum_a", static_cast<std::size_t>(dim * host_.n));
    // (a's host copy: refill's buffer off the host; on the host made when to_host_csr asks)
    if constexpr (!linalg::host_space_v<Space>) a_host_.assign(static_cast<std::size_t>(dim * host_.n), 0.0);
    id_ = linalg::detail::next_operator_id();
  }

  Index rows() const override { return host_.dim * host_.n; }
  /// The stored rows' nodes and row offsets (MomentumRows::csr_row, csr.rowptr): where
  /// refill's values go.
  const std::vector<int>& stored_rows() const { return host_.csr_row; }
  const std::vector<int>& stored_rowptr() const { return host_.csr.rowptr; }

  /// New values: fill(double* a, double* values) writes a[dim i + d] = (ũ − u^g)_d on (at
  /// least) every run row i and the stored rows' entries (values[k] of csr's entry k). In a
  /// host-accessible space these are the operator's own arrays; elsewhere host copies that are
  /// then copied over.
  template <class Fill>
  void refill(Fill&& fill) {
    if constexpr (linalg::host_space_v<Space>) {
      fill(a_.data(), values_.data());
      host_stale_ = true;
    } else {
      fill(a_host_.data(), host_.csr.values.data());
      Kokkos::View<const double*, Kokkos::HostSpace, Kokkos::MemoryTraits<Kokkos::Unmanaged>> a(a_host_.data(),
                                                                                              a_host_.size());
      Kokkos::View<const double*, Kokkos::HostSpace, Kokkos::MemoryTraits<Kokkos::Unmanaged>> v(
          host_.csr.values.data(), host_.csr.values.size());
      Kokkos::deep_copy(a_, a);
      Kokkos::deep_copy(values_, v);
    }
    id_ = linalg::detail::next_operator_id();
  }

  void apply(const vector_type& x, const vector_type& y) const override {
    if (host_.dim == 3) apply_dim<3>(x, y);
    else apply_dim<2>(x, y);
  }
  /// The product row by row (one thread per row, as on a device) also on the host: tests
  /// compare it with apply()'s run-by-run path.
  void apply_by_rows(const vector_type& x, const vector_type& y) const {
    if (host_.dim == 3) apply_rows<3>(x, y);
    else apply_rows<2>(x, y);
  }
  void diagonal(const vector_type& d) const override {
    if (host_.dim == 3) diagonal_dim<3, false>(d);
    else diagonal_dim<2, false>(d);
  }
  /// One division per node for its dim components.
  Index inverse_diagonal(const vector_type& d) const override {
    return (host_.dim == 3 ? diagonal_dim<3, true>(d) : diagonal_dim<2, true>(d)) * host_.dim;
  }
  /// A ⊗ I_dim assembled (tests, direct solvers): the run rows' entries formed as apply() forms them.
  linalg::HostCsr to_host_csr() const override {
    sync_host();
    const int K = host_.dim, m = 2 * K + 1;
    const double half_dt = 0.5 * host_.dt;
    const std::vector<int> cls = node_classes(host_);
    linalg::HostCsr out;
    out.rows = out.cols = K * host_.n;
    out.rowptr.push_back(0);
    std::vector<int> cols;
    std::vector<double> vals;
    for (Index i = 0; i < host_.n; ++i) {
      cols.clear();
      vals.clear();
      const int q = cls[static_cast<std::size_t>(i)];
      if (q >= 0) {
        double a[3] = {0.0, 0.0, 0.0};
        for (int d = 0; d < K; ++d) a[d] = a_host_[static_cast<std::size_t>(K * i + d)];
        const double* w = host_.weights.data() + static_cast<std::size_t>(q) * static_cast<std::size_t>((1 + K) * m);
        auto wf = [w](int k) { return w[k]; };
        for (int j = 0; j < m; ++j) {
          cols.push_back(static_cast<int>(i) + host_.offsets[static_cast<std::size_t>(q * m + j)]);
          vals.push_back(K == 3 ? detail::momentum_entry<3>(j, a, wf, host_.nu, half_dt)
                                : detail::momentum_entry<2>(j, a, wf, host_.nu, half_dt));
        }
      } else {
        const auto k = static_cast<std::size_t>(-1 - q);
        for (int p = host_.csr.rowptr[k]; p < host_.csr.rowptr[k + 1]; ++p) {
          cols.push_back(host_.csr.colind[static_cast<std::size_t>(p)]);
          vals.push_back(host_.csr.values[static_cast<std::size_t>(p)]);
        }
      }
      for (int c = 0; c < K; ++c) {
        for (std::size_t e = 0; e < cols.size(); ++e) {
          out.colind.push_back(K * cols[e] + c);
          out.values.push_back(vals[e]);
        }
        out.rowptr.push_back(static_cast<int>(out.colind.size()));
      }
    }
    return out;
  }
  std::string describe() const override {
    Index run_rows = 0;
    for (const MomentumRows::Run& r : host_.runs) run_rows += r.end - r.begin;
    return fmt::format("momentum operator, {} interleaved components of {} nodes ({} in {} lattice runs of {} "
                       "pattern classes, {} with stored entries)",
                       host_.dim, host_.n, run_rows, host_.runs.size(), host_.offsets.size() / (2 * host_.dim + 1),
                       host_.csr_row.size());
  }
  std::uint64_t values_id() const override { return id_; }
 private:
  // Per node: its run's class, or −1 − its stored row; DimensionError unless every node lies in
  // exactly one run or stored row.
  static std::vector<int> node_classes(const MomentumRows& R) {
    std::vector<int> cls(static_cast<std::size_t>(R.n), 0);
    std::vector<int> seen(static_cast<std::size_t>(R.n), 0);
    for (const MomentumRows::Run& r : R.runs)
      for (Index i = r.begin; i < r.end; ++i) {
        cls[static_cast<std::size_t>(i)] = r.cls;
        ++seen[static_cast<std::size_t>(i)];
      }
    for (std::size_t k = 0; k < R.csr_row.size(); ++k) {
      cls[static_cast<std::size_t>(R.csr_row[k])] = -1 - static_cast<int>(k);
      ++seen[static_cast<std::size_t>(R.csr_row[k])];
    }
    for (Index i = 0; i < R.n; ++i)
      FLAPFSI_CHECK(seen[static_cast<std::size_t>(i)] == 1, DimensionError,
                    "MomentumOperator: node {} lies in {} of the runs and stored rows, expected exactly one", i,
                    seen[static_cast<std::size_t>(i)]);
    return cls;
  }

  // (free of `this` inside the kernels: the views and scalars are copied into locals first)
  template <int Dim>
  void apply_dim(const vector_type& x, const vector_type& y) const {
    if constexpr (linalg::host_space_v<Space>) {
      apply_runs_host<Dim>(x, y);
      apply_stored<Dim>(x, y);
    } else {
      apply_rows<Dim>(x, y);
    }
  }

  // Run by run on the host: the rows of a run in SIMD lanes (their columns at fixed offsets).
  template <int Dim>
  void apply_runs_host(const vector_type& x, const vector_type& y) const {
    constexpr int K = Dim, M = 2 * Dim + 1;
    const MomentumRows::Run* runs = host_.runs.data();
    const int* offsets = host_.offsets.data();
    const double* weights = host_.weights.data();
    const double* av = a_.data();
    const double* xv = x.data();
    double* yv = y.data();
    const double nu = host_.nu, half_dt = 0.5 * host_.dt;
    Kokkos::parallel_for(
        "flapfsi::flow::momentum_apply_runs",
        Kokkos::RangePolicy<Space, Kokkos::Schedule<Kokkos::Dynamic>>(0, static_cast<int>(host_.runs.size())),
        [=](const int r) {
          const MomentumRows::Run run = runs[r];
          double w[(1 + Dim) * M];
          Index off[M];
          for (int k = 0; k < (1 + Dim) * M; ++k) w[k] = weights[static_cast<std::size_t>(run.cls) * ((1 + Dim) * M) + k];
          for (int j = 0; j < M; ++j) off[j] = offsets[static_cast<std::size_t>(run.cls) * M + j];
          auto wf = [&w](int k) { return w[k]; };
#pragma omp simd
          for (Index i = run.begin; i < run.end; ++i) {
            double a[K], s[K];
            FLAPFSI_MOMENTUM_UNROLL
            for (int d = 0; d < K; ++d) {
              a[d] = av[K * i + d];
              s[d] = 0.0;
            }
            FLAPFSI_MOMENTUM_UNROLL
            for (int j = 0; j < M; ++j) {
              const double e = detail::momentum_entry<Dim>(j, a, wf, nu, half_dt);
              const Index col = K * (i + off[j]);
              FLAPFSI_MOMENTUM_UNROLL
              for (int c = 0; c < K; ++c) s[c] += e * xv[col + c];
            }
            FLAPFSI_MOMENTUM_UNROLL
            for (int c = 0; c < K; ++c) yv[K * i + c] = s[c];
          }
        });
  }

  // The stored rows (host path; apply_rows does them on a device).
  template <int Dim>
  void apply_stored(const vector_type& x, const vector_type& y) const {
    constexpr int K = Dim;
    const auto csr_row = csr_row_;
    const auto rowptr = rowptr_;
    const auto colind = colind_;
    const auto values = values_;
    Kokkos::parallel_for(
        "flapfsi::flow::momentum_apply_stored", Kokkos::RangePolicy<Space>(0, static_cast<int>(csr_row.extent(0))),
        KOKKOS_LAMBDA(const int k) {
          double s[K];
          for (int c = 0; c < K; ++c) s[c] = 0.0;
          detail::momentum_stored_sum<K>(rowptr, colind, values, k, x, s);
          const int i = csr_row(k);
          for (int c = 0; c < K; ++c) y(K * i + c) = s[c];
        });
  }

  // One thread per row (devices; apply_by_rows on the host).
  template <int Dim>
  void apply_rows(const vector_type& x, const vector_type& y) const {
    constexpr int K = Dim, M = 2 * Dim + 1;
    const auto cls = cls_;
    const auto offsets = offsets_;
    const auto weights = weights_;
    const auto rowptr = rowptr_;
    const auto colind = colind_;
    const auto values = values_;
    const auto av = a_;
    const double nu = host_.nu, half_dt = 0.5 * host_.dt;
    Kokkos::parallel_for(
        "flapfsi::flow::momentum_apply_rows", Kokkos::RangePolicy<Space>(0, static_cast<int>(host_.n)),
        KOKKOS_LAMBDA(const int i) {
          double s[K];
          for (int c = 0; c < K; ++c) s[c] = 0.0;
          const int q = cls(i);
          if (q >= 0) {
            double a[K];
            for (int d = 0; d < K; ++d) a[d] = av(K * i + d);
            const int wb = q * (1 + Dim) * M;
            auto wf = [&](int k) { return weights(wb + k); };
            for (int j = 0; j < M; ++j) {
              const double e = detail::momentum_entry<Dim>(j, a, wf, nu, half_dt);
              const int col = K * (i + offsets(q * M + j));
              for (int c = 0; c < K; ++c) s[c] += e * x(col + c);
            }
          } else {
            detail::momentum_stored_sum<K>(rowptr, colind, values, -1 - q, x, s);
          }
          for (int c = 0; c < K; ++c) y(K * i + c) = s[c];
        });
  }

  // d(K i + c) = A_ii (Invert: 1 / A_ii, and the count of nodes where it is zero or not finite).
  template <int Dim, bool Invert>
  Index diagonal_dim(const vector_type& d) const {
    constexpr int K = Dim;
    const auto cls = cls_;
    const auto weights = weights_;
    const auto rowptr = rowptr_;
    const auto values = values_;
    const auto av = a_;
    const double nu = host_.nu, half_dt = 0.5 * host_.dt;
    int bad = 0;
    Kokkos::parallel_reduce(
        Invert ? "flapfsi::flow::momentum_inverse_diagonal" : "flapfsi::flow::momentum_diagonal",
        Kokkos::RangePolicy<Space>(0, static_cast<int>(host_.n)),
        KOKKOS_LAMBDA(const int i, int& count) {
          const int q = cls(i);
          double v;
          if (q >= 0) {
            double a[K];
            for (int c = 0; c < K; ++c) a[c] = av(K * i + c);
            const int wb = q * (1 + Dim) * (2 * Dim + 1);
            auto wf = [&](int k) { return weights(wb + k); };
            v = detail::momentum_entry<Dim>(0, a, wf, nu, half_dt);
          } else {
            v = values(rowptr(-1 - q));
          }
          if constexpr (Invert) {
            count += linalg::detail::bad_diagonal(v);
            v = 1.0 / v;
          }
          for (int c = 0; c < K; ++c) d(K * i + c) = v;
        },
        bad);
    return bad;
  }

  void sync_host() const {
    if constexpr (linalg::host_space_v<Space>) {
      if (!host_stale_ && a_host_.size() == a_.extent(0)) return;
      a_host_.assign(a_.data(), a_.data() + a_.extent(0));
      for (std::size_t k = 0; k < host_.csr.values.size(); ++k) host_.csr.values[k] = values_(k);
      host_stale_ = false;
    }
  }

  mutable MomentumRows host_;
  mutable std::vector<double> a_host_;
  mutable bool host_stale_ = false;
  Kokkos::View<const int*, memory_space> cls_, offsets_, csr_row_, rowptr_, colind_;
  Kokkos::View<const double*, memory_space> weights_;
  Kokkos::View<double*, memory_space> values_;
  vector_type a_;
  std::uint64_t id_ = 0;
};

}  // namespace flapfsi::flow
