// Operators and level-1 kernels of flapfsi::linalg: CSR from triplets, the
// matrix-free stencil against its assembled form, the all-Neumann null space,
// fused kernels against their unfused definitions.
#include "catch.hpp"

#include "linalg_test_util.hpp"

#include <algorithm>
#include <cmath>
#include <memory>

using namespace linalg_test;
using Space = flapfsi::linalg::DefaultSpace;

TEST_CASE("CSR from triplets sums duplicates and multiplies like the host reference") {
  const std::vector<Triplet> t{{0, 0, 2.0}, {0, 2, -1.0}, {1, 1, 3.0}, {2, 0, 1.0},
                               {2, 2, 4.0}, {0, 0, 0.5}, {1, 0, -2.0}};
  const CsrMatrix<Space> A(3, t);
  REQUIRE(A.nnz() == 6);
  const std::vector<double> x{1.0, -2.0, 0.5};
  Vector<Space> yv("y", 3);
  A.apply(to_view<Space>(x), yv);
  const auto y = to_host(yv);
  CHECK(y[0] == Approx(2.5 * 1.0 - 0.5));
  CHECK(y[1] == Approx(-2.0 - 6.0));
  CHECK(y[2] == Approx(1.0 + 2.0));
  Vector<Space> d("d", 3);
  A.diagonal(d);
  const auto dh = to_host(d);
  CHECK(dh == std::vector<double>{2.5, 3.0, 4.0});
  CHECK_THROWS_AS(CsrMatrix<Space>(3, {{3, 0, 1.0}}), DimensionError);
  // New values on the same pattern (A's nonzeros in CSR order: (0,0) (0,2) (1,0) (1,1) (2,0) (2,2)).
  CsrMatrix<Space> B(3, t);
  REQUIRE(B.host_csr().colind == std::vector<int>{0, 2, 0, 1, 0, 2});
  B.refill_values([](double* v) {
    for (int k = 0; k < 6; ++k) v[k] = k + 1.0;
  });
  B.apply(to_view<Space>(x), yv);
  const auto yb = to_host(yv);
  CHECK(yb == std::vector<double>{1.0 * 1.0 + 2.0 * 0.5, 3.0 * 1.0 - 4.0 * 2.0, 5.0 * 1.0 + 6.0 * 0.5});
  B.diagonal(d);
  CHECK(to_host(d) == std::vector<double>{1.0, 4.0, 6.0});
  CHECK(B.to_host_csr().values == std::vector<double>{1.0, 2.0, 3.0, 4.0, 5.0, 6.0});
  CHECK(B.host_csr().rowptr == std::vector<int>{0, 2, 4, 6});
  // The diagonal from the kept positions: a row without a diagonal entry gives 0; a pattern
  // with a row holding two (a HostCsr given directly) sums them by scanning the rows.
  HostCsr h;
  h.rows = h.cols = 3;
  h.rowptr = {0, 2, 3, 4};
  h.colind = {0, 1, 0, 2};  // row 1 has no (1, 1)
  h.values = {5.0, 1.0, 7.0, 2.0};
  const CsrMatrix<Space> C(h);
  CHECK(C.diagonal_positions().extent(0) == 3);
  C.diagonal(d);
  CHECK(to_host(d) == std::vector<double>{5.0, 0.0, 2.0});
  h.rowptr = {0, 2, 3, 5};
  h.colind = {0, 1, 1, 2, 2};  // row 1 now has (1, 1); row 2 two entries at (2, 2)
  h.values = {5.0, 1.0, 7.0, 2.0, 3.0};
  const CsrMatrix<Space> D(h);
  CHECK(D.diagonal_positions().extent(0) == 0);
  D.diagonal(d);
  CHECK(to_host(d) == std::vector<double>{5.0, 7.0, 5.0});
  // The inverse diagonal in one pass: the reciprocals of diagonal()'s values, the zero or
  // non-finite ones counted (C's row 1 has none: one), for K interleaved components too.
  CHECK(D.inverse_diagonal(d) == 0);
  CHECK(to_host(d) == std::vector<double>{1.0 / 5.0, 1.0 / 7.0, 1.0 / 5.0});
  CHECK(C.inverse_diagonal(d) == 1);
  const auto A_shared = std::make_shared<const CsrMatrix<Space>>(3, t);
  const InterleavedCsr<Space> I3(A_shared, 3);
  Vector<Space> d9("d9", 9);
  CHECK(I3.inverse_diagonal(d9) == 0);
  CHECK(to_host(d9) == std::vector<double>{1 / 2.5, 1 / 2.5, 1 / 2.5, 1 / 3.0, 1 / 3.0, 1 / 3.0, 0.25, 0.25, 0.25});
  // The default (diagonal(), then inverted) on a matrix-free operator.
  const StencilOperator<Space> S(StencilGrid::cube(5, 2, Boundary::dirichlet));
  Vector<Space> ds("ds", static_cast<size_t>(S.rows())), dinv("dinv", static_cast<size_t>(S.rows()));
  S.diagonal(ds);
  CHECK(S.inverse_diagonal(dinv) == 0);
  const auto dsh = to_host(ds), dih = to_host(dinv);
  for (std::size_t i = 0; i < dsh.size(); ++i) CHECK(dih[i] == 1.0 / dsh[i]);
  // Jacobi names the last offending row; NaN and infinite diagonals are refused as zero ones.
  JacobiPreconditioner<Space> jac;
  CHECK_THROWS_WITH(jac.setup(C), Catch::Contains("row 1 has a zero or non-finite diagonal"));
  HostCsr hn;
  hn.rows = hn.cols = 3;
  hn.rowptr = {0, 1, 2, 3};
  hn.colind = {0, 1, 2};
  hn.values = {std::nan(""), 1.0, HUGE_VAL};
  CHECK_THROWS_WITH(jac.setup(CsrMatrix<Space>(hn)), Catch::Contains("row 2 has a zero or non-finite diagonal"));
  jac.setup(D);
  Vector<Space> z("z", 3);
  jac.apply(to_view<Space>(std::vector<double>{5.0, 7.0, 10.0}), z);
  CHECK(to_host(z) == std::vector<double>{5.0 / 5.0, 7.0 / 7.0, 10.0 / 5.0});
}

TEST_CASE("matrix-free stencil equals its assembled CSR for every boundary combination") {
  for (int dim : {2, 3}) {
    for (int mask = 0; mask < 64; mask += 7) {
      StencilGrid g = StencilGrid::cube(dim == 3 ? 6 : 9, dim, Boundary::dirichlet);
      g.nx += 1;  // non-cubic
      g.hx = 1.0 / g.nx;
      for (int f = 0; f < 6; ++f)
        if (mask & (1 << f)) g.with_boundary(static_cast<Face>(f), Boundary::neumann);
      const StencilOperator<Space> S(g);
      const HostCsr A = S.to_host_csr();
      const std::vector<double> x = make_rhs(g.size(), 0.3 * mask);
      Vector<Space> y("y", static_cast<size_t>(g.size()));
      S.apply(to_view<Space>(x), y);
      const std::vector<double> yref = A.multiply(x);
      CHECK(rel_diff(to_host(y), yref) < 1e-14);
      // symmetric
      double asym = 0.0;
      for (Index i = 0; i < A.rows; ++i)
        for (int p = A.rowptr[i]; p < A.rowptr[i + 1]; ++p) {
          const int j = A.colind[p];
          const auto* b = &A.colind[A.rowptr[j]];
          const auto* e = &A.colind[A.rowptr[j + 1]];
          const auto it = std::find(b, e, static_cast<int>(i));
          REQUIRE(it != e);
          asym = std::max(asym, std::abs(A.values[p] - A.values[A.rowptr[j] + (it - b)]));
        }
      CHECK(asym == 0.0);
      Vector<Space> d("d", static_cast<size_t>(g.size()));
      S.diagonal(d);
      const auto dh = to_host(d);
      for (Index i = 0; i < A.rows; ++i)
        for (int p = A.rowptr[i]; p < A.rowptr[i + 1]; ++p)
          if (A.colind[p] == i) REQUIRE(dh[i] == A.values[p]);
    }
  }
}

TEST_CASE("all-Neumann stencil has exactly the constant null space") {
  for (int dim : {2, 3}) {
    const StencilGrid g = StencilGrid::cube(dim == 3 ? 8 : 16, dim, Boundary::neumann);
    const StencilOperator<Space> S(g);
    REQUIRE(S.has_constant_null_space());
    // A·1 = 0 exactly
    Vector<Space> one("one", static_cast<size_t>(g.size())), y("y", static_cast<size_t>(g.size()));
    Kokkos::deep_copy(one, 1.0);
    S.apply(one, y);
    double m = 0.0;
    for (double v : to_host(y)) m = std::max(m, std::abs(v));
    CHECK(m == 0.0);
    // pinning one node leaves an SPD matrix (CHOLMOD succeeds): the null space is 1-dimensional
    const HostCsr pinned = remove_row_and_column(S.to_host_csr(), 0);
    CHECK_NOTHROW(direct_solve_host(pinned, std::vector<double>(pinned.rows, 1.0), DirectMethod::cholmod));
    // and the unpinned matrix is singular
    CHECK_THROWS_AS(direct_solve_host(S.to_host_csr(), make_rhs(g.size()), DirectMethod::cholmod),
                    NumericalError);
    // one Dirichlet face or a shift removes it
    StencilGrid gd = g;
    gd.with_boundary(Face::x_hi, Boundary::dirichlet);
    CHECK_FALSE(StencilOperator<Space>(gd).has_constant_null_space());
    CHECK_NOTHROW(direct_solve_host(assemble_stencil(gd), make_rhs(g.size()), DirectMethod::cholmod));
  }
}

TEST_CASE("level-1 and fused kernels match their definitions") {
  const Index n = 1001;
  const std::vector<double> xh = make_rhs(n, 0.1), yh = make_rhs(n, 0.7);
  const auto x = to_view<Space>(xh);
  auto y = to_view<Space>(yh);
  double d = 0.0, s = 0.0;
  for (Index i = 0; i < n; ++i) {
    d += xh[i] * yh[i];
    s += xh[i];
  }
  CHECK(dot<Space>(x, y) == Approx(d).epsilon(1e-13));
  CHECK(sum<Space>(x) == Approx(s).epsilon(1e-13));
  const SumN<2> p = dot_pair<Space>(x, y);
  CHECK(p.v[0] == Approx(d).epsilon(1e-13));
  CHECK(p.v[1] == Approx(dot<Space>(x, x)).epsilon(1e-13));
  const double yy = axpby_dot_self<Space>(2.0, x, -0.5, y);
  const auto yn = to_host(y);
  double ref = 0.0;
  for (Index i = 0; i < n; ++i) {
    REQUIRE(yn[i] == Approx(2.0 * xh[i] - 0.5 * yh[i]));
    ref += yn[i] * yn[i];
  }
  CHECK(yy == Approx(ref).epsilon(1e-13));
  const double mean = project_zero_mean<Space>(y);
  CHECK(std::abs(sum<Space>(y)) < 1e-12 * n * std::abs(mean) + 1e-12);
}
