// Krylov solvers against SuiteSparse direct solutions; singular Neumann
// problems; breakdown; Serial vs OpenMP; the factory.
#include "catch.hpp"

#include "linalg_test_util.hpp"

#include "flapfsi/core/log.hpp"

#include <fmt/ranges.h>

#include <limits>
#include <memory>
#include <string>

using namespace linalg_test;
using Space = flapfsi::linalg::DefaultSpace;

namespace {

struct Run {
  SolveResult result;
  std::vector<double> x;
};

template <class S = Space>
Run run(const LinearOperator<S>& A, const std::vector<double>& b, SolverParams p,
        const std::vector<double>* x0 = nullptr) {
  auto solver = make_solver<S>(p);
  auto bv = to_view<S>(b);
  auto xv = to_view<S>(x0 ? *x0 : std::vector<double>(b.size(), 0.0));
  Run r;
  r.result = solver->solve(A, bv, xv);
  r.x = to_host(xv);
  return r;
}

void report(const std::string& problem, const std::string& what, const Run& r, double err) {
  flapfsi::log::info("{:28s} {:22s} iterations {:4d}  rel.residual {:.2e}  rel.error vs direct {:.2e}",
                     problem, what, r.result.iterations, r.result.relative_residual, err);
}

// Every Krylov solver in `types` with every preconditioner in `precs` agrees
// with `direct` to 1e-8 relative.
void agree_with(const std::string& problem, const LinearOperator<Space>& A,
                const std::vector<double>& b, const std::vector<double>& direct,
                const std::vector<std::string>& types, const std::vector<std::string>& precs) {
  for (const auto& t : types)
    for (const auto& pc : precs) {
      const Run r = run(A, b, SolverParams{}.with_type(t).with_preconditioner(pc).with_rtol(1e-12)
                                  .with_max_iterations(3000).with_restart(40));
      const double err = rel_diff(r.x, direct);
      report(problem, t + "+" + pc, r, err);
      INFO(problem << " " << t << "+" << pc);
      CHECK(r.result.converged);
      CHECK(err < 1e-8);
      CHECK(r.result.relative_residual < 1e-11);
      REQUIRE(r.result.history.size() == static_cast<size_t>(r.result.iterations) + 1);
      CHECK(r.result.history.front() == Approx(r.result.initial_residual));
    }
}

}  // namespace

TEST_CASE("Krylov solvers agree with CHOLMOD and UMFPACK on Dirichlet and mixed Poisson problems") {
  struct Case {
    std::string name;
    StencilGrid grid;
  };
  std::vector<Case> cases;
  cases.push_back({"2D Dirichlet 32^2", StencilGrid::cube(32, 2, Boundary::dirichlet)});
  cases.push_back({"3D Dirichlet 16^3", StencilGrid::cube(16, 3, Boundary::dirichlet)});
  StencilGrid mixed2 = StencilGrid::cube(32, 2, Boundary::neumann);
  mixed2.with_boundary(Face::x_lo, Boundary::dirichlet);
  cases.push_back({"2D mixed (x_lo D) 32^2", mixed2});
  StencilGrid mixed3 = StencilGrid::cube(16, 3, Boundary::neumann);
  mixed3.with_boundary(Face::z_hi, Boundary::dirichlet).with_boundary(Face::x_lo, Boundary::dirichlet);
  cases.push_back({"3D mixed (z_hi, x_lo D) 16^3", mixed3});
  for (const Case& c : cases) {
    const StencilOperator<Space> A(c.grid);
    const std::vector<double> b = make_rhs(c.grid.size());
    const Run chol = run(A, b, SolverParams{}.with_type("cholmod"));
    const Run lu = run(A, b, SolverParams{}.with_type("umfpack"));
    CHECK(rel_diff(lu.x, chol.x) < 1e-12);
    agree_with(c.name, A, b, chol.x, {"cg", "bicgstab", "gmres"}, {"none", "jacobi", "multigrid"});
  }
}

TEST_CASE("BiCGStab and GMRES agree with UMFPACK on upwinded convection-diffusion (CSR)") {
  const CsrMatrix<Space> A(convection_diffusion(30, 40.0, -25.0));
  const std::vector<double> b = make_rhs(A.rows());
  const Run lu = run(A, b, SolverParams{}.with_type("umfpack"));
  agree_with("convection-diffusion 30^2", A, b, lu.x, {"bicgstab", "gmres"}, {"none", "jacobi"});
  // CHOLMOD refuses nothing here (it reads one triangle), so it is not a reference; multigrid
  // needs the stencil operator:
  CHECK_THROWS_AS(run(A, b, SolverParams{}.with_preconditioner("multigrid")), ConfigError);
}

TEST_CASE("singular all-Neumann problems converge to the zero-mean solution") {
  for (int dim : {2, 3}) {
    const StencilGrid g = StencilGrid::cube(dim == 3 ? 16 : 32, dim, Boundary::neumann);
    const StencilOperator<Space> A(g);
    const std::vector<double> b = zero_mean(make_rhs(g.size()));
    // reference: the system pinned at node 0, projected to zero mean
    const HostCsr pinned = remove_row_and_column(A.to_host_csr(), 0);
    const std::vector<double> xp =
        direct_solve_host(pinned, std::vector<double>(b.begin() + 1, b.end()), DirectMethod::cholmod);
    std::vector<double> ref(b.size(), 0.0);
    std::copy(xp.begin(), xp.end(), ref.begin() + 1);
    ref = zero_mean(ref);
    const Run chol = run(A, b, SolverParams{}.with_type("cholmod"));
    CHECK(rel_diff(chol.x, ref) < 1e-12);
    agree_with(dim == 3 ? "3D Neumann 16^3" : "2D Neumann 32^2", A, b, ref,
               {"cg", "bicgstab", "gmres"}, {"none", "jacobi", "multigrid"});
    // a warm start with a constant offset still gives the zero-mean solution
    std::vector<double> x0(b.size(), 3.0);
    const Run warm = run(A, b, SolverParams{}.with_preconditioner("jacobi").with_rtol(1e-12), &x0);
    CHECK(rel_diff(warm.x, ref) < 1e-8);
    // a tiny mean (round-off level) is projected out and reported
    std::vector<double> b2 = b;
    for (double& v : b2) v += 1e-12;
    const Run proj = run(A, b2, SolverParams{}.with_rtol(1e-12));
    CHECK(proj.result.projected);
    CHECK(proj.result.rhs_mean_removed == Approx(1e-12).epsilon(1e-3));
    CHECK(rel_diff(proj.x, ref) < 1e-8);
  }
}

TEST_CASE("an incompatible right-hand side of the singular problem is reported") {
  const StencilGrid g = StencilGrid::cube(16, 3, Boundary::neumann);
  const StencilOperator<Space> A(g);
  const std::vector<double> b = make_rhs(g.size());  // mean 0.2-ish: incompatible
  for (const char* type : {"cg", "bicgstab", "gmres", "cholmod", "umfpack"}) {
    INFO(type);
    try {
      run(A, b, SolverParams{}.with_type(type));
      FAIL("no error for an incompatible right-hand side");
    } catch (const NumericalError& e) {
      CHECK_THAT(e.message(), Catch::Contains("incompatible right-hand side"));
      CHECK_THAT(e.message(), Catch::Contains("sum to zero"));
    }
  }
  // with null_space = "none" the Krylov solver does not check (and cannot converge)
  const Run none = run(A, b, SolverParams{}.with_null_space("none").with_max_iterations(50));
  CHECK_FALSE(none.result.converged);
}

TEST_CASE("convergence controls: tolerances, iteration cap, warm start, history") {
  const StencilOperator<Space> A(StencilGrid::cube(16, 3, Boundary::dirichlet));
  const std::vector<double> b = make_rhs(A.rows());
  const Run loose = run(A, b, SolverParams{}.with_rtol(1e-4));
  const Run tight = run(A, b, SolverParams{}.with_rtol(1e-10));
  CHECK(loose.result.converged);
  CHECK(loose.result.relative_residual <= 1e-4);
  CHECK(tight.result.iterations > loose.result.iterations);
  // absolute tolerance
  const Run abs = run(A, b, SolverParams{}.with_rtol(0.0).with_atol(1e-3 * loose.result.rhs_norm));
  CHECK(abs.result.residual_norm <= 1e-3 * loose.result.rhs_norm);
  // cap
  const Run capped = run(A, b, SolverParams{}.with_max_iterations(3));
  CHECK_FALSE(capped.result.converged);
  CHECK(capped.result.iterations == 3);
  CHECK_THROWS_AS(run(A, b, SolverParams{}.with_max_iterations(3).with_throw_on_failure(true)),
                  NumericalError);
  // warm start from the loose solution needs fewer iterations than from zero
  const Run warm = run(A, b, SolverParams{}.with_rtol(1e-10), &loose.x);
  CHECK(warm.result.converged);
  CHECK(warm.result.iterations < tight.result.iterations);
  // warm start from the solution: no iterations
  const Run done = run(A, b, SolverParams{}.with_rtol(1e-8), &tight.x);
  CHECK(done.result.iterations == 0);
  // b = 0: x = 0
  const Run zero = run(A, std::vector<double>(b.size(), 0.0), SolverParams{});
  CHECK(zero.result.converged);
  CHECK(zero.result.iterations == 0);
  // GMRES with a short restart still converges, with more iterations than without restart
  const Run g5 = run(A, b, SolverParams{}.with_type("gmres").with_restart(5).with_rtol(1e-10));
  const Run g60 = run(A, b, SolverParams{}.with_type("gmres").with_restart(60).with_rtol(1e-10));
  CHECK(g5.result.converged);
  CHECK(g5.result.iterations > g60.result.iterations);
  // set_tolerances: the same solver object (its multigrid set-up kept) stops at the new
  // tolerances; bad ones are refused with the rule's message.
  {
    auto s = make_solver<Space>(SolverParams{}.with_preconditioner("multigrid").with_rtol(1e-10));
    auto bv = to_view<Space>(b);
    auto x1 = to_view<Space>(std::vector<double>(b.size(), 0.0));
    const SolveResult r1 = s->solve(A, bv, x1);
    s->set_tolerances(1e-10, 1e-3 * r1.rhs_norm);
    CHECK(s->params().atol == 1e-3 * r1.rhs_norm);
    auto x2 = to_view<Space>(std::vector<double>(b.size(), 0.0));
    const SolveResult r2 = s->solve(A, bv, x2);
    CHECK(r2.converged);
    CHECK(r2.residual_norm <= 1e-3 * r1.rhs_norm);
    CHECK(r2.iterations < r1.iterations);
    CHECK_THROWS_WITH(s->set_tolerances(-1.0, 0.0), Catch::Contains("expected finite rtol >= 0 and atol >= 0"));
    CHECK_THROWS_AS(s->set_tolerances(1e-8, std::nan("")), ConfigError);
    CHECK(s->params().rtol == 1e-10);  // unchanged by the refused calls
  }
  flapfsi::log::info("3D Dirichlet 16^3 bicgstab: rtol 1e-4 {} it, 1e-10 {} it, warm {} it; "
                     "gmres(5) {} it, gmres(60) {} it",
                     loose.result.iterations, tight.result.iterations, warm.result.iterations,
                     g5.result.iterations, g60.result.iterations);
}

namespace {
// Counts the products of the operator it wraps.
struct CountingOperator final : LinearOperator<Space> {
  explicit CountingOperator(const LinearOperator<Space>& a) : A(a) {}
  const LinearOperator<Space>& A;
  mutable int applies = 0;
  Index rows() const override { return A.rows(); }
  void apply(const vector_type& x, const vector_type& y) const override { ++applies; A.apply(x, y); }
  void diagonal(const vector_type& d) const override { A.diagonal(d); }
  HostCsr to_host_csr() const override { return A.to_host_csr(); }
  std::string describe() const override { return "counting " + A.describe(); }
};
}  // namespace

TEST_CASE("true_residual off: the same iterates, the recursive residual reported, one product fewer") {
  // SolverParams::true_residual = false skips finish()'s b − A x for CG and BiCGStab (the
  // flow's momentum solves, whose outer iteration checks the result): x and the iteration
  // count must be bitwise the same; the reported residual is the recursion's last, which the
  // true one matches up to rounding; GMRES keeps the true residual either way.
  const StencilOperator<Space> A(StencilGrid::cube(16, 3, Boundary::dirichlet));
  const std::vector<double> b = make_rhs(A.rows());
  for (const std::string type : {"cg", "bicgstab", "gmres"})
    for (const std::string pc : {"none", "jacobi"}) {
      INFO(type << "+" << pc);
      const SolverParams p = SolverParams{}.with_type(type).with_preconditioner(pc).with_rtol(1e-10);
      const CountingOperator ct(A), cr(A);
      const Run t = run<Space>(ct, b, p);
      const Run r = run<Space>(cr, b, SolverParams(p).with_true_residual(false));
      CHECK(r.result.converged);
      CHECK(r.result.iterations == t.result.iterations);
      CHECK(r.x == t.x);
      if (type == "gmres") {
        CHECK(cr.applies == ct.applies);
        CHECK(r.result.residual_norm == t.result.residual_norm);
        continue;
      }
      CHECK(cr.applies == ct.applies - 1);
      CHECK(r.result.residual_norm == r.result.history.back());
      CHECK(r.result.residual_norm <= 1e-10 * r.result.rhs_norm);
      CHECK(std::abs(r.result.residual_norm - t.result.residual_norm) <= 1e-3 * t.result.residual_norm);
    }
}

TEST_CASE("a solver object reused across sizes and operators gives a fresh solver's result") {
  // The Krylov solvers keep their work vectors between solves, uninitialised: a solve must
  // not read what an earlier one (of another size or operator) left in them.
  const StencilOperator<Space> A(StencilGrid::cube(12, 3, Boundary::dirichlet));
  const StencilOperator<Space> B(StencilGrid::cube(8, 3, Boundary::neumann));
  const std::vector<double> ba = make_rhs(A.rows());
  std::vector<double> bb = make_rhs(B.rows());
  double mean = 0.0;
  for (double v : bb) mean += v / static_cast<double>(bb.size());
  for (double& v : bb) v -= mean;  // compatible with B's constant null space
  for (const std::string type : {"cg", "bicgstab", "gmres"})
    for (const std::string pc : {"none", "jacobi", "multigrid"}) {
      const SolverParams p = SolverParams{}.with_type(type).with_preconditioner(pc).with_rtol(1e-10).with_max_iterations(2000);
      const Run fresh_a = run(A, ba, p), fresh_b = run(B, bb, p);
      auto s = make_solver<Space>(p);
      std::vector<std::vector<double>> xs;
      for (int k = 0; k < 3; ++k) {  // A, then B (smaller, singular), then A again
        const bool on_a = k != 1;
        auto bv = to_view<Space>(on_a ? ba : bb);
        auto xv = to_view<Space>(std::vector<double>(on_a ? ba.size() : bb.size(), 0.0));
        const SolveResult r = s->solve(on_a ? static_cast<const LinearOperator<Space>&>(A) : B, bv, xv);
        CHECK(r.iterations == (on_a ? fresh_a : fresh_b).result.iterations);
        xs.push_back(to_host(xv));
      }
      INFO(type << "+" << pc);
      CHECK(xs[0] == fresh_a.x);  // bitwise: the same operations in the same order
      CHECK(xs[1] == fresh_b.x);
      CHECK(xs[2] == fresh_a.x);
    }
}

TEST_CASE("Jacobi keeps its set-up while the matrix values stay and redoes it after a refill") {
  // CsrMatrix::refill_values gives the matrix a new values_id: a reused solver must then
  // precondition with the new diagonal, exactly as a fresh one (a stale diagonal changes the
  // iterates, so bitwise agreement fails).
  const HostCsr base = StencilOperator<Space>(StencilGrid::cube(10, 3, Boundary::dirichlet)).to_host_csr();
  CsrMatrix<Space> A(base);
  const std::uint64_t id0 = A.values_id();
  CHECK(id0 != 0);
  const std::vector<double> b = make_rhs(A.rows());
  const SolverParams p = SolverParams{}.with_type("bicgstab").with_preconditioner("jacobi").with_rtol(1e-10);
  auto s = make_solver<Space>(p);
  auto solve = [&](LinearSolver<Space>& solver, const CsrMatrix<Space>& M) {
    auto bv = to_view<Space>(b);
    auto xv = to_view<Space>(std::vector<double>(b.size(), 0.0));
    const SolveResult r = solver.solve(M, bv, xv);
    CHECK(r.converged);
    return std::make_pair(r.iterations, to_host(xv));
  };
  const auto first = solve(*s, A);
  CHECK(solve(*s, A) == first);  // the kept set-up: the same solve
  CHECK(A.values_id() == id0);
  // rows scaled unevenly: a new diagonal
  A.refill_values([&](double* v) {
    for (Index i = 0; i < A.rows(); ++i)
      for (int k = base.rowptr[static_cast<std::size_t>(i)]; k < base.rowptr[static_cast<std::size_t>(i) + 1]; ++k)
        v[k] = base.values[static_cast<std::size_t>(k)] * (1.0 + 0.5 * static_cast<double>(i % 7)) +
               (base.colind[static_cast<std::size_t>(k)] == i ? 3.0 : 0.0);
  });
  CHECK(A.values_id() != id0);
  const auto reused = solve(*s, A);
  auto fresh_solver = make_solver<Space>(p);
  const auto fresh = solve(*fresh_solver, A);
  CHECK(reused.first == fresh.first);
  CHECK(reused.second == fresh.second);
  CHECK(reused.second != first.second);
}

TEST_CASE("breakdowns and non-finite input raise NumericalError, not NaN") {
  // skew-symmetric: (r0, A r0) = 0, so BiCGStab's (rhat, v) and CG's p.Ap vanish at once
  const CsrMatrix<Space> S(4, {{0, 1, 1.0}, {1, 0, -1.0}, {2, 3, 2.0}, {3, 2, -2.0}});
  const std::vector<double> b{1.0, 0.5, -1.0, 2.0};
  try {
    run(S, b, SolverParams{}.with_type("bicgstab"));
    FAIL("BiCGStab did not report the breakdown");
  } catch (const NumericalError& e) {
    CHECK_THAT(e.message(), Catch::Contains("breakdown"));
  }
  CHECK_THROWS_AS(run(S, b, SolverParams{}.with_type("cg")), NumericalError);
  // GMRES has no such breakdown: it solves the system
  const Run g = run(S, b, SolverParams{}.with_type("gmres").with_rtol(1e-12));
  CHECK(g.result.converged);
  const Run lu = run(S, b, SolverParams{}.with_type("umfpack"));
  CHECK(rel_diff(g.x, lu.x) < 1e-10);
  // NaN in the right-hand side
  const StencilOperator<Space> A(StencilGrid::cube(8, 2, Boundary::dirichlet));
  std::vector<double> bn = make_rhs(A.rows());
  bn[5] = std::nan("");
  for (const char* t : {"cg", "bicgstab", "gmres"}) {
    INFO(t);
    CHECK_THROWS_AS(run(A, bn, SolverParams{}.with_type(t).with_null_space("none")), NumericalError);
  }
  // zero diagonal: Jacobi refuses
  CHECK_THROWS_AS(run(S, b, SolverParams{}.with_type("gmres").with_preconditioner("jacobi")),
                  NumericalError);
  // singular matrix: UMFPACK reports it
  CHECK_THROWS_AS(run(StencilOperator<Space>(StencilGrid::cube(8, 2, Boundary::neumann)),
                      zero_mean(make_rhs(64)), SolverParams{}.with_type("umfpack").with_null_space("none")),
                  NumericalError);
}

#ifdef KOKKOS_ENABLE_SERIAL
TEST_CASE("Serial and the default backend give the same iterations and solutions") {
  StencilGrid g = StencilGrid::cube(16, 3, Boundary::neumann);
  g.with_boundary(Face::x_lo, Boundary::dirichlet);
  const std::vector<double> b = make_rhs(g.size());
  const StencilOperator<Space> Ad(g);
  const StencilOperator<Kokkos::Serial> As(g);
  const CsrMatrix<Space> Cd(convection_diffusion(24, 30.0, 10.0));
  const CsrMatrix<Kokkos::Serial> Cs(convection_diffusion(24, 30.0, 10.0));
  const std::vector<double> bc = make_rhs(Cd.rows());
  for (const char* t : {"cg", "bicgstab", "gmres"})
    for (const char* pc : {"none", "jacobi", "multigrid"}) {
      INFO(t << "+" << pc);
      const SolverParams p = SolverParams{}.with_type(t).with_preconditioner(pc).with_rtol(1e-10);
      const Run d = run<Space>(Ad, b, p);
      const Run s = run<Kokkos::Serial>(As, b, p);
      CHECK(d.result.iterations == s.result.iterations);
      CHECK(rel_diff(d.x, s.x) < 1e-10);
      if (std::string(t) != "cg" && std::string(pc) != "multigrid") {
        const Run dc = run<Space>(Cd, bc, p);
        const Run sc = run<Kokkos::Serial>(Cs, bc, p);
        CHECK(dc.result.iterations == sc.result.iterations);
        CHECK(rel_diff(dc.x, sc.x) < 1e-10);
      }
    }
}
#endif

TEST_CASE("the factory builds every solver and rejects unknown names with the valid list") {
  for (const auto& t : solver_types()) {
    auto s = make_solver(SolverParams{}.with_type(t));
    CHECK(s->name() == t);
  }
  try {
    make_solver(SolverParams{}.with_type("bicgstabb"));
    FAIL("unknown solver accepted");
  } catch (const ConfigError& e) {
    CHECK_THAT(e.message(), Catch::Contains("bicgstabb") && Catch::Contains("cg, bicgstab, gmres, umfpack, cholmod"));
  }
  try {
    make_solver(SolverParams{}.with_preconditioner("ilu"));
    FAIL("unknown preconditioner accepted");
  } catch (const ConfigError& e) {
    CHECK_THAT(e.message(), Catch::Contains("none, jacobi, multigrid"));
  }
  CHECK_THROWS_AS(make_solver(SolverParams{}.with_null_space("mean")), ConfigError);
  CHECK_THROWS_AS(make_solver(SolverParams{}.with_type("cholmod").with_preconditioner("jacobi")),
                  ConfigError);
  CHECK_THROWS_AS(make_solver(SolverParams{}.with_rtol(-1.0)), ConfigError);
  CHECK_THROWS_AS(make_solver(SolverParams{}.with_restart(0)), ConfigError);
  // size mismatch
  const StencilOperator<Space> A(StencilGrid::cube(4, 2, Boundary::dirichlet));
  CHECK_THROWS_AS(run(A, std::vector<double>(15, 1.0), SolverParams{}), DimensionError);
}

TEST_CASE("multigrid-preconditioned iteration counts do not grow with refinement") {
  for (int dim : {2, 3}) {
    const std::vector<int> ns = dim == 2 ? std::vector<int>{32, 64, 128} : std::vector<int>{16, 32};
    for (Boundary bc : {Boundary::dirichlet, Boundary::neumann}) {
      std::vector<int> its_bicg, its_cg;
      for (int n : ns) {
        const StencilOperator<Space> A(StencilGrid::cube(n, dim, bc));
        const std::vector<double> b = zero_mean(make_rhs(A.rows()));
        its_bicg.push_back(run(A, b, SolverParams{}.with_preconditioner("multigrid")).result.iterations);
        its_cg.push_back(
            run(A, b, SolverParams{}.with_type("cg").with_preconditioner("multigrid")).result.iterations);
      }
      flapfsi::log::info("multigrid {}D {}: bicgstab iterations {}, cg iterations {} (n = {})", dim,
                         bc == Boundary::dirichlet ? "Dirichlet" : "Neumann", fmt::join(its_bicg, "/"),
                         fmt::join(its_cg, "/"), fmt::join(ns, "/"));
      for (size_t i = 0; i < ns.size(); ++i) {
        CHECK(its_bicg[i] <= 6);
        CHECK(its_cg[i] <= 10);
        CHECK(its_bicg[i] <= its_bicg.front() + 1);
        CHECK(its_cg[i] <= its_cg.front() + 1);
      }
    }
  }
}

TEST_CASE("SparseLu: one factorisation solves A x = b and A^T x = b, singular matrices refused") {
  using namespace flapfsi::linalg;
  const HostCsr A = convection_diffusion(12, 3.0, -2.0);  // non-symmetric
  const SparseLu lu(A);
  const std::vector<double> b = make_rhs(A.rows);
  const std::vector<double> x = lu.solve(b);
  CHECK(rel_diff(x, direct_solve_host(A, b, DirectMethod::umfpack)) < 1e-12);
  // Without iterative refinement (as inside a preconditioner): the same solution to round-off.
  CHECK(rel_diff(A.multiply(lu.solve(b, /*refine=*/false)), b) < 1e-12);
  CHECK(rel_diff(lu.solve(b, false), x) < 1e-12);
  // Aᵀ y = b: check the residual with the explicit transpose.
  std::vector<Triplet> t;
  for (Index i = 0; i < A.rows; ++i)
    for (int k = A.rowptr[static_cast<std::size_t>(i)]; k < A.rowptr[static_cast<std::size_t>(i) + 1]; ++k)
      t.push_back({A.colind[static_cast<std::size_t>(k)], i, A.values[static_cast<std::size_t>(k)]});
  const HostCsr At = csr_from_triplets(A.rows, A.cols, t);
  const std::vector<double> y = lu.solve_transpose(b);
  CHECK(rel_diff(At.multiply(y), b) < 1e-12);
  CHECK(rel_diff(A.multiply(y), b) > 1e-3);  // A is not symmetric: the two solves differ
  CHECK(lu.memory_bytes() > static_cast<std::size_t>(A.nnz()) * sizeof(double));
  const HostCsr N = assemble_stencil(StencilGrid::cube(6, 2, Boundary::neumann));
  CHECK_THROWS_AS(SparseLu(N), flapfsi::NumericalError);
}

TEST_CASE("SupernodalLu: the SparseLu factors in dense supernode blocks solve A x = b as UMFPACK does") {
  using namespace flapfsi::linalg;
  // Three matrices: the 2-D convection–diffusion operator; the same with its columns scaled
  // over twelve decades (the rows of the Aᵀ that UMFPACK factors, so its row scaling R must be
  // applied); and a matrix UMFPACK has to pivot
  // on (zero diagonal entries, so P ≠ Q), with denser rows (a 2-D 13-point pattern).
  const HostCsr A1 = convection_diffusion(24, 3.0, -2.0);
  HostCsr A2 = A1;
  for (Index i = 0; i < A2.rows; ++i)
    for (int k = A2.rowptr[static_cast<std::size_t>(i)]; k < A2.rowptr[static_cast<std::size_t>(i) + 1]; ++k)
      A2.values[static_cast<std::size_t>(k)] *= std::pow(10.0, static_cast<double>(A2.colind[static_cast<std::size_t>(k)] % 13) - 6.0);
  std::vector<Triplet> t;
  const int m = 20;
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < m; ++j)
      for (int di = -2; di <= 2; ++di)
        for (int dj = -2; dj <= 2; ++dj) {
          if (std::abs(di) + std::abs(dj) > 2 || i + di < 0 || i + di >= m || j + dj < 0 || j + dj >= m) continue;
          const bool centre = di == 0 && dj == 0;
          const double v = centre ? ((i + j) % 7 == 0 ? 0.0 : 4.0) : std::sin(1.0 + 3.0 * i + 7.0 * j + 11.0 * di + 5.0 * dj);
          t.push_back({i * m + j, (i + di) * m + j + dj, v});
        }
  const HostCsr A3 = csr_from_triplets(m * m, m * m, t);
  for (const HostCsr* A : {&A1, static_cast<const HostCsr*>(&A2), &A3}) {
    const SparseLu lu(*A);
    const SupernodalLu sn(lu);
    INFO(A->rows << " rows: " << sn.supernodes_u() << " + " << sn.supernodes_l() << " supernodes, "
                 << 100.0 * sn.zero_fraction() << " % explicit zeros");
    CHECK(sn.rows() == A->rows);
    CHECK(sn.supernodes_u() < static_cast<std::size_t>(A->rows));  // the runs do form
    CHECK(sn.zero_fraction() <= 0.25);
    const std::vector<double> b = make_rhs(A->rows, 0.3);
    const std::vector<double> x = sn.solve(b);
    CHECK(rel_diff(x, lu.solve(b, /*refine=*/false)) < 1e-11);
    CHECK(rel_diff(A->multiply(x), b) < 1e-11);
    // The same factors solved on two threads wherever a split exists (every size allowed).
    const SupernodalLu sn2(lu, 0);
    INFO("share on two threads " << sn2.parallel_fraction());
    CHECK(rel_diff(sn2.solve(b), x) < 1e-13);
  }
  // A nested-dissection-friendly problem (a 2-D grid of 6400 unknowns): the two-thread split
  // exists and takes most of the work, with the same answer.
  {
    const HostCsr A = convection_diffusion(80, 1.0, 0.5);
    const SparseLu lu(A);
    const SupernodalLu one(lu, std::numeric_limits<std::size_t>::max()), two(lu, 0);
    INFO("share on two threads " << two.parallel_fraction());
    CHECK(one.parallel_fraction() == 0.0);
    CHECK(two.parallel_fraction() > 0.5);
    const std::vector<double> b = make_rhs(A.rows, 0.7);
    const std::vector<double> x = one.solve(b);
    CHECK(rel_diff(A.multiply(x), b) < 1e-11);
    CHECK(rel_diff(two.solve(b), x) < 1e-13);
  }
  CHECK_THROWS_AS(SupernodalLu(SparseLu(A1)).solve(std::vector<double>(3, 1.0)), flapfsi::DimensionError);
}

TEST_CASE("IncompleteLu: exact with room for every fill-in, an approximate inverse with little, bad input refused") {
  using namespace flapfsi::linalg;
  const HostCsr A = convection_diffusion(12, 3.0, -2.0);  // 144 rows, non-symmetric
  const std::vector<double> b = make_rhs(A.rows);
  const std::vector<double> x = direct_solve_host(A, b, DirectMethod::umfpack);
  // No dropping and a fill cap above the row length: the complete LU, so the exact solution.
  const IncompleteLu full(A, 0.0, 200);
  CHECK(full.rows() == A.rows);
  CHECK(rel_diff(full.solve(b), x) < 1e-10);
  // Fill 1 with dropping: not exact, but M⁻¹ reduces the residual of x0 = 0 well below ||b||,
  // and a few Richardson steps x += M⁻¹ (b − A x) converge towards x.
  const IncompleteLu cheap(A, 1e-2, 1);
  const std::vector<double> x1 = cheap.solve(b);
  const double r1 = rel_diff(A.multiply(x1), b);
  INFO("ILUT(1e-2, 1): residual after one application " << r1 << ", error " << rel_diff(x1, x));
  CHECK(rel_diff(x1, x) > 1e-8);
  CHECK(r1 < 0.5);
  std::vector<double> xk(b.size(), 0.0);
  for (int k = 0; k < 20; ++k) {
    const std::vector<double> Ax = A.multiply(xk);
    std::vector<double> r(b.size());
    for (std::size_t i = 0; i < b.size(); ++i) r[i] = b[i] - Ax[i];
    const std::vector<double> d = cheap.solve(r);
    for (std::size_t i = 0; i < b.size(); ++i) xk[i] += d[i];
  }
  const double r20 = rel_diff(A.multiply(xk), b);
  INFO("after 20 Richardson steps: residual " << r20 << ", error " << rel_diff(xk, x));
  CHECK(r20 < 0.25 * r1);  // measured 0.064 against 0.355: M⁻¹ A is far from I on smooth modes at fill 1
  CHECK(rel_diff(xk, x) < 0.5 * rel_diff(x1, x));
  CHECK(cheap.memory_bytes() < full.memory_bytes());
  CHECK_THROWS_AS(IncompleteLu(A, -1.0, 10), flapfsi::ConfigError);
  CHECK_THROWS_AS(IncompleteLu(A, 1e-4, 0), flapfsi::ConfigError);
  HostCsr R = A;
  R.cols = A.cols + 1;
  CHECK_THROWS_AS(IncompleteLu(R, 1e-4, 10), flapfsi::DimensionError);
  CHECK_THROWS_AS(full.solve(std::vector<double>(3, 1.0)), flapfsi::DimensionError);
  // Its SolverParams keys are checked by name and range.
  CHECK_THROWS_AS(SolverParams{}.with_mg_block_factor("ilu0").validate(), flapfsi::ConfigError);
  CHECK_THROWS_AS(SolverParams{}.with_mg_block_ilut(0, 1e-4).validate(), flapfsi::ConfigError);
  CHECK_NOTHROW(SolverParams{}.with_mg_block_factor("ilut").validate());
}

TEST_CASE("K systems with one matrix as A (x) I_K on interleaved vectors: products, diagonal, BiCGStab vs direct") {
  // linalg::InterleavedCsr (the flow solver's momentum components): entry K i + c is
  // component c of row i. Its product and diagonal equal the matrix's on each component
  // (bitwise: the same sums in the same order), its assembled form is A (x) I_K, and one
  // Jacobi-BiCGStab solve of the interleaved system agrees with K direct solves.
  const HostCsr a = convection_diffusion(24, 30.0, -12.0);
  const auto A = std::make_shared<CsrMatrix<Space>>(a);
  const Index n = a.rows;
  for (const int K : {1, 2, 3}) {
    const InterleavedCsr<Space> AK(A, K);
    REQUIRE(AK.rows() == K * n);
    std::vector<std::vector<double>> xc(static_cast<std::size_t>(K)), bc(static_cast<std::size_t>(K));
    std::vector<double> x(static_cast<std::size_t>(K * n)), b(static_cast<std::size_t>(K * n));
    for (int c = 0; c < K; ++c) {
      xc[static_cast<std::size_t>(c)] = make_rhs(n, 0.7 * c);
      bc[static_cast<std::size_t>(c)] = make_rhs(n, 1.3 + 0.4 * c);
      for (Index i = 0; i < n; ++i) {
        x[static_cast<std::size_t>(K * i + c)] = xc[static_cast<std::size_t>(c)][static_cast<std::size_t>(i)];
        b[static_cast<std::size_t>(K * i + c)] = bc[static_cast<std::size_t>(c)][static_cast<std::size_t>(i)];
      }
    }
    Vector<Space> y("y", static_cast<std::size_t>(K * n)), yc("yc", static_cast<std::size_t>(n));
    AK.apply(to_view<Space>(x), y);
    const auto yh = to_host(y);
    Vector<Space> d("d", static_cast<std::size_t>(K * n)), dc("dc", static_cast<std::size_t>(n));
    AK.diagonal(d);
    A->diagonal(dc);
    const auto dh = to_host(d), dch = to_host(dc);
    const std::vector<double> yref = AK.to_host_csr().multiply(x);
    bool same = true, same_diag = true;
    double assembled = 0.0;
    for (int c = 0; c < K; ++c) {
      A->apply(to_view<Space>(xc[static_cast<std::size_t>(c)]), yc);
      const auto ych = to_host(yc);
      for (Index i = 0; i < n; ++i) {
        const auto k = static_cast<std::size_t>(K * i + c);
        same = same && yh[k] == ych[static_cast<std::size_t>(i)];
        same_diag = same_diag && dh[k] == dch[static_cast<std::size_t>(i)];
        assembled = std::max(assembled, std::abs(yref[k] - yh[k]) / (1.0 + std::abs(yh[k])));
      }
    }
    CHECK(same);
    CHECK(same_diag);
    CHECK(assembled < 1e-13);
    auto solver = make_solver<Space>(SolverParams{}.with_type("bicgstab").with_preconditioner("jacobi").with_rtol(1e-11)
                                         .with_max_iterations(2000));
    Vector<Space> xs("xs", static_cast<std::size_t>(K * n));
    const SolveResult r = solver->solve(AK, to_view<Space>(b), xs);
    REQUIRE(r.converged);
    const auto xsh = to_host(xs);
    double err = 0.0;
    for (int c = 0; c < K; ++c) {
      const std::vector<double> ref = direct_solve_host(a, bc[static_cast<std::size_t>(c)], DirectMethod::umfpack);
      std::vector<double> got(static_cast<std::size_t>(n));
      for (Index i = 0; i < n; ++i) got[static_cast<std::size_t>(i)] = xsh[static_cast<std::size_t>(K * i + c)];
      err = std::max(err, rel_diff(got, ref));
    }
    flapfsi::log::info("A (x) I_{}: {} BiCGStab iterations, max relative error vs direct {:.2e}", K, r.iterations, err);
    CHECK(err < 1e-8);
  }
  CHECK_THROWS_AS(InterleavedCsr<Space>(A, 4), DimensionError);
  CHECK_THROWS_AS(InterleavedCsr<Space>(nullptr, 2), DimensionError);
}
