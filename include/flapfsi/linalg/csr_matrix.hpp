// CSR sparse matrix in Kokkos Views, built from host triplets.
#pragma once

#include "flapfsi/core/error.hpp"
#include "flapfsi/linalg/operator.hpp"

#include <fmt/format.h>

#include <string>
#include <vector>

namespace flapfsi::linalg {

/// y = A x, one thread per row (free function so the kernel lambda does not
/// capture `this`).
template <class Space>
void csr_multiply(const Kokkos::View<const int*, typename Space::memory_space>& rowptr,
                  const Kokkos::View<const int*, typename Space::memory_space>& colind,
                  const Kokkos::View<const double*, typename Space::memory_space>& values,
                  const Vector<Space>& x, const Vector<Space>& y) {
  Kokkos::parallel_for(
      "flapfsi::linalg::csr_spmv", Kokkos::RangePolicy<Space>(0, y.extent(0)),
      KOKKOS_LAMBDA(const int i) {
        double s = 0.0;
        for (int k = rowptr(i); k < rowptr(i + 1); ++k) s += values(k) * x(colind(k));
        y(i) = s;
      });
}

template <class Space>
void csr_diagonal(const Kokkos::View<const int*, typename Space::memory_space>& rowptr,
                  const Kokkos::View<const int*, typename Space::memory_space>& colind,
                  const Kokkos::View<const double*, typename Space::memory_space>& values,
                  const Vector<Space>& d) {
  Kokkos::parallel_for(
      "flapfsi::linalg::csr_diagonal", Kokkos::RangePolicy<Space>(0, d.extent(0)),
      KOKKOS_LAMBDA(const int i) {
        double s = 0.0;
        for (int k = rowptr(i); k < rowptr(i + 1); ++k)
          if (colind(k) == i) s += values(k);
        d(i) = s;
      });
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
  }

  Index rows() const override { return host_.rows; }
  Index nnz() const { return host_.nnz(); }
  void apply(const vector_type& x, const vector_type& y) const override {
    csr_multiply<Space>(rowptr_, colind_, values_, x, y);
  }
  void diagonal(const vector_type& d) const override {
    csr_diagonal<Space>(rowptr_, colind_, values_, d);
  }
  HostCsr to_host_csr() const override { return host_; }
  std::string describe() const override {
    return fmt::format("CSR matrix {} x {}, {} nonzeros", host_.rows, host_.cols, host_.nnz());
  }

  Kokkos::View<const int*, memory_space> rowptr() const { return rowptr_; }
  Kokkos::View<const int*, memory_space> colind() const { return colind_; }
  Kokkos::View<const double*, memory_space> values() const { return values_; }

  /// The host copy (pattern and values) without copying it.
  const HostCsr& host_csr() const { return host_; }

  /// New values for the same sparsity pattern, written in place: `fill(double* values)` sets
  /// values[k] for every nonzero k (values[k] belongs to host_csr().colind[k]); the matrix then
  /// copies them to its memory space. For operators re-linearised every iteration (the flow
  /// solver's Picard momentum matrix).
  template <class Fill>
  void refill_values(Fill&& fill) {
    fill(host_.values.data());
    Kokkos::View<const double*, Kokkos::HostSpace, Kokkos::MemoryTraits<Kokkos::Unmanaged>> src(
        host_.values.data(), host_.values.size());
    Kokkos::deep_copy(values_, src);
    values_id_ = detail::next_operator_id();
  }
  std::uint64_t values_id() const override { return values_id_; }

 private:
  HostCsr host_;
  Kokkos::View<const int*, memory_space> rowptr_;
  Kokkos::View<const int*, memory_space> colind_;
  Kokkos::View<double*, memory_space> values_;
  std::uint64_t values_id_ = 0;
};

}  // namespace flapfsi::linalg
