// UMFPACK / CHOLMOD behind direct_solve_host. CSR arrays of A are the CSC
// arrays of Aᵀ, so UMFPACK solves with UMFPACK_At; CHOLMOD gets them with
// stype = 1 (upper triangle used), which for a symmetric A is A itself.
#include "flapfsi/linalg/direct.hpp"

#include <cholmod.h>
#include <umfpack.h>

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <set>

namespace flapfsi::linalg {
namespace {

void check_square(const HostCsr& A, size_t nb) {
  FLAPFSI_CHECK(A.rows == A.cols && static_cast<size_t>(A.rows) == nb, DimensionError,
                "direct solve: expected a square matrix and a right-hand side of matching size, "
                "got {} x {} and {}",
                A.rows, A.cols, nb);
}

std::vector<double> umfpack(const HostCsr& A, const std::vector<double>& b) {
  return SparseLu(A).solve(b);
}

std::vector<double> cholmod(const HostCsr& A, const std::vector<double>& b) {
  const size_t n = static_cast<size_t>(A.rows);
  cholmod_common common;
  cholmod_start(&common);
  common.print = 0;
  cholmod_sparse* As = cholmod_allocate_sparse(n, n, A.values.size(), 1, 1, 1, CHOLMOD_REAL, &common);
  std::copy(A.rowptr.begin(), A.rowptr.end(), static_cast<int*>(As->p));
  std::copy(A.colind.begin(), A.colind.end(), static_cast<int*>(As->i));
  std::copy(A.values.begin(), A.values.end(), static_cast<double*>(As->x));
  cholmod_dense* bd = cholmod_allocate_dense(n, 1, n, CHOLMOD_REAL, &common);
  std::copy(b.begin(), b.end(), static_cast<double*>(bd->x));
  cholmod_factor* L = cholmod_analyze(As, &common);
  const int ok = L != nullptr && cholmod_factorize(As, L, &common) == 1;
  int status = common.status;
  // A numerically singular matrix (tiny positive pivot) passes the factorisation.
  const double rcond = ok && status == CHOLMOD_OK ? cholmod_rcond(L, &common) : 0.0;
  if (ok && status == CHOLMOD_OK && !(rcond > 1e-13)) status = CHOLMOD_NOT_POSDEF;
  std::vector<double> x;
  cholmod_dense* xd = nullptr;
  if (ok && status == CHOLMOD_OK) xd = cholmod_solve(CHOLMOD_A, L, bd, &common);
  if (xd != nullptr) {
    const double* xp = static_cast<const double*>(xd->x);
    x.assign(xp, xp + n);
  }
  cholmod_free_dense(&xd, &common);
  cholmod_free_dense(&bd, &common);
  cholmod_free_factor(&L, &common);
  cholmod_free_sparse(&As, &common);
  cholmod_finish(&common);
  FLAPFSI_CHECK(!x.empty(), NumericalError,
                "CHOLMOD failed (status {}{}); expected a symmetric positive definite matrix. Use "
                "umfpack for non-symmetric or indefinite systems, null_space = \"constant\" for "
                "the all-Neumann Laplacian",
                status, status == CHOLMOD_NOT_POSDEF ? ": not positive definite" : "");
  return x;
}

}  // namespace

SparseLu::SparseLu(const HostCsr& A) : A_(A) {
  FLAPFSI_CHECK(A.rows == A.cols && A.rows > 0, DimensionError,
                "SparseLu: expected a non-empty square matrix, got {} x {}", A.rows, A.cols);
  const int n = static_cast<int>(A_.rows);
  // Ordering: CHOLMOD's choice (AMD/COLAMD, then METIS where their fill is high) first. On the
  // meshless block of a 3-D sphere cloud (13 219 rows, 615 031 entries) the factors fall from
  // 246 MB (UMFPACK's default AMD/COLAMD) to 153 MB. The pivot sequence follows the ordering,
  // and on a few small blocks (a 56-row block of test_linalg_hybrid) it met a zero pivot where
  // the default ordering did not, so a failed factorisation is tried again with the default.
  double info[UMFPACK_INFO];
  int status = UMFPACK_OK;
  for (const double ordering : {static_cast<double>(UMFPACK_ORDERING_CHOLMOD), static_cast<double>(UMFPACK_ORDERING_AMD)}) {
    double control[UMFPACK_CONTROL];
    umfpack_di_defaults(control);
    control[UMFPACK_ORDERING] = ordering;
    void* symbolic = nullptr;
    status = umfpack_di_symbolic(n, n, A_.rowptr.data(), A_.colind.data(), A_.values.data(), &symbolic,
                                 control, nullptr);
    FLAPFSI_CHECK(status == UMFPACK_OK, NumericalError,
                  "UMFPACK symbolic analysis failed (status {}) on a {} x {} matrix with {} nonzeros",
                  status, n, n, A_.nnz());
    status = umfpack_di_numeric(A_.rowptr.data(), A_.colind.data(), A_.values.data(), symbolic,
                                &numeric_, control, info);
    umfpack_di_free_symbolic(&symbolic);
    rcond_ = info[UMFPACK_RCOND];
    if (status == UMFPACK_OK && rcond_ > 1e-13) break;
    if (numeric_ != nullptr) umfpack_di_free_numeric(&numeric_);
    numeric_ = nullptr;
  }
  FLAPFSI_CHECK(numeric_ != nullptr, NumericalError,
                "UMFPACK could not factor the {} x {} matrix (status {}, reciprocal pivot ratio "
                "{:.2e}, expected > 1e-13): it is singular or nearly so. A singular system with a "
                "constant null space needs null_space = \"constant\" (or a pinned unknown)",
                n, n, status, rcond_);
  const double unit = info[UMFPACK_SIZE_OF_UNIT] > 0.0 ? info[UMFPACK_SIZE_OF_UNIT] : 8.0;
  memory_bytes_ = static_cast<std::size_t>(info[UMFPACK_NUMERIC_SIZE] * unit) +
                  A_.values.size() * (sizeof(double) + sizeof(int)) + A_.rowptr.size() * sizeof(int);
}

SparseLu::~SparseLu() {
  if (numeric_ != nullptr) umfpack_di_free_numeric(&numeric_);
}

SparseLu::SparseLu(SparseLu&& other) noexcept
    : A_(std::move(other.A_)), numeric_(other.numeric_), rcond_(other.rcond_),
      memory_bytes_(other.memory_bytes_) {
  other.numeric_ = nullptr;
}

SparseLu& SparseLu::operator=(SparseLu&& other) noexcept {
  if (this != &other) {
    if (numeric_ != nullptr) umfpack_di_free_numeric(&numeric_);
    A_ = std::move(other.A_);
    numeric_ = other.numeric_;
    rcond_ = other.rcond_;
    memory_bytes_ = other.memory_bytes_;
    other.numeric_ = nullptr;
  }
  return *this;
}

std::vector<double> SparseLu::solve_system(int sys, const std::vector<double>& b, bool refine) const {
  FLAPFSI_CHECK(numeric_ != nullptr, InternalError, "SparseLu: solve on a moved-from factorisation");
  check_square(A_, b.size());
  std::vector<double> x(b.size(), 0.0);
  double control[UMFPACK_CONTROL];
  umfpack_di_defaults(control);
  if (!refine) control[UMFPACK_IRSTEP] = 0;
  const int status = umfpack_di_solve(sys, A_.rowptr.data(), A_.colind.data(), A_.values.data(),
                                      x.data(), b.data(), numeric_, control, nullptr);
  FLAPFSI_CHECK(status == UMFPACK_OK, NumericalError, "UMFPACK solve failed (status {})", status);
  return x;
}

// The CSR arrays are the CSC arrays of Aᵀ, so UMFPACK_At solves with A and UMFPACK_A with Aᵀ.
std::vector<double> SparseLu::solve(const std::vector<double>& b, bool refine) const {
  return solve_system(UMFPACK_At, b, refine);
}
std::vector<double> SparseLu::solve_transpose(const std::vector<double>& b, bool refine) const {
  return solve_system(UMFPACK_A, b, refine);
}

SparseLu::Factors SparseLu::factors() const {
  FLAPFSI_CHECK(numeric_ != nullptr, InternalError, "SparseLu: factors of a moved-from factorisation");
  int lnz = 0, unz = 0, n_row = 0, n_col = 0, nz_udiag = 0;
  int status = umfpack_di_get_lunz(&lnz, &unz, &n_row, &n_col, &nz_udiag, numeric_);
  FLAPFSI_CHECK(status == UMFPACK_OK && n_row == n_col, NumericalError,
                "UMFPACK could not report the factor sizes (status {})", status);
  const auto n = static_cast<std::size_t>(n_row);
  std::vector<int> lp(n + 1), lj(static_cast<std::size_t>(lnz)), up(n + 1), ui(static_cast<std::size_t>(unz));
  std::vector<double> lx(lj.size()), ux(ui.size());
  Factors f;
  f.n = n_row;
  f.row_perm.resize(n);
  f.col_perm.resize(n);
  f.row_scale.resize(n);
  int do_recip = 0;
  status = umfpack_di_get_numeric(lp.data(), lj.data(), lx.data(), up.data(), ui.data(), ux.data(),
                                  f.row_perm.data(), f.col_perm.data(), nullptr, &do_recip,
                                  f.row_scale.data(), numeric_);
  FLAPFSI_CHECK(status == UMFPACK_OK, NumericalError, "UMFPACK could not copy out its factors (status {})", status);
  if (!do_recip)
    for (double& r : f.row_scale) r = 1.0 / r;
  // UMFPACK returns L by rows and U by columns; transpose both (a counting sort keeps each
  // pivot's indices ascending, so the diagonal comes first).
  const auto transpose = [n](const std::vector<int>& ptr, const std::vector<int>& idx,
                             const std::vector<double>& val, std::vector<int>& tptr, std::vector<int>& tidx,
                             std::vector<double>& tval) {
    tptr.assign(n + 1, 0);
    for (int j : idx) ++tptr[static_cast<std::size_t>(j) + 1];
    for (std::size_t j = 0; j < n; ++j) tptr[j + 1] += tptr[j];
    tidx.resize(idx.size());
    tval.resize(idx.size());
    std::vector<int> next(tptr.begin(), tptr.end() - 1);
    for (std::size_t i = 0; i < n; ++i)
      for (int q = ptr[i]; q < ptr[i + 1]; ++q) {
        const auto d = static_cast<std::size_t>(next[static_cast<std::size_t>(idx[static_cast<std::size_t>(q)])]++);
        tidx[d] = static_cast<int>(i);
        tval[d] = val[static_cast<std::size_t>(q)];
      }
  };
  transpose(lp, lj, lx, f.l_colptr, f.l_rowind, f.l_values);
  transpose(up, ui, ux, f.u_rowptr, f.u_colind, f.u_values);
  return f;
}

namespace {

// Supernodes of one factor given pivot by pivot (U by rows or L by columns; entries of pivot i
// at indices >= i, sorted, the diagonal first). Pivot i + 1 joins the run of pivot i when
// pivot i's pattern beyond itself lies in {i + 1} and pivot i + 1's pattern, and the zeros
// this stores stay within a quarter of the run's block. Each pivot r of a run of k stores
// k − r entries for the run's own indices (the diagonal first) and then one per off index.
SupernodalLu::Blocks supernode_blocks(Index n, const std::vector<int>& ptr, const std::vector<int>& idx,
                                      const std::vector<double>& val, std::size_t& stored) {
  for (Index i = 0; i < n; ++i)
    FLAPFSI_CHECK(ptr[static_cast<std::size_t>(i)] < ptr[static_cast<std::size_t>(i) + 1] &&
                      idx[static_cast<std::size_t>(ptr[static_cast<std::size_t>(i)])] == i,
                  NumericalError, "SupernodalLu: pivot {} of the factors has no diagonal entry", i);
  SupernodalLu::Blocks b;
  b.start.push_back(0);
  const auto len = [&](int i) { return static_cast<std::size_t>(ptr[static_cast<std::size_t>(i) + 1] - ptr[static_cast<std::size_t>(i)]); };
  std::size_t actual = len(0);
  for (int i = 0; i + 1 < n; ++i) {
    const int* a = idx.data() + ptr[static_cast<std::size_t>(i)] + 1;
    const int* a_end = idx.data() + ptr[static_cast<std::size_t>(i) + 1];
    const int* c = idx.data() + ptr[static_cast<std::size_t>(i) + 1] + 1;
    const int* c_end = idx.data() + ptr[static_cast<std::size_t>(i) + 2];
    if (a != a_end && *a == i + 1) ++a;
    bool nested = true;
    for (; a != a_end; ++a, ++c) {
      while (c != c_end && *c < *a) ++c;
      if (c == c_end || *c != *a) {
        nested = false;
        break;
      }
    }
    const int s = b.start.back();
    const auto k = static_cast<std::size_t>(i + 2 - s);
    const std::size_t m = len(i + 1) - 1;  // pivot i + 1's entries beyond the run
    const std::size_t block = k * (k + 1) / 2 + k * m;
    if (nested && 4 * (block - (actual + len(i + 1))) <= block) {
      actual += len(i + 1);
      continue;
    }
    b.start.push_back(i + 1);
    actual = len(i + 1);
  }
  b.start.push_back(static_cast<int>(n));
  // The blocks.
  const std::size_t ns = b.start.size() - 1;
  std::vector<int> where(static_cast<std::size_t>(n), -1);
  b.offptr.assign(1, 0);
  b.valptr.assign(1, 0);
  for (std::size_t r = 0; r < ns; ++r) {
    const int s = b.start[r], e = b.start[r + 1];
    const auto k = static_cast<std::size_t>(e - s);
    for (int q = ptr[static_cast<std::size_t>(e) - 1] + 1; q < ptr[static_cast<std::size_t>(e)]; ++q)
      b.off.push_back(idx[static_cast<std::size_t>(q)]);
    b.offptr.push_back(static_cast<int>(b.off.size()));
    const auto m = static_cast<std::size_t>(b.offptr[r + 1] - b.offptr[r]);
    for (std::size_t q = 0; q < m; ++q) where[static_cast<std::size_t>(b.off[b.offptr[r] + q])] = static_cast<int>(q);
    std::size_t at = b.valptr.back();
    b.values.resize(at + k * (k + 1) / 2 + k * m, 0.0);
    for (int i = s; i < e; ++i) {
      const auto own = static_cast<std::size_t>(e - i);
      for (int q = ptr[static_cast<std::size_t>(i)]; q < ptr[static_cast<std::size_t>(i) + 1]; ++q) {
        const int j = idx[static_cast<std::size_t>(q)];
        const std::size_t pos = j < e ? static_cast<std::size_t>(j - i) : own + static_cast<std::size_t>(where[static_cast<std::size_t>(j)]);
        b.values[at + pos] = val[static_cast<std::size_t>(q)];
      }
      at += own + m;
    }
    for (std::size_t q = 0; q < m; ++q) where[static_cast<std::size_t>(b.off[b.offptr[r] + q])] = -1;
    b.valptr.push_back(at);
  }
  stored += b.values.size();
  return b;
}

// The split of one factor's supernodes into two independent runs and what follows them:
// [0, mid) and [mid, sep) share no dependence when no supernode before mid has an off index in
// the pivots of [mid, sep). A nested-dissection ordering (METIS, chosen through CHOLMOD's
// ordering) puts the two halves of its top level so; the split found minimises the critical
// path max(left, right) + rest, in stored entries. None (mid = sep = 0) when it saves under
// a quarter of the serial work.
SupernodalLu::Split two_way_split(const SupernodalLu::Blocks& b) {
  SupernodalLu::Split best;
  const std::size_t ns = b.start.size() - 1;
  const auto work = [&](std::size_t s) { return b.valptr[s]; };  // entries before supernode s
  const std::size_t total = work(ns);
  std::size_t best_path = total;
  std::multiset<int> seen;  // off indices of the supernodes before mid
  for (std::size_t mid = 1; mid < ns; ++mid) {
    for (int q = b.offptr[mid - 1]; q < b.offptr[mid]; ++q) seen.insert(b.off[static_cast<std::size_t>(q)]);
    const int pivot_mid = b.start[mid];
    const auto it = seen.lower_bound(pivot_mid);
    const int first_needed = it == seen.end() ? b.start[ns] : *it;
    // The last supernode boundary at or below first_needed.
    const auto sep = static_cast<std::size_t>(std::upper_bound(b.start.begin(), b.start.end(), first_needed) - b.start.begin()) - 1;
    if (sep <= mid) continue;
    const std::size_t path = std::max(work(mid), work(sep) - work(mid)) + (total - work(sep));
    if (path < best_path) {
      best_path = path;
      best.mid = mid;
      best.sep = sep;
    }
  }
  if (4 * (total - best_path) < total) best = SupernodalLu::Split{};
  return best;
}

}  // namespace

SupernodalLu::SupernodalLu(const SparseLu& lu, std::size_t min_parallel_entries) {
  SparseLu::Factors f = lu.factors();
  n_ = f.n;
  std::size_t stored = 0;
  u_ = supernode_blocks(n_, f.u_rowptr, f.u_colind, f.u_values, stored);
  l_ = supernode_blocks(n_, f.l_colptr, f.l_rowind, f.l_values, stored);
  const std::size_t actual = f.u_values.size() + f.l_values.size();
  zero_fraction_ = stored > 0 ? static_cast<double>(stored - actual) / static_cast<double>(stored) : 0.0;
  row_perm_ = std::move(f.row_perm);
  col_perm_ = std::move(f.col_perm);
  row_scale_ = std::move(f.row_scale);
  for (const Blocks* b : {&u_, &l_})
    for (std::size_t r = 0; r + 1 < b->offptr.size(); ++r)
      max_off_ = std::max(max_off_, static_cast<std::size_t>(b->offptr[r + 1] - b->offptr[r]));
  if (stored >= min_parallel_entries) {
    u_split_ = two_way_split(u_);
    l_split_ = two_way_split(l_);
  }
}

std::size_t SupernodalLu::memory_bytes() const {
  std::size_t s = 4 * (row_perm_.size() + col_perm_.size()) + 8 * row_scale_.size();
  for (const Blocks* b : {&u_, &l_})
    s += 4 * (b->start.size() + b->offptr.size() + b->off.size()) + 8 * (b->valptr.size() + b->values.size());
  return s;
}

double SupernodalLu::parallel_fraction() const {
  const auto fraction = [](const Blocks& b, const Split& sp) {
    return sp.sep == 0 ? 0.0 : static_cast<double>(b.valptr[sp.sep]) / static_cast<double>(b.valptr.back());
  };
  return 0.5 * (fraction(u_, u_split_) + fraction(l_, l_split_));
}

namespace {

// Forward solve with Uᵀ over supernodes [s0, s1) of U's row blocks: y[pivots] /= their
// triangle, then y[off] −= the block's off part times them. Off indices at or above
// `redirect` are subtracted from z[j − redirect] instead (the other thread owns them).
void forward_blocks(const SupernodalLu::Blocks& u, std::size_t s0, std::size_t s1, double* __restrict y,
                    double* __restrict t, int redirect, double* __restrict z) {
  for (std::size_t r = s0; r < s1; ++r) {
    const int s = u.start[r], e = u.start[r + 1];
    const int* off = u.off.data() + u.offptr[r];
    const auto m = static_cast<std::size_t>(u.offptr[r + 1] - u.offptr[r]);
    const double* p = u.values.data() + u.valptr[r];
    for (int i = s; i < e; ++i) {
      const auto own = static_cast<std::size_t>(e - i);
      const double yi = y[i] / p[0];
      y[i] = yi;
      double* __restrict yr = y + i;
      for (std::size_t c = 1; c < own; ++c) yr[c] -= p[c] * yi;
      const double* __restrict po = p + own;
      for (std::size_t q = 0; q < m; ++q) t[q] += po[q] * yi;
      p += own + m;
    }
    const auto mine = static_cast<std::size_t>(std::lower_bound(off, off + m, redirect) - off);
    for (std::size_t q = 0; q < mine; ++q) y[off[q]] -= t[q];
    for (std::size_t q = mine; q < m; ++q) z[off[q] - redirect] += t[q];
    for (std::size_t q = 0; q < m; ++q) t[q] = 0.0;
  }
}

// Backward solve with Lᵀ over supernodes [s0, s1) of L's column blocks, last first: each
// pivot's y −= its row of the block times y at the run's later pivots and at off (unit
// diagonal).
void backward_blocks(const SupernodalLu::Blocks& l, std::size_t s0, std::size_t s1, double* __restrict y,
                     double* __restrict t) {
  for (std::size_t r = s1; r-- > s0;) {
    const int s = l.start[r], e = l.start[r + 1];
    const int* off = l.off.data() + l.offptr[r];
    const auto m = static_cast<std::size_t>(l.offptr[r + 1] - l.offptr[r]);
    const auto k = static_cast<std::size_t>(e - s);
    for (std::size_t q = 0; q < m; ++q) t[q] = y[off[q]];
    for (std::size_t j = k; j-- > 0;) {
      // Row j of the block: k − j own entries (the unit diagonal first), then m off entries.
      const double* __restrict p = l.values.data() + l.valptr[r] + j * (k + m) - j * (j - 1) / 2;
      const std::size_t own = k - j;
      const double* __restrict yr = y + s + j;
      double acc = 0.0;
#pragma omp simd reduction(+ : acc)
      for (std::size_t c = 1; c < own; ++c) acc += p[c] * yr[c];
      const double* __restrict po = p + own;
#pragma omp simd reduction(+ : acc)
      for (std::size_t q = 0; q < m; ++q) acc += po[q] * t[q];
      y[s + static_cast<int>(j)] -= acc;
    }
  }
}

}  // namespace

// A = Cᵀ with P R C Q = L U (SparseLu::Factors), so A x = b is Uᵀ Lᵀ y = Qᵀ b with
// y = P R⁻¹ x: y[k] = b[Q[k]], a forward solve with Uᵀ (U's row blocks are Uᵀ's column
// blocks), a backward solve with Lᵀ (L's column blocks are Lᵀ's row blocks), then
// x[P[k]] = R[P[k]] y[k]. With a split, the two independent runs go to two threads: in the
// forward solve the second thread's updates of the later pivots are gathered apart and added
// after both runs; in the backward solve the later pivots are final before the runs start.
void SupernodalLu::solve(const double* b, double* x) const {
  const auto n = static_cast<std::size_t>(n_);
  std::vector<double> y(n), t(2 * max_off_, 0.0);
  for (std::size_t k = 0; k < n; ++k) y[k] = b[col_perm_[k]];
  const std::size_t ns_u = u_.start.size() - 1, ns_l = l_.start.size() - 1;
  const bool threads = (u_split_.sep > 0 || l_split_.sep > 0) && omp_get_max_threads() >= 2 && omp_in_parallel() == 0;
  if (threads && u_split_.sep > 0) {
    const int sep = u_.start[u_split_.sep];
    std::vector<double> z(n - static_cast<std::size_t>(sep), 0.0);
#pragma omp parallel num_threads(2)
    {
      if (omp_get_thread_num() == 0)
        forward_blocks(u_, 0, u_split_.mid, y.data(), t.data(), static_cast<int>(n), nullptr);
      else
        forward_blocks(u_, u_split_.mid, u_split_.sep, y.data(), t.data() + max_off_, sep, z.data());
    }
    for (std::size_t i = 0; i < z.size(); ++i) y[static_cast<std::size_t>(sep) + i] -= z[i];
    forward_blocks(u_, u_split_.sep, ns_u, y.data(), t.data(), static_cast<int>(n), nullptr);
  } else {
    forward_blocks(u_, 0, ns_u, y.data(), t.data(), static_cast<int>(n), nullptr);
  }
  if (threads && l_split_.sep > 0) {
    backward_blocks(l_, l_split_.sep, ns_l, y.data(), t.data());
#pragma omp parallel num_threads(2)
    {
      if (omp_get_thread_num() == 0)
        backward_blocks(l_, 0, l_split_.mid, y.data(), t.data());
      else
        backward_blocks(l_, l_split_.mid, l_split_.sep, y.data(), t.data() + max_off_);
    }
  } else {
    backward_blocks(l_, 0, ns_l, y.data(), t.data());
  }
  for (std::size_t k = 0; k < n; ++k) x[row_perm_[k]] = row_scale_[static_cast<std::size_t>(row_perm_[k])] * y[k];
}

std::vector<double> SupernodalLu::solve(const std::vector<double>& b) const {
  FLAPFSI_CHECK(b.size() == static_cast<std::size_t>(n_), DimensionError,
                "SupernodalLu: expected a right-hand side of {} entries, got {}", n_, b.size());
  std::vector<double> x(b.size());
  solve(b.data(), x.data());
  return x;
}

std::vector<double> direct_solve_host(const HostCsr& A, const std::vector<double>& b,
                                      DirectMethod method) {
  check_square(A, b.size());
  return method == DirectMethod::cholmod ? cholmod(A, b) : umfpack(A, b);
}

std::vector<double> direct_solve_host_singular(const HostCsr& A, const std::vector<double>& b,
                                               DirectMethod method, double null_space_tol,
                                               double* rhs_mean) {
  check_square(A, b.size());
  const double n = static_cast<double>(b.size());
  double s = 0.0, bb = 0.0;
  for (double v : b) {
    s += v;
    bb += v * v;
  }
  const double bn = std::sqrt(bb);
  const double fraction = bn > 0.0 ? std::abs(s) / std::sqrt(n) / bn : 0.0;
  if (fraction > null_space_tol) detail::throw_incompatible_rhs(fraction, null_space_tol, s / n);
  const double mean = s / n;
  if (rhs_mean) *rhs_mean = mean;
  // Pin unknown 0: drop its row and column, solve the rest with x0 = 0.
  const HostCsr B = remove_row_and_column(A, 0);
  std::vector<double> bp(b.size() - 1);
  for (size_t i = 0; i + 1 < b.size(); ++i) bp[i] = b[i + 1] - mean;
  const std::vector<double> xp = direct_solve_host(B, bp, method);
  std::vector<double> x(b.size(), 0.0);
  for (size_t i = 0; i < xp.size(); ++i) x[i + 1] = xp[i];
  double xs = 0.0;
  for (double v : x) xs += v;
  for (double& v : x) v -= xs / n;
  return x;
}

}  // namespace flapfsi::linalg
