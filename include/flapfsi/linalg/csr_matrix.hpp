// CSR sparse matrix in Kokkos Views, built from host triplets.
#pragma once

#include "flapfsi/core/error.hpp"
#include "flapfsi/linalg/operator.hpp"

#include <fmt/format.h>

#include <memory>
#include <string>
#include <vector>

namespace flapfsi::linalg {

/// y = (A ⊗ I_K) x for K interleaved components (entry K i + c is component c of row i): the
/// matrix entries are read once for all K components; K = 1 is the plain product y = A x. One
/// thread per row (a free function, so the kernel lambda does not capture `this`).
template <class Space, int K>
void csr_multiply_interleaved(const Kokkos::View<const int*, typename Space::memory_space>& rowptr,
                              const Kokkos::View<const int*, typename Space::memory_space>& colind,
                              const Kokkos::View<const double*, typename Space::memory_space>& values,
                              Index rows, const Vector<Space>& x, const Vector<Space>& y) {
  Kokkos::parallel_for(
      "flapfsi::linalg::csr_spmv_interleaved", Kokkos::RangePolicy<Space>(0, static_cast<int>(rows)),
      KOKKOS_LAMBDA(const int i) {
        double s[K];
        for (int c = 0; c < K; ++c) s[c] = 0.0;
        for (int k = rowptr(i); k < rowptr(i + 1); ++k) {
          const double a = values(k);
          const int j = K * colind(k);
          for (int c = 0; c < K; ++c) s[c] += a * x(j + c);
        }
        for (int c = 0; c < K; ++c) y(K * i + c) = s[c];
      });
}

/// d(K i + c) = A_ii for c < K (K = 1: the main diagonal); with Invert, 1 / A_ii in the same
/// pass, and the count of rows whose diagonal is zero or not finite is returned (0 without).
/// diag_pos (empty: scan the rows): the position of each row's one diagonal entry, −1 where it
/// has none (CsrMatrix keeps it; the scan read the whole pattern, 2 % of a developed flow step
/// on the 2.16·10⁶-node sphere).
template <class Space, bool Invert = false>
Index csr_diagonal_interleaved(const Kokkos::View<const int*, typename Space::memory_space>& rowptr,
                               const Kokkos::View<const int*, typename Space::memory_space>& colind,
                               const Kokkos::View<const double*, typename Space::memory_space>& values,
                               const Kokkos::View<const int*, typename Space::memory_space>& diag_pos,
                               Index rows, int components, const Vector<Space>& d) {
  const bool scan = diag_pos.extent(0) == 0;
  int bad = 0;
  Kokkos::parallel_reduce(
      Invert ? "flapfsi::linalg::csr_inverse_diagonal_interleaved" : "flapfsi::linalg::csr_diagonal_interleaved",
      Kokkos::RangePolicy<Space>(0, static_cast<int>(rows)),
      KOKKOS_LAMBDA(const int i, int& count) {
        double s = 0.0;
        if (scan) {
          for (int k = rowptr(i); k < rowptr(i + 1); ++k)
            if (colind(k) == i) s += values(k);
        } else if (diag_pos(i) >= 0) {
          s += values(diag_pos(i));  // (0 + a, as the scan sums it)
        }
        if constexpr (Invert) {
          count += detail::bad_diagonal(s);
          s = 1.0 / s;
        }
        for (int c = 0; c < components; ++c) d(components * i + c) = s;
      },
      bad);
  return bad;
}

template <class Space = DefaultSpace>
class CsrMatrix final : public LinearOperator<Space> {
 public:
  using memory_space = typename Space::memory_space;
  using vector_type = Vector<Space>;

  /// From host triplets (duplicates summed). The matrix must be square.
  CsrMatrix(Index n, const std::vector<Triplet>& triplets)
      : CsrMatrix(csr_from_triplets(n, n, triplets)) {}

  explicit CsrMatrix(HostCsr host) : host_(std::move(host)) {
    FLAPFSI_CHECK(host_.rows == host_.cols && host_.rows > 0, DimensionError,
                  "CsrMatrix: expected a non-empty square matrix, got {} x {}; "
                  "Krylov solvers need square systems",
                  host_.rows, host_.cols);
    rowptr_ = copy_to_space<int, memory_space>("flapfsi::linalg::csr_rowptr", host_.rowptr);
    colind_ = copy_to_space<int, memory_space>("flapfsi::linalg::csr_colind", host_.colind);
    values_ = copy_to_space<double, memory_space>("flapfsi::linalg::csr_values", host_.values);
    values_id_ = detail::next_operator_id();
    // each row's diagonal entry (none: −1); a row with two keeps the scan for every row
    std::vector<int> pos(static_cast<std::size_t>(host_.rows), -1);
    bool repeated = false;
    for (Index i = 0; i < host_.rows && !repeated; ++i)
      for (int k = host_.rowptr[static_cast<std::size_t>(i)]; k < host_.rowptr[static_cast<std::size_t>(i) + 1]; ++k)
        if (host_.colind[static_cast<std::size_t>(k)] == i) {
          repeated = pos[static_cast<std::size_t>(i)] >= 0;
          pos[static_cast<std::size_t>(i)] = k;
        }
    if (!repeated) diag_pos_ = copy_to_space<int, memory_space>("flapfsi::linalg::csr_diag_pos", pos);
  }

  Index rows() const override { return host_.rows; }
  Index nnz() const { return host_.nnz(); }
  void apply(const vector_type& x, const vector_type& y) const override {
    csr_multiply_interleaved<Space, 1>(rowptr_, colind_, values_, host_.rows, x, y);
  }
  void diagonal(const vector_type& d) const override {
    csr_diagonal_interleaved<Space>(rowptr_, colind_, values_, diag_pos_, host_.rows, 1, d);
  }
  Index inverse_diagonal(const vector_type& d) const override {
    return csr_diagonal_interleaved<Space, true>(rowptr_, colind_, values_, diag_pos_, host_.rows, 1, d);
  }
  HostCsr to_host_csr() const override { return host_csr(); }
  std::string describe() const override {
    return fmt::format("CSR matrix {} x {}, {} nonzeros", host_.rows, host_.cols, host_.nnz());
  }

  Kokkos::View<const int*, memory_space> rowptr() const { return rowptr_; }
  Kokkos::View<const int*, memory_space> colind() const { return colind_; }
  Kokkos::View<const double*, memory_space> values() const { return values_; }
  /// Each row's diagonal entry's position (−1: none); empty when a row has two.
  Kokkos::View<const int*, memory_space> diagonal_positions() const { return diag_pos_; }

  /// The host copy (pattern and values) without copying it (after refill_values on a
  /// host-accessible space the values are first copied back from the matrix's own).
  const HostCsr& host_csr() const {
    sync_host_values();
    return host_;
  }
  /// The pattern on the host, never copying values.
  const std::vector<int>& host_rowptr() const { return host_.rowptr; }
  const std::vector<int>& host_colind() const { return host_.colind; }

  /// New values for the same sparsity pattern, written in place: `fill(double* values)` sets
  /// values[k] for every nonzero k (values[k] belongs to host_colind()[k]). In a host-accessible
  /// memory space it writes the matrix's own values (no copy: the host copy is refreshed only
  /// when host_csr() or to_host_csr() asks for it); elsewhere it writes the host copy, which is
  /// then copied to the memory space. For operators re-linearised every iteration (the flow
  /// solver's Picard momentum matrix; the copy was 2–3 % of its developed steps).
  template <class Fill>
  void refill_values(Fill&& fill) {
    if constexpr (Kokkos::SpaceAccessibility<Kokkos::HostSpace, memory_space>::accessible) {
      fill(values_.data());
      host_values_stale_ = true;
    } else {
      fill(host_.values.data());
      Kokkos::View<const double*, Kokkos::HostSpace, Kokkos::MemoryTraits<Kokkos::Unmanaged>> src(
          host_.values.data(), host_.values.size());
      Kokkos::deep_copy(values_, src);
    }
    values_id_ = detail::next_operator_id();
  }
  std::uint64_t values_id() const override { return values_id_; }

 private:
  void sync_host_values() const {
    if (!host_values_stale_) return;
    Kokkos::View<double*, Kokkos::HostSpace, Kokkos::MemoryTraits<Kokkos::Unmanaged>> dst(host_.values.data(),
                                                                                          host_.values.size());
    Kokkos::deep_copy(dst, values_);
    host_values_stale_ = false;
  }

  mutable HostCsr host_;
  mutable bool host_values_stale_ = false;
  Kokkos::View<const int*, memory_space> rowptr_;
  Kokkos::View<const int*, memory_space> colind_;
  Kokkos::View<const int*, memory_space> diag_pos_;  ///< see diagonal_positions()
  Kokkos::View<double*, memory_space> values_;
  std::uint64_t values_id_ = 0;
};

/// A ⊗ I_K: the CSR matrix A applied to each of K interleaved components (entry K i + c of a
/// vector is component c of row i) — K systems with one matrix solved as one, the matrix read
/// once per product for all of them (e.g. the velocity components of a momentum equation
/// whose matrix is the same for each; the flow solver's own, whose rows mostly follow from
/// the advecting velocity, is flow::MomentumOperator). Keeps a shared reference to A:
/// refilling A's values changes this operator too (values_id() is A's).
template <class Space = DefaultSpace>
class InterleavedCsr final : public LinearOperator<Space> {
 public:
  using vector_type = Vector<Space>;

  InterleavedCsr(std::shared_ptr<const CsrMatrix<Space>> A, int components) : A_(std::move(A)), k_(components) {
    FLAPFSI_CHECK(A_ != nullptr, DimensionError, "InterleavedCsr: expected a matrix, got none");
    FLAPFSI_CHECK(k_ >= 1 && k_ <= 3, DimensionError,
                  "InterleavedCsr: expected 1, 2 or 3 interleaved components, got {}", k_);
  }
  Index rows() const override { return A_->rows() * k_; }
  void apply(const vector_type& x, const vector_type& y) const override {
    switch (k_) {
      case 1: csr_multiply_interleaved<Space, 1>(A_->rowptr(), A_->colind(), A_->values(), A_->rows(), x, y); break;
      case 2: csr_multiply_interleaved<Space, 2>(A_->rowptr(), A_->colind(), A_->values(), A_->rows(), x, y); break;
      default: csr_multiply_interleaved<Space, 3>(A_->rowptr(), A_->colind(), A_->values(), A_->rows(), x, y); break;
    }
  }
  void diagonal(const vector_type& d) const override {
    csr_diagonal_interleaved<Space>(A_->rowptr(), A_->colind(), A_->values(), A_->diagonal_positions(), A_->rows(), k_, d);
  }
  /// One division per row of A for its K components (Jacobi's set-up after each refill).
  Index inverse_diagonal(const vector_type& d) const override {
    return csr_diagonal_interleaved<Space, true>(A_->rowptr(), A_->colind(), A_->values(), A_->diagonal_positions(),
                                                 A_->rows(), k_, d) * k_;
  }
  /// A ⊗ I_K assembled (direct solvers, tests).
  HostCsr to_host_csr() const override {
    const HostCsr& a = A_->host_csr();
    HostCsr out;
    out.rows = out.cols = a.rows * k_;
    out.rowptr.reserve(static_cast<std::size_t>(out.rows) + 1);
    out.colind.reserve(a.colind.size() * static_cast<std::size_t>(k_));
    out.values.reserve(a.values.size() * static_cast<std::size_t>(k_));
    out.rowptr.push_back(0);
    for (Index i = 0; i < a.rows; ++i)
      for (int c = 0; c < k_; ++c) {
        for (int e = a.rowptr[static_cast<std::size_t>(i)]; e < a.rowptr[static_cast<std::size_t>(i) + 1]; ++e) {
          out.colind.push_back(k_ * a.colind[static_cast<std::size_t>(e)] + c);
          out.values.push_back(a.values[static_cast<std::size_t>(e)]);
        }
        out.rowptr.push_back(static_cast<int>(out.colind.size()));
      }
    return out;
  }
  std::string describe() const override {
    return fmt::format("{} interleaved components of a {}", k_, A_->describe());
  }
  std::uint64_t values_id() const override { return A_->values_id(); }

 private:
  std::shared_ptr<const CsrMatrix<Space>> A_;
  int k_;
};

}  // namespace flapfsi::linalg
