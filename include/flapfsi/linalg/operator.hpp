// The linear-operator interface every solver works on, and the host-side CSR
// form (for direct solvers, assembly and tests).
#pragma once

#include "flapfsi/core/types.hpp"
#include "flapfsi/linalg/vector.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace flapfsi::linalg {

/// One entry (row, col, value) of a sparse matrix given on the host.
struct Triplet {
  Index row = 0;
  Index col = 0;
  double value = 0.0;
};

/// Compressed sparse rows on the host: sorted column indices, no duplicates.
struct HostCsr {
  Index rows = 0;
  Index cols = 0;
  std::vector<int> rowptr;  ///< rows + 1 offsets
  std::vector<int> colind;
  std::vector<double> values;

  Index nnz() const { return static_cast<Index>(values.size()); }
  /// y = A x on the host (reference and tests).
  std::vector<double> multiply(const std::vector<double>& x) const;
};

/// Assembles triplets (duplicates are summed, explicit zeros kept) into CSR.
/// Throws DimensionError for indices outside rows x cols.
HostCsr csr_from_triplets(Index rows, Index cols, const std::vector<Triplet>& triplets);

/// The matrix with row and column k removed (pins unknown k of a singular
/// system to zero).
HostCsr remove_row_and_column(const HostCsr& A, Index k);

/// y = A x for Views in `Space`. Square operators only.
template <class Space = DefaultSpace>
class LinearOperator {
 public:
  using execution_space = Space;
  using vector_type = Vector<Space>;

  virtual ~LinearOperator() = default;
  virtual Index rows() const = 0;
  /// y = A x (y and x must not alias). Writes every entry of y: its contents on entry are
  /// undefined (the Krylov solvers reuse uninitialised work vectors).
  virtual void apply(const vector_type& x, const vector_type& y) const = 0;
  /// The main diagonal (for Jacobi). Writes every entry of d (Jacobi refills its last buffer).
  virtual void diagonal(const vector_type& d) const = 0;
  /// d = 1 / diag(A) entry by entry; returns how many diagonal entries are zero or not finite
  /// (their d is then meaningless). The default takes diagonal() and inverts it in a second
  /// pass; an operator that reads its diagonal cheaply does both in one.
  virtual Index inverse_diagonal(const vector_type& d) const;
  /// The operator as host CSR (direct solvers); assembled on demand.
  virtual HostCsr to_host_csr() const = 0;
  /// True when the operator's null space is exactly the constant vector
  /// (e.g. the all-Neumann Laplacian); solvers can then project.
  virtual bool has_constant_null_space() const { return false; }
  virtual std::string describe() const = 0;
  /// An identifier of the operator's current values, unique among operators and new whenever
  /// they change; 0 when the operator does not track them. Preconditioners keep their set-up
  /// while it stays the same (the flow solver's momentum matrix serves three solves per refill).
  virtual std::uint64_t values_id() const { return 0; }
};

namespace detail {
/// A process-wide unique, non-zero identifier (LinearOperator::values_id).
std::uint64_t next_operator_id();
/// 1 when v is zero or not finite (v − v is NaN for ±inf and NaN), else 0: branch-free, so the
/// inverse-diagonal loops vectorise.
KOKKOS_INLINE_FUNCTION int bad_diagonal(double v) { return static_cast<int>(v == 0.0) | static_cast<int>(!(v - v == 0.0)); }
}  // namespace detail

template <class Space>
Index LinearOperator<Space>::inverse_diagonal(const vector_type& d) const {
  diagonal(d);
  int bad = 0;
  Kokkos::parallel_reduce(
      "flapfsi::linalg::invert_diagonal", Kokkos::RangePolicy<Space>(0, static_cast<int>(d.extent(0))),
      KOKKOS_LAMBDA(const int i, int& count) {
        const double v = d(i);
        count += detail::bad_diagonal(v);
        d(i) = 1.0 / v;
      },
      bad);
  return bad;
}

}  // namespace flapfsi::linalg
