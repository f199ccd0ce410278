// Solver parameters, results and the two interfaces every solver and
// preconditioner implements.
#pragma once

#include "flapfsi/linalg/operator.hpp"

#include <memory>
#include <string>
#include <vector>

namespace flapfsi::linalg {

/// Builder-style solver parameters:
///   SolverParams{}.with_type("bicgstab").with_preconditioner("jacobi").with_rtol(1e-8)
/// Names are checked by validate() (and by make_solver), which lists the
/// valid ones.
struct SolverParams {
  std::string type = "bicgstab";       ///< cg, bicgstab, gmres, umfpack, cholmod
  std::string preconditioner = "none"; ///< none, jacobi, multigrid
  double rtol = 1e-8;                  ///< stop when ||b − A x|| <= max(rtol ||b||, atol)
  double atol = 0.0;
  int max_iterations = 1000;           ///< iterations (GMRES: inner steps in all)
  int restart = 30;                    ///< GMRES(m) restart length m
  /// Constant null space: "auto" (project when the operator says it has one,
  /// e.g. the all-Neumann stencil), "constant" (always), "none" (never).
  std::string null_space = "auto";
  /// A right-hand side whose mean component |Σb|/√n exceeds this fraction of
  /// ||b|| is incompatible with the constant null space (NumericalError).
  double null_space_tol = 1e-8;
  /// |rho|, |(r̂, v)| or |omega| relative to the norms involved below this is
  /// a breakdown (NumericalError).
  double breakdown_tol = 1e-18;
  bool record_history = true;
  bool throw_on_failure = false;  ///< NumericalError instead of converged = false
  /// Recompute ||b − A x|| once at the end (one operator product) for SolveResult's
  /// residual_norm. false: CG and BiCGStab report their recursive residual instead, which
  /// differs from the true one by the iteration's rounding (for a caller that checks its own
  /// outer convergence, such as the flow's momentum solves of one or two iterations each).
  bool true_residual = true;
  // Geometric multigrid (preconditioner = "multigrid", stencil operators only).
  int mg_max_levels = 0;          ///< 0: coarsen while every extent is even and > 2
  int mg_pre_sweeps = 2;          ///< red-black Gauss–Seidel sweeps before / after
  int mg_post_sweeps = 2;
  int mg_coarse_sweeps = 40;      ///< sweeps on the coarsest level
  /// Hybrid operators: a coarsest vertex level with at least this many nodes (a lattice whose
  /// node counts stop halving early, e.g. 169 × 113 × 113 → 22 × 15 × 15) is solved exactly by
  /// LU (UMFPACK, host) instead of mg_coarse_sweeps sweeps, which leave its smooth error
  /// nearly untouched there; all-Neumann lattices keep the sweeps. 0: never.
  int mg_coarse_direct_min = 512;
  /// Hybrid operators: damped Jacobi sweeps of the assembled rows after each V-cycle.
  int mg_assembled_sweeps = 2;
  double mg_assembled_omega = 0.6;
  /// Hybrid operators: after each V-cycle, one exact (UMFPACK, host) block solve of the
  /// assembled rows the V-cycle does not see (meshless, interface and extra unknowns: MG
  /// weight 0), the lattice values fixed — a multiplicative Schwarz step on the cloud.
  bool mg_block_direct = true;
  /// How that block is solved: "lu" (exact, UMFPACK; its fill grows quickly on large 3-D
  /// clouds) or "ilut" (incomplete LU, IncompleteLu: bounded factors, more Krylov
  /// iterations; on a 10 768-row sphere cloud fill 3 took 37 MB against 122 MB and about the
  /// same time per step, docs/benchmarks.md).
  std::string mg_block_factor = "lu";
  int mg_block_ilut_fill = 3;            ///< "ilut": L and U rows keep fill · nnz/n + 1 entries
  double mg_block_ilut_droptol = 1e-4;   ///< "ilut": relative drop tolerance

  SolverParams& with_type(std::string v) { type = std::move(v); return *this; }
  SolverParams& with_preconditioner(std::string v) { preconditioner = std::move(v); return *this; }
  SolverParams& with_rtol(double v) { rtol = v; return *this; }
  SolverParams& with_atol(double v) { atol = v; return *this; }
  SolverParams& with_max_iterations(int v) { max_iterations = v; return *this; }
  SolverParams& with_restart(int v) { restart = v; return *this; }
  SolverParams& with_null_space(std::string v) { null_space = std::move(v); return *this; }
  SolverParams& with_null_space_tol(double v) { null_space_tol = v; return *this; }
  SolverParams& with_breakdown_tol(double v) { breakdown_tol = v; return *this; }
  SolverParams& with_record_history(bool v) { record_history = v; return *this; }
  SolverParams& with_throw_on_failure(bool v) { throw_on_failure = v; return *this; }
  SolverParams& with_true_residual(bool v) { true_residual = v; return *this; }
  SolverParams& with_mg_max_levels(int v) { mg_max_levels = v; return *this; }
  SolverParams& with_mg_sweeps(int pre, int post) { mg_pre_sweeps = pre; mg_post_sweeps = post; return *this; }
  SolverParams& with_mg_coarse_sweeps(int v) { mg_coarse_sweeps = v; return *this; }
  SolverParams& with_mg_coarse_direct_min(int v) { mg_coarse_direct_min = v; return *this; }
  SolverParams& with_mg_assembled_sweeps(int sweeps, double omega) { mg_assembled_sweeps = sweeps; mg_assembled_omega = omega; return *this; }
  SolverParams& with_mg_block_direct(bool v) { mg_block_direct = v; return *this; }
  SolverParams& with_mg_block_factor(std::string v) { mg_block_factor = std::move(v); return *this; }
  SolverParams& with_mg_block_ilut(int fill, double droptol) { mg_block_ilut_fill = fill; mg_block_ilut_droptol = droptol; return *this; }

  /// Throws ConfigError naming the bad field and the valid values.
  void validate() const;
  bool is_direct() const { return type == "umfpack" || type == "cholmod"; }
};

const std::vector<std::string>& solver_types();
const std::vector<std::string>& preconditioner_types();
const std::vector<std::string>& null_space_modes();

struct SolveResult {
  std::string solver;
  std::string preconditioner;
  bool converged = false;
  int iterations = 0;
  double rhs_norm = 0.0;           ///< ||b|| (after projection, if any)
  double initial_residual = 0.0;   ///< ||b − A x0||
  double residual_norm = 0.0;      ///< true ||b − A x|| of the returned x (recursive: SolverParams::true_residual)
  double relative_residual = 0.0;  ///< residual_norm / ||b|| (0 when b = 0)
  bool projected = false;          ///< constant null space projected out
  double rhs_mean_removed = 0.0;   ///< mean of b that was projected out
  std::vector<double> history;     ///< residual norm at the start and after each iteration
};

/// z = M⁻¹ r.
template <class Space = DefaultSpace>
class Preconditioner {
 public:
  virtual ~Preconditioner() = default;
  /// Builds what apply() needs from the operator (called by the solver).
  virtual void setup(const LinearOperator<Space>& A) = 0;
  /// Writes every entry of z (its contents on entry are undefined).
  virtual void apply(const Vector<Space>& r, const Vector<Space>& z) const = 0;
  virtual bool is_identity() const { return false; }
  virtual std::string name() const = 0;
};

namespace detail {
/// rtol >= 0, atol >= 0, not both zero, finite (SolverParams::validate's rule); ConfigError.
void check_tolerances(double rtol, double atol);
}  // namespace detail

/// Solves A x = b; x holds the initial guess on entry (warm start) and the
/// solution on return.
template <class Space = DefaultSpace>
class LinearSolver {
 public:
  virtual ~LinearSolver() = default;
  virtual SolveResult solve(const LinearOperator<Space>& A, const Vector<Space>& b,
                            const Vector<Space>& x) = 0;
  virtual std::string name() const = 0;
  virtual const SolverParams& params() const = 0;
  /// New stopping tolerances for the next solves (||b − A x|| <= max(rtol ||b||, atol)), with
  /// the preconditioner's set-up kept; a direct solver records them and solves exactly anyway.
  /// Throws ConfigError for tolerances SolverParams::validate would refuse.
  void set_tolerances(double rtol, double atol) {
    detail::check_tolerances(rtol, atol);
    mutable_params().rtol = rtol;
    mutable_params().atol = atol;
  }

 protected:
  virtual SolverParams& mutable_params() = 0;
};

/// Shared error texts (lib/linalg/params.cpp).
namespace detail {
[[noreturn]] void throw_incompatible_rhs(double mean_fraction, double tol, double mean);
[[noreturn]] void throw_not_converged(const std::string& solver, int iterations, double residual,
                                      double target);
void check_sizes(const std::string& solver, Index rows, size_t b, size_t x);
}  // namespace detail

}  // namespace flapfsi::linalg
