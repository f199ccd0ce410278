// The SuiteSparse imported targets from cmake/FindSuiteSparse.cmake link and
// solve: UMFPACK, CHOLMOD and KLU against Eigen's dense LU on a small SPD
// system (the 1D Poisson matrix plus a diagonal shift).
#include "catch.hpp"

#include "flapfsi/core/types.hpp"

#include <Eigen/LU>

#include <cholmod.h>
#include <klu.h>
#include <umfpack.h>

#include <vector>

using flapfsi::MatX;
using flapfsi::VecX;

namespace {
constexpr int n = 6;

struct Csc {
  std::vector<int> colptr, rowind;
  std::vector<double> values;
};

MatX dense_matrix() {
  MatX A = MatX::Zero(n, n);
  for (int i = 0; i < n; ++i) {
    A(i, i) = 2.5;
    if (i > 0) A(i, i - 1) = -1.0;
    if (i + 1 < n) A(i, i + 1) = -1.0;
  }
  return A;
}

Csc to_csc(const MatX& A) {
  Csc c;
  c.colptr.push_back(0);
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      if (A(i, j) != 0.0) {
        c.rowind.push_back(i);
        c.values.push_back(A(i, j));
      }
    }
    c.colptr.push_back(static_cast<int>(c.rowind.size()));
  }
  return c;
}

VecX rhs() {
  VecX b(n);
  for (int i = 0; i < n; ++i) b(i) = 1.0 + 0.5 * i;
  return b;
}
}  // namespace

TEST_CASE("UMFPACK, CHOLMOD and KLU agree with a dense LU solve") {
  const MatX A = dense_matrix();
  const VecX b = rhs();
  const VecX x_ref = A.partialPivLu().solve(b);
  Csc c = to_csc(A);

  SECTION("UMFPACK") {
    void *symbolic = nullptr, *numeric = nullptr;
    REQUIRE(umfpack_di_symbolic(n, n, c.colptr.data(), c.rowind.data(), c.values.data(), &symbolic,
                                nullptr, nullptr) == UMFPACK_OK);
    REQUIRE(umfpack_di_numeric(c.colptr.data(), c.rowind.data(), c.values.data(), symbolic,
                               &numeric, nullptr, nullptr) == UMFPACK_OK);
    VecX x(n);
    REQUIRE(umfpack_di_solve(UMFPACK_A, c.colptr.data(), c.rowind.data(), c.values.data(),
                             x.data(), b.data(), numeric, nullptr, nullptr) == UMFPACK_OK);
    umfpack_di_free_symbolic(&symbolic);
    umfpack_di_free_numeric(&numeric);
    REQUIRE((x - x_ref).norm() / x_ref.norm() < 1e-13);
  }

  SECTION("KLU") {
    klu_common common;
    klu_defaults(&common);
    klu_symbolic* symbolic = klu_analyze(n, c.colptr.data(), c.rowind.data(), &common);
    REQUIRE(symbolic != nullptr);
    klu_numeric* numeric =
        klu_factor(c.colptr.data(), c.rowind.data(), c.values.data(), symbolic, &common);
    REQUIRE(numeric != nullptr);
    VecX x = b;
    REQUIRE(klu_solve(symbolic, numeric, n, 1, x.data(), &common) == 1);
    klu_free_numeric(&numeric, &common);
    klu_free_symbolic(&symbolic, &common);
    REQUIRE((x - x_ref).norm() / x_ref.norm() < 1e-13);
  }

  SECTION("CHOLMOD") {
    cholmod_common common;
    cholmod_start(&common);
    cholmod_sparse* As = cholmod_allocate_sparse(n, n, c.values.size(), /*sorted=*/1, /*packed=*/1,
                                                 /*stype: symmetric, upper part=*/1, CHOLMOD_REAL,
                                                 &common);
    REQUIRE(As != nullptr);
    std::copy(c.colptr.begin(), c.colptr.end(), static_cast<int*>(As->p));
    std::copy(c.rowind.begin(), c.rowind.end(), static_cast<int*>(As->i));
    std::copy(c.values.begin(), c.values.end(), static_cast<double*>(As->x));
    cholmod_dense* bd = cholmod_allocate_dense(n, 1, n, CHOLMOD_REAL, &common);
    std::copy(b.data(), b.data() + n, static_cast<double*>(bd->x));
    cholmod_factor* L = cholmod_analyze(As, &common);
    REQUIRE(cholmod_factorize(As, L, &common) == 1);
    REQUIRE(common.status == CHOLMOD_OK);
    cholmod_dense* xd = cholmod_solve(CHOLMOD_A, L, bd, &common);
    REQUIRE(xd != nullptr);
    const VecX x = Eigen::Map<const VecX>(static_cast<double*>(xd->x), n);
    cholmod_free_dense(&xd, &common);
    cholmod_free_dense(&bd, &common);
    cholmod_free_factor(&L, &common);
    cholmod_free_sparse(&As, &common);
    cholmod_finish(&common);
    REQUIRE((x - x_ref).norm() / x_ref.norm() < 1e-13);
  }
}
