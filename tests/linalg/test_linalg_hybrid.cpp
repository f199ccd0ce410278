// The hybrid operator (matrix-free lattice Laplacian + assembled rows) and its multigrid
// preconditioner: the operator equals its assembled form, the row classification of an
// assembled lattice matrix is right (with a pinned node that stays assembled), and
// multigrid-preconditioned BiCGStab agrees with UMFPACK / the exact discrete solution on
// flow-like pressure systems (one-sided Neumann box rows, a hole with extra unknowns; singular
// all-Neumann or with a Dirichlet face), size-independently where there is no hole.
#include "catch.hpp"

#include "linalg_test_util.hpp"

#include "flapfsi/core/log.hpp"

#include <array>
#include <map>

using namespace linalg_test;
using Space = flapfsi::linalg::DefaultSpace;

namespace {

// A pressure-like system on the vertex lattice of the unit square/cube, n nodes per direction:
// +∇² on interior nodes, one-sided second-order n·∇p on box faces (first face in x_lo..z_hi
// order), optionally a ball hole of radius `hole` at the centre whose lattice nodes are
// inactive (identity rows) and replaced by extra unknowns coupled to the nodes around it, and
// either a pinned node or a Dirichlet x_hi face.
struct Problem {
  VertexLattice lattice;
  HostCsr A;                      // assembled, lattice order + extras
  std::vector<double> weight;     // preconditioner weights (as the flow solver sets them)
  Index holes = 0, extras = 0;
  Index pin = -1;
};

Problem make_problem(int dim, int n, double hole, bool dirichlet_x_hi, bool pinned = true) {
  Problem P;
  VertexLattice& L = P.lattice;
  L.nx = L.ny = n;
  L.nz = dim == 3 ? n : 1;
  L.h = 1.0 / (n - 1);
  if (dirichlet_x_hi) L.bc[1] = Boundary::dirichlet;
  const double h = L.h, c = 1.0 / (h * h);
  const Index nl = L.size();
  auto ijk = [&](Index i) {
    return std::array<int, 3>{static_cast<int>(i % L.nx), static_cast<int>((i / L.nx) % L.ny),
                              static_cast<int>(i / (static_cast<Index>(L.nx) * L.ny))};
  };
  auto idx = [&](int i, int j, int k) { return static_cast<Index>(i + L.nx * (j + L.ny * k)); };
  auto in_hole = [&](Index i) {
    const auto p = ijk(i);
    double r2 = 0.0;
    for (int d = 0; d < dim; ++d) r2 += (p[d] * h - 0.5) * (p[d] * h - 0.5);
    return hole > 0.0 && r2 < hole * hole;
  };
  std::vector<Triplet> t;
  P.weight.assign(static_cast<std::size_t>(nl), 0.0);
  std::map<Index, Index> extra_of;  // lattice node next to the hole -> its extra unknown
  const Index pin = dirichlet_x_hi || !pinned ? -1 : idx(n / 4, n / 4, dim == 3 ? n / 4 : 0);
  P.pin = pin;
  for (Index i = 0; i < nl; ++i) {
    const auto p = ijk(i);
    if (in_hole(i)) {
      t.push_back({i, i, 1.0});
      ++P.holes;
      continue;
    }
    if (i == pin) {
      t.push_back({i, i, 1.0});
      continue;
    }
    int face = -1;
    for (int d = 0; d < dim && face < 0; ++d) {
      if (p[d] == 0) face = 2 * d;
      else if (p[d] == n - 1) face = 2 * d + 1;
    }
    if (face == 1 && dirichlet_x_hi) {
      t.push_back({i, i, 1.0});
      continue;
    }
    if (face >= 0) {  // outward normal derivative, one-sided: (3 p0 - 4 p1 + p2) / (2h)
      const int d = face / 2, s = face % 2 == 0 ? 1 : -1;
      auto q = p;
      t.push_back({i, i, 1.5 / h});
      q[d] = p[d] + s;
      t.push_back({i, idx(q[0], q[1], q[2]), -2.0 / h});
      q[d] = p[d] + 2 * s;
      t.push_back({i, idx(q[0], q[1], q[2]), 0.5 / h});
      P.weight[static_cast<std::size_t>(i)] = 2.0 / h;
      continue;
    }
    P.weight[static_cast<std::size_t>(i)] = -1.0;
    // Laplacian; a neighbour in the hole is replaced by this node's extra unknown
    double diag = 0.0;
    for (int d = 0; d < dim; ++d)
      for (int s : {-1, 1}) {
        auto q = p;
        q[d] += s;
        const Index j = idx(q[0], q[1], q[2]);
        Index col = j;
        if (in_hole(j)) {
          auto it = extra_of.find(i);
          if (it == extra_of.end()) it = extra_of.emplace(i, nl + static_cast<Index>(extra_of.size())).first;
          col = it->second;
        }
        t.push_back({i, col, c});
        diag -= c;
      }
    t.push_back({i, i, diag});
  }
  // extra unknowns: x_e between its lattice node a and the next extra unknown (a ring)
  P.extras = static_cast<Index>(extra_of.size());
  std::vector<Index> owner(static_cast<std::size_t>(P.extras));
  for (const auto& [a, e] : extra_of) owner[static_cast<std::size_t>(e - nl)] = a;
  for (Index k = 0; k < P.extras; ++k) {
    const Index e = nl + k, a = owner[static_cast<std::size_t>(k)];
    const Index e2 = nl + (k + 1) % P.extras;
    t.push_back({e, e, -3.0 * c});
    t.push_back({e, a, 2.0 * c});
    t.push_back({e, e2, c});
  }
  P.A = csr_from_triplets(nl + P.extras, nl + P.extras, t);
  return P;
}

struct Solved {
  int iterations = 0;
  double error_vs_direct = 0.0;
  double relative_residual = 0.0;
};

// Solves A x = b, b = A x_s for a smooth x_s, by BiCGStab with `pc`; the error is against
// UMFPACK (regular systems) or against x_s up to a constant (the singular all-Neumann system).
Solved solve(const Problem& P, const std::string& pc, bool block_direct = true, const std::string& block_factor = "lu",
             int coarse_direct_min = SolverParams{}.mg_coarse_direct_min) {
  HybridRows rows = hybrid_from_csr(P.A, P.lattice, 1.0);
  rows.lattice_weight = P.weight;
  const HybridOperator<Space> H(rows);
  std::vector<double> xs(static_cast<std::size_t>(P.A.rows));
  const VertexLattice& L = P.lattice;
  for (Index q = 0; q < P.A.rows; ++q) {
    const double X = static_cast<double>(q % L.nx) * L.h, Y = static_cast<double>((q / L.nx) % L.ny) * L.h,
                 Z = static_cast<double>(q / (static_cast<Index>(L.nx) * L.ny) % L.nz) * L.h;
    xs[static_cast<std::size_t>(q)] = std::cos(1.3 * X + 0.2) * std::cos(2.1 * Y) * std::cos(0.7 * Z + 0.5) +
                                      0.3 * std::sin(7.0 * X * Y);
  }
  const std::vector<double> b = P.A.multiply(xs);
  const bool singular = P.pin < 0 && L.all_neumann();
  auto solver = make_solver<Space>(SolverParams{}
                                       .with_type("bicgstab")
                                       .with_preconditioner(pc)
                                       .with_mg_block_direct(block_direct)
                                       .with_mg_block_factor(block_factor)
                                       .with_mg_coarse_direct_min(coarse_direct_min)
                                       .with_rtol(1e-11)
                                       .with_null_space("none")
                                       .with_max_iterations(20000));
  auto bv = to_view<Space>(b);
  auto xv = to_view<Space>(std::vector<double>(b.size(), 0.0));
  const SolveResult r = solver->solve(H, bv, xv);
  Solved s;
  s.iterations = r.iterations;
  s.relative_residual = r.relative_residual;
  std::vector<double> x = to_host(xv);
  if (singular) {  // x_s is the solution up to a constant on the active unknowns
    double shift = 0.0, count = 0.0;
    for (Index i = 0; i < P.A.rows; ++i)
      if (i >= L.size() || rows.kind[static_cast<std::size_t>(i)] != RowKind::inactive) {
        shift += x[static_cast<std::size_t>(i)] - xs[static_cast<std::size_t>(i)];
        count += 1.0;
      }
    for (Index i = 0; i < P.A.rows; ++i)
      if (i >= L.size() || rows.kind[static_cast<std::size_t>(i)] != RowKind::inactive)
        x[static_cast<std::size_t>(i)] -= shift / count;
    s.error_vs_direct = rel_diff(x, xs);
  } else {
    s.error_vs_direct = rel_diff(x, direct_solve_host(P.A, b, DirectMethod::umfpack));
  }
  CHECK(r.converged);
  return s;
}

// A vertex lattice with mixed faces (Dirichlet x_hi and y_lo, Neumann elsewhere; nz = 1: 2-D)
// and a non-smooth field x and right-hand side b on it.
VertexLattice mixed_lattice(int nx, int ny, int nz) {
  VertexLattice L;
  L.nx = nx;
  L.ny = ny;
  L.nz = nz;
  L.h = 0.37;
  L.bc[1] = Boundary::dirichlet;  // x_hi
  L.bc[2] = Boundary::dirichlet;  // y_lo
  return L;
}
void mixed_fields(std::size_t m, std::vector<double>& x, std::vector<double>& b) {
  x.resize(m);
  b.resize(m);
  for (std::size_t i = 0; i < m; ++i) {
    x[i] = std::sin(0.37 * static_cast<double>(i)) + 0.01 * static_cast<double>(i % 11);
    b[i] = std::cos(0.23 * static_cast<double>(i));
  }
}

}  // namespace

TEST_CASE("hybrid operator equals its assembled rows and splits an assembled lattice matrix", "[linalg][hybrid]") {
  for (int dim : {2, 3}) {
    const Problem P = make_problem(dim, dim == 3 ? 17 : 33, 0.2, false);
    const HybridRows rows = hybrid_from_csr(P.A, P.lattice, 1.0);
    Index stencil = 0, inactive = 0;
    for (RowKind k : rows.kind) {
      stencil += k == RowKind::stencil;
      inactive += k == RowKind::inactive;
    }
    INFO("dim " << dim << ": stencil rows " << stencil << ", inactive " << inactive << ", holes " << P.holes);
    CHECK(inactive == P.holes);  // the pinned node is referenced by its neighbours: stays assembled
    const Index n = P.lattice.nx;
    const Index interior = dim == 3 ? (n - 2) * (n - 2) * (n - 2) : (n - 2) * (n - 2);
    CHECK(stencil < interior - P.holes);           // rows next to the hole and the pin are assembled
    CHECK(stencil > interior - P.holes - 2 * P.extras - 10);
    const HybridOperator<Space> H(rows);
    const std::vector<double> x = make_rhs(P.A.rows, 0.7);
    auto xv = to_view<Space>(x);
    Vector<Space> yv("y", x.size());
    H.apply(xv, yv);
    CHECK(rel_diff(to_host(yv), P.A.multiply(x)) < 1e-14);
    // assembled back, the same matrix; and the same diagonal
    const HostCsr back = H.to_host_csr();
    CHECK(rel_diff(back.multiply(x), P.A.multiply(x)) < 1e-14);
    Vector<Space> dv("d", x.size());
    H.diagonal(dv);
    CsrMatrix<Space> C(P.A);
    Vector<Space> dc("dc", x.size());
    C.diagonal(dc);
    CHECK(rel_diff(to_host(dv), to_host(dc)) < 1e-15);
  }
}

TEST_CASE("hybrid rows are checked", "[linalg][hybrid]") {
  Problem P = make_problem(2, 9, 0.0, false);
  HybridRows rows = hybrid_from_csr(P.A, P.lattice, 1.0);
  rows.kind[0] = RowKind::stencil;  // a boundary node cannot be a stencil row
  CHECK_THROWS_AS(HybridOperator<Space>(rows), flapfsi::ConfigError);
  rows = hybrid_from_csr(P.A, P.lattice, 1.0);
  rows.kind.pop_back();
  CHECK_THROWS_AS(HybridOperator<Space>(rows), flapfsi::DimensionError);
  VertexLattice bad = P.lattice;
  bad.nx = 2;
  CHECK_THROWS_AS(bad.validate(), flapfsi::ConfigError);
}

TEST_CASE("multigrid-preconditioned BiCGStab on hybrid pressure systems agrees with UMFPACK",
          "[linalg][hybrid][multigrid]") {
  struct Case {
    int dim, n_small, n_large;
    double hole;
    bool dirichlet;
  };
  // singular all-Neumann systems (as the flow solver solves them, unpinned) and a Dirichlet face
  for (const Case& cs : {Case{3, 17, 33, 0.0, false}, Case{2, 65, 257, 0.15, false},
                         Case{3, 17, 33, 0.2, false}, Case{3, 17, 33, 0.0, true}}) {
    int its[2];
    int k = 0;
    for (int n : {cs.n_small, cs.n_large}) {
      const Problem P = make_problem(cs.dim, n, cs.hole, cs.dirichlet, /*pinned=*/false);
      const Solved mg = solve(P, "multigrid");
      const Solved jac = solve(P, "jacobi");
      flapfsi::log::info("hybrid {}-D n = {} (holes {}, extras {}, {}): multigrid {} it. (error {:.2e}), "
                         "jacobi {} it. ({:.2e})",
                         cs.dim, n, P.holes, P.extras, cs.dirichlet ? "Dirichlet x_hi" : "singular",
                         mg.iterations, mg.error_vs_direct, jac.iterations, jac.error_vs_direct);
      CHECK(mg.error_vs_direct < 1e-8);
      CHECK(jac.error_vs_direct < 1e-8);
      CHECK(mg.iterations * 8 < jac.iterations);
      its[k++] = mg.iterations;
    }
    INFO("multigrid iterations " << its[0] << " -> " << its[1]);
    if (cs.hole == 0.0) {  // the Cartesian block alone: bounded and size-independent
      CHECK(its[1] <= 12);
      CHECK(its[1] <= 1.3 * its[0] + 2);
    } else {
      // With meshless rows: the exact block solve of the rows the V-cycle does not see
      // (SolverParams::mg_block_direct, default) against Jacobi on them. Measured 2-D 65²/257²:
      // 15/23 vs 26/58; 3-D 17³/33³: 10/12 vs 16/22.
      const Problem P = make_problem(cs.dim, cs.n_large, cs.hole, cs.dirichlet, /*pinned=*/false);
      const Solved jacobi_rows = solve(P, "multigrid", /*block_direct=*/false);
      flapfsi::log::info("hybrid {}-D n = {} without the block solve: multigrid {} it. (error {:.2e})", cs.dim,
                         cs.n_large, jacobi_rows.iterations, jacobi_rows.error_vs_direct);
      CHECK(jacobi_rows.error_vs_direct < 1e-8);
      CHECK(its[1] <= 0.7 * jacobi_rows.iterations);
      CHECK(its[1] <= 1.6 * its[0] + 2);
      // The incomplete block solve (mg_block_factor "ilut", default fill 3): the same solution, and
      // between the exact block solve and none in iterations.
      const Solved ilut_rows = solve(P, "multigrid", /*block_direct=*/true, "ilut");
      flapfsi::log::info("hybrid {}-D n = {} with the incomplete block solve: multigrid {} it. (error {:.2e})",
                         cs.dim, cs.n_large, ilut_rows.iterations, ilut_rows.error_vs_direct);
      CHECK(ilut_rows.error_vs_direct < 1e-8);
      CHECK(ilut_rows.iterations < jacobi_rows.iterations);
      CHECK(ilut_rows.iterations >= its[1] - 1);
    }
  }
}

TEST_CASE("vertex smoother and residual: the interior lines' path equals the row formula bitwise",
          "[linalg][hybrid]") {
  // vertex_rbgs_half_sweep and vertex_residual skip vertex_row's face tests on lines inside
  // the lattice; on every node they must give exactly what vertex_row gives.
  for (const std::array<int, 3>& n : {std::array<int, 3>{9, 8, 7}, std::array<int, 3>{10, 9, 1}}) {
    const VertexLattice L = mixed_lattice(n[0], n[1], n[2]);
    const VertexCoeffs c = vertex_coeffs(L);
    const auto m = static_cast<std::size_t>(L.size());
    std::vector<double> x0, b;
    mixed_fields(m, x0, b);
    auto host_row = [&](const std::vector<double>& x, int i, int j, int k, double& d, double& s) {
      Kokkos::View<const double*, Kokkos::HostSpace, Kokkos::MemoryTraits<Kokkos::Unmanaged>> v(x.data(), x.size());
      flapfsi::linalg::detail::vertex_row(c, v, i, j, k, d, s);
    };
    // residual
    const auto bv = to_view<Space>(b);
    const auto xv = to_view<Space>(x0);
    Vector<Space> rv("r", m);
    vertex_residual<Space>(c, bv, xv, rv);
    const std::vector<double> r = to_host(rv);
    Index differ = 0;
    for (int k = 0; k < L.nz; ++k)
      for (int j = 0; j < L.ny; ++j)
        for (int i = 0; i < L.nx; ++i) {
          const auto id = static_cast<std::size_t>(i + L.nx * (j + L.ny * k));
          double d = 0.0, s = 0.0;
          host_row(x0, i, j, k, d, s);
          differ += r[id] != b[id] - (d * x0[id] - s) ? 1 : 0;
        }
    CHECK(differ == 0);
    // one red and one black half sweep (a colour's nodes read only the other colour)
    std::vector<double> x = x0;
    for (int color : {0, 1}) {
      vertex_rbgs_half_sweep<Space>(c, bv, xv, color);
      std::vector<double> next = x;
      for (int k = 0; k < L.nz; ++k)
        for (int j = 0; j < L.ny; ++j)
          for (int i = 0; i < L.nx; ++i) {
            if (((i + j + k) & 1) != color) continue;
            const auto id = static_cast<std::size_t>(i + L.nx * (j + L.ny * k));
            double d = 0.0, s = 0.0;
            host_row(x, i, j, k, d, s);
            next[id] = (b[id] + s) / d;
          }
      x = next;
      const std::vector<double> got = to_host(xv);
      differ = 0;
      for (std::size_t i = 0; i < m; ++i) differ += got[i] != x[i] ? 1 : 0;
      INFO("colour " << color << ", lattice " << L.nx << "x" << L.ny << "x" << L.nz);
      CHECK(differ == 0);
    }
    CHECK(to_host(xv) != x0);
  }
}

TEST_CASE("vertex smoother by planes, from zero, restriction and prolongation by lines equal their per-node forms bitwise",
          "[linalg][hybrid][multigrid]") {
  // vertex_rbgs_sweep updates a block's planes in one pass (first colour of plane p, then the
  // second colour of plane p − 1) and the blocks' end planes after: on every node it must give
  // exactly the two whole half sweeps. Lattices with 8+ planes per thread take the plane path
  // (17 planes in 3-D, 33 lines in 2-D: one or two blocks on one or two threads; 7 planes: the
  // fallback). vertex_restrict's fixed offsets off the faces must equal the mirrored form.
  for (const std::array<int, 3>& n :
       {std::array<int, 3>{9, 9, 17}, std::array<int, 3>{13, 33, 1}, std::array<int, 3>{9, 9, 7}}) {
    const VertexLattice L = mixed_lattice(n[0], n[1], n[2]);
    const VertexCoeffs c = vertex_coeffs(L);
    const auto m = static_cast<std::size_t>(L.size());
    std::vector<double> x0, b;
    mixed_fields(m, x0, b);
    const auto bv = to_view<Space>(b);
    for (int first : {0, 1}) {
      const auto fused = to_view<Space>(x0);
      const auto halves = to_view<Space>(x0);
      for (int sweep = 0; sweep < 2; ++sweep) {
        vertex_rbgs_sweep<Space>(c, bv, fused, first);
        vertex_rbgs_half_sweep<Space>(c, bv, halves, first);
        vertex_rbgs_half_sweep<Space>(c, bv, halves, 1 - first);
      }
      const std::vector<double> got = to_host(fused), want = to_host(halves);
      Index differ = 0;
      for (std::size_t i = 0; i < m; ++i) differ += got[i] != want[i] ? 1 : 0;
      INFO("first colour " << first << ", lattice " << L.nx << "x" << L.ny << "x" << L.nz);
      CHECK(differ == 0);
      CHECK(got != x0);
      // from_zero on an x holding other values = the sweep of a zeroed x
      const auto zeroed = to_view<Space>(std::vector<double>(m, 0.0));
      const auto dirty = to_view<Space>(x0);
      vertex_rbgs_sweep<Space>(c, bv, zeroed, first);
      vertex_rbgs_sweep<Space>(c, bv, dirty, first, /*from_zero=*/true);
      const std::vector<double> z = to_host(zeroed), dz = to_host(dirty);
      differ = 0;
      for (std::size_t i = 0; i < m; ++i) differ += z[i] != dz[i] ? 1 : 0;
      CHECK(differ == 0);
      CHECK(dz != x0);
    }
    // restriction to the lattice with every other node (odd extents here where they halve)
    if ((L.nx - 1) % 2 != 0 || (L.ny - 1) % 2 != 0 || (L.nz > 1 && (L.nz - 1) % 2 != 0)) continue;
    VertexLattice C = L;
    C.nx = (L.nx - 1) / 2 + 1;
    C.ny = (L.ny - 1) / 2 + 1;
    if (L.nz > 1) C.nz = (L.nz - 1) / 2 + 1;
    C.h = 2.0 * L.h;
    const VertexCoeffs cc = vertex_coeffs(C);
    Vector<Space> coarse("bc", static_cast<std::size_t>(C.size()));
    vertex_restrict<Space>(c, cc, to_view<Space>(x0), coarse);
    const std::vector<double> got = to_host(coarse);
    Index differ = 0, fixed = 0;
    const double w[3] = {0.25, 0.5, 0.25};
    const int kr = L.nz > 1 ? 1 : 0;
    for (int K = 0; K < C.nz; ++K)
      for (int J = 0; J < C.ny; ++J)
        for (int I = 0; I < C.nx; ++I) {
          double want = 0.0;
          if (flapfsi::linalg::detail::vertex_fixed(cc, I, J, K)) {
            ++fixed;
          } else {
            for (int kc = -kr; kc <= kr; ++kc)
              for (int jb = -1; jb <= 1; ++jb)
                for (int ia = -1; ia <= 1; ++ia) {
                  const int i = flapfsi::linalg::detail::vertex_mirror(2 * I + ia, L.nx);
                  const int j = flapfsi::linalg::detail::vertex_mirror(2 * J + jb, L.ny);
                  const int k = flapfsi::linalg::detail::vertex_mirror(2 * K + kc, L.nz);
                  want += (kr ? w[kc + 1] : 1.0) * w[jb + 1] * w[ia + 1] *
                          x0[static_cast<std::size_t>(i + L.nx * (j + L.ny * k))];
                }
          }
          differ += got[static_cast<std::size_t>(I + C.nx * (J + C.ny * K))] != want ? 1 : 0;
        }
    INFO("restriction of lattice " << L.nx << "x" << L.ny << "x" << L.nz);
    CHECK(differ == 0);
    CHECK(fixed > 0);
    // prolongation x += P xc against the interpolation written per fine node
    const auto xf = to_view<Space>(x0);
    vertex_prolong_add<Space>(c, cc, coarse, xf);
    const std::vector<double> fine = to_host(xf);
    differ = 0;
    for (int k = 0; k < L.nz; ++k)
      for (int j = 0; j < L.ny; ++j)
        for (int i = 0; i < L.nx; ++i) {
          const int is[2] = {i / 2, (i + 1) / 2}, js[2] = {j / 2, (j + 1) / 2}, ks[2] = {k / 2, (k + 1) / 2};
          const int ni = (i & 1) ? 2 : 1, nj = (j & 1) ? 2 : 1, nk = (k & 1) ? 2 : 1;
          double v = 0.0;
          for (int kc = 0; kc < nk; ++kc)
            for (int jb = 0; jb < nj; ++jb)
              for (int ia = 0; ia < ni; ++ia)
                v += got[static_cast<std::size_t>(is[ia] + C.nx * (js[jb] + C.ny * ks[kc]))];
          const double want = x0[static_cast<std::size_t>(i + L.nx * (j + L.ny * k))] +
                              ((i & 1) ? 0.5 : 1.0) * ((j & 1) ? 0.5 : 1.0) * ((k & 1) ? 0.5 : 1.0) * v;
          differ += fine[static_cast<std::size_t>(i + L.nx * (j + L.ny * k))] != want ? 1 : 0;
        }
    CHECK(differ == 0);
  }
}

TEST_CASE("the coarsest vertex level by LU: its matrix is vertex_row's, its solve exact, fewer Krylov iterations",
          "[linalg][hybrid][multigrid]") {
  // vertex_csr assembles A_L as vertex_row applies it (mirrored neighbours, identity rows on
  // Dirichlet faces); with one level the V-cycle is then the exact solve. On a lattice whose
  // node counts stop halving early (23 per direction: 23 → 12, then 11 intervals are odd) the
  // coarsest level has 12³ nodes, where 40 sweeps leave its smooth error nearly untouched.
  const VertexLattice L = mixed_lattice(9, 8, 7);
  const VertexCoeffs c = vertex_coeffs(L);
  const HostCsr A = vertex_csr(c);
  const auto m = static_cast<std::size_t>(L.size());
  std::vector<double> x, b;
  mixed_fields(m, x, b);
  const std::vector<double> ax = A.multiply(x);
  Kokkos::View<const double*, Kokkos::HostSpace, Kokkos::MemoryTraits<Kokkos::Unmanaged>> xv(x.data(), m);
  double worst = 0.0;
  for (int k = 0; k < L.nz; ++k)
    for (int j = 0; j < L.ny; ++j)
      for (int i = 0; i < L.nx; ++i) {
        double d = 0.0, sum = 0.0;
        flapfsi::linalg::detail::vertex_row(c, xv, i, j, k, d, sum);
        const auto id = static_cast<std::size_t>(i + L.nx * (j + L.ny * k));
        worst = std::max(worst, std::abs(ax[id] - (d * x[id] - sum)) / (c.c * 10.0));
      }
  CHECK(worst < 1e-13);
  // One level: the V-cycle is the coarsest solve.
  auto residual_of = [&](int direct_min) {
    VertexMultigrid<Space> mg(L, SolverParams{}.with_mg_max_levels(1).with_mg_coarse_direct_min(direct_min));
    CHECK(mg.coarse_direct() == (direct_min > 0));
    auto bh = Kokkos::create_mirror_view(mg.rhs());
    for (std::size_t i = 0; i < m; ++i) bh(i) = b[i];
    Kokkos::deep_copy(mg.rhs(), bh);
    mg.vcycle();
    const std::vector<double> sol = to_host(mg.solution());
    const std::vector<double> r = A.multiply(sol);
    double rn = 0.0, bn = 0.0;
    for (std::size_t i = 0; i < m; ++i) {
      rn += (r[i] - b[i]) * (r[i] - b[i]);
      bn += b[i] * b[i];
    }
    return std::sqrt(rn / bn);
  };
  const double exact = residual_of(1), swept = residual_of(0);
  flapfsi::log::info("coarsest 9x8x7 level: relative residual {:.2e} by LU, {:.2e} by 40 sweeps", exact, swept);
  CHECK(exact < 1e-12);
  CHECK(swept > 1e-4);
  // BiCGStab with the hybrid multigrid on a lattice whose coarsest level is 12³ (Dirichlet x_hi).
  const Problem P = make_problem(3, 23, 0.0, true, /*pinned=*/false);
  const Solved lu = solve(P, "multigrid", true, "lu", 512);
  const Solved sweeps = solve(P, "multigrid", true, "lu", 0);
  flapfsi::log::info("3-D n = 23 (coarsest 12^3): multigrid {} it. with the coarsest level by LU, {} by sweeps",
                     lu.iterations, sweeps.iterations);
  CHECK(lu.error_vs_direct < 1e-8);
  CHECK(sweeps.error_vs_direct < 1e-8);
  CHECK(lu.iterations < sweeps.iterations);
}
