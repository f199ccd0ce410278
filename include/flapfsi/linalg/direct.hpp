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
