// The implicit momentum step's operator (flow::MomentumOperator): lattice runs applied from the
// advecting velocity without stored entries, the other rows stored. Checked against the same
// matrix assembled independently from the entry formula (product, diagonal, assembly), its
// row-by-row device path against the host's run-by-run one, a BiCGStab/Jacobi solve against
// UMFPACK on the assembled matrix, and its bad-input errors.
#include "catch.hpp"
#include "flow_test_util.hpp"

#include "flapfsi/flow/momentum_operator.hpp"
#include "flapfsi/linalg/direct.hpp"
#include "flapfsi/linalg/factory.hpp"

#include <cmath>
#include <random>

using namespace flapfsi;
using namespace flapfsi::flow;
using flapfsi_test::contains;
using Space = linalg::DefaultSpace;

namespace {

// A dim-dimensional lattice n0 × n1 (× n2): the lines of interior rows are runs (each split in
// two, of two pattern classes with their own random weights); the face rows are stored rows of
// random entries (diagonal first, dominant). a: random advecting velocity.
struct Case {
  MomentumRows rows;
  std::vector<double> a;
};

Case make_case(int dim, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const int n0 = 7, n1 = 6, n2 = dim == 3 ? 5 : 1;
  const int m = 2 * dim + 1;
  Case c;
  MomentumRows& R = c.rows;
  R.dim = dim;
  R.n = n0 * n1 * n2;
  R.nu = 0.01;
  R.dt = 0.05;
  std::vector<int> off = {0, -1, 1, -n0, n0};
  if (dim == 3) {
    off.push_back(-n0 * n1);
    off.push_back(n0 * n1);
  }
  for (int cls = 0; cls < 2; ++cls) {
    R.offsets.insert(R.offsets.end(), off.begin(), off.end());
    for (int k = 0; k < (1 + dim) * m; ++k) R.weights.push_back(unit(rng));  // (diagonally dominant rows)
  }
  R.csr.cols = R.n;
  R.csr.rowptr.assign(1, 0);
  auto interior = [&](int j, int k) { return j > 0 && j < n1 - 1 && (dim == 2 || (k > 0 && k < n2 - 1)); };
  for (int k = 0; k < n2; ++k)
    for (int j = 0; j < n1; ++j) {
      const Index line = static_cast<Index>(n0) * (j + static_cast<Index>(n1) * k);
      auto stored = [&](Index i) {
        R.csr_row.push_back(static_cast<int>(i));
        R.csr.colind.push_back(static_cast<int>(i));
        R.csr.values.push_back(8.0 + unit(rng));
        for (int e = 0; e < 3; ++e) {
          R.csr.colind.push_back(static_cast<int>((i + 1 + 5 * e) % R.n));
          R.csr.values.push_back(unit(rng));
        }
        R.csr.rowptr.push_back(static_cast<int>(R.csr.colind.size()));
      };
      if (!interior(j, k)) {
        for (int i = 0; i < n0; ++i) stored(line + i);
        continue;
      }
      stored(line);
      R.runs.push_back({line + 1, line + 3, 0});
      R.runs.push_back({line + 3, line + n0 - 1, (j + k) % 2});
      stored(line + n0 - 1);
    }
  R.csr.rows = static_cast<Index>(R.csr_row.size());
  c.a.resize(static_cast<std::size_t>(dim * R.n));
  for (double& v : c.a) v = unit(rng) * 2.0;
  return c;
}

// The same matrix ⊗ I_dim from the entry formula, assembled row by row.
linalg::HostCsr assembled(const Case& c) {
  const MomentumRows& R = c.rows;
  const int K = R.dim, m = 2 * K + 1;
  std::vector<std::vector<std::pair<int, double>>> row(static_cast<std::size_t>(R.n));
  for (const MomentumRows::Run& r : R.runs)
    for (Index i = r.begin; i < r.end; ++i) {
      const double* w = R.weights.data() + static_cast<std::size_t>(r.cls * (1 + K) * m);
      for (int j = 0; j < m; ++j) {
        double s = R.nu * w[j];
        for (int d = 0; d < K; ++d) s -= c.a[static_cast<std::size_t>(K * i + d)] * w[(1 + d) * m + j];
        row[static_cast<std::size_t>(i)].push_back(
            {static_cast<int>(i) + R.offsets[static_cast<std::size_t>(r.cls * m + j)], (j == 0 ? 1.0 : 0.0) - 0.5 * R.dt * s});
      }
    }
  for (std::size_t k = 0; k < R.csr_row.size(); ++k)
    for (int p = R.csr.rowptr[k]; p < R.csr.rowptr[k + 1]; ++p)
      row[static_cast<std::size_t>(R.csr_row[k])].push_back(
          {R.csr.colind[static_cast<std::size_t>(p)], R.csr.values[static_cast<std::size_t>(p)]});
  linalg::HostCsr A;
  A.rows = A.cols = K * R.n;
  A.rowptr.push_back(0);
  for (Index i = 0; i < R.n; ++i)
    for (int comp = 0; comp < K; ++comp) {
      for (const auto& [col, v] : row[static_cast<std::size_t>(i)]) {
        A.colind.push_back(K * col + comp);
        A.values.push_back(v);
      }
      A.rowptr.push_back(static_cast<int>(A.colind.size()));
    }
  return A;
}

MomentumOperator<Space> make_operator(const Case& c) {
  MomentumOperator<Space> op(c.rows);
  op.refill([&](double* a, double* values) {
    std::copy(c.a.begin(), c.a.end(), a);
    std::copy(c.rows.csr.values.begin(), c.rows.csr.values.end(), values);
  });
  return op;
}

std::vector<double> to_host(const linalg::Vector<Space>& v) {
  auto h = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), v);
  return std::vector<double>(h.data(), h.data() + h.extent(0));
}

linalg::Vector<Space> to_space(const std::vector<double>& v) {
  return linalg::copy_to_space<double, Space::memory_space>("v", v);
}

}  // namespace

TEST_CASE("momentum operator: runs applied from the velocity equal the assembled matrix") {
  for (int dim : {2, 3}) {
    CAPTURE(dim);
    const Case c = make_case(dim, 7u + static_cast<unsigned>(dim));
    const MomentumOperator<Space> op = make_operator(c);
    const linalg::HostCsr A = assembled(c);
    REQUIRE(op.rows() == A.rows);
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> unit(-1.0, 1.0);
    std::vector<double> x(static_cast<std::size_t>(A.rows));
    for (double& v : x) v = unit(rng);
    const std::vector<double> y_ref = A.multiply(x);
    const linalg::Vector<Space> xv = to_space(x);
    linalg::Vector<Space> y("y", x.size()), y_rows("y_rows", x.size());
    op.apply(xv, y);
    op.apply_by_rows(xv, y_rows);
    const std::vector<double> yh = to_host(y), yr = to_host(y_rows);
    double err = 0.0, scale = 0.0, rows_diff = 0.0;
    for (std::size_t k = 0; k < x.size(); ++k) {
      err = std::max(err, std::abs(yh[k] - y_ref[k]));
      scale = std::max(scale, std::abs(y_ref[k]));
      rows_diff = std::max(rows_diff, std::abs(yh[k] - yr[k]));
    }
    // the same entries summed in the same order: equal to rounding of the entries' formula
    CHECK(err <= 1e-14 * scale);
    CHECK(rows_diff == 0.0);  // run by run and row by row: the same arithmetic
    // assembly and diagonal
    const linalg::HostCsr B = op.to_host_csr();
    REQUIRE(B.rowptr == A.rowptr);
    REQUIRE(B.colind == A.colind);
    double assembly_err = 0.0;
    for (std::size_t k = 0; k < A.values.size(); ++k) assembly_err = std::max(assembly_err, std::abs(B.values[k] - A.values[k]));
    CHECK(assembly_err <= 1e-14 * 40.0);
    linalg::Vector<Space> d("d", x.size()), dinv("dinv", x.size());
    op.diagonal(d);
    CHECK(op.inverse_diagonal(dinv) == 0);
    const std::vector<double> dh = to_host(d), dih = to_host(dinv);
    double diag_err = 0.0;
    for (Index r = 0; r < A.rows; ++r) {
      double ref = 0.0;
      for (int p = A.rowptr[static_cast<std::size_t>(r)]; p < A.rowptr[static_cast<std::size_t>(r) + 1]; ++p)
        if (A.colind[static_cast<std::size_t>(p)] == r) ref += A.values[static_cast<std::size_t>(p)];
      diag_err = std::max(diag_err, std::abs(dh[static_cast<std::size_t>(r)] - ref) + std::abs(dih[static_cast<std::size_t>(r)] * ref - 1.0));
    }
    CHECK(diag_err <= 1e-13);
    // a refill gives a new values id (Jacobi's set-up is redone) and new products
    MomentumOperator<Space> op2 = make_operator(c);
    const auto id = op2.values_id();
    op2.refill([&](double* a, double* values) {
      for (std::size_t k = 0; k < c.a.size(); ++k) a[k] = 2.0 * c.a[k];
      std::copy(c.rows.csr.values.begin(), c.rows.csr.values.end(), values);
      values[c.rows.csr.rowptr[1]] = 0.0;  // stored row 1's diagonal
    });
    CHECK(op2.values_id() != id);
    CHECK(op2.inverse_diagonal(dinv) == dim);
  }
}

TEST_CASE("momentum operator: BiCGStab with Jacobi agrees with UMFPACK on the assembled matrix") {
  const Case c = make_case(3, 11u);
  const MomentumOperator<Space> op = make_operator(c);
  const linalg::HostCsr A = op.to_host_csr();
  std::vector<double> b(static_cast<std::size_t>(A.rows));
  for (std::size_t k = 0; k < b.size(); ++k) b[k] = std::sin(0.37 * static_cast<double>(k));
  std::vector<linalg::Triplet> t;  // (UMFPACK takes sorted rows without repeats)
  for (Index r = 0; r < A.rows; ++r)
    for (int p = A.rowptr[static_cast<std::size_t>(r)]; p < A.rowptr[static_cast<std::size_t>(r) + 1]; ++p)
      t.push_back({r, A.colind[static_cast<std::size_t>(p)], A.values[static_cast<std::size_t>(p)]});
  const std::vector<double> x_ref = linalg::SparseLu(linalg::csr_from_triplets(A.rows, A.rows, t)).solve(b);
  auto solver = linalg::make_solver<Space>(
      linalg::SolverParams{}.with_type("bicgstab").with_preconditioner("jacobi").with_rtol(1e-12).with_max_iterations(500));
  const linalg::Vector<Space> bv = to_space(b);
  linalg::Vector<Space> xv("x", b.size());
  const linalg::SolveResult r = solver->solve(op, bv, xv);
  REQUIRE(r.converged);
  const std::vector<double> x = to_host(xv);
  double err = 0.0, scale = 0.0;
  for (std::size_t k = 0; k < x.size(); ++k) {
    err = std::max(err, std::abs(x[k] - x_ref[k]));
    scale = std::max(scale, std::abs(x_ref[k]));
  }
  CHECK(err <= 1e-9 * scale);
}

TEST_CASE("momentum operator: inconsistent rows get a clear error") {
  const Case c = make_case(3, 5u);
  // the operator built from c's rows changed by `edit` throws a DimensionError saying `what`
  auto refused = [&](const auto& edit, const std::string& what) {
    MomentumRows R = c.rows;
    edit(R);
    try {
      MomentumOperator<Space> op(R);
      FAIL("expected DimensionError");
    } catch (const DimensionError& e) {
      CHECK_THAT(std::string(e.what()), contains(what));
    }
  };
  // a run's rows in neither a run nor a stored row
  refused([](MomentumRows& R) { R.runs.pop_back(); }, "lies in 0 of the runs and stored rows");
  // stored row 0 no longer starts with its diagonal
  refused([](MomentumRows& R) { std::swap(R.csr.colind[0], R.csr.colind[1]); }, "must start with its diagonal entry");
  refused([](MomentumRows& R) { R.weights.pop_back(); }, "weights per pattern class");
}
