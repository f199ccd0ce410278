// SuiteSparse direct solvers behind the LinearSolver interface: UMFPACK (LU,
// any non-singular matrix) and CHOLMOD (Cholesky, symmetric positive
// definite). Host only: the operator is assembled as host CSR, b is copied to
// the host and x back. Used for small systems and as reference answers.
//
// With a constant null space (SolverParams::null_space), b is checked and
// projected to zero mean, unknown 0 is pinned (its row and column removed),
// and the solution is projected to zero mean: the minimum-norm solution of the
// consistent singular system.
#pragma once

#include "flapfsi/core/error.hpp"
#include "flapfsi/linalg/solver.hpp"

#include <vector>

namespace flapfsi::linalg {

enum class DirectMethod { umfpack, cholmod };

/// Solves A x = b on the host; throws NumericalError for a singular (UMFPACK)
/// or not positive definite (CHOLMOD) matrix.
std::vector<double> direct_solve_host(const HostCsr& A, const std::vector<double>& b,
                                      DirectMethod method);

/// The same with the constant null space handled as described above; returns
/// the mean removed from b in *rhs_mean (if given).
std::vector<double> direct_solve_host_singular(const HostCsr& A, const std::vector<double>& b,
                                               DirectMethod method, double null_space_tol,
                                               double* rhs_mean = nullptr);

/// A cached UMFPACK LU factorisation of one square matrix: factor once, then solve A x = b
/// or Aᵀ x = b as often as needed (a fixed-geometry pressure Poisson matrix is factored once
/// per run). Host only. NumericalError when the matrix is singular (reciprocal pivot ratio
/// <= 1e-13) or UMFPACK fails.
class SparseLu {
 public:
  explicit SparseLu(const HostCsr& A);
  ~SparseLu();
  SparseLu(SparseLu&& other) noexcept;
  SparseLu& operator=(SparseLu&& other) noexcept;
  SparseLu(const SparseLu&) = delete;
  SparseLu& operator=(const SparseLu&) = delete;

  Index rows() const { return A_.rows; }
  /// UMFPACK's reciprocal pivot ratio (a cheap condition estimate).
  double rcond() const { return rcond_; }
  /// x with A x = b. `refine`: UMFPACK's iterative refinement (up to 2 steps, each one more
  /// multiply and solve); off for a solve inside a preconditioner, where a few ulps don't matter.
  std::vector<double> solve(const std::vector<double>& b, bool refine = true) const;
  /// x with Aᵀ x = b (same factorisation).
  std::vector<double> solve_transpose(const std::vector<double>& b, bool refine = true) const;
  /// Bytes held by the factors (UMFPACK's own count) and the copy of A.
  std::size_t memory_bytes() const { return memory_bytes_; }

  /// The factors as UMFPACK defines them, P R Aᵀ Q = L U with R = diag(row_scale) (UMFPACK
  /// factors the CSC matrix whose arrays are A's CSR arrays, i.e. Aᵀ). L (unit lower) by
  /// columns and U (upper) by rows, each pivot's entries sorted with the diagonal first.
  struct Factors {
    Index n = 0;
    std::vector<int> l_colptr, l_rowind;  ///< L by columns (rows >= the column)
    std::vector<double> l_values;
    std::vector<int> u_rowptr, u_colind;  ///< U by rows (columns >= the row)
    std::vector<double> u_values;
    std::vector<int> row_perm, col_perm;  ///< P[k], Q[k]: the k-th pivot row and column of Aᵀ
    std::vector<double> row_scale;        ///< multiplies row i of Aᵀ
  };
  Factors factors() const;

 private:
  std::vector<double> solve_system(int sys, const std::vector<double>& b, bool refine) const;
  HostCsr A_;
  void* numeric_ = nullptr;
  double rcond_ = 0.0;
  std::size_t memory_bytes_ = 0;
};

/// The factors of a SparseLu copied into dense supernode blocks, for fast repeated solves
/// with A (host). A supernode is a run of pivots whose rows of U (or columns of L) share one
/// pattern beyond the run; its entries are stored as one dense block of packed rows, so a
/// solve streams the factors with unit stride instead of following UMFPACK's compressed fronts.
/// Runs whose patterns differ by a few entries are merged with explicit zeros (at most a
/// quarter of a block). The solve takes the same products in a different order from
/// UMFPACK's, so it agrees with SparseLu::solve to rounding, not bitwise.
class SupernodalLu {
 public:
  /// `min_parallel_entries`: factors with fewer stored entries are solved on one thread (two
  /// threads pay only well beyond the caches: the solve forks twice).
  explicit SupernodalLu(const SparseLu& lu, std::size_t min_parallel_entries = std::size_t{1} << 20);
  Index rows() const { return n_; }
  /// x with A x = b (x and b may not alias).
  void solve(const double* b, double* x) const;
  std::vector<double> solve(const std::vector<double>& b) const;
  std::size_t memory_bytes() const;
  /// Supernodes of U and of L, and the fraction of stored entries that are explicit zeros.
  std::size_t supernodes_u() const { return u_.start.size() - 1; }
  std::size_t supernodes_l() const { return l_.start.size() - 1; }
  double zero_fraction() const { return zero_fraction_; }
  /// The share of the stored entries that the solve takes on two threads (0 when it runs on one).
  double parallel_fraction() const;

  /// One triangular factor by supernodes: pivots start[s] .. start[s+1]-1 share the indices
  /// off[offptr[s] .. offptr[s+1]) beyond the run; block s (values from valptr[s]) holds its
  /// k pivots' rows packed, row r with k − r entries for the run's own indices from r on (the
  /// diagonal first), then m for the off indices.
  struct Blocks {
    std::vector<int> start, offptr, off;
    std::vector<std::size_t> valptr;
    std::vector<double> values;
  };
  /// Supernodes [0, mid) and [mid, sep) of one factor depend on each other in neither
  /// direction (sep = 0: no such split).
  struct Split {
    std::size_t mid = 0, sep = 0;
  };

 private:
  Index n_ = 0;
  Blocks u_, l_;
  std::vector<int> row_perm_, col_perm_;
  std::vector<double> row_scale_;
  Split u_split_, l_split_;
  std::size_t max_off_ = 0;
  double zero_fraction_ = 0.0;
};

template <class Space = DefaultSpace>
class DirectSolver final : public LinearSolver<Space> {
 public:
  explicit DirectSolver(SolverParams params) : params_(std::move(params)) {
    params_.validate();
    FLAPFSI_CHECK(params_.is_direct(), ConfigError,
                  "DirectSolver: expected type \"umfpack\" or \"cholmod\", got \"{}\"", params_.type);
    method_ = params_.type == "cholmod" ? DirectMethod::cholmod : DirectMethod::umfpack;
  }
  std::string name() const override { return params_.type; }
  const SolverParams& params() const override { return params_; }

 protected:
  SolverParams& mutable_params() override { return params_; }

 public:

  SolveResult solve(const LinearOperator<Space>& A, const Vector<Space>& b,
                    const Vector<Space>& x) override {
    detail::check_sizes(name(), A.rows(), b.extent(0), x.extent(0));
    SolveResult res;
    res.solver = name();
    res.preconditioner = "none";
    const HostCsr csr = A.to_host_csr();
    auto bh = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), b);
    std::vector<double> bv(bh.data(), bh.data() + bh.extent(0));
    const bool project = params_.null_space == "constant" ||
                         (params_.null_space == "auto" && A.has_constant_null_space());
    res.projected = project;
    std::vector<double> xv;
    if (project) {
      xv = direct_solve_host_singular(csr, bv, method_, params_.null_space_tol, &res.rhs_mean_removed);
      for (double& v : bv) v -= res.rhs_mean_removed;
    } else {
      xv = direct_solve_host(csr, bv, method_);
    }
    auto xh = Kokkos::create_mirror_view(x);
    for (size_t i = 0; i < xv.size(); ++i) xh(i) = xv[i];
    Kokkos::deep_copy(x, xh);
    const std::vector<double> Ax = csr.multiply(xv);
    double rr = 0.0, bb = 0.0;
    for (size_t i = 0; i < xv.size(); ++i) {
      rr += (bv[i] - Ax[i]) * (bv[i] - Ax[i]);
      bb += bv[i] * bv[i];
    }
    res.converged = true;
    res.rhs_norm = std::sqrt(bb);
    res.residual_norm = std::sqrt(rr);
    res.relative_residual = bb > 0.0 ? res.residual_norm / res.rhs_norm : 0.0;
    return res;
  }

 private:
  SolverParams params_;
  DirectMethod method_ = DirectMethod::umfpack;
};

}  // namespace flapfsi::linalg
