// SVD-GFD least-squares weights (paper §2.3, eq. 5-6) with an optional Cholesky fast path.
#include "flapfsi/gfd/least_squares.hpp"

#include "fit_internal.hpp"

#include "flapfsi/core/error.hpp"
#include "flapfsi/gfd/stencil.hpp"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <limits>

namespace flapfsi::gfd {

void FitOptions::validate() const {
  FLAPFSI_CHECK(dim == 2 || dim == 3, ConfigError, "FitOptions.dim must be 2 or 3, got {}", dim);
  FLAPFSI_CHECK(order == TaylorOrder::second || order == TaylorOrder::third, ConfigError,
                "FitOptions.order must be TaylorOrder::second or ::third, got {}",
                static_cast<int>(order));
  FLAPFSI_CHECK(std::isfinite(gaussian_shape) && gaussian_shape >= 0.0, ConfigError,
                "FitOptions.gaussian_shape must be finite and >= 0, got {}", gaussian_shape);
  FLAPFSI_CHECK(singular_value_cutoff >= 0.0 && singular_value_cutoff < 1.0, ConfigError,
                "FitOptions.singular_value_cutoff must lie in [0, 1), got {}",
                singular_value_cutoff);
  FLAPFSI_CHECK(max_condition >= 1.0, ConfigError,
                "FitOptions.max_condition must be >= 1 (a condition number), got {}",
                max_condition);
  FLAPFSI_CHECK(fast_path_max_condition >= 1.0, ConfigError,
                "FitOptions.fast_path_max_condition must be >= 1, got {}",
                fast_path_max_condition);
  FLAPFSI_CHECK(duplicate_tolerance >= 0.0 && duplicate_tolerance < 1.0, ConfigError,
                "FitOptions.duplicate_tolerance must lie in [0, 1) (relative to the support "
                "radius), got {}",
                duplicate_tolerance);
}

namespace detail {
namespace {

const TaylorBasis& basis_for(int dim, TaylorOrder order) {
  static const TaylorBasis b22(2, TaylorOrder::second), b23(2, TaylorOrder::third),
      b32(3, TaylorOrder::second), b33(3, TaylorOrder::third);
  if (dim == 2) return order == TaylorOrder::second ? b22 : b23;
  return order == TaylorOrder::second ? b32 : b33;
}

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr Index kMaxFastTerms = 20;  // 19 terms + the constant of a point fit

}  // namespace

bool fit(const Vec3& x0, const Vec3* s, Index n, const FitOptions& o, bool point_fit,
         LocalWeights& out, FitWorkspace& ws, FitDiagnostic& diag) {
  const TaylorBasis& basis = basis_for(o.dim, o.order);
  const int dim = o.dim;
  const int off = point_fit ? 1 : 0;           // column of the constant, if any
  const Index K = basis.terms() + off;         // unknowns
  diag = FitDiagnostic{};
  diag.unknowns = K;
  diag.supports = n;
  const auto fail = [&](FitStatus st) {
    diag.status = st;
    return false;
  };
  if (n < K) return fail(FitStatus::too_few);
  const auto planar = [dim](const Vec3& v) { return dim == 2 ? Vec3(v.x(), v.y(), 0.0) : v; };

  // Support radius and input checks.
  const Vec3 c = planar(x0);
  if (!c.allFinite()) return fail(FitStatus::non_finite);
  double R = 0.0;
  for (Index i = 0; i < n; ++i) {
    const Vec3 d = planar(s[i]) - c;
    if (!d.allFinite()) {
      diag.first = i;
      return fail(FitStatus::non_finite);
    }
    R = std::max(R, d.norm());
  }
  // Duplicates: two coinciding supports have distances to the centre within tol of each
  // other (triangle inequality), so only neighbours in distance order need comparing.
  const double tol = o.duplicate_tolerance * R;
  ws.order.resize(static_cast<std::size_t>(n));
  ws.dist.resize(static_cast<std::size_t>(n));
  for (Index i = 0; i < n; ++i) {
    ws.order[static_cast<std::size_t>(i)] = i;
    ws.dist[static_cast<std::size_t>(i)] = (planar(s[i]) - c).norm();
    if (!point_fit && ws.dist[static_cast<std::size_t>(i)] <= tol) {
      diag.first = i;
      return fail(FitStatus::duplicate);
    }
  }
  std::sort(ws.order.begin(), ws.order.end(), [&](Index a, Index b) {
    return ws.dist[static_cast<std::size_t>(a)] < ws.dist[static_cast<std::size_t>(b)];
  });
  for (std::size_t a = 0; a < ws.order.size(); ++a) {
    const Index i = ws.order[a];
    for (std::size_t b = a + 1; b < ws.order.size(); ++b) {
      const Index j = ws.order[b];
      if (ws.dist[static_cast<std::size_t>(j)] - ws.dist[static_cast<std::size_t>(i)] > tol) break;
      if ((planar(s[i]) - planar(s[j])).norm() <= tol) {
        diag.first = std::min(i, j);
        diag.second = std::max(i, j);
        return fail(FitStatus::duplicate);
      }
    }
  }
  if (!(R > 0.0)) {  // every support on the centre (point fits) or no spread at all
    diag.flatness = 0.0;
    return fail(FitStatus::degenerate_geometry);
  }

  // Rows: omega_i * basis(xi_i); moments of xi for the flatness check; on the fast path also
  // the lower half of the Gram matrix G = A^T A of the unscaled rows.
  const bool fast = o.method != FitMethod::jacobi_svd && K <= kMaxFastTerms;
  double G[kMaxFastTerms][kMaxFastTerms];
  if (fast) {
    for (Index t = 0; t < K; ++t)
      for (Index u = 0; u <= t; ++u) G[t][u] = 0.0;
  }
  ws.A.resize(n, K);
  ws.omega.resize(n);
  ws.row.resize(static_cast<std::size_t>(K));
  Mat3 M = Mat3::Zero();
  const double invR = 1.0 / R;
  double* row = ws.row.data();
  for (Index i = 0; i < n; ++i) {
    const Vec3 xi = (planar(s[i]) - c) * invR;
    M.noalias() += xi * xi.transpose();
    const double rho2 = xi.squaredNorm();
    const double w = o.weighting == Weighting::gaussian ? std::exp(-o.gaussian_shape * rho2) : 1.0;
    ws.omega[i] = w;
    if (point_fit) row[0] = 1.0;
    basis.evaluate(xi, row + off);
    for (Index t = 0; t < K; ++t) {
      row[t] *= w;
      ws.A(i, t) = row[t];
    }
    if (fast) {
      for (Index t = 0; t < K; ++t) {
        const double rt = row[t];
        for (Index u = 0; u <= t; ++u) G[t][u] += rt * row[u];
      }
    }
  }
  {
    // Smallest principal second moment of the supports about x0 relative to the largest:
    // zero when they lie on a line (2-D) or plane (3-D) through x0.
    Eigen::SelfAdjointEigenSolver<Mat3> es;
    if (dim == 2) {
      Eigen::SelfAdjointEigenSolver<Mat2> es2;
      es2.computeDirect(M.topLeftCorner<2, 2>());
      const Vec2 ev = es2.eigenvalues();
      diag.flatness = std::sqrt(std::max(0.0, ev[0]) / std::max(ev[1], 1e-300));
      const Vec2 nv = es2.eigenvectors().col(0);
      diag.normal = Vec3(nv.x(), nv.y(), 0.0);
    } else {
      es.computeDirect(M);
      const Vec3 ev = es.eigenvalues();
      diag.flatness = std::sqrt(std::max(0.0, ev[0]) / std::max(ev[2], 1e-300));
      diag.normal = es.eigenvectors().col(0);
    }
    // A point fit with every support on one plane through x is just as undetermined.
    if (diag.flatness < 1e-7) return fail(FitStatus::degenerate_geometry);
  }

  // Column equilibration: unit 2-norm columns (applied to G here, to A on the SVD path).
  ws.colscale.resize(K);
  for (Index t = 0; t < K; ++t) {
    const double nrm = fast ? std::sqrt(G[t][t]) : ws.A.col(t).norm();
    if (!(nrm > 0.0)) {
      diag.condition = kInf;
      return fail(FitStatus::ill_conditioned);
    }
    ws.colscale[t] = 1.0 / nrm;
  }
  if (fast) {
    for (Index t = 0; t < K; ++t)
      for (Index u = 0; u <= t; ++u) G[t][u] *= ws.colscale[t] * ws.colscale[u];
  }

  // The unknowns the operators need: [constant,] x, y, [z], xx, yy, [zz].
  const int nt = off + 2 * dim;
  int terms[7];
  int k = 0;
  if (point_fit) terms[k++] = 0;
  for (int d = 0; d < dim; ++d) {
    int e[3] = {0, 0, 0};
    e[d] = 1;
    terms[k++] = off + basis.term_index(e[0], e[1], e[2]);
  }
  for (int d = 0; d < dim; ++d) {
    int e[3] = {0, 0, 0};
    e[d] = 2;
    terms[k++] = off + basis.term_index(e[0], e[1], e[2]);
  }

  // ws.C (n x nt): column tau = row terms[tau] of the pseudo-inverse of the scaled A.
  bool solved = false;
  if (fast) {
    // Normal equations G = A^T A (unit diagonal after equilibration), Cholesky G = L L^T and
    // the explicit inverse, on the stack: these are at most 20 x 20.
    double L[kMaxFastTerms][kMaxFastTerms];
    double Li[kMaxFastTerms][kMaxFastTerms];
    bool spd = true;
    for (Index j = 0; j < K && spd; ++j) {
      double d = G[j][j];
      for (Index q = 0; q < j; ++q) d -= L[j][q] * L[j][q];
      if (!(d > 1e-15 * G[j][j])) {
        spd = false;
        break;
      }
      L[j][j] = std::sqrt(d);
      const double inv = 1.0 / L[j][j];
      for (Index i = j + 1; i < K; ++i) {
        double v = G[i][j];
        for (Index q = 0; q < j; ++q) v -= L[i][q] * L[j][q];
        L[i][j] = v * inv;
      }
    }
    double cond_est = kInf;
    if (spd) {
      // L^{-1} (lower), then G^{-1} = L^{-T} L^{-1} (lower half; symmetric).
      for (Index j = 0; j < K; ++j) {
        Li[j][j] = 1.0 / L[j][j];
        for (Index i = j + 1; i < K; ++i) {
          double v = 0.0;
          for (Index q = j; q < i; ++q) v += L[i][q] * Li[q][j];
          Li[i][j] = -v / L[i][i];
        }
      }
      double g2 = 0.0, gi2 = 0.0;
      for (Index t = 0; t < K; ++t) {
        for (Index u = 0; u <= t; ++u) {
          double v = 0.0;
          for (Index q = t; q < K; ++q) v += Li[q][t] * Li[q][u];
          const double m = t == u ? 1.0 : 2.0;
          g2 += m * G[t][u] * G[t][u];
          gi2 += m * v * v;
          G[u][t] = v;  // upper half and diagonal of G now hold G^{-1}
        }
      }
      // ||G||_F ||G^-1||_F bounds cond_2(G) from above (by at most a factor K), so its square
      // root bounds cond_2(A) from above by at most sqrt(K).
      cond_est = std::sqrt(std::sqrt(g2) * std::sqrt(gi2));
    }
    if (o.method == FitMethod::normal_equations) {
      diag.condition = cond_est;
      if (!spd) return fail(FitStatus::cholesky_failed);
      if (!(cond_est <= o.max_condition)) return fail(FitStatus::ill_conditioned);
    }
    if (spd && (o.method == FitMethod::normal_equations ||
                cond_est <= std::min(o.fast_path_max_condition, o.max_condition))) {
      // Column tau of C = A_scaled G^{-1} e_terms[tau] (the pseudo-inverse row of that term)
      // = A_raw (D G^{-1} e_terms[tau]) with D the column scaling.
      ws.C.setZero(n, nt);
      for (int tau = 0; tau < nt; ++tau) {
        const Index t = terms[tau];
        double* ct = ws.C.col(tau).data();
        for (Index u = 0; u < K; ++u) {
          const double y = (u <= t ? G[u][t] : G[t][u]) * ws.colscale[u];
          const double* au = ws.A.col(u).data();
          for (Index i = 0; i < n; ++i) ct[i] += y * au[i];
        }
      }
      out.condition = cond_est;
      out.rank = static_cast<int>(K);
      out.method = FitMethod::normal_equations;
      solved = true;
    }
  }
  if (!solved) {
    for (Index t = 0; t < K; ++t) ws.A.col(t) *= ws.colscale[t];
    ws.svd.compute(ws.A, Eigen::ComputeThinU | Eigen::ComputeThinV);
    const VecX& sv = ws.svd.singularValues();
    const double smax = sv[0];
    const double smin = sv[K - 1];
    const double cond = smin > 0.0 ? smax / smin : kInf;
    diag.condition = cond;
    if (!(cond <= o.max_condition)) return fail(FitStatus::ill_conditioned);
    Index rank = 0;
    while (rank < K && sv[rank] > o.singular_value_cutoff * smax) ++rank;
    const MatX& U = ws.svd.matrixU();
    const MatX& V = ws.svd.matrixV();
    ws.C.resize(n, nt);
    for (int tau = 0; tau < nt; ++tau) {
      const VecX coeff =
          V.row(terms[tau]).head(rank).transpose().cwiseQuotient(sv.head(rank));
      ws.C.col(tau).noalias() = U.leftCols(rank) * coeff;
    }
    out.condition = cond;
    out.rank = static_cast<int>(rank);
    out.method = FitMethod::jacobi_svd;
  }

  // Operator weights: undo the column scaling, apply the row weights and R^{|e|}.
  const int nops = off + dim + 1;
  out.weights.resize(nops, n);
  out.support_radius = R;
  const double invR2 = invR * invR;
  for (Index i = 0; i < n; ++i) {
    const double w = ws.omega[i];
    int r = 0;
    if (point_fit) out.weights(r++, i) = ws.colscale[terms[0]] * ws.C(i, 0) * w;
    for (int d = 0; d < dim; ++d) {
      out.weights(r++, i) = ws.colscale[terms[off + d]] * ws.C(i, off + d) * w * invR;
    }
    double lap = 0.0;
    for (int d = 0; d < dim; ++d) {
      lap += ws.colscale[terms[off + dim + d]] * ws.C(i, off + dim + d);
    }
    out.weights(r, i) = lap * w * invR2;
  }
  if (point_fit) {
    out.centre.resize(0);
  } else {
    out.centre = -out.weights.rowwise().sum();
  }
  if (!out.weights.allFinite() || !out.centre.allFinite()) {
    diag.condition = kInf;
    return fail(FitStatus::ill_conditioned);
  }
  return true;
}

std::string describe(const FitDiagnostic& d, const FitOptions& o) {
  switch (d.status) {
    case FitStatus::ok: return "no error";
    case FitStatus::too_few:
      return fmt::format(
          "too few supports: the {}-D {}-order Taylor fit has {} unknowns and needs at least "
          "that many supporting nodes (more, about 1.6x, for a well-conditioned fit), got {}",
          o.dim, o.order == TaylorOrder::third ? "third" : "second", d.unknowns, d.supports);
    case FitStatus::non_finite:
      return d.first >= 0
                 ? fmt::format("{} {} has a non-finite coordinate (NaN or inf)",
                               d.ids_are_nodes ? "node" : "support", d.first)
                 : std::string("the centre has a non-finite coordinate (NaN or inf)");
    case FitStatus::duplicate:
      return d.second >= 0
                 ? fmt::format("duplicate nodes: {} {} and {} coincide (closer than "
                               "duplicate_tolerance {} of the support radius); remove one",
                               d.ids_are_nodes ? "nodes" : "supports", d.first, d.second,
                               o.duplicate_tolerance)
                 : fmt::format("duplicate nodes: {} {} coincides with the centre (closer "
                               "than duplicate_tolerance {} of the support radius); do not "
                               "pass the centre as its own support, remove duplicates",
                               d.ids_are_nodes ? "node" : "support", d.first,
                               o.duplicate_tolerance);
    case FitStatus::degenerate_geometry:
      return fmt::format(
          "degenerate supports: all {} supports lie {} through the centre (normal ({:.3g}, "
          "{:.3g}, {:.3g}), relative thickness {:.2g}); the {} derivatives are undetermined, "
          "add supports off that {}",
          d.supports, o.dim == 3 ? "in one plane" : "on one line", d.normal.x(), d.normal.y(),
          d.normal.z(), d.flatness, o.dim == 3 ? "out-of-plane" : "cross-line",
          o.dim == 3 ? "plane" : "line");
    case FitStatus::ill_conditioned:
      return fmt::format(
          "ill-conditioned stencil: condition number {:.3g} exceeds max_condition {:.3g} "
          "with {} supports for {} unknowns; the supports are badly spread (e.g. nearly "
          "coplanar or one-sided): add or redistribute nodes, or raise max_condition",
          d.condition, o.max_condition, d.supports, d.unknowns);
    case FitStatus::cholesky_failed:
      return fmt::format(
          "the normal equations of {} supports for {} unknowns are not positive definite "
          "(Cholesky failed); use FitMethod::automatic or ::jacobi_svd",
          d.supports, d.unknowns);
  }
  return "unknown failure";
}

void throw_failure(const FitDiagnostic& d, const FitOptions& o, const std::string& where,
                   const char* file, int line) {
  const std::string msg = where + ": " + describe(d, o);
  if (d.status == FitStatus::ill_conditioned || d.status == FitStatus::cholesky_failed) {
    throw NumericalError(msg, file, line);
  }
  throw ConfigError(msg, file, line);
}

}  // namespace detail

namespace {
LocalWeights fit_public(const Vec3& x0, const std::vector<Vec3>& supports,
                        const FitOptions& options, bool point_fit) {
  options.validate();
  detail::FitWorkspace ws;
  detail::FitDiagnostic diag;
  LocalWeights out;
  if (!detail::fit(x0, supports.data(), static_cast<Index>(supports.size()), options, point_fit,
                   out, ws, diag)) {
    detail::throw_failure(diag, options,
                          fmt::format("{} at ({:.6g}, {:.6g}, {:.6g})",
                                      point_fit ? "fit_point_weights" : "fit_node_weights",
                                      x0.x(), x0.y(), x0.z()),
                          __FILE__, __LINE__);
  }
  return out;
}
}  // namespace

LocalWeights fit_node_weights(const Vec3& x0, const std::vector<Vec3>& supports,
                              const FitOptions& options) {
  return fit_public(x0, supports, options, false);
}

LocalWeights fit_point_weights(const Vec3& x, const std::vector<Vec3>& supports,
                               const FitOptions& options) {
  return fit_public(x, supports, options, true);
}

}  // namespace flapfsi::gfd
