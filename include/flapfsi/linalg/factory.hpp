// One entry point for every solver: make_solver<Space>(params).
//   auto solver = make_solver(SolverParams{}.with_type("bicgstab").with_preconditioner("jacobi"));
//   SolveResult r = solver->solve(A, b, x);
// Unknown names throw ConfigError listing the valid ones.
#pragma once

#include "flapfsi/linalg/direct.hpp"
#include "flapfsi/linalg/krylov.hpp"
#include "flapfsi/linalg/multigrid.hpp"
#include "flapfsi/linalg/preconditioner.hpp"

#include <memory>

namespace flapfsi::linalg {

template <class Space = DefaultSpace>
std::shared_ptr<Preconditioner<Space>> make_preconditioner(const SolverParams& params) {
  params.validate();
  if (params.preconditioner == "jacobi") return std::make_shared<JacobiPreconditioner<Space>>();
  if (params.preconditioner == "multigrid")
    return std::make_shared<MultigridPreconditioner<Space>>(params);
  return std::make_shared<IdentityPreconditioner<Space>>();
}

template <class Space = DefaultSpace>
std::unique_ptr<LinearSolver<Space>> make_solver(const SolverParams& params) {
  params.validate();
  if (params.is_direct()) return std::make_unique<DirectSolver<Space>>(params);
  auto M = make_preconditioner<Space>(params);
  if (params.type == "cg") return std::make_unique<ConjugateGradient<Space>>(params, M);
  if (params.type == "gmres") return std::make_unique<Gmres<Space>>(params, M);
  return std::make_unique<BiCGStab<Space>>(params, M);
}

}  // namespace flapfsi::linalg
