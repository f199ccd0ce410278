// Linear-solver benchmark: BiCGStab on the 3D all-Neumann Poisson problem
// (matrix-free 7-point stencil, cell-centred, zero-mean right-hand side) at
// 64³, 128³ and 256³ (default; other sizes as arguments) with no, Jacobi and multigrid preconditioning, and a
// STREAM-triad kernel in the same run to express the unpreconditioned
// iteration as a fraction of the machine's memory bandwidth; and the hybrid multigrid's exact
// block solve (SupernodalLu) against UMFPACK's solve of the same factors. Prints JSON.
#include "bench_util.hpp"

#include "flapfsi/core/kokkos_runtime.hpp"
#include "flapfsi/linalg/linalg.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

using namespace flapfsi;
using namespace flapfsi::linalg;
using Space = DefaultSpace;

namespace {

// Vectors one unpreconditioned matrix-free BiCGStab iteration reads or writes
// (each counted once; stencil neighbours assumed cached): direction update 4,
// two stencil applications 2 + 2, two fused dot pairs 2 + 2, half step 3,
// fused full step (x, p, s, t, r̂ read; x, r written) 7.
constexpr double bicgstab_vectors_per_iteration = 22.0;

// Persistent state in doubles per unknown (x and b included).
double state_bytes(const std::string& pc) {
  double v = 8.0;                                   // x, b, r, r̂, p, v, s, t
  if (pc != "none") v += 2.0;                       // p̂, ŝ
  if (pc == "jacobi") v += 1.0;                     // inverse diagonal
  if (pc == "multigrid") v += 1.0 + 3.0 / 7.0;      // fine residual + (b, x, r) on coarse levels
  v += 1.0;                                         // projected copy of b (null space)
  return 8.0 * v;
}

// a = b + q c (STREAM triad); a free function so the kernel is not defined inside a lambda.
void triad_kernel(const Vector<Space>& a, const Vector<Space>& b, const Vector<Space>& c, double q) {
  Kokkos::parallel_for(
      "triad", Kokkos::RangePolicy<Space>(0, a.extent(0)),
      KOKKOS_LAMBDA(const int i) { a(i) = b(i) + q * c(i); });
  Kokkos::fence();
}

double triad_GBps(Index n) {
  Vector<Space> a("a", static_cast<size_t>(n)), b("b", static_cast<size_t>(n)),
      c("c", static_cast<size_t>(n));
  Kokkos::deep_copy(b, 1.0);
  Kokkos::deep_copy(c, 2.0);
  const double q = 3.0;
  auto triad = [&] { triad_kernel(a, b, c, q); };
  triad();
  const double t = bench::best_of(10, triad);
  return 3.0 * 8.0 * static_cast<double>(n) / t / 1e9;
}

// Times of the building blocks at the largest size (diagnostics).
std::string kernel_times(const StencilOperator<Space>& A) {
  const size_t n = static_cast<size_t>(A.rows());
  Vector<Space> x("x", n), y("y", n);
  Kokkos::deep_copy(x, 1.0);
  const double t_apply = bench::best_of(5, [&] { A.apply(x, y); Kokkos::fence(); });
  double sink = 0.0;
  const double t_dot = bench::best_of(5, [&] { sink += dot<Space>(x, y); });
  const double t_axpby = bench::best_of(5, [&] { axpby<Space>(0.5, x, 0.5, y); Kokkos::fence(); });
  const double gb = 8.0 * static_cast<double>(n) / 1e9;
  return fmt::format(
      "{{\"stencil_apply_s\": {:.5f}, \"stencil_apply_GBps\": {:.2f}, \"dot_s\": {:.5f}, "
      "\"dot_GBps\": {:.2f}, \"axpby_s\": {:.5f}, \"axpby_GBps\": {:.2f}, \"sink\": {}}}",
      t_apply, 2 * gb / t_apply, t_dot, 2 * gb / t_dot, t_axpby, 3 * gb / t_axpby, sink > 0 ? 1 : 0);
}

// The exact block solve of the hybrid multigrid (SupernodalLu on SparseLu's factors) against
// UMFPACK's own solve of the same factors, on a matrix like the sphere cloud's block: a 3-D
// non-symmetric 27-point operator on a 24³ grid (13 824 rows; the D/14 sphere's block has
// 13 093 rows of about 46 entries). Same right-hand side for all; STREAM-style copy of a
// buffer the factors' size in the same run for scale.
std::string block_solve_times() {
  const int m = 24;
  const auto id = [m](int i, int j, int k) { return (i * m + j) * m + k; };
  std::vector<Triplet> t;
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < m; ++j)
      for (int k = 0; k < m; ++k)
        for (int di = -1; di <= 1; ++di)
          for (int dj = -1; dj <= 1; ++dj)
            for (int dk = -1; dk <= 1; ++dk) {
              if (i + di < 0 || i + di >= m || j + dj < 0 || j + dj >= m || k + dk < 0 || k + dk >= m) continue;
              const bool centre = di == 0 && dj == 0 && dk == 0;
              const double v = centre ? 30.0 : -1.0 + 0.3 * std::sin(1.0 + 3.0 * di + 5.0 * dj + 7.0 * dk + 0.01 * id(i, j, k));
              t.push_back({id(i, j, k), id(i + di, j + dj, k + dk), v});
            }
  const Index n = m * m * m;
  const HostCsr A = csr_from_triplets(n, n, t);
  const SparseLu lu(A);
  const SupernodalLu two(lu), one(lu, std::numeric_limits<std::size_t>::max());
  std::vector<double> b(static_cast<std::size_t>(n)), x1, x2, x3;
  for (std::size_t i = 0; i < b.size(); ++i) b[i] = std::sin(0.37 * static_cast<double>(i));
  const double t_umf = bench::best_of(5, [&] { x1 = lu.solve(b, /*refine=*/false); });
  const double t_one = bench::best_of(5, [&] { x2 = one.solve(b); });
  const double t_two = bench::best_of(5, [&] { x3 = two.solve(b); });
  double diff = 0.0, norm = 0.0;
  for (std::size_t i = 0; i < b.size(); ++i) {
    diff = std::max({diff, std::abs(x2[i] - x1[i]), std::abs(x3[i] - x1[i])});
    norm = std::max(norm, std::abs(x1[i]));
  }
  const double bytes = static_cast<double>(two.memory_bytes());
  std::vector<double> src(static_cast<std::size_t>(bytes / 8.0), 1.0), dst(src.size());
  const double t_copy = bench::best_of(5, [&] { std::copy(src.begin(), src.end(), dst.begin()); });
  return fmt::format(
      "{{\"rows\": {}, \"entries\": {}, \"factor_MB\": {:.1f}, \"supernodes\": {}, \"parallel_fraction\": {:.3f}, "
      "\"umfpack_solve_ms\": {:.2f}, \"supernodal_1thread_solve_ms\": {:.2f}, \"supernodal_solve_ms\": {:.2f}, "
      "\"supernodal_over_umfpack\": {:.3f}, \"supernodal_GBps\": {:.2f}, \"copy_1thread_GBps\": {:.2f}, "
      "\"max_rel_difference\": {:.2e}, \"sink\": {}}}",
      n, A.nnz(), bytes / 1e6, two.supernodes_u() + two.supernodes_l(), two.parallel_fraction(), 1e3 * t_umf,
      1e3 * t_one, 1e3 * t_two, t_two / t_umf, bytes / t_two / 1e9, 2.0 * bytes / t_copy / 1e9, diff / norm,
      dst[dst.size() / 2] > 0.0 ? 1 : 0);
}

}  // namespace

int main(int argc, char** argv) {
  KokkosRuntime kokkos;
  std::vector<int> sizes{64, 128, 256};  // the sizes (about 7 minutes on 2 cores)
  if (argc > 1) {  // bench_solvers 64 128: a quicker run; any other sizes
    sizes.clear();
    for (int i = 1; i < argc; ++i) sizes.push_back(std::stoi(argv[i]));
  }
  std::string kernels;
  const std::vector<std::string> precs{"none", "jacobi", "multigrid"};
  std::vector<std::string> rows;
  double none_time_per_it_largest = 0.0;
  Index largest = 0;
  for (int n : sizes) {
    const StencilGrid g = StencilGrid::cube(n, 3, Boundary::neumann);
    const StencilOperator<Space> A(g);
    const Index N = g.size();
    auto bh = Kokkos::create_mirror_view(Vector<Space>("b", static_cast<size_t>(N)));
    double s = 0.0;
    for (Index i = 0; i < N; ++i) {
      bh(i) = std::sin(0.37 * i) + 0.5 * std::cos(1e-4 * static_cast<double>(i) * i);
      s += bh(i);
    }
    for (Index i = 0; i < N; ++i) bh(i) -= s / N;
    Vector<Space> b("b", static_cast<size_t>(N)), x("x", static_cast<size_t>(N));
    Kokkos::deep_copy(b, bh);
    if (n == sizes.back()) kernels = kernel_times(A);
    for (const auto& pc : precs) {
      auto solver = make_solver<Space>(SolverParams{}
                                           .with_type("bicgstab")
                                           .with_preconditioner(pc)
                                           .with_rtol(1e-8)
                                           .with_max_iterations(5000));
      SolveResult res;
      const double t = bench::best_of(pc == "multigrid" ? 3 : 1, [&] {
        Kokkos::deep_copy(x, 0.0);
        res = solver->solve(A, b, x);
        Kokkos::fence();
      });
      const double per_it = res.iterations > 0 ? t / res.iterations : 0.0;
      if (pc == "none" && N > largest) {
        largest = N;
        none_time_per_it_largest = per_it;
      }
      rows.push_back(fmt::format(
          "    {{\"n\": {}, \"unknowns\": {}, \"solver\": \"bicgstab\", \"preconditioner\": \"{}\", "
          "\"iterations\": {}, \"converged\": {}, \"relative_residual\": {:.3e}, \"time_s\": {:.4f}, "
          "\"time_per_iteration_s\": {:.6f}, \"state_bytes_per_unknown\": {:.1f}}}",
          n, N, pc, res.iterations, res.converged ? "true" : "false", res.relative_residual, t,
          per_it, state_bytes(pc)));
    }
  }
  const double triad = triad_GBps(largest);
  const double triad_dram = triad_GBps(Index{1} << 26);  // 3 x 512 MiB: beyond any cache
  const double iter_GBps =
      bicgstab_vectors_per_iteration * 8.0 * static_cast<double>(largest) / none_time_per_it_largest / 1e9;
  fmt::print("{{\n  \"backend\": \"{}\",\n  \"problem\": \"3D all-Neumann Poisson, 7-point cell-centred "
             "stencil, matrix-free, rtol 1e-8\",\n  \"solves\": [\n{}\n  ],\n",
             KokkosRuntime::describe(), fmt::join(rows, ",\n"));
  fmt::print("  \"bicgstab_bytes_per_unknown_per_iteration\": {:.0f},\n",
             bicgstab_vectors_per_iteration * 8.0);
  fmt::print("  \"kernels_at_largest\": {},\n", kernels);
  fmt::print("  \"block_lu\": {},\n", block_solve_times());
  fmt::print("  \"bicgstab_iteration_GBps\": {:.2f},\n  \"triad_GBps\": {:.2f},\n  "
             "\"triad_dram_GBps\": {:.2f},\n  \"bandwidth_fraction\": {:.3f}\n}}\n",
             iter_GBps, triad, triad_dram, iter_GBps / triad);
}
