// Identity and Jacobi (inverse diagonal) preconditioners.
#pragma once

#include "flapfsi/core/error.hpp"
#include "flapfsi/linalg/solver.hpp"

#include <cmath>
#include <string>

namespace flapfsi::linalg {

template <class Space = DefaultSpace>
class IdentityPreconditioner final : public Preconditioner<Space> {
 public:
  void setup(const LinearOperator<Space>&) override {}
  void apply(const Vector<Space>& r, const Vector<Space>& z) const override {
    if (z.data() != r.data()) Kokkos::deep_copy(z, r);
  }
  bool is_identity() const override { return true; }
  std::string name() const override { return "none"; }
};

template <class Space = DefaultSpace>
class JacobiPreconditioner final : public Preconditioner<Space> {
 public:
  void setup(const LinearOperator<Space>& A) override {
    const Index n = A.rows();
    // the same values as at the last set-up: the inverse diagonal stands
    if (A.values_id() != 0 && A.values_id() == built_for_ && inv_diag_.extent(0) == static_cast<size_t>(n)) return;
    // (the last set-up's buffer when it fits: refilled, not allocated and zeroed again)
    Vector<Space> d = inv_diag_.extent(0) == static_cast<size_t>(n)
                          ? inv_diag_
                          : Vector<Space>(Kokkos::view_alloc(Kokkos::WithoutInitializing, std::string("flapfsi::linalg::jacobi_diag")),
                                          static_cast<size_t>(n));
    built_for_ = 0;  // inv_diag_ may be overwritten below: stale until this set-up succeeds
    if (A.inverse_diagonal(d) > 0) {
      // (the rare failure: find the last offending row for the message)
      A.diagonal(d);
      int bad = -1;
      Kokkos::parallel_reduce(
          "flapfsi::linalg::jacobi_bad_row", Kokkos::RangePolicy<Space>(0, n),
          KOKKOS_LAMBDA(const int i, int& last_bad) {
            if (detail::bad_diagonal(d(i)) && i > last_bad) last_bad = i;
          },
          Kokkos::Max<int>(bad));
      FLAPFSI_THROW(NumericalError,
                    "Jacobi preconditioner: expected a non-zero finite diagonal, row {} has a zero "
                    "or non-finite diagonal entry; use preconditioner \"none\" or fix the matrix",
                    bad);
    }
    inv_diag_ = d;
    built_for_ = A.values_id();
  }
  void apply(const Vector<Space>& r, const Vector<Space>& z) const override {
    multiply<Space>(inv_diag_, r, z);
  }
  std::string name() const override { return "jacobi"; }

 private:
  Vector<Space> inv_diag_;
  std::uint64_t built_for_ = 0;
};

}  // namespace flapfsi::linalg
