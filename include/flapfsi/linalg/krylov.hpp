// Krylov solvers on LinearOperator<Space>: preconditioned CG (SPD), BiCGStab
// (van der Vorst 1992, right-preconditioned, as used for the pressure system of
// the reference method) and restarted GMRES(m) (right-preconditioned,
// classical Gram–Schmidt with reorthogonalisation, Givens rotations).
//
// Common behaviour: x is the initial guess (warm start); convergence when the
// residual norm <= max(rtol ||b||, atol); the residual history starts with
// ||b − A x0||; the returned residual_norm is recomputed as ||b − A x||.
// Breakdowns (rho, (r̂, v) or omega ≈ 0, p·Ap <= 0 in CG) and non-finite
// values throw NumericalError instead of returning NaN. With a constant null
// space (SolverParams::null_space), b is checked for compatibility and
// projected to zero mean, preconditioned vectors and the returned x too.
#pragma once

#include "flapfsi/core/error.hpp"
#include "flapfsi/core/log.hpp"
#include "flapfsi/linalg/preconditioner.hpp"
#include "flapfsi/linalg/solver.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <utility>
#include <vector>

namespace flapfsi::linalg {

// ---- fused kernels of the solvers (free functions: lambdas never capture this) ----

/// CG: x += alpha p; r −= alpha q; returns r·r.
template <class Space>
double cg_update(double alpha, const Vector<Space>& p, const Vector<Space>& q,
                 const Vector<Space>& x, const Vector<Space>& r) {
  return reduce_sum<Space, 1>(
             "flapfsi::linalg::cg_update", x.extent(0),
             KOKKOS_LAMBDA(const int i, SumN<1>& acc) {
               x(i) += alpha * p(i);
               const double ri = r(i) - alpha * q(i);
               r(i) = ri;
               acc.v[0] += ri * ri;
             })
      .v[0];
}

/// BiCGStab: p = r + beta (p_old − omega v) (p_old may be p itself).
template <class Space>
void bicgstab_direction(const Vector<Space>& r, double beta, double omega, const Vector<Space>& v,
                        const Vector<Space>& p_old, const Vector<Space>& p) {
  Kokkos::parallel_for(
      "flapfsi::linalg::bicgstab_direction", Kokkos::RangePolicy<Space>(0, p.extent(0)),
      KOKKOS_LAMBDA(const int i) { p(i) = r(i) + beta * (p_old(i) - omega * v(i)); });
}

/// s = r − alpha v; returns s·s.
template <class Space>
double bicgstab_half_step(const Vector<Space>& r, double alpha, const Vector<Space>& v,
                          const Vector<Space>& s) {
  return reduce_sum<Space, 1>(
             "flapfsi::linalg::bicgstab_half_step", s.extent(0),
             KOKKOS_LAMBDA(const int i, SumN<1>& acc) {
               const double si = r(i) - alpha * v(i);
               s(i) = si;
               acc.v[0] += si * si;
             })
      .v[0];
}

/// x += alpha ph + omega sh; r = s − omega t; returns {r·r, r̂·r}.
template <class Space>
SumN<2> bicgstab_full_step(double alpha, const Vector<Space>& ph, double omega,
                           const Vector<Space>& sh, const Vector<Space>& s, const Vector<Space>& t,
                           const Vector<Space>& rhat, const Vector<Space>& x,
                           const Vector<Space>& r) {
  return reduce_sum<Space, 2>(
      "flapfsi::linalg::bicgstab_full_step", x.extent(0), KOKKOS_LAMBDA(const int i, SumN<2>& acc) {
        x(i) += alpha * ph(i) + omega * sh(i);
        const double ri = s(i) - omega * t(i);
        r(i) = ri;
        acc.v[0] += ri * ri;
        acc.v[1] += rhat(i) * ri;
      });
}

/// GMRES Krylov basis: one column per basis vector (contiguous columns).
template <class Space>
using Basis = Kokkos::View<double**, Kokkos::LayoutLeft, typename Space::memory_space>;

/// h[c] = V(:, c) · w for c < k in one pass over the k columns (deterministic
/// chunks, like reduce_sum).
template <class Space>
void basis_dots(const Basis<Space>& V, int k, const Vector<Space>& w, std::vector<double>& h) {
  const size_t n = w.extent(0);
  const size_t nc = std::min<size_t>(std::max<size_t>((n + 255) / 256, 1), 8192);
  Kokkos::View<double*, typename Space::memory_space> partial(
      Kokkos::view_alloc(Kokkos::WithoutInitializing, "flapfsi::linalg::gmres_partial"),
      nc * static_cast<size_t>(k));
  const int n_i = static_cast<int>(n), nc_i = static_cast<int>(nc);
  const int len = static_cast<int>((n + nc - 1) / nc);
  const bool host = host_space_v<Space>;
  Kokkos::parallel_for(
      "flapfsi::linalg::gmres_dots", Kokkos::RangePolicy<Space>(0, nc_i), KOKKOS_LAMBDA(const int c) {
        const int begin = host ? c * len : c;
        const int end = host ? (c * len + len < n_i ? c * len + len : n_i) : n_i;
        const int step = host ? 1 : nc_i;
        for (int col = 0; col < k; ++col) {
          double acc = 0.0;
          for (int i = begin; i < end; i += step) acc += V(i, col) * w(i);
          partial(c + nc_i * col) = acc;
        }
      });
  auto hp = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), partial);
  h.assign(static_cast<size_t>(k), 0.0);
  for (int col = 0; col < k; ++col)
    for (size_t c = 0; c < nc; ++c) h[col] += hp(c + nc * col);
}

/// w = keep * w − Σ_{c<k} a[c] V(:, c).
template <class Space>
void basis_update(const Basis<Space>& V, int k, const std::vector<double>& a, double keep,
                  const Vector<Space>& w) {
  Kokkos::View<double*, typename Space::memory_space> ad("flapfsi::linalg::gmres_coeffs",
                                                         static_cast<size_t>(k));
  auto ah = Kokkos::create_mirror_view(ad);
  for (int c = 0; c < k; ++c) ah(c) = a[c];
  Kokkos::deep_copy(ad, ah);
  Kokkos::parallel_for(
      "flapfsi::linalg::gmres_update", Kokkos::RangePolicy<Space>(0, w.extent(0)),
      KOKKOS_LAMBDA(const int i) {
        double s = keep * w(i);
        for (int c = 0; c < k; ++c) s -= ad(c) * V(i, c);
        w(i) = s;
      });
}

/// Base of the Krylov solvers: parameters, preconditioner, null-space handling.
template <class Space = DefaultSpace>
class KrylovSolver : public LinearSolver<Space> {
 public:
  KrylovSolver(SolverParams params, std::shared_ptr<Preconditioner<Space>> M)
      : params_(std::move(params)), M_(std::move(M)) {
    params_.validate();
    if (!M_) M_ = std::make_shared<IdentityPreconditioner<Space>>();
  }
  const SolverParams& params() const override { return params_; }
  const Preconditioner<Space>& preconditioner() const { return *M_; }

 protected:
  SolverParams& mutable_params() override { return params_; }

 public:

  /// Checks sizes, handles the null space, sets up the preconditioner; returns
  /// the (possibly projected) right-hand side to use.
  Vector<Space> prepare(const LinearOperator<Space>& A, const Vector<Space>& b,
                        const Vector<Space>& x, SolveResult& res) {
    detail::check_sizes(this->name(), A.rows(), b.extent(0), x.extent(0));
    res.solver = this->name();
    res.preconditioner = M_->name();
    project_ = params_.null_space == "constant" ||
               (params_.null_space == "auto" && A.has_constant_null_space());
    res.projected = project_;
    Vector<Space> bw = b;
    if (project_) {
      const double bn = norm2<Space>(b);
      const double s = sum<Space>(b);
      const double n = static_cast<double>(b.extent(0));
      const double fraction = bn > 0.0 ? std::abs(s) / std::sqrt(n) / bn : 0.0;
      if (fraction > params_.null_space_tol) detail::throw_incompatible_rhs(fraction, params_.null_space_tol, s / n);
      bw = Vector<Space>("flapfsi::linalg::b_projected", b.extent(0));
      Kokkos::deep_copy(bw, b);
      res.rhs_mean_removed = project_zero_mean<Space>(bw);
      project_zero_mean<Space>(x);
    }
    res.rhs_norm = norm2<Space>(bw);
    check_finite(res.rhs_norm, "||b||", 0);
    M_->setup(A);
    return bw;
  }
  double target(const SolveResult& res) const {
    return std::max(params_.rtol * res.rhs_norm, params_.atol);
  }
  /// z = M⁻¹ r (projected when the null space is handled).
  void precondition(const Vector<Space>& r, const Vector<Space>& z) const {
    M_->apply(r, z);
    if (project_ && !M_->is_identity()) project_zero_mean<Space>(z);
  }
  /// r = b − A x; returns ||r|| (the subtraction and the sum of squares in one pass: the same
  /// values as axpby then norm2).
  static double residual(const LinearOperator<Space>& A, const Vector<Space>& b,
                         const Vector<Space>& x, const Vector<Space>& r) {
    A.apply(x, r);
    return std::sqrt(axpby_dot_self<Space>(1.0, b, -1.0, r));
  }
  void record(SolveResult& res, double rnorm) const {
    if (params_.record_history) res.history.push_back(rnorm);
  }
  void check_finite(double v, const char* what, int iteration) const {
    FLAPFSI_CHECK(std::isfinite(v), NumericalError,
                  "{}: {} is not finite ({}) at iteration {}; expected finite values. Check the "
                  "matrix and right-hand side for NaN/Inf or use a more robust solver",
                  this->name(), what, v, iteration);
  }
  /// Projects x, recomputes the true residual (or, with SolverParams::true_residual off and a
  /// recursive residual given, takes that), fills the result.
  void finish(const LinearOperator<Space>& A, const Vector<Space>& b, const Vector<Space>& x,
              SolveResult& res, double recursive_residual = -1.0) const {
    if (project_) project_zero_mean<Space>(x);
    if (!params_.true_residual && recursive_residual >= 0.0) {
      res.residual_norm = recursive_residual;
    } else {
      const Vector<Space> r = work(final_residual_slot, x.extent(0));
      res.residual_norm = residual(A, b, x, r);
    }
    check_finite(res.residual_norm, "the final residual", res.iterations);
    res.relative_residual = res.rhs_norm > 0.0 ? res.residual_norm / res.rhs_norm : 0.0;
    if (!res.converged) {
      if (params_.throw_on_failure)
        detail::throw_not_converged(this->name(), res.iterations, res.residual_norm, target(res));
      log::warn("{}: not converged after {} iterations, ||r|| = {:.3e}, target {:.3e}", this->name(),
                res.iterations, res.residual_norm, target(res));
    }
  }
  /// |num| <= breakdown_tol * scale means breakdown.
  void check_breakdown(double num, double scale, const char* what, int iteration,
                       const char* advice) const {
    check_finite(num, what, iteration);
    FLAPFSI_CHECK(std::abs(num) > params_.breakdown_tol * scale, NumericalError,
                  "{} breakdown at iteration {}: {} = {:.3e}, expected |{}| > {:.1e} x {:.3e}; {}",
                  this->name(), iteration, what, num, what, params_.breakdown_tol, scale, advice);
  }

 protected:
  /// Work vector `slot` of length n, kept from one solve to the next and allocated without
  /// initialisation: every solve writes a work vector before it reads it (LinearOperator::apply
  /// and Preconditioner::apply write all of their output). Fresh zeroed vectors for every
  /// solve showed in profiles of the flow solver, whose momentum solves take one or two
  /// BiCGStab iterations (memset 2.3 % of the samples on the 411 266-node sphere).
  Vector<Space> work(std::size_t slot, std::size_t n) const {
    if (work_.size() <= slot) work_.resize(slot + 1);
    if (work_[slot].extent(0) != n)
      work_[slot] = Vector<Space>(Kokkos::view_alloc(Kokkos::WithoutInitializing, std::string("flapfsi::linalg::krylov_work")), n);
    return work_[slot];
  }
  static constexpr std::size_t final_residual_slot = 8;  ///< finish()'s; solvers use 0..7

  SolverParams params_;
  std::shared_ptr<Preconditioner<Space>> M_;
  bool project_ = false;

 private:
  mutable std::vector<Vector<Space>> work_;
};

template <class Space = DefaultSpace>
class ConjugateGradient final : public KrylovSolver<Space> {
 public:
  using Base = KrylovSolver<Space>;
  using Base::Base;
  std::string name() const override { return "cg"; }

  SolveResult solve(const LinearOperator<Space>& A, const Vector<Space>& b_in,
                    const Vector<Space>& x) override {
    SolveResult res;
    const Vector<Space> b = this->prepare(A, b_in, x, res);
    const size_t n = x.extent(0);
    const double tgt = this->target(res);
    const Vector<Space> r = this->work(0, n), p = this->work(1, n), q = this->work(2, n);
    const bool identity = this->M_->is_identity();
    const Vector<Space> z = identity ? r : this->work(3, n);
    double rnorm = this->residual(A, b, x, r);
    res.initial_residual = rnorm;
    this->record(res, rnorm);
    if (rnorm <= tgt) res.converged = true;
    if (!res.converged) {
      this->precondition(r, z);
      double rz = identity ? rnorm * rnorm : dot<Space>(r, z);
      this->check_breakdown(rz, rnorm * rnorm, "r.z", 0, "the preconditioner must be SPD for cg");
      Kokkos::deep_copy(p, z);
      for (int it = 1; it <= this->params_.max_iterations; ++it) {
        A.apply(p, q);
        const double pq = dot<Space>(p, q);
        this->check_finite(pq, "p.Ap", it);
        FLAPFSI_CHECK(pq > 0.0, NumericalError,
                      "cg breakdown at iteration {}: p.Ap = {:.3e}, expected > 0 for a symmetric "
                      "positive definite operator; use bicgstab or gmres for this matrix",
                      it, pq);
        const double alpha = rz / pq;
        rnorm = std::sqrt(cg_update<Space>(alpha, p, q, x, r));
        res.iterations = it;
        this->check_finite(rnorm, "||r||", it);
        this->record(res, rnorm);
        if (rnorm <= tgt) {
          res.converged = true;
          break;
        }
        this->precondition(r, z);
        const double rz_new = identity ? rnorm * rnorm : dot<Space>(r, z);
        this->check_breakdown(rz_new, rnorm * rnorm, "r.z", it,
                              "the preconditioner must be SPD for cg");
        axpby<Space>(1.0, z, rz_new / rz, p);
        rz = rz_new;
      }
    }
    this->finish(A, b, x, res, rnorm);
    return res;
  }
};

template <class Space = DefaultSpace>
class BiCGStab final : public KrylovSolver<Space> {
 public:
  using Base = KrylovSolver<Space>;
  using Base::Base;
  std::string name() const override { return "bicgstab"; }

  SolveResult solve(const LinearOperator<Space>& A, const Vector<Space>& b_in,
                    const Vector<Space>& x) override {
    static constexpr const char* restart_advice =
        "restart from the current x (warm start) or use gmres";
    SolveResult res;
    const Vector<Space> b = this->prepare(A, b_in, x, res);
    const size_t n = x.extent(0);
    const double tgt = this->target(res);
    const Vector<Space> r = this->work(0, n), rhat = this->work(1, n), p = this->work(2, n),
                        v = this->work(3, n), s = this->work(4, n), t = this->work(5, n);
    const bool identity = this->M_->is_identity();
    const Vector<Space> sh = identity ? s : this->work(7, n);
    // The first residual r₀ goes to r̂ (the shadow residual, r̂ = r₀) and serves as the
    // iteration-1 residual and direction (p₁ = r₀) from there: no copies. r holds rₖ from
    // the first full step on.
    double rnorm = this->residual(A, b, x, rhat);
    res.initial_residual = rnorm;
    this->record(res, rnorm);
    if (rnorm <= tgt) res.converged = true;
    const double rhat_norm = rnorm;
    double rho = rnorm * rnorm, alpha = 1.0, omega = 1.0, rho_old = 1.0;
    for (int it = 1; !res.converged && it <= this->params_.max_iterations; ++it) {
      this->check_breakdown(rho, rhat_norm * rnorm, "rho", it, restart_advice);
      const double beta = (rho / rho_old) * (alpha / omega);
      const Vector<Space> rk = it == 1 ? rhat : r;       // the current residual
      const Vector<Space> pk = it == 1 ? rhat : p;       // the current direction
      if (it > 1) bicgstab_direction<Space>(r, beta, omega, v, it == 2 ? rhat : p, p);
      const Vector<Space> ph = identity ? pk : this->work(6, n);
      if (!identity) this->precondition(pk, ph);
      A.apply(ph, v);
      const SumN<2> rv = dot_pair<Space>(v, rhat);  // {v.rhat, v.v}
      this->check_breakdown(rv.v[0], rhat_norm * std::sqrt(rv.v[1]), "(rhat, v)", it,
                            restart_advice);
      alpha = rho / rv.v[0];
      const double snorm = std::sqrt(bicgstab_half_step<Space>(rk, alpha, v, s));
      this->check_finite(snorm, "||s||", it);
      res.iterations = it;
      if (snorm <= tgt) {
        axpby<Space>(alpha, ph, 1.0, x);
        rnorm = snorm;
        this->record(res, rnorm);
        res.converged = true;
        break;
      }
      this->precondition(s, sh);
      A.apply(sh, t);
      const SumN<2> ts = dot_pair<Space>(t, s);  // {t.s, t.t}
      this->check_breakdown(ts.v[0], std::sqrt(ts.v[1]) * snorm, "omega", it, restart_advice);
      omega = ts.v[0] / ts.v[1];
      const SumN<2> rr = bicgstab_full_step<Space>(alpha, ph, omega, sh, s, t, rhat, x, r);
      rnorm = std::sqrt(rr.v[0]);
      this->check_finite(rnorm, "||r||", it);
      this->record(res, rnorm);
      rho_old = rho;
      rho = rr.v[1];
      if (rnorm <= tgt) res.converged = true;
    }
    this->finish(A, b, x, res, rnorm);
    return res;
  }
};

template <class Space = DefaultSpace>
class Gmres final : public KrylovSolver<Space> {
 public:
  using Base = KrylovSolver<Space>;
  using Base::Base;
  std::string name() const override { return "gmres"; }

  SolveResult solve(const LinearOperator<Space>& A, const Vector<Space>& b_in,
                    const Vector<Space>& x) override {
    SolveResult res;
    const Vector<Space> b = this->prepare(A, b_in, x, res);
    const size_t n = x.extent(0);
    const double tgt = this->target(res);
    const int m = this->params_.restart;
    // Flexible form (Saad 1993): the preconditioned directions z_j = M⁻¹ v_j are kept in Z, so
    // that x += Z y needs no further preconditioner application at the end of a cycle (one
    // multigrid V-cycle less per solve; the same iterates as right-preconditioned GMRES for a
    // fixed M). Both bases are kept from one solve to the next, allocated without
    // initialisation: only the columns a solve uses are touched (a fresh zeroed basis per solve
    // cost (m + 1) n writes, 536 MB at m = 30 on the 2.16·10⁶-node sphere).
    const bool identity = this->M_->is_identity();
    const Basis<Space> V = basis(basis_v_, n, static_cast<size_t>(m) + 1);
    const Basis<Space> Z = identity ? V : basis(basis_z_, n, static_cast<size_t>(m));
    auto col = [&V](int j) -> Vector<Space> { return Kokkos::subview(V, Kokkos::ALL(), j); };
    auto zcol = [&Z](int j) -> Vector<Space> { return Kokkos::subview(Z, Kokkos::ALL(), j); };
    const Vector<Space> w = this->work(0, n);
    std::vector<double> H(static_cast<size_t>((m + 1) * m), 0.0), cs(m), sn(m), g(m + 1), y(m), hc;
    auto h = [&](int i, int j) -> double& { return H[static_cast<size_t>(i + (m + 1) * j)]; };
    int total = 0;
    bool first = true;
    while (true) {
      const Vector<Space> v0 = col(0);
      const double beta = this->residual(A, b, x, v0);
      this->check_finite(beta, "||r||", total);
      if (first) {
        res.initial_residual = beta;
        this->record(res, beta);
        first = false;
      }
      if (beta <= tgt) {
        res.converged = true;
        break;
      }
      if (total >= this->params_.max_iterations) break;
      axpby<Space>(0.0, v0, 1.0 / beta, v0);
      std::fill(g.begin(), g.end(), 0.0);
      g[0] = beta;
      int k = 0;  // columns built in this cycle
      bool stop = false;
      for (int j = 0; j < m && total < this->params_.max_iterations; ++j) {
        if (!identity) this->precondition(col(j), zcol(j));
        A.apply(zcol(j), w);
        // classical Gram–Schmidt, twice ("twice is enough"): 4 passes instead of 2(j+1)
        for (int i = 0; i <= j; ++i) h(i, j) = 0.0;
        for (int pass = 0; pass < 2; ++pass) {
          basis_dots<Space>(V, j + 1, w, hc);
          basis_update<Space>(V, j + 1, hc, 1.0, w);
          for (int i = 0; i <= j; ++i) h(i, j) += hc[i];
        }
        const double hn = norm2<Space>(w);
        this->check_finite(hn, "||w||", total + 1);
        h(j + 1, j) = hn;
        for (int i = 0; i < j; ++i) {  // previous rotations
          const double a = h(i, j), c = h(i + 1, j);
          h(i, j) = cs[i] * a + sn[i] * c;
          h(i + 1, j) = -sn[i] * a + cs[i] * c;
        }
        const double a = h(j, j), c = h(j + 1, j);
        const double rden = std::hypot(a, c);
        this->check_breakdown(rden, std::abs(beta), "the Hessenberg column norm", total + 1,
                              "the Krylov space is degenerate; check the operator");
        cs[j] = a / rden;
        sn[j] = c / rden;
        h(j, j) = rden;
        h(j + 1, j) = 0.0;
        g[j + 1] = -sn[j] * g[j];
        g[j] = cs[j] * g[j];
        ++total;
        k = j + 1;
        const double est = std::abs(g[j + 1]);
        this->record(res, est);
        res.iterations = total;
        if (est <= tgt || hn <= 1e-14 * beta) {  // converged or happy breakdown
          stop = true;
          break;
        }
        axpby<Space>(1.0 / hn, w, 0.0, col(j + 1));
      }
      // y = H(0:k, 0:k)^-1 g; x += M^-1 (V y)
      for (int i = k - 1; i >= 0; --i) {
        double s = g[i];
        for (int l = i + 1; l < k; ++l) s -= h(i, l) * y[l];
        y[i] = s / h(i, i);
      }
      for (int i = 0; i < k; ++i) y[i] = -y[i];
      basis_update<Space>(Z, k, y, 1.0, x);  // x += Z y
      if (stop) {
        // Confirm with the true residual (the loop recomputes it).
        if (this->residual(A, b, x, w) <= tgt) {
          res.converged = true;
          break;
        }
      }
      if (total >= this->params_.max_iterations) break;
    }
    this->finish(A, b, x, res);
    return res;
  }

 private:
  /// `slot` with n rows and `cols` columns, reallocated (uninitialised) only when either changes.
  static Basis<Space> basis(Basis<Space>& slot, size_t n, size_t cols) {
    if (slot.extent(0) != n || slot.extent(1) != cols)
      slot = Basis<Space>(Kokkos::view_alloc(Kokkos::WithoutInitializing, std::string("flapfsi::linalg::gmres_basis")), n, cols);
    return slot;
  }
  Basis<Space> basis_v_, basis_z_;
};

}  // namespace flapfsi::linalg
