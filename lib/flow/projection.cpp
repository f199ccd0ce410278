// Projection solver (paper §2.2, STEP 1–3). Host code over Eigen vectors; the pressure
// system goes to flapfsi::linalg (cached UMFPACK factorisation or a Krylov solver).
#include "flapfsi/flow/projection.hpp"

#include "flapfsi/core/kokkos_runtime.hpp"
#include "flapfsi/core/log.hpp"
#include "flapfsi/flow/momentum_operator.hpp"
#include "flapfsi/linalg/csr_matrix.hpp"
#include "flapfsi/linalg/direct.hpp"
#include "flapfsi/linalg/factory.hpp"
#include "flapfsi/linalg/hybrid.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iterator>
#include <map>
#include <type_traits>

namespace flapfsi::flow {

namespace {
using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}
// Rows are independent in these loops: threads over rows (the elementwise vector updates of a
// step; serial, they left the second core idle for about a quarter of the step).
template <class F>
void parallel_rows(Index n, const F& f) {
#pragma omp parallel for schedule(static) if (n > 8192)
  for (Index i = 0; i < n; ++i) f(i);
}
template <class F>
void parallel_rows(const std::vector<Index>& rows, const F& f) {
  const auto m = static_cast<Index>(rows.size());
#pragma omp parallel for schedule(static) if (m > 8192)
  for (Index k = 0; k < m; ++k) f(rows[static_cast<std::size_t>(k)]);
}
// The sorted union of the stencil neighbours (centres included) of `rows`.
std::vector<Index> stencil_support(const gfd::StencilSet& s, const std::vector<Index>& rows, Index n) {
  std::vector<char> mark(static_cast<std::size_t>(n), 0);
  for (Index i : rows) {
    const Index* nb = s.neighbours(i);
    for (Index j = 0; j < s.row_size(i); ++j) mark[static_cast<std::size_t>(nb[j])] = 1;
  }
  std::vector<Index> out;
  for (Index i = 0; i < n; ++i)
    if (mark[static_cast<std::size_t>(i)]) out.push_back(i);
  return out;
}

// Inner loops of the SIMD row loops below, unrolled so that the loop over rows has one basic
// block (GCC vectorises no loop whose body holds loops).
#if defined(__GNUC__)
#define FLAPFSI_UNROLL _Pragma("GCC unroll 32")
#else
#define FLAPFSI_UNROLL
#endif

// One term of derivative_sums' sums at a row: column col, entry j of the row's pattern (w[c][j]:
// operator c's weights, pointers into the stencils or a run's copy).
template <int NOps, int NF, bool Diagonal, class W, class Value>
inline void derivative_term(const W& w, Index j, Index col, const Value& value, double (&d)[NOps][NF]) {
  if constexpr (Diagonal) {
    FLAPFSI_UNROLL
    for (int c = 0; c < NOps; ++c) d[c][c] += w[c][j] * value(c, col);
  } else {
    double v[NF];
    FLAPFSI_UNROLL
    for (int a = 0; a < NF; ++a) v[a] = value(a, col);
    FLAPFSI_UNROLL
    for (int c = 0; c < NOps; ++c) {
      FLAPFSI_UNROLL
      for (int a = 0; a < NF; ++a) d[c][a] += w[c][j] * v[a];
    }
  }
}

// The rows [begin, end) of a run with an M-point pattern (cols: its first row's columns, w its
// weights): with M known at compile time and the inner loops unrolled, the loop over the rows
// runs in SIMD lanes, each row's sums still formed term by term in the stencil's order (so the
// same values bitwise; the lattice's rows are such runs, 98 % of the sphere's; row by row with a
// run-time M these sums were 13 % of a developed flow step at 2·10⁶ nodes). fn must not branch
// on run-time values (it is part of the vectorised loop body).
// cols: the pattern of row `origin` of the run (rows [begin, end) lie in it).
template <int M, int NOps, int NF, bool Diagonal, class Value, class Fn>
void derivative_run(Index origin, Index begin, Index end, const Index* cols, const double* const* w,
                    const Value& value, const Fn& fn) {
  Index o[M];
  double c[NOps][M];
  for (int j = 0; j < M; ++j) o[j] = cols[j] - origin;
  for (int q = 0; q < NOps; ++q)
    for (int j = 0; j < M; ++j) c[q][j] = w[q][j];
#pragma omp simd
  for (Index r = begin; r < end; ++r) {
    double d[NOps][NF] = {};
    FLAPFSI_UNROLL
    for (int j = 0; j < M; ++j) derivative_term<NOps, NF, Diagonal>(c, j, r + o[j], value, d);
    fn(r, d);
  }
}

// True when the span is a run of rows sharing the lattice's (2 Dim + 1)-point pattern, the
// rows derivative_run takes in SIMD lanes.
inline bool lattice_run(const gfd::StencilSet& st, const gfd::StencilSet::Span& sp, int dim) {
  return sp.shared && sp.end > sp.begin && st.row_size(sp.begin) == 2 * dim + 1;
}

// −Σ_c (u_c − u^g_c) d[c][a] for c < n in order from 0: the convective term of component a at
// row r from the row's first-derivative sums d (u, g: the velocity and node velocity fields,
// anything indexed [c][r]). The one formula of convective(), F(uⁿ) and the boundary terms.
template <class U, class G, class Sums>
inline double convective_sum(int n, const U& u, const G& g, Index r, const Sums& d, int a) {
  double s = 0.0;
  FLAPFSI_UNROLL
  for (int c = 0; c < n; ++c) s -= (u[c][r] - g[c][r]) * d[c][a];
  return s;
}

// Several stencil sums in one pass over the rows, each field value read once for all
// operators (instead of one whole-field product per operator and field, each with its own
// output field): fn(r, d) for every row r with d[c][a] = Σ_j w_c(r, j) value(a, col_j), c < Dim
// the operators dx, dy(, dz) and, with Lap, c = Dim the Laplacian; a < NF. Diagonal: only
// d[c][c] (a divergence, NF = Dim; with Lap also d[Dim][Dim], the Laplacian of field Dim).
// Each sum is formed term by term in the stencil's order from 0, as StencilSet::apply, so it
// is bitwise apply(op_c, f_a)[r]. Runs of rows sharing a pattern read it once.
template <int Dim, int NF, bool Diagonal, bool Lap = false, class Value, class Fn>
void derivative_sums(const gfd::StencilSet& st, const Value& value, const Fn& fn) {
  constexpr int NOps = Dim + (Lap ? 1 : 0);
  static_assert(!Diagonal || NF == NOps, "a divergence has one field per direction (and one for the Laplacian)");
  std::array<gfd::Operator, NOps> ops;
  {
    const auto first = gfd::node_operators(Dim);
    for (int c = 0; c < Dim; ++c) ops[static_cast<std::size_t>(c)] = first[static_cast<std::size_t>(c)];
    if constexpr (Lap) ops[Dim] = gfd::Operator::laplacian;
  }
  const std::vector<gfd::StencilSet::Span>& spans = st.spans();
  const auto nspans = static_cast<Index>(spans.size());
  const Index n = st.rows();
#pragma omp parallel for schedule(dynamic, 16) if (n > 8192)
  for (Index k = 0; k < nspans; ++k) {
    const gfd::StencilSet::Span& sp = spans[static_cast<std::size_t>(k)];
    const double* w[NOps];
    const Index* cols = nullptr;
    Index m = 0;
    constexpr Index lattice_m = 2 * Dim + 1;  // the Cartesian rows' pattern
    if (lattice_run(st, sp, Dim)) {
      for (int c = 0; c < NOps; ++c) w[c] = st.weights(sp.begin, ops[static_cast<std::size_t>(c)]);
      derivative_run<lattice_m, NOps, NF, Diagonal>(sp.begin, sp.begin, sp.end, st.neighbours(sp.begin), w, value, fn);
      continue;
    }
    for (Index r = sp.begin; r < sp.end; ++r) {
      if (!sp.shared || r == sp.begin) {  // a run's rows read its first row's pattern
        for (int c = 0; c < NOps; ++c) w[c] = st.weights(r, ops[static_cast<std::size_t>(c)]);
        cols = st.neighbours(r);
        m = st.row_size(r);
      }
      const Index shift = sp.shared ? r - sp.begin : 0;
      double d[NOps][NF] = {};
      for (Index j = 0; j < m; ++j) derivative_term<NOps, NF, Diagonal>(w, j, cols[j] + shift, value, d);
      fn(r, d);
    }
  }
}

// Σ_c D_c f_c (f_c = value(c, ·)) into out, summed over c in order from 0 as
// VecX::Zero + apply(dx, f_0) + apply(dy, f_1) (+ apply(dz, f_2)).
template <class Value>
void divergence_sums(const gfd::StencilSet& st, int dim, const Value& value, VecX& out) {
  out.resize(st.rows());
  auto sum = [&](Index r, const auto& d) {
    double s = 0.0;
    for (std::size_t c = 0; c < std::size(d); ++c) s += d[c][c];
    out[r] = s;
  };
  if (dim == 3) derivative_sums<3, 3, true>(st, value, sum);
  else derivative_sums<2, 2, true>(st, value, sum);
}

// out[c] = D_c f for c < dim, one pass (bitwise apply(ops[c], f)).
void gradient_sums(const gfd::StencilSet& st, int dim, const VecX& f, std::array<VecX, 3>& out) {
  for (int c = 0; c < dim; ++c) out[static_cast<std::size_t>(c)].resize(st.rows());
  auto value = [&](int, Index col) { return f[col]; };
  auto store = [&](Index r, const auto& d) {
    for (std::size_t c = 0; c < std::size(d); ++c) out[c][r] = d[c][0];
  };
  if (dim == 3) derivative_sums<3, 1, false>(st, value, store);
  else derivative_sums<2, 1, false>(st, value, store);
}

// s[a] = Σ_j w_op(i, j) f_a(col_j) at row i for a < nf, each summed as StencilSet::apply(i, op,
// f_a) sums it (the same values), in one pass over the row's pattern and without apply's
// per-call checks (the filter's Laplacians; one pass per component, each fetching the row's
// weights out of line, were 2.6 % of a developed flow step at 2·10⁶ nodes).
inline void row_sums(const gfd::StencilSet& st, Index i, gfd::Operator op, int nf, const double* const* f, double* s) {
  const double* w = st.weights(i, op);
  const Index* cols = st.neighbours(i);
  const Index m = st.row_size(i);
  double acc[3] = {0.0, 0.0, 0.0};
  for (Index j = 0; j < m; ++j) {
    const double wj = w[j];
    const Index c = cols[j];
    for (int a = 0; a < nf; ++a) acc[a] += wj * f[a][c];
  }
  for (int a = 0; a < nf; ++a) s[a] = acc[a];
}

// fn(r, D) for each r of `rows` (sorted ascending) with D[c][a] = Σ_j w_c(r, j) f_a(col_j), c < Dim
// the operators dx, dy(, dz), a < NF: derivative_sums on a row list (each sum term by term in
// the stencil's order, as StencilSet::apply), the stretches of consecutive rows inside one
// lattice run in SIMD lanes by derivative_run (the far-field faces' rows and their neighbours
// are such stretches).
template <int Dim, int NF, class Fn>
void derivative_sums_on(const gfd::StencilSet& st, const std::vector<Index>& rows, const std::array<const VecX*, 3>& f,
                        const Fn& fn) {
  const auto ops = gfd::node_operators(Dim);
  const std::vector<gfd::StencilSet::Span>& spans = st.spans();
  const double* fa[NF];
  for (int a = 0; a < NF; ++a) fa[a] = f[static_cast<std::size_t>(a)]->data();
  const auto value = [&](int a, Index col) { return fa[a][col]; };
  constexpr Index chunk = 256;
  const auto m = static_cast<Index>(rows.size());
#pragma omp parallel for schedule(dynamic, 4) if (m > 8192)
  for (Index k0 = 0; k0 < m; k0 += chunk) {
    const Index k_end = std::min(m, k0 + chunk);
    for (Index k = k0; k < k_end;) {
      const Index r = rows[static_cast<std::size_t>(k)];
      const auto it = std::upper_bound(spans.begin(), spans.end(), r,
                                       [](Index x, const gfd::StencilSet::Span& sp) { return x < sp.begin; }) - 1;
      const double* w[Dim];
      if (lattice_run(st, *it, Dim)) {
        Index k2 = k + 1;
        while (k2 < k_end && rows[static_cast<std::size_t>(k2)] == r + (k2 - k) && r + (k2 - k) < it->end) ++k2;
        for (int c = 0; c < Dim; ++c) w[c] = st.weights(it->begin, ops[static_cast<std::size_t>(c)]);
        derivative_run<2 * Dim + 1, Dim, NF, false>(it->begin, r, r + (k2 - k), st.neighbours(it->begin), w, value, fn);
        k = k2;
        continue;
      }
      for (int c = 0; c < Dim; ++c) w[c] = st.weights(r, ops[static_cast<std::size_t>(c)]);
      const Index* cols = st.neighbours(r);
      double d[Dim][NF] = {};
      for (Index j = 0; j < st.row_size(r); ++j) derivative_term<Dim, NF, false>(w, j, cols[j], value, d);
      fn(r, d);
      ++k;
    }
  }
}

// The correction's scan of the new iterate un against the last one uo (ProjectionSolver::step),
// rows added in ascending order per thread and row set, the parts merged so that the result is
// what one serial scan in node order finds: per component a the largest |Δu_a| and the first
// node reaching it, the first node whose Δu_a is not finite, and the largest |u_a| over the
// finite ones; for the blow-up check, the largest |u|² and its first node, and the first node
// whose |u|² is not finite. (One pass with the update u = u* − Δt ∇φ instead of one per
// component and another over the accepted velocity.)
struct ChangeScan {
  double change[3] = {0.0, 0.0, 0.0};
  Index worst[3] = {-1, -1, -1};
  Index bad[3] = {-1, -1, -1};
  double umax = 0.0;
  double speed2 = 0.0;
  Index fastest = -1, bad_speed = -1;

  void add(int dim, Index i, const double* un, const double* uo) {
    for (int a = 0; a < dim; ++a) {
      const double d = std::abs(un[a] - uo[a]);
      if (!std::isfinite(d)) {
        if (bad[a] < 0) bad[a] = i;
        continue;
      }
      if (d > change[a]) {
        change[a] = d;
        worst[a] = i;
      }
      umax = std::max(umax, std::abs(un[a]));
    }
    double s = 0.0;
    for (int a = 0; a < dim; ++a) s += un[a] * un[a];
    if (!std::isfinite(s)) {
      if (bad_speed < 0) bad_speed = i;
    } else if (s > speed2) {
      speed2 = s;
      fastest = i;
    }
  }
  static void first_of(Index& mine, Index theirs) {
    if (theirs >= 0 && (mine < 0 || theirs < mine)) mine = theirs;
  }
  static void largest_of(double& v, Index& at, double v_o, Index at_o) {
    if (at_o >= 0 && (v_o > v || (v_o == v && at_o < at))) {
      v = v_o;
      at = at_o;
    }
  }
  void merge(const ChangeScan& o) {
    for (int a = 0; a < 3; ++a) {
      first_of(bad[a], o.bad[a]);
      largest_of(change[a], worst[a], o.change[a], o.worst[a]);
    }
    umax = std::max(umax, o.umax);
    first_of(bad_speed, o.bad_speed);
    largest_of(speed2, fastest, o.speed2, o.fastest);
  }
};

// One fluid row of the Picard momentum matrix (ProjectionSolver::solve_momentum), entry j of m:
// δ_j0 − Δt/2 (ν wl_j − Σ_d a_d wd_dj), a = ũ − u^g at the row, wl and wd the row's Laplacian
// and first-derivative weights.
inline void picard_entries(Index m, int dim, const double* wl, const double* const* wd, const double* a, double nu,
                           double dt, double* out) {
  for (Index j = 0; j < m; ++j) {
    double c = nu * wl[j];
    for (int d = 0; d < dim; ++d) c -= a[d] * wd[d][j];
    out[j] = (j == 0 ? 1.0 : 0.0) - 0.5 * dt * c;
  }
}

}  // namespace

double FlowParams::cfl_step(double h_min) const { return cfl * h_min / reference_velocity; }

double FlowParams::time_step(double h_min) const {
  if (dt > 0.0) return dt;
  double d = cfl_step(h_min);
  if (viscous_limit > 0.0) d = std::min(d, viscous_limit * reynolds * h_min * h_min);
  return d;
}

void FlowParams::validate() const {
  FLAPFSI_CHECK(std::isfinite(reynolds) && reynolds > 0.0, ConfigError,
                "flow: reynolds must be positive, got {}", reynolds);
  FLAPFSI_CHECK(std::isfinite(dt) && dt >= 0.0, ConfigError,
                "flow: dt must be >= 0 (0 = from the CFL number), got {}", dt);
  FLAPFSI_CHECK(cfl > 0.0 && cfl_max > 0.0 && reference_velocity > 0.0, ConfigError,
                "flow: cfl, cfl_max and reference_velocity must be positive, got {}, {}, {}", cfl,
                cfl_max, reference_velocity);
  FLAPFSI_CHECK(viscous_limit >= 0.0, ConfigError, "flow: viscous_limit must be >= 0, got {}",
                viscous_limit);
  FLAPFSI_CHECK(max_iterations >= 1 && momentum_sweeps >= 1, ConfigError,
                "flow: max_iterations and momentum_sweeps must be >= 1, got {} and {}",
                max_iterations, momentum_sweeps);
  FLAPFSI_CHECK(tolerance > 0.0, ConfigError, "flow: tolerance must be positive, got {}", tolerance);
  FLAPFSI_CHECK(convergence_rate_steps >= 0, ConfigError,
                "flow: convergence_rate_steps must be >= 0 (0: stop on the measured change only), got {}",
                convergence_rate_steps);
  FLAPFSI_CHECK(std::isfinite(divergence_relaxation_time) && divergence_relaxation_time >= 0.0, ConfigError,
                "flow: divergence_relaxation_time must be >= 0 (0 = h_min / reference_velocity), got {}",
                divergence_relaxation_time);
  FLAPFSI_CHECK(pressure_form == "auto" || pressure_form == "total" || pressure_form == "relaxed" ||
                    pressure_form == "incremental",
                ConfigError,
                "flow: pressure_form must be \"auto\", \"incremental\", \"total\" or \"relaxed\", got \"{}\"",
                pressure_form);
  FLAPFSI_CHECK(pressure_bc_viscous == "rotational" || pressure_bc_viscous == "laplacian" ||
                    pressure_bc_viscous == "none",
                ConfigError,
                "flow: pressure_bc_viscous must be \"rotational\", \"laplacian\" or \"none\", got \"{}\"",
                pressure_bc_viscous);
  FLAPFSI_CHECK(momentum == "auto" || momentum == "jacobi" || momentum == "implicit", ConfigError,
                "flow: momentum must be \"auto\", \"jacobi\" or \"implicit\", got \"{}\"", momentum);
  FLAPFSI_CHECK(momentum_rtol > 0.0 && momentum_rtol < 1.0, ConfigError,
                "flow: momentum_rtol must lie in (0, 1), got {}", momentum_rtol);
  FLAPFSI_CHECK(std::isfinite(momentum_forcing) && momentum_forcing >= 0.0 && momentum_forcing <= 1.0, ConfigError,
                "flow: momentum_forcing must lie in [0, 1] (0: every momentum solve to momentum_rtol), got {}",
                momentum_forcing);
  FLAPFSI_CHECK(std::isfinite(pressure_forcing) && pressure_forcing >= 0.0 && pressure_forcing <= 1.0, ConfigError,
                "flow: pressure_forcing must lie in [0, 1] (0: every pressure solve to its rtol), got {}",
                pressure_forcing);
  FLAPFSI_CHECK(extrapolation_order >= 0 && extrapolation_order <= 2, ConfigError,
                "flow: extrapolation_order must be 0, 1 or 2 (the degree in time of the first "
                "iterate's extrapolation), got {}",
                extrapolation_order);
  FLAPFSI_CHECK(gfd_filter_sweeps >= 0 && gfd_filter_sweeps <= 50, ConfigError,
                "flow: gfd_filter_sweeps must lie in [0, 50] (0: the filter's iterate half lagged), got {}",
                gfd_filter_sweeps);
  FLAPFSI_CHECK(gfd_filter >= 0.0 && gfd_filter <= 0.03, ConfigError,
                "flow: gfd_filter must lie in [0, 0.03] (the explicit filter is unstable above about "
                "2 / 64 = 0.031), got {}",
                gfd_filter);
  if (pressure_solver != "direct") {
    FLAPFSI_CHECK(pressure_solver == "krylov", ConfigError,
                  "flow: pressure_solver must be \"direct\" or \"krylov\", got \"{}\"", pressure_solver);
    krylov.validate();
    FLAPFSI_CHECK(!krylov.is_direct(), ConfigError,
                  "flow: the Krylov pressure solver takes type cg/bicgstab/gmres (for a direct "
                  "solve set pressure_solver = \"direct\"); got type \"{}\"",
                  krylov.type);
  }
}

namespace {
// The unpinned pressure matrix A (flow node order) as a linalg::HybridOperator for the
// multigrid-preconditioned Krylov solve: lattice nodes first (in lattice order; lattice nodes
// that are not flow nodes become inactive identity rows), then the meshless nodes; rows that
// are the plain lattice Laplacian become matrix-free stencil rows. The multigrid sees a Neumann
// lattice face unless the face's nodes carry p = 0 (outflow), and takes the residual of fluid
// rows as −∇² (weight −1) and of one-sided Neumann box rows n·∇p as (2/h) n·∇p (the vertex
// mirror row's scale); p = 0 rows and the meshless nodes get Jacobi.
std::unique_ptr<linalg::HybridOperator<>> hybrid_pressure_operator(const FlowGrid& g, const linalg::HostCsr& A,
                                                                   std::vector<Index>& unknown_of) {
  const Index n = g.size();
  const Index nl = g.lattice.size();
  linalg::VertexLattice L;
  L.nx = static_cast<int>(g.lattice.n[0]);
  L.ny = static_cast<int>(g.lattice.n[1]);
  L.nz = g.dim == 3 ? static_cast<int>(g.lattice.n[2]) : 1;
  L.h = g.lattice.h;
  // a face is Dirichlet for the multigrid when most of its nodes are p = 0 rows
  std::array<Index, 6> on_face{}, dirichlet_on_face{};
  std::vector<char> is_node(static_cast<std::size_t>(nl), 0);
  unknown_of.assign(static_cast<std::size_t>(n), -1);
  Index extra = 0;
  for (Index i = 0; i < n; ++i) {
    const Index q = g.lattice_node[static_cast<std::size_t>(i)];
    unknown_of[static_cast<std::size_t>(i)] = q >= 0 ? q : nl + extra++;
    if (q < 0) continue;
    is_node[static_cast<std::size_t>(q)] = 1;
    const auto ijk = g.lattice.ijk(q);
    const bool dir = g.role[static_cast<std::size_t>(i)] == NodeRole::boundary &&
                     g.conditions[static_cast<std::size_t>(g.boundary_of[static_cast<std::size_t>(i)])].pressure_dirichlet();
    for (int d = 0; d < g.dim; ++d)
      for (int side = 0; side < 2; ++side)
        if (ijk[static_cast<std::size_t>(d)] == (side == 0 ? 0 : g.lattice.n[static_cast<std::size_t>(d)] - 1)) {
          ++on_face[static_cast<std::size_t>(2 * d + side)];
          if (dir) ++dirichlet_on_face[static_cast<std::size_t>(2 * d + side)];
        }
  }
  for (int f = 0; f < 2 * g.dim; ++f)
    if (2 * dirichlet_on_face[static_cast<std::size_t>(f)] > on_face[static_cast<std::size_t>(f)])
      L.bc[static_cast<std::size_t>(f)] = linalg::Boundary::dirichlet;
  const Index m = nl + extra;
  std::vector<linalg::Triplet> t;
  t.reserve(static_cast<std::size_t>(A.nnz() + nl - n + extra));
  for (Index i = 0; i < n; ++i) {
    const Index u = unknown_of[static_cast<std::size_t>(i)];
    for (int k = A.rowptr[static_cast<std::size_t>(i)]; k < A.rowptr[static_cast<std::size_t>(i) + 1]; ++k)
      t.push_back({u, unknown_of[static_cast<std::size_t>(A.colind[static_cast<std::size_t>(k)])],
                   A.values[static_cast<std::size_t>(k)]});
  }
  for (Index q = 0; q < nl; ++q)
    if (!is_node[static_cast<std::size_t>(q)]) t.push_back({q, q, 1.0});
  linalg::HybridRows R = linalg::hybrid_from_csr(linalg::csr_from_triplets(m, m, t), L, 1.0);
  R.lattice_weight.assign(static_cast<std::size_t>(nl), 0.0);
  for (Index i = 0; i < n; ++i) {
    const Index q = g.lattice_node[static_cast<std::size_t>(i)];
    if (q < 0) continue;
    double w = -1.0;
    if (g.role[static_cast<std::size_t>(i)] == NodeRole::boundary) {
      const BoundaryCondition& bc = g.conditions[static_cast<std::size_t>(g.boundary_of[static_cast<std::size_t>(i)])];
      w = bc.pressure_dirichlet() ? 0.0 : 2.0 / g.lattice.h;
    }
    R.lattice_weight[static_cast<std::size_t>(q)] = w;
  }
  return std::make_unique<linalg::HybridOperator<>>(std::move(R));
}
}  // namespace

// The pressure system: assembled once (fixed geometry).
struct ProjectionSolver::Pressure {
  linalg::HostCsr A;          // rows as assembled (singular when all-Neumann)
  bool singular = false;
  Index pin = -1;             // pinned fluid row (singular systems)
  std::vector<double> left;   // left null vector ℓ, ℓ[pin] = 1
  double left_dot_fluid = 0.0;
  std::vector<char> fluid_row;
  std::unique_ptr<linalg::SparseLu> lu;
  std::unique_ptr<linalg::LinearOperator<>> op;
  std::unique_ptr<linalg::LinearSolver<>> krylov;
  // Multigrid path: the unpinned system as a linalg::HybridOperator, unknowns in lattice
  // order then the meshless nodes; unknown_of[i] is flow node i's unknown.
  std::vector<Index> unknown_of;
  linalg::Vector<linalg::DefaultSpace> b, x;
  double last_incompatibility = 0.0;
  double user_atol = 0.0;     // FlowParams::krylov.atol, the floor of the per-solve atol

  // atol: the residual 2-norm at which a Krylov solve may stop before rtol (pressure_forcing;
  // never below the user's own atol).
  VecX solve(std::vector<double> rhs, const VecX& guess, int* iterations, double atol = 0.0) {
    const Index n = A.rows;
    if (singular) {
      double lb = 0.0;
      for (Index i = 0; i < n; ++i) lb += left[static_cast<std::size_t>(i)] * rhs[static_cast<std::size_t>(i)];
      const double c = lb / left_dot_fluid;
      for (Index i = 0; i < n; ++i)
        if (fluid_row[static_cast<std::size_t>(i)]) rhs[static_cast<std::size_t>(i)] -= c;
      last_incompatibility = c;
      if (unknown_of.empty()) rhs[static_cast<std::size_t>(pin)] = 0.0;  // pinned system
    }
    VecX p(n);
    *iterations = 0;
    if (lu) {
      const std::vector<double> x = lu->solve(rhs, /*refine=*/false);  // the LU's backward error is far below the projection tolerance
      parallel_rows(n, [&](Index i) { p[i] = x[static_cast<std::size_t>(i)]; });
    } else {
      auto bh = Kokkos::create_mirror_view(b);
      auto xh = Kokkos::create_mirror_view(x);
      if (unknown_of.empty()) {
        const double shift = singular ? guess[pin] : 0.0;
        parallel_rows(n, [&](Index i) {
          bh(i) = rhs[static_cast<std::size_t>(i)];
          xh(i) = guess[i] - shift;
        });
      } else {
        Kokkos::deep_copy(bh, 0.0);
        Kokkos::deep_copy(xh, 0.0);
        parallel_rows(n, [&](Index i) {  // unknown_of is one-to-one
          const Index u = unknown_of[static_cast<std::size_t>(i)];
          bh(u) = rhs[static_cast<std::size_t>(i)];
          xh(u) = guess[i];
        });
      }
      Kokkos::deep_copy(b, bh);
      Kokkos::deep_copy(x, xh);
      const double stop = std::max(user_atol, atol);
      if (krylov->params().atol != stop) krylov->set_tolerances(krylov->params().rtol, stop);
      const linalg::SolveResult r = krylov->solve(*op, b, x);
      *iterations = r.iterations;
      if (!r.converged) {
        FLAPFSI_THROW(NumericalError,
                      "pressure solve ({}/{}) did not converge: relative residual {:.3e} after {} "
                      "iterations (rtol {:.1e})",
                      r.solver, r.preconditioner, r.relative_residual, r.iterations, krylov->params().rtol);
      }
      Kokkos::deep_copy(xh, x);
      if (unknown_of.empty()) parallel_rows(n, [&](Index i) { p[i] = xh(i); });
      else parallel_rows(n, [&](Index i) { p[i] = xh(unknown_of[static_cast<std::size_t>(i)]); });
    }
    if (singular) {
      double mean = 0.0;
      for (Index i = 0; i < n; ++i) mean += p[i];
      mean /= static_cast<double>(n);
      for (Index i = 0; i < n; ++i) p[i] -= mean;
    }
    return p;
  }
};

// Implicit STEP 1 (ProjectionSolver::solve_momentum): the matrix pattern (the stencil rows;
// one entry on velocity rows), the matrix, its solver and vectors, made on the first call.
// The components share the matrix and are solved as one system A ⊗ I_dim on interleaved
// vectors (entry dim·i + a: component a at node i).
struct ProjectionSolver::Momentum {
  enum Kind : char { fluid, velocity, zero_gradient };
  std::vector<char> kind;
  // Rows whose solution solve_momentum returns as it is (the filter sweeps read v − u^k there:
  // FlowParams::gfd_filter_sweeps); empty when there are none. On the others it returns
  // u* = v + Δt ∇φ (fluid and, with boundary_correction, velocity rows) in the same pass.
  std::vector<char> raw;
  // The matrix: lattice runs of fluid rows applied from ũ − u^g, the other rows stored
  // (MomentumOperator); its stored fluid rows (k of its stored rows) and the rows whose weights
  // they read (a run's first row), refilled with every Picard iterate.
  std::unique_ptr<MomentumOperator<linalg::DefaultSpace>> op;
  std::vector<Index> stored_fluid, stored_weight_row;
  std::unique_ptr<linalg::LinearSolver<linalg::DefaultSpace>> solver;
  linalg::Vector<linalg::DefaultSpace> b, x;  // interleaved, dim·n
};

ProjectionSolver::ProjectionSolver(FlowGrid grid, FlowParams params)
    : grid_(std::move(grid)), params_(std::move(params)) {
  grid_.validate();
  params_.validate();
  KokkosRuntime::ensure_initialized();  // the Krylov solvers work on Kokkos views
  const Index n = grid_.size();
  const int dim = grid_.dim;
  dt_ = params_.time_step(grid_.h_min);
  {
    Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
    for (const Vec3& x : grid_.x) {
      lo = lo.cwiseMin(x);
      hi = hi.cwiseMax(x);
    }
    if (dim == 2) lo.z() = hi.z() = 0.0;
    domain_diagonal_ = n > 0 ? std::max((hi - lo).norm(), grid_.h_min) : 1.0;
  }
  for (Index i = 0; i < n; ++i)
    (grid_.role[static_cast<std::size_t>(i)] == NodeRole::fluid ? fluid_ : boundary_).push_back(i);
  for (Index i : fluid_) {
    const NodeOrigin o = grid_.origin[static_cast<std::size_t>(i)];
    if (o == NodeOrigin::meshless || o == NodeOrigin::cartesian_interface) gfd_fluid_.push_back(i);
  }
  for (Index i : boundary_)
    if (grid_.conditions[static_cast<std::size_t>(grid_.boundary_of[static_cast<std::size_t>(i)])].velocity_dirichlet())
      dirichlet_.push_back(i);
  FLAPFSI_CHECK(!fluid_.empty(), ConfigError, "flow: the grid has no fluid nodes");
  filter_support_ = stencil_support(grid_.stencils, gfd_fluid_, n);
  filter_support2_ = stencil_support(grid_.stencils, filter_support_, n);
  // The filter's fixed per-node factor (FlowParams::gfd_filter, gfd_filter_local_step): hᵢ⁴
  // from the Laplacian's diagonal, hᵢ² = 2 dim / |∇²ᵢᵢ|, times h_min/hᵢ per the node's own step.
  filter_h4_.resize(gfd_fluid_.size());
  for (std::size_t k = 0; k < gfd_fluid_.size(); ++k) {
    const double h2 = 2.0 * dim / std::abs(grid_.stencils.weights(gfd_fluid_[k], gfd::Operator::laplacian)[0]);
    filter_h4_[k] = h2 * h2 * (params_.gfd_filter_local_step ? std::min(1.0, grid_.h_min / std::sqrt(h2)) : 1.0);
  }
  dirichlet_support_ = stencil_support(grid_.stencils, dirichlet_, n);
  for (Index i : boundary_) {
    const BoundaryCondition& bc = grid_.conditions[static_cast<std::size_t>(grid_.boundary_of[static_cast<std::size_t>(i)])];
    boundary_kind_.push_back(bc.type == "no_slip"       ? BoundaryKind::no_slip
                             : bc.type == "moving_wall" ? BoundaryKind::moving_wall
                             : bc.velocity_dirichlet()  ? BoundaryKind::velocity
                                                        : BoundaryKind::zero_gradient);
  }
  for (int c = 0; c < 3; ++c) state_.u[static_cast<std::size_t>(c)] = VecX::Zero(n);
  state_.p = VecX::Zero(n);
  state_.p_half = VecX::Zero(n);
  ug_ = {VecX::Zero(n), VecX::Zero(n), VecX::Zero(n)};

  // Pressure rows: ∇² on fluid nodes, n·∇ (Neumann) or identity (p = 0) on boundary nodes.
  pressure_ = std::make_unique<Pressure>();
  Pressure& P = *pressure_;
  std::vector<linalg::Triplet> trip;
  trip.reserve(static_cast<std::size_t>(grid_.stencils.entries()));
  P.fluid_row.assign(static_cast<std::size_t>(n), 0);
  const auto ops = gfd::node_operators(dim);
  bool any_dirichlet = false;
  for (Index i = 0; i < n; ++i) {
    const Index m = grid_.stencils.row_size(i);
    const Index* nb = grid_.stencils.neighbours(i);
    if (grid_.role[static_cast<std::size_t>(i)] == NodeRole::fluid) {
      P.fluid_row[static_cast<std::size_t>(i)] = 1;
      const double* w = grid_.stencils.weights(i, gfd::Operator::laplacian);
      for (Index j = 0; j < m; ++j) trip.push_back({i, nb[j], w[j]});
      continue;
    }
    const BoundaryCondition& bc = grid_.conditions[static_cast<std::size_t>(grid_.boundary_of[static_cast<std::size_t>(i)])];
    if (bc.pressure_dirichlet()) {
      trip.push_back({i, i, 1.0});
      any_dirichlet = true;
      continue;
    }
    const Vec3& nrm = grid_.normal[static_cast<std::size_t>(i)];
    for (int c = 0; c < dim; ++c) {
      const double* w = grid_.stencils.weights(i, ops[static_cast<std::size_t>(c)]);
      for (Index j = 0; j < m; ++j) trip.push_back({i, nb[j], nrm[c] * w[j]});
    }
  }
  P.A = linalg::csr_from_triplets(n, n, trip);
  P.singular = !any_dirichlet;
  linalg::HostCsr Ahat = P.A;
  if (P.singular) {
    // Pin the fluid node nearest the centroid of the fluid nodes.
    Vec3 centroid = Vec3::Zero();
    for (Index i : fluid_) centroid += grid_.x[static_cast<std::size_t>(i)];
    centroid /= static_cast<double>(fluid_.size());
    double best = std::numeric_limits<double>::infinity();
    for (Index i : fluid_) {
      const double d = (grid_.x[static_cast<std::size_t>(i)] - centroid).squaredNorm();
      if (d < best) { best = d; P.pin = i; }
    }
    std::vector<linalg::Triplet> t2;
    t2.reserve(trip.size());
    for (const auto& t : trip)
      if (t.row != P.pin) t2.push_back(t);
    t2.push_back({P.pin, P.pin, 1.0});
    Ahat = linalg::csr_from_triplets(n, n, t2);
  }
  // rhs of the left-null-vector system: r_j = -A(pin, j), j != pin.
  std::vector<double> r(static_cast<std::size_t>(n), 0.0);
  if (P.singular) {
    for (int k = P.A.rowptr[static_cast<std::size_t>(P.pin)]; k < P.A.rowptr[static_cast<std::size_t>(P.pin) + 1]; ++k) {
      const int j = P.A.colind[static_cast<std::size_t>(k)];
      if (j != P.pin) r[static_cast<std::size_t>(j)] = -P.A.values[static_cast<std::size_t>(k)];
    }
  }
  if (params_.pressure_solver == "direct") {
    P.lu = std::make_unique<linalg::SparseLu>(Ahat);
    if (P.singular) P.left = P.lu->solve_transpose(r);
  } else {
    linalg::SolverParams kp = params_.krylov;
    kp.null_space = "none";
    P.krylov = linalg::make_solver<>(kp);
    P.user_atol = kp.atol;
    Index unknowns = n;
    if (kp.preconditioner == "multigrid") {
      P.op = hybrid_pressure_operator(grid_, P.A, P.unknown_of);
      unknowns = P.op->rows();
    } else {
      P.op = std::make_unique<linalg::CsrMatrix<>>(Ahat);
    }
    P.b = linalg::Vector<linalg::DefaultSpace>("flapfsi::flow::pressure_b", static_cast<std::size_t>(unknowns));
    P.x = linalg::Vector<linalg::DefaultSpace>("flapfsi::flow::pressure_x", static_cast<std::size_t>(unknowns));
    if (P.singular) {
      // (the left null vector: Jacobi-preconditioned, multigrid takes no transposed operator)
      kp.preconditioner = kp.preconditioner == "multigrid" ? "jacobi" : kp.preconditioner;
      // ℓ from Âᵀ ℓ = r, by the same Krylov method on the transposed matrix.
      std::vector<linalg::Triplet> tt;
      for (Index i = 0; i < n; ++i)
        for (int k = Ahat.rowptr[static_cast<std::size_t>(i)]; k < Ahat.rowptr[static_cast<std::size_t>(i) + 1]; ++k)
          tt.push_back({Ahat.colind[static_cast<std::size_t>(k)], i, Ahat.values[static_cast<std::size_t>(k)]});
      linalg::CsrMatrix<> At(n, tt);
      linalg::SolverParams lp = kp;
      lp.rtol = 1e-12;
      auto s = linalg::make_solver<>(lp);
      linalg::Vector<linalg::DefaultSpace> rb("flapfsi::flow::left_rhs", static_cast<std::size_t>(n));
      linalg::Vector<linalg::DefaultSpace> lx("flapfsi::flow::left_x", static_cast<std::size_t>(n));
      auto rh = Kokkos::create_mirror_view(rb);
      for (Index i = 0; i < n; ++i) rh(i) = r[static_cast<std::size_t>(i)];
      Kokkos::deep_copy(rb, rh);
      const linalg::SolveResult res = s->solve(At, rb, lx);
      FLAPFSI_CHECK(res.converged, NumericalError,
                    "flow: the left null vector of the pressure matrix (transposed solve) did not "
                    "converge: relative residual {:.3e} after {} iterations; use pressure_solver = "
                    "\"direct\" or more iterations",
                    res.relative_residual, res.iterations);
      auto lh = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), lx);
      P.left.assign(lh.data(), lh.data() + n);
    }
  }
  if (P.singular) {
    P.left[static_cast<std::size_t>(P.pin)] = 1.0;
    for (Index i : fluid_) P.left_dot_fluid += P.left[static_cast<std::size_t>(i)];
    FLAPFSI_CHECK(std::abs(P.left_dot_fluid) > 1e-300, NumericalError,
                  "flow: the left null vector of the pressure matrix is orthogonal to the fluid "
                  "rows; the pressure system cannot be made compatible");
  }
}

ProjectionSolver::~ProjectionSolver() = default;
ProjectionSolver::ProjectionSolver(ProjectionSolver&&) noexcept = default;
ProjectionSolver& ProjectionSolver::operator=(ProjectionSolver&&) noexcept = default;

bool ProjectionSolver::uses_incremental_form() const {
  return params_.pressure_form == "incremental" || (params_.pressure_form == "auto" && gfd_fluid_.empty());
}

double ProjectionSolver::relaxation_time() const {
  const bool relaxed = params_.pressure_form == "relaxed" ||
                       (params_.pressure_form == "auto" && !uses_incremental_form());
  if (!relaxed) return 0.0;
  return params_.divergence_relaxation_time > 0.0 ? params_.divergence_relaxation_time
                                                  : grid_.h_min / params_.reference_velocity;
}

void ProjectionSolver::fail(const std::string& reason, const std::string& what, Index node) const {
  std::string where;
  if (node >= 0 && node < grid_.size()) {
    const Vec3& x = grid_.x[static_cast<std::size_t>(node)];
    where = fmt::format(" at node {} ({}, x = ({:.4g}, {:.4g}, {:.4g}))", node,
                        to_string(grid_.origin[static_cast<std::size_t>(node)]), x.x(), x.y(), x.z());
  }
  // The relaxed form's iteration amplifies divergence modes by about Δt/(2τ) times the
  // eigenvalues of G L⁻¹D: a failure at Δt > τ says so.
  const double tau = relaxation_time();
  const std::string hint = tau > 0.0 && dt_ > tau
                               ? fmt::format("; dt = {:.3g} is {:.3g} times the divergence relaxation time {:.3g}: "
                                             "reduce dt or raise divergence_relaxation_time",
                                             dt_, dt_ / tau, tau)
                               : std::string();
  throw FlowDivergence(fmt::format("flow diverged at step {} (t = {:.6g} -> {:.6g}): {}{}{}. The state "
                                   "of the last good step is kept",
                                   state_.step + 1, state_.t, state_.t + dt_, what, where, hint),
                       __FILE__, __LINE__, reason);
}

Vec3 ProjectionSolver::boundary_velocity(std::size_t b, double t) const {
  const Index i = boundary_[b];
  const auto si = static_cast<std::size_t>(i);
  switch (boundary_kind_[b]) {
    case BoundaryKind::no_slip: return Vec3(ug_[0][i], ug_[1][i], ug_[2][i]);
    case BoundaryKind::moving_wall: return grid_.conditions[static_cast<std::size_t>(grid_.boundary_of[si])].velocity;
    case BoundaryKind::velocity: return grid_.conditions[static_cast<std::size_t>(grid_.boundary_of[si])].field(grid_.x[si], t);
    case BoundaryKind::zero_gradient: break;
  }
  FLAPFSI_THROW(InternalError, "flow: boundary node {} has no velocity value (zero-gradient condition)", i);
}

std::vector<Vec3> ProjectionSolver::boundary_values(double t) const {
  std::vector<Vec3> g(boundary_.size(), Vec3::Zero());
  // (serial: the conditions' callbacks are not known to be thread-safe)
  for (std::size_t b = 0; b < boundary_.size(); ++b)
    if (boundary_kind_[b] != BoundaryKind::zero_gradient) g[b] = boundary_velocity(b, t);
  return g;
}

void ProjectionSolver::apply_velocity_boundary(std::array<VecX, 3>& u, double t) const {
  apply_velocity_boundary(u, boundary_values(t));
}

void ProjectionSolver::apply_velocity_boundary(std::array<VecX, 3>& u, const std::vector<Vec3>& g) const {
  const int dim = grid_.dim;
  const auto ops = gfd::node_operators(dim);
  // Dirichlet first, then the zero-normal-gradient nodes (which may use Dirichlet values).
  const auto nb = static_cast<Index>(boundary_.size());
  parallel_rows(nb, [&](Index b) {
    const auto sb = static_cast<std::size_t>(b);
    if (boundary_kind_[sb] == BoundaryKind::zero_gradient) return;
    const Index i = boundary_[sb];
    for (int c = 0; c < dim; ++c) u[static_cast<std::size_t>(c)][i] = g[sb][c];
  });
  // (serial, in boundary_ order: a zero-gradient row reads its neighbours' new values, other
  // zero-gradient rows' among them on an outflow face)
  for (std::size_t b = 0; b < boundary_.size(); ++b) {
    if (boundary_kind_[b] != BoundaryKind::zero_gradient) continue;
    const Index i = boundary_[b];
    const auto si = static_cast<std::size_t>(i);
    // n·∇u = 0: u_i = −Σ_{j≠i} W_ij u_j / W_ii, W = Σ_c n_c d_c.
    const Index m = grid_.stencils.row_size(i);
    const Index* nb_i = grid_.stencils.neighbours(i);
    const Vec3& nrm = grid_.normal[si];
    const double* wc[3];
    for (int c = 0; c < dim; ++c) wc[c] = grid_.stencils.weights(i, ops[static_cast<std::size_t>(c)]);
    for (int a = 0; a < dim; ++a) {
      double wii = 0.0, s = 0.0;
      for (int c = 0; c < dim; ++c) {
        const double* w = wc[c];
        wii += nrm[c] * w[0];
        for (Index j = 1; j < m; ++j) s += nrm[c] * w[j] * u[static_cast<std::size_t>(a)][nb_i[j]];
      }
      u[static_cast<std::size_t>(a)][i] = -s / wii;
    }
  }
}

// out_a = −((u − u^g)·∇) u_a on every node.
void ProjectionSolver::convective(const std::array<VecX, 3>& u, std::array<VecX, 3>& out) const {
  // −Σ_c (u_c − u^g_c) D_c u_a, the terms in c order from 0 (one pass: derivative_sums)
  const int dim = grid_.dim;
  const Index n = grid_.size();
  for (int a = 0; a < dim; ++a) out[static_cast<std::size_t>(a)].resize(n);
  auto value = [&](int a, Index col) { return u[static_cast<std::size_t>(a)][col]; };
  auto combine = [&](Index r, const auto& d) {
    for (int a = 0; a < dim; ++a) out[static_cast<std::size_t>(a)][r] = convective_sum(dim, u, ug_, r, d, a);
  };
  if (dim == 3) derivative_sums<3, 3, false>(grid_.stencils, value, combine);
  else derivative_sums<2, 2, false>(grid_.stencils, value, combine);
}

void ProjectionSolver::boundary_momentum_terms(const std::array<VecX, 3>& v, std::array<VecX, 3>& out) const {
  // The same sums as convective() and the full-field stencil products, row by row on the rows
  // that need them (the pressure's Neumann data reads only the velocity-boundary rows).
  const int dim = grid_.dim;
  if (dim == 3) boundary_momentum_terms<3>(v, out);
  else boundary_momentum_terms<2>(v, out);
}

template <int Dim>
void ProjectionSolver::boundary_momentum_terms(const std::array<VecX, 3>& v, std::array<VecX, 3>& out) const {
  const Index n = grid_.size();
  const gfd::StencilSet& st = grid_.stencils;
  const double nu = 1.0 / params_.reynolds;
  // (only the velocity-boundary rows are written: a buffer of the right size keeps its zeros)
  for (int a = 0; a < Dim; ++a)
    if (out[static_cast<std::size_t>(a)].size() != n) out[static_cast<std::size_t>(a)] = VecX::Zero(n);
  const std::array<const VecX*, 3> vf{&v[0], &v[1], &v[2]};
  double* o[Dim];
  const double* u[Dim];
  const double* g[Dim];
  for (int a = 0; a < Dim; ++a) {
    o[a] = out[static_cast<std::size_t>(a)].data();
    u[a] = v[static_cast<std::size_t>(a)].data();
    g[a] = ug_[static_cast<std::size_t>(a)].data();
  }
  // (D[c][a] = ∂_c f_a at the row)
  derivative_sums_on<Dim, Dim>(st, dirichlet_, vf, [&](Index i, const auto& D) {
    for (int a = 0; a < Dim; ++a) o[a][i] = convective_sum(Dim, u, g, i, D, a);
  });
  if (params_.pressure_bc_viscous == "laplacian") {
    parallel_rows(dirichlet_, [&](Index i) {
      for (int a = 0; a < Dim; ++a)
        out[static_cast<std::size_t>(a)][i] += nu * st.apply(i, gfd::Operator::laplacian, v[static_cast<std::size_t>(a)]);
    });
  } else if (params_.pressure_bc_viscous == "rotational") {
    // ν∇²u = −ν ∇×(∇×u) for ∇·u = 0 (Karniadakis, Israeli & Orszag 1991): the vorticity on
    // the rows the boundary rows' stencils read, then its curl on the boundary rows.
    std::array<VecX, 3>& w = bc_vorticity_;  // written and read on dirichlet_support_ only
    constexpr int nw = Dim == 2 ? 1 : 3;
    double* wv[nw];
    for (int k = 0; k < nw; ++k) {
      if (w[static_cast<std::size_t>(k)].size() != n) w[static_cast<std::size_t>(k)] = VecX::Zero(n);
      wv[k] = w[static_cast<std::size_t>(k)].data();
    }
    derivative_sums_on<Dim, Dim>(st, dirichlet_support_, vf, [&](Index i, const auto& D) {
      if constexpr (Dim == 2) {
        wv[0][i] = D[0][1] - D[1][0];
      } else {
        wv[0][i] = D[1][2] - D[2][1];
        wv[1][i] = D[2][0] - D[0][2];
        wv[2][i] = D[0][1] - D[1][0];
      }
    });
    const std::array<const VecX*, 3> wf{&w[0], &w[1], &w[2]};
    derivative_sums_on<Dim, nw>(st, dirichlet_, wf, [&](Index i, const auto& W) {
      if constexpr (Dim == 2) {
        o[0][i] -= nu * W[1][0];
        o[1][i] += nu * W[0][0];
      } else {
        o[0][i] -= nu * (W[1][2] - W[2][1]);
        o[1][i] -= nu * (W[2][0] - W[0][2]);
        o[2][i] -= nu * (W[0][1] - W[1][0]);
      }
    });
  }
}

void ProjectionSolver::initialise(const VectorField& u0, const ScalarField& p0, double t0) {
  FLAPFSI_CHECK(static_cast<bool>(u0), ConfigError, "flow: initialise needs a velocity field");
  const Index n = grid_.size();
  // The state at t0 and, from the same functions, the two steps before it: the scheme's
  // extrapolations (boundary pressure data, first iterate) then start at their full order when
  // the fields are a known time-dependent solution, and reduce to a constant start otherwise.
  auto fill = [&](FlowState& s, double t) {
    for (int c = 0; c < 3; ++c) s.u[static_cast<std::size_t>(c)] = VecX::Zero(n);
    s.p = VecX::Zero(n);
    s.p_half = VecX::Zero(n);
    for (Index i = 0; i < n; ++i) {
      const Vec3& x = grid_.x[static_cast<std::size_t>(i)];
      const Vec3 v = u0(x, t);
      for (int c = 0; c < grid_.dim; ++c) s.u[static_cast<std::size_t>(c)][i] = v[c];
      s.p[i] = p0 ? p0(x, t) : 0.0;
      s.p_half[i] = p0 ? p0(x, t - 0.5 * dt_) : 0.0;
    }
    s.t = t;
    s.step = 0;
    apply_velocity_boundary(s.u, t);
  };
  fill(previous2_, t0 - 2.0 * dt_);
  fill(previous_, t0 - dt_);
  fill(state_, t0);
  if (params_.project_initial) {
    const double before = divergence().cwiseAbs().maxCoeff();
    const int its = project(previous2_.u, previous2_.t) + project(previous_.u, previous_.t) +
                    project(state_.u, state_.t);
    log::info("flow: initial velocity projected, max |div u| {:.3g} -> {:.3g} ({} pressure iterations)",
              before, divergence().cwiseAbs().maxCoeff(), its);
  }
  have_previous_ = have_previous2_ = true;
  first_change_ = 0.0;
  rate_ = 1.0;
  rate_step_ = -1;
  bc_terms_t_ = std::numeric_limits<double>::quiet_NaN();
  div_state_t_ = std::numeric_limits<double>::quiet_NaN();
}

int ProjectionSolver::project(std::array<VecX, 3>& u, double t) {
  const Index n = grid_.size();
  const auto ops = gfd::node_operators(grid_.dim);
  VecX div = VecX::Zero(n);
  for (int c = 0; c < grid_.dim; ++c) div += grid_.stencils.apply(ops[static_cast<std::size_t>(c)], u[static_cast<std::size_t>(c)]);
  std::vector<double> rhs(static_cast<std::size_t>(n), 0.0);  // boundary rows: homogeneous data
  for (Index i : fluid_) rhs[static_cast<std::size_t>(i)] = div[i];
  int kit = 0;
  VecX phi;
  try {
    phi = pressure_->solve(std::move(rhs), VecX::Zero(n), &kit);
  } catch (const NumericalError& e) {
    FLAPFSI_THROW(NumericalError, "flow: the projection of the initial velocity failed: {}; set "
                                  "project_initial = false or fix the pressure solver settings",
                  e.message());
  }
  for (int c = 0; c < grid_.dim; ++c) {
    const auto sc = static_cast<std::size_t>(c);
    const VecX g = grid_.stencils.apply(ops[sc], phi);
    for (Index i : fluid_) u[sc][i] -= g[i];
  }
  apply_velocity_boundary(u, t);
  return kit;
}

StepReport ProjectionSolver::step() {
  const int dim = grid_.dim;
  const Index n = grid_.size();
  const double dt = dt_;
  const double nu = 1.0 / params_.reynolds;
  const double t1 = state_.t + dt;
  const std::vector<Vec3> g1 = boundary_values(t1);  // the velocity rows' values at t^{n+1}
  const auto ops = gfd::node_operators(dim);
  const gfd::Operator lap = gfd::Operator::laplacian;
  const bool implicit_momentum = params_.momentum == "implicit" ||
                                 (params_.momentum == "auto" && !gfd_fluid_.empty());
  const bool incremental = uses_incremental_form();
  StepReport rep;
  auto t_start = Clock::now();

  // (4a-c) for the Crank–Nicolson pressure q = (pⁿ + p^{n+1})/2 = p^{n+1/2}, in incremental
  // form q^{n+1/2} = q^{n−1/2} + φ (docs/method.md "Projection method" says why).
  // Explicit part: base = uⁿ + Δt/2 F(uⁿ) − Δt ∇q^{n−1/2} on fluid nodes.
  VecX diag;  // ∇²ᵢᵢ, for the point-Jacobi sweeps only
  if (!implicit_momentum) {
    diag.resize(n);
    parallel_rows(n, [&](Index i) { diag[i] = grid_.stencils.weights(i, lap)[0]; });
  }
  std::array<VecX, 3> base, conv, gpn;
  if (incremental) gradient_sums(grid_.stencils, dim, state_.p_half, gpn);  // ∇q^{n−1/2}: incremental form only
  {
    // F(uⁿ) = −((uⁿ − u^g)·∇) uⁿ + ν ∇²uⁿ in one pass: the convective sums (convective()'s)
    // and the Laplacians (StencilSet::apply's) of every component, the same values bitwise.
    for (int a = 0; a < dim; ++a) base[static_cast<std::size_t>(a)].resize(n);
    const double half_dt = 0.5 * dt;
    // (raw pointers and the form flag at compile time: form is part of a vectorised loop)
    const double* un[3] = {state_.u[0].data(), state_.u[1].data(), state_.u[2].data()};
    const double* ug[3] = {ug_[0].data(), ug_[1].data(), ug_[2].data()};
    const double* gq[3] = {gpn[0].data(), gpn[1].data(), gpn[2].data()};
    double* bo[3] = {base[0].data(), base[1].data(), base[2].data()};
    auto value = [&](int a, Index col) { return un[a][col]; };
    auto form = [&](auto incremental_form) {
      return [&, incremental_form](Index r, const auto& d) {
        constexpr int D = static_cast<int>(std::extent_v<std::remove_reference_t<decltype(d)>>) - 1;  // d[D]: the Laplacians
        FLAPFSI_UNROLL
        for (int a = 0; a < D; ++a) {
          const double c = convective_sum(D, un, ug, r, d, a);
          double b = un[a][r] + half_dt * (c + nu * d[D][a]);
          if constexpr (decltype(incremental_form)::value) b -= dt * gq[a][r];
          bo[a][r] = b;
        }
      };
    };
    if (dim == 3) {
      if (incremental) derivative_sums<3, 3, false, true>(grid_.stencils, value, form(std::true_type{}));
      else derivative_sums<3, 3, false, true>(grid_.stencils, value, form(std::false_type{}));
    } else {
      if (incremental) derivative_sums<2, 2, false, true>(grid_.stencils, value, form(std::true_type{}));
      else derivative_sums<2, 2, false, true>(grid_.stencils, value, form(std::false_type{}));
    }
  }
  // Biharmonic filter on the GFD fluid nodes (FlowParams::gfd_filter), a term of the momentum
  // equation taken Crank–Nicolson like the rest: half at uⁿ here, half at the iterate below.
  // Local h⁴ from the Laplacian's diagonal, h_i² = 2 dim / |∇²_ii| (= h² on a lattice), so the
  // filter stays stable on finer cloud layers. Strength α per CFL step Δt_f = cfl h_min / U
  // (α Δt/Δt_f per step): a fixed rate whatever Δt.
  const bool filtering = params_.gfd_filter > 0.0 && !gfd_fluid_.empty();
  const double alpha = params_.gfd_filter * dt / params_.cfl_step(grid_.h_min);
  // ∇²f is needed only where the GFD rows' Laplacian reads it (filter_support_; l1 holds it
  // there and nothing elsewhere). All components in one pass over the rows, each row's pattern
  // read once for them; each sum as StencilSet::apply(i, lap, ·) forms it (the same values).
  std::array<VecX, 3> l1;
  if (filtering)
    for (int a = 0; a < dim; ++a) l1[static_cast<std::size_t>(a)] = VecX(n);
  // out[a] −= weight α h⁴ ∇²∇² f[a] on the GFD rows, a < dim
  auto subtract_filter = [&](const std::array<const VecX*, 3>& f, double weight, const std::array<VecX*, 3>& out) {
    const double* fa[3] = {f[0]->data(), f[1]->data(), dim == 3 ? f[2]->data() : nullptr};
    double* la[3] = {l1[0].data(), l1[1].data(), dim == 3 ? l1[2].data() : nullptr};
    parallel_rows(filter_support_, [&](Index i) {
      double s[3];
      row_sums(grid_.stencils, i, lap, dim, fa, s);
      for (int a = 0; a < dim; ++a) la[a][i] = s[a];
    });
    const auto m = static_cast<Index>(gfd_fluid_.size());
    parallel_rows(m, [&](Index k) {
      const Index i = gfd_fluid_[static_cast<std::size_t>(k)];
      double s[3];
      row_sums(grid_.stencils, i, lap, dim, la, s);
      for (int a = 0; a < dim; ++a)
        (*out[static_cast<std::size_t>(a)])[i] -= weight * alpha * filter_h4_[static_cast<std::size_t>(k)] * s[a];
    });
  };
  if (filtering) subtract_filter({&state_.u[0], &state_.u[1], &state_.u[2]}, 0.5, {&base[0], &base[1], &base[2]});

  // First iterate: u and q extrapolated in time (FlowParams::extrapolation_order; lower when
  // the history is shorter), f(t^{n+1}) ≈ Σ_k c_k f(t^{n−k}).
  const int order = std::min(params_.extrapolation_order, have_previous2_ ? 2 : have_previous_ ? 1 : 0);
  const double c0 = order == 0 ? 1.0 : order == 1 ? 2.0 : 3.0;
  const double c1 = order == 0 ? 0.0 : order == 1 ? -1.0 : -3.0;
  const double c2 = order == 2 ? 1.0 : 0.0;
  auto extrapolated = [&](const VecX& f0, const VecX& f1, const VecX& f2, Index i) {
    double v = c0 * f0[i];
    if (c1 != 0.0) v += c1 * f1[i];
    if (c2 != 0.0) v += c2 * f2[i];
    return v;
  };
  auto extrapolate = [&](const VecX& f0, const VecX& f1, const VecX& f2) {
    VecX out(n);
    parallel_rows(n, [&](Index i) { out[i] = extrapolated(f0, f1, f2, i); });
    return out;
  };
  std::array<VecX, 3> u;
  for (int a = 0; a < dim; ++a) {
    const auto sa = static_cast<std::size_t>(a);
    u[sa] = order == 0 ? state_.u[sa] : extrapolate(state_.u[sa], previous_.u[sa], previous2_.u[sa]);
  }
  for (int a = dim; a < 3; ++a) u[static_cast<std::size_t>(a)] = state_.u[static_cast<std::size_t>(a)];
  apply_velocity_boundary(u, g1);
  // φ: the total and relaxed forms solve for q^{n+1/2} itself, the incremental form for
  // q^{n+1/2} − q^{n−1/2}.
  VecX phi(n);
  parallel_rows(n, [&](Index i) {
    double v = order == 0 ? state_.p_half[i] : extrapolated(state_.p_half, previous_.p_half, previous2_.p_half, i);
    if (incremental) v -= state_.p_half[i];
    phi[i] = v;
  });
  std::array<VecX, 3> gp, ustar, unew;
  // Relaxed total form: τ, and D uⁿ (once per step).
  const double tau = relaxation_time();
  // β = Δt/(2τ): the weight of the iterate's divergence (see relaxed_implicit_divergence).
  const double beta = tau > 0.0 ? 0.5 * dt / tau : 0.0;
  const bool compensate = tau > 0.0 && params_.relaxed_implicit_divergence;
  // (the last step ended by computing it: kept, unless the state came from initialise)
  const bool div_kept = div_state_t_ == state_.t;
  VecX div_fresh;
  if (tau > 0.0 && !div_kept)
    divergence_sums(grid_.stencils, dim, [&](int c, Index col) { return state_.u[static_cast<std::size_t>(c)][col]; }, div_fresh);
  const VecX& div_n = div_kept ? div_state_ : div_fresh;
  rep.seconds_momentum += seconds_since(t_start);

  bool converged = false;
  Index worst = -1;
  bool bc_terms_ready = false;
  const std::array<VecX, 3>& bc_terms = bc_terms_;
  bool gp_ready = false;  // ∇φ of the current φ, kept from the last correction
  double previous_change = 0.0;  // the last iteration's max|Δu|, velocity units (momentum_forcing)
  std::array<std::vector<double>, 3> base_gfd;  // base on the GFD fluid rows before the filter's iterate half
  std::array<VecX, 3> source;    // the fields whose divergence is the Poisson source
  std::vector<double> rhs_boundary;  // the boundary rows' Poisson data, per boundary_ row
  ChangeScan last_scan;  // the last iteration's (its new iterate is the accepted velocity)
  for (int it = 0; it < params_.max_iterations; ++it) {
    auto t0 = Clock::now();
    if (!gp_ready) gradient_sums(grid_.stencils, dim, phi, gp);
    // STEP 1: point-Jacobi sweeps of the Crank–Nicolson momentum equation.
    std::array<VecX, 3> ut;  // the point-Jacobi sweeps' iterate
    if (!implicit_momentum) ut = u;
    if (filtering) {  // base_k = base + the filter's half at the iterate, in place: it differs on the GFD rows only
      const auto m = static_cast<Index>(gfd_fluid_.size());
      for (int a = 0; a < dim; ++a) {
        const auto sa = static_cast<std::size_t>(a);
        if (it == 0) base_gfd[sa].resize(static_cast<std::size_t>(m));
        parallel_rows(m, [&](Index k) {
          const auto sk = static_cast<std::size_t>(k);
          const Index i = gfd_fluid_[sk];
          if (it == 0) base_gfd[sa][sk] = base[sa][i];
          else base[sa][i] = base_gfd[sa][sk];
        });
      }
      subtract_filter({&u[0], &u[1], &u[2]}, 0.5, {&base[0], &base[1], &base[2]});
    }
    const std::array<VecX, 3>& base_k = base;
    int iteration_pressure = 0, iteration_momentum = 0;
    // The previous iteration's max|Δu| (the first: the last step's first), for the forcings.
    const double last_change = it == 0 ? first_change_ : previous_change;
    if (implicit_momentum) {
      iteration_momentum = solve_momentum(u, base_k, gp, g1, ustar, params_.momentum_forcing * last_change);
      rep.momentum_iterations += iteration_momentum;
      // The filter's iterate half taken implicitly on the GFD rows (FlowParams::gfd_filter_sweeps):
      // w = v − ½α h⁴∇⁴(w − u^k), Richardson from w = v; zero correction at the fixed point.
      if (filtering && params_.gfd_filter_sweeps > 0) {
        // All components at once (they do not couple). d = v − u^k is read only on the rows
        // filter_support_'s stencils read (filter_support2_), d0 and corr only on the GFD rows:
        // the fields hold nothing elsewhere.
        std::array<VecX, 3> d, d0, corr;
        for (int a = 0; a < dim; ++a) {
          const auto sa = static_cast<std::size_t>(a);
          d[sa] = VecX(n);
          d0[sa] = VecX(n);
          corr[sa] = VecX(n);
          parallel_rows(filter_support2_, [&](Index i) { d[sa][i] = ustar[sa][i] - u[sa][i]; });
          // w − u^k = (v − u^k) + corr: only the GFD rows change, v stays in ustar's other rows
          // and, for these rows, in d0 = v − u^k.
          parallel_rows(gfd_fluid_, [&](Index i) { d0[sa][i] = d[sa][i]; });
        }
        for (int sweep = 0; sweep < params_.gfd_filter_sweeps; ++sweep) {
          for (int a = 0; a < dim; ++a) parallel_rows(gfd_fluid_, [&](Index i) { corr[static_cast<std::size_t>(a)][i] = 0.0; });
          subtract_filter({&d[0], &d[1], &d[2]}, 0.5, {&corr[0], &corr[1], &corr[2]});
          for (int a = 0; a < dim; ++a) {
            const auto sa = static_cast<std::size_t>(a);
            parallel_rows(gfd_fluid_, [&](Index i) { d[sa][i] = d0[sa][i] + corr[sa][i]; });
          }
        }
        for (int a = 0; a < dim; ++a) {
          const auto sa = static_cast<std::size_t>(a);
          parallel_rows(gfd_fluid_, [&](Index i) { ustar[sa][i] = u[sa][i] + d[sa][i]; });
        }
      }
      // u* = v + Δt ∇φ on fluid and velocity-boundary nodes: solve_momentum added it on the
      // rows it did not leave to the filter (Momentum::raw), here the rest.
      if (!momentum_->raw.empty()) {
        const auto& kind = momentum_->kind;
        parallel_rows(filter_support2_, [&](Index i) {
          const char k = kind[static_cast<std::size_t>(i)];
          if (k == Momentum::fluid || (k == Momentum::velocity && params_.boundary_correction))
            for (int a = 0; a < dim; ++a) ustar[static_cast<std::size_t>(a)][i] += dt * gp[static_cast<std::size_t>(a)][i];
        });
      }
    }
    for (int sweep = 0; sweep < (implicit_momentum ? 0 : params_.momentum_sweeps); ++sweep) {
      convective(ut, conv);
      // Implicit diagonal of F: ν ∇²_ii − κ⁺, κ = Σ_c (u_c − u^g_c) d_c,ii the diagonal of the
      // convective operator, taken where it damps (κ > 0; one-sided GFD rows next to walls,
      // where the explicit part alone stalls the iteration once Δt |∇u| ~ 1).
      VecX fdiag = nu * diag;
      if (!gfd_fluid_.empty()) {
        for (Index i : fluid_) {
          double kappa = 0.0;
          for (int c = 0; c < dim; ++c)
            kappa += (ut[static_cast<std::size_t>(c)][i] - ug_[static_cast<std::size_t>(c)][i]) *
                     grid_.stencils.weights(i, ops[static_cast<std::size_t>(c)])[0];
          if (kappa > 0.0) fdiag[i] -= kappa;
        }
      }
      for (int a = 0; a < dim; ++a) {
        const auto sa = static_cast<std::size_t>(a);
        const VecX lu = grid_.stencils.apply(lap, ut[sa]);
        ustar[sa] = ut[sa];
        for (Index i : fluid_) {
          const double num = base_k[sa][i] + 0.5 * dt * (conv[sa][i] + nu * lu[i] - fdiag[i] * ut[sa][i] -
                                                       fdiag[i] * dt * gp[sa][i]);
          ustar[sa][i] = num / (1.0 - 0.5 * dt * fdiag[i]);
        }
      }
      apply_velocity_boundary(ustar, g1);
      // u* on velocity boundaries: g + Δt/2 ∇p^k, so that u^{n+1} = u* − Δt/2 ∇p^{n+1} holds on
      // every node once the iteration has converged (Kim & Moin 1985). With u* = g there (the
      // paper's STEP 1 read literally) D u* carries an O(Δt/h) source next to the boundary and
      // the scheme drops to first order in time.
      if (params_.boundary_correction) for (Index i : dirichlet_)
        for (int a = 0; a < dim; ++a) ustar[static_cast<std::size_t>(a)][i] += dt * gp[static_cast<std::size_t>(a)][i];
      for (int a = 0; a < dim; ++a) {
        const auto sa = static_cast<std::size_t>(a);
        ut[sa] = ustar[sa];
        for (Index i : fluid_) ut[sa][i] -= dt * gp[sa][i];
      }
      apply_velocity_boundary(ut, g1);
    }
    rep.seconds_momentum += seconds_since(t0);

    // STEP 2: pressure Poisson.
    t0 = Clock::now();
    std::vector<double> rhs(static_cast<std::size_t>(n), 0.0);
    {
      // Source D u*/Δt; relaxed: D(u* − uⁿ)/Δt + D(uⁿ + u)/(2τ)
      //   = D(u*/Δt + u/(2τ)) + (1/(2τ) − 1/Δt) D uⁿ   (u the latest iterate; one divergence).
      // (the source field per node first: its divisions once per node, not once per stencil entry)
      const double two_tau = 2.0 * tau;
      for (int c = 0; c < dim; ++c) source[static_cast<std::size_t>(c)].resize(n);
      parallel_rows(n, [&](Index i) {
        for (int c = 0; c < dim; ++c) {
          const auto sc = static_cast<std::size_t>(c);
          source[sc][i] = tau > 0.0 ? ustar[sc][i] / dt + u[sc][i] / two_tau : ustar[sc][i] / dt;
        }
      });
      // One pass: D(source) (divergence_sums' sums), + k D uⁿ (relaxed), and with the
      // compensation (FlowParams::relaxed_implicit_divergence)
      //   (1 + β) L φ^{k+1} = source + β L φ^k, divided by 1 + β so that the matrix stays L
      // (the fixed point is the same), L φ^k = StencilSet::apply's Laplacian, the same values
      // bitwise. Written on every row; the boundary rows are overwritten below.
      const double k_div = tau > 0.0 ? 0.5 / tau - 1.0 / dt : 0.0;
      // (fields by raw pointers, φ after the source's dim components; the flags at compile
      // time: to_rhs is part of a vectorised loop)
      const double* sf[4] = {source[0].data(), source[1].data(), dim == 3 ? source[2].data() : phi.data(), phi.data()};
      const double* dn = tau > 0.0 ? div_n.data() : nullptr;
      double* rh = rhs.data();
      auto source_value = [&](int c, Index col) { return sf[c][col]; };
      auto to_rhs = [&](auto relaxed, auto with_lphi) {
        return [&, relaxed, with_lphi](Index r, const auto& d) {
          constexpr bool lphi = decltype(with_lphi)::value;
          constexpr int D = static_cast<int>(std::extent_v<std::remove_reference_t<decltype(d)>>) - (lphi ? 1 : 0);
          double s = 0.0;
          FLAPFSI_UNROLL
          for (int c = 0; c < D; ++c) s += d[c][c];
          if constexpr (decltype(relaxed)::value) s += k_div * dn[r];
          if constexpr (lphi) rh[r] = (s + beta * d[D][D]) / (1.0 + beta);
          else rh[r] = s;
        };
      };
      const std::true_type yes;
      const std::false_type no;
      if (dim == 3) {
        if (compensate) derivative_sums<3, 4, true, true>(grid_.stencils, source_value, to_rhs(yes, yes));
        else if (tau > 0.0) derivative_sums<3, 3, true>(grid_.stencils, source_value, to_rhs(yes, no));
        else derivative_sums<3, 3, true>(grid_.stencils, source_value, to_rhs(no, no));
      } else {
        if (compensate) derivative_sums<2, 3, true, true>(grid_.stencils, source_value, to_rhs(yes, yes));
        else if (tau > 0.0) derivative_sums<2, 2, true>(grid_.stencils, source_value, to_rhs(yes, no));
        else derivative_sums<2, 2, true>(grid_.stencils, source_value, to_rhs(no, no));
      }
      // Momentum-equation Neumann data on velocity boundaries at t^{n+1/2}. The convective and
      // viscous terms are extrapolated from the last two steps (3/2 F^n − 1/2 F^{n−1}, second
      // order): taken from the current iterate they feed the pressure back into its own
      // boundary data with a gain of about nu dt / h^2, which stalls the iteration on fine grids.
      if (!bc_terms_ready) {
        bc_terms_ready = true;
        const bool need = std::any_of(boundary_.begin(), boundary_.end(), [&](Index i) {
          return grid_.conditions[static_cast<std::size_t>(grid_.boundary_of[static_cast<std::size_t>(i)])].velocity_dirichlet();
        });
        if (need) {
          std::array<VecX, 3>& now = bc_terms_now_;
          boundary_momentum_terms(state_.u, now);
          // u^{n−1}'s terms: the previous step's uⁿ terms when it computed them (the same values)
          const bool cached = previous_.t == bc_terms_t_;
          if (have_previous_ && !cached) boundary_momentum_terms(previous_.u, bc_terms_old_);
          const std::array<VecX, 3>& older = cached ? bc_terms_last_ : bc_terms_old_;
          for (int a = 0; a < dim; ++a) {
            const auto sa = static_cast<std::size_t>(a);
            if (bc_terms_[sa].size() != n) bc_terms_[sa] = VecX::Zero(n);
            if (have_previous_) parallel_rows(dirichlet_, [&](Index i) { bc_terms_[sa][i] = 1.5 * now[sa][i] - 0.5 * older[sa][i]; });
            else parallel_rows(dirichlet_, [&](Index i) { bc_terms_[sa][i] = now[sa][i]; });
          }
          std::swap(bc_terms_last_, bc_terms_now_);  // the next step's older terms (its buffers reused)
          bc_terms_t_ = state_.t;
        }
      }
      // The boundary rows' data are the same in every iteration of the step (pⁿ, ∇pⁿ, the
      // extrapolated terms, the conditions at tⁿ and t^{n+1}): formed in the first (serially,
      // the callbacks), written in parallel after.
      if (rhs_boundary.size() != boundary_.size()) {
        rhs_boundary.resize(boundary_.size());
        for (std::size_t b = 0; b < boundary_.size(); ++b) {
          const Index i = boundary_[b];
          const auto si = static_cast<std::size_t>(i);
          const auto& bc = grid_.conditions[static_cast<std::size_t>(grid_.boundary_of[si])];
          // Increment data: φ = −pⁿ (p = 0 on outflow), n·∇φ = g − n·∇pⁿ on Neumann rows.
          double npn = 0.0;
          if (incremental)
            for (int a = 0; a < dim; ++a) npn += grid_.normal[si][a] * gpn[static_cast<std::size_t>(a)][i];
          if (bc.pressure_dirichlet()) {
            rhs_boundary[b] = incremental ? -state_.p_half[i] : 0.0;
            continue;
          }
          if (!bc.velocity_dirichlet()) {  // far field: n·∇p = 0
            rhs_boundary[b] = -npn;
            continue;
          }
          Vec3 dudt = Vec3::Zero();
          if (boundary_kind_[b] == BoundaryKind::velocity) {  // (g1[b]: the field at t^{n+1})
            dudt = bc.field_dt ? bc.field_dt(grid_.x[si], state_.t + 0.5 * dt)
                               : (g1[b] - bc.field(grid_.x[si], state_.t)) / dt;
          }
          double g = 0.0;
          for (int a = 0; a < dim; ++a)
            g += grid_.normal[si][a] * (-dudt[a] + bc_terms[static_cast<std::size_t>(a)][i]);
          rhs_boundary[b] = g - npn;
        }
      }
      parallel_rows(static_cast<Index>(boundary_.size()), [&](Index b) {
        rhs[static_cast<std::size_t>(boundary_[static_cast<std::size_t>(b)])] = rhs_boundary[static_cast<std::size_t>(b)];
      });
    }
    VecX phinew;
    try {
      int kit = 0;
      phinew = pressure_->solve(std::move(rhs), phi, &kit,
                                params_.pressure_forcing * M_PI * last_change / (dt * domain_diagonal_));
      rep.pressure_iterations += kit;
      iteration_pressure = kit;
    } catch (const NumericalError& e) {
      fail("pressure", e.message(), -1);
    }
    rep.seconds_pressure += seconds_since(t0);

    // STEP 3: correction.
    t0 = Clock::now();
    gradient_sums(grid_.stencils, dim, phinew, gp);  // also the next iteration's ∇φ
    for (int a = 0; a < dim; ++a) unew[static_cast<std::size_t>(a)].resize(n);
    // u^{k+1} = u* − Δt ∇φ on fluid nodes, u* elsewhere (then the boundary values), and in the
    // same pass the scan of the fluid rows (ChangeScan); the boundary rows' after their values.
    // Largest change and the first node reaching it (component-major order, as a serial scan
    // finds it), largest |u|; a NaN or infinity stops the run at the first node that has one.
    ChangeScan scan;
    {
      const double* us[3] = {ustar[0].data(), ustar[1].data(), ustar[2].data()};
      const double* gq[3] = {gp[0].data(), gp[1].data(), gp[2].data()};
      const double* uo[3] = {u[0].data(), u[1].data(), u[2].data()};
      double* un[3] = {unew[0].data(), unew[1].data(), unew[2].data()};
      const NodeRole* role = grid_.role.data();
#pragma omp parallel if (n > 8192)
      {
        ChangeScan local;
#pragma omp for schedule(static) nowait
        for (Index i = 0; i < n; ++i) {
          const bool fluid = role[i] == NodeRole::fluid;
          double vn[3], vo[3];
          for (int a = 0; a < dim; ++a) {
            vn[a] = fluid ? us[a][i] - dt * gq[a][i] : us[a][i];
            un[a][i] = vn[a];
            vo[a] = uo[a][i];
          }
          if (fluid) local.add(dim, i, vn, vo);
        }
#pragma omp critical(flapfsi_flow_change)
        scan.merge(local);
      }
      gp_ready = true;
      apply_velocity_boundary(unew, g1);
      const auto nb = static_cast<Index>(boundary_.size());
#pragma omp parallel if (nb > 8192)
      {
        ChangeScan local;
#pragma omp for schedule(static) nowait
        for (Index b = 0; b < nb; ++b) {
          const Index i = boundary_[static_cast<std::size_t>(b)];
          double vn[3], vo[3];
          for (int a = 0; a < dim; ++a) {
            vn[a] = un[a][i];
            vo[a] = uo[a][i];
          }
          local.add(dim, i, vn, vo);
        }
#pragma omp critical(flapfsi_flow_change)
        scan.merge(local);
      }
    }
    double change = 0.0;
    const double umax = scan.umax;
    worst = -1;
    for (int a = 0; a < dim; ++a) {
      if (scan.bad[a] >= 0) fail("nan", "a velocity became NaN or infinite", scan.bad[a]);
      if (scan.change[a] > change) {
        change = scan.change[a];
        worst = scan.worst[a];
      }
    }
    last_scan = scan;
    // Contraction rate R (FlowParams::convergence_rate_steps), from the changes in velocity units.
    const long this_step = state_.step + 1;
    if (params_.convergence_rate_steps > 0 && it > 0 && previous_change > 0.0) {
      rate_ = std::max(0.3 * rate_, change / previous_change);
      rate_step_ = this_step;
    }
    // (rate_step_ stays −1 when the test is off)
    const bool rate_usable = rate_step_ >= 0 && this_step - rate_step_ <= params_.convergence_rate_steps;
    const double rate = rate_usable ? std::min(1.0, rate_) : 1.0;
    previous_change = change;
    if (it == 0) first_change_ = change;
    change /= std::max(umax, params_.reference_velocity);
    if (it == 0) rep.first_change = change;
    rep.rate = rate;
    for (int a = 0; a < dim; ++a) std::swap(u[static_cast<std::size_t>(a)], unew[static_cast<std::size_t>(a)]);
    std::swap(phi, phinew);
    rep.iterations = it + 1;
    rep.change = change;
    log::trace("flow step {} iteration {}: change {:.3e} at node {}, rate {:.3g} ({} momentum, {} pressure Krylov iterations)",
               this_step, it, change, worst, rate, iteration_momentum, iteration_pressure);
    rep.seconds_correct += seconds_since(t0);
    // the measured change, or the one predicted for the next iteration
    if (rate * change < params_.tolerance) {
      converged = true;
      break;
    }
  }
  if (!converged) {
    fail("projection",
         fmt::format("the projection iteration did not converge in {} iterations (last change "
                     "{:.3e}, tolerance {:.1e}); reduce dt or the CFL number",
                     params_.max_iterations, rep.change, params_.tolerance),
         worst);
  }
  VecX p_half(n), p(n);
  // Blow-up checks before the step is accepted: the first node with a NaN or infinity, the
  // first node of largest |u| (the velocity's from the last iteration's scan, the pressure's
  // here; threads over rows, combined as a serial scan finds them).
  Index bad = last_scan.bad_speed;
#pragma omp parallel if (n > 8192)
  {
    Index bad_loc = -1;
#pragma omp for schedule(static) nowait
    for (Index i = 0; i < n; ++i) {
      const double q = incremental ? state_.p_half[i] + phi[i] : phi[i];
      p_half[i] = q;
      p[i] = q + 0.5 * (q - state_.p_half[i]);  // extrapolated to t^{n+1}
      if (!std::isfinite(p[i]) && bad_loc < 0) bad_loc = i;
    }
#pragma omp critical(flapfsi_flow_blowup)
    ChangeScan::first_of(bad, bad_loc);
  }
  const double umax2 = last_scan.speed2;
  const Index at = last_scan.fastest;
  if (bad >= 0) fail("nan", "a velocity or pressure became NaN or infinite", bad);
  const double umax = std::sqrt(umax2);
  rep.cfl = umax * dt / grid_.h_min;
  if (rep.cfl > params_.cfl_max) {
    fail("cfl", fmt::format("the CFL number max|u| dt / h_min = {:.3g} exceeds cfl_max = {:.3g} "
                            "(|u| = {:.4g}, dt = {:.4g}, h_min = {:.4g}); reduce dt",
                            rep.cfl, params_.cfl_max, umax, dt, grid_.h_min),
         at);
  }
  // The history moves back by one step; the new state takes this step's fields (moves, no
  // copies of the node fields).
  previous2_ = std::move(previous_);
  have_previous2_ = have_previous_;
  previous_ = std::move(state_);
  have_previous_ = true;
  state_.u = std::move(u);
  state_.p = std::move(p);
  state_.p_half = std::move(p_half);
  state_.t = t1;
  state_.step = previous_.step + 1;
  div_state_ = divergence();  // also the next step's D uⁿ
  div_state_t_ = state_.t;
  {
    double m = 0.0;
    const auto nf = static_cast<Index>(fluid_.size());
#pragma omp parallel for reduction(max : m) schedule(static) if (nf > 8192)
    for (Index k = 0; k < nf; ++k) m = std::max(m, std::abs(div_state_[fluid_[static_cast<std::size_t>(k)]]));
    rep.max_divergence = m;
  }
  return rep;
}

// STEP 1 as one linear system per velocity component for v = u^{n+1} (with u* = v + Δt ∇φ):
//   fluid rows      v − Δt/2 [ν ∇²v − ((ũ − u^g)·∇) v] = base − Δt ∇φ   (Picard: ũ the iterate)
//   velocity rows   v = g(t^{n+1});   zero-gradient rows  n·∇v = 0.
// Returns u* = v + Δt ∇φ on fluid and (with boundary_correction) velocity rows in the pass that
// unpacks v, v itself elsewhere and on Momentum::raw's rows (the caller adds Δt ∇φ there after
// the filter sweeps; a separate pass over the fluid rows was 1.3 % of a developed flow step).
// The matrix is the same for every component: the dim systems are solved as one, A ⊗ I_dim on
// interleaved vectors (before 2026-12-20 one BiCGStab per component), its stopping test on the
// combined residual's 2-norm, which bounds every component's residual. The operator
// (MomentumOperator, made on the first call) applies the lattice runs' rows from ũ − u^g and
// their shared weights; every Picard iterate refills ũ − u^g and the stored rows' entries
// (before 2026-12-21 all rows were stored: a CSR matrix refilled and read whole).
int ProjectionSolver::solve_momentum(const std::array<VecX, 3>& ut, const std::array<VecX, 3>& base,
                                     const std::array<VecX, 3>& gp, const std::vector<Vec3>& g,
                                     std::array<VecX, 3>& v, double atol) {
  const int dim = grid_.dim;
  const Index n = grid_.size();
  const double dt = dt_, nu = 1.0 / params_.reynolds;
  const auto ops = gfd::node_operators(dim);
  if (!momentum_) {
    auto M = std::make_unique<Momentum>();
    M->kind.resize(static_cast<std::size_t>(n));
    for (Index i = 0; i < n; ++i) {
      const auto si = static_cast<std::size_t>(i);
      if (grid_.role[si] == NodeRole::fluid) M->kind[si] = Momentum::fluid;
      else if (grid_.conditions[static_cast<std::size_t>(grid_.boundary_of[si])].velocity_dirichlet())
        M->kind[si] = Momentum::velocity;
      else M->kind[si] = Momentum::zero_gradient;
    }
    // Runs: the stencil spans of fluid rows with the lattice's (2 dim + 1)-point pattern, their
    // patterns (column offsets and weights) merged into classes of equal ones; the other rows
    // stored: velocity rows the identity, zero-gradient rows n·∇, other fluid rows refilled.
    MomentumRows R;
    R.dim = dim;
    R.n = n;
    R.nu = nu;
    R.dt = dt;
    const Index m_lattice = 2 * dim + 1;
    std::map<std::vector<double>, int> class_of;  // offsets then weights -> class
    R.csr.rows = 0;
    R.csr.cols = n;
    R.csr.rowptr.assign(1, 0);
    for (const gfd::StencilSet::Span& sp : grid_.stencils.spans()) {
      bool run = lattice_run(grid_.stencils, sp, dim);  // (a run's rows share its first row's pattern)
      for (Index i = sp.begin; run && i < sp.end; ++i) run = M->kind[static_cast<std::size_t>(i)] == Momentum::fluid;
      if (run) {
        const Index* nb = grid_.stencils.neighbours(sp.begin);
        std::vector<double> key;
        for (Index j = 0; j < m_lattice; ++j) key.push_back(static_cast<double>(nb[j] - sp.begin));
        const double* wl = grid_.stencils.weights(sp.begin, gfd::Operator::laplacian);
        key.insert(key.end(), wl, wl + m_lattice);
        for (int d = 0; d < dim; ++d) {
          const double* wd = grid_.stencils.weights(sp.begin, ops[static_cast<std::size_t>(d)]);
          key.insert(key.end(), wd, wd + m_lattice);
        }
        auto [it, fresh] = class_of.emplace(key, static_cast<int>(class_of.size()));
        if (fresh) {
          for (Index j = 0; j < m_lattice; ++j) R.offsets.push_back(static_cast<int>(nb[j] - sp.begin));
          R.weights.insert(R.weights.end(), key.begin() + m_lattice, key.end());
        }
        R.runs.push_back({sp.begin, sp.end, it->second});
        continue;
      }
      for (Index i = sp.begin; i < sp.end; ++i) {
        const auto si = static_cast<std::size_t>(i);
        const Index m = grid_.stencils.row_size(i);
        const Index* nb = grid_.stencils.neighbours(i);
        R.csr_row.push_back(static_cast<int>(i));
        if (M->kind[si] == Momentum::velocity) {
          R.csr.colind.push_back(static_cast<int>(i));
          R.csr.values.push_back(1.0);
        } else if (M->kind[si] == Momentum::zero_gradient) {  // n·∇ (fixed)
          const std::size_t first = R.csr.values.size();
          for (Index j = 0; j < m; ++j) {
            R.csr.colind.push_back(static_cast<int>(nb[j]));
            R.csr.values.push_back(0.0);
          }
          for (int d = 0; d < dim; ++d) {
            const double* w = grid_.stencils.weights(i, ops[static_cast<std::size_t>(d)]);
            for (Index j = 0; j < m; ++j) R.csr.values[first + static_cast<std::size_t>(j)] += grid_.normal[si][d] * w[j];
          }
        } else {
          M->stored_fluid.push_back(static_cast<Index>(R.csr_row.size()) - 1);
          M->stored_weight_row.push_back(sp.shared ? sp.begin : i);  // a run's rows read its first row's weights
          for (Index j = 0; j < m; ++j) {
            R.csr.colind.push_back(static_cast<int>(nb[j]));
            R.csr.values.push_back(0.0);
          }
        }
        R.csr.rowptr.push_back(static_cast<int>(R.csr.colind.size()));
      }
    }
    R.csr.rows = static_cast<Index>(R.csr_row.size());
    if (params_.gfd_filter > 0.0 && !gfd_fluid_.empty() && params_.gfd_filter_sweeps > 0) {
      M->raw.assign(static_cast<std::size_t>(n), 0);
      for (Index i : filter_support2_) M->raw[static_cast<std::size_t>(i)] = 1;
    }
    M->op = std::make_unique<MomentumOperator<linalg::DefaultSpace>>(std::move(R));
    log::debug("flow: implicit momentum {}", M->op->describe());
    const linalg::SolverParams sp = linalg::SolverParams{}.with_type("bicgstab").with_preconditioner("jacobi")
                                        .with_rtol(params_.momentum_rtol).with_max_iterations(2000)
                                        .with_null_space("none").with_record_history(false)
                                        .with_true_residual(false);  // the projection iteration checks the result
    M->solver = linalg::make_solver<linalg::DefaultSpace>(sp);
    M->b = linalg::Vector<linalg::DefaultSpace>("flapfsi::flow::momentum_b", static_cast<std::size_t>(n * dim));
    M->x = linalg::Vector<linalg::DefaultSpace>("flapfsi::flow::momentum_x", static_cast<std::size_t>(n * dim));
    momentum_ = std::move(M);
  }
  Momentum& M = *momentum_;
  if (M.solver->params().atol != atol) M.solver->set_tolerances(params_.momentum_rtol, atol);
  // The Picard iterate: ũ − u^g on every row (the runs' entries follow from it), the stored
  // fluid rows' entries (picard_entries, as the runs form theirs); in the same pass over the
  // rows the interleaved right-hand side (base − Δt ∇φ on fluid rows, the velocity rows' values
  // below, zero elsewhere) and first iterate ũ.
  auto bh = Kokkos::create_mirror_view(M.b);
  auto xh = Kokkos::create_mirror_view(M.x);
  const std::vector<int>& stored_row = M.op->stored_rows();
  const std::vector<int>& stored_ptr = M.op->stored_rowptr();
  M.op->refill([&](double* a, double* values) {
    const double* u[3] = {ut[0].data(), ut[1].data(), dim == 3 ? ut[2].data() : nullptr};
    const double* g[3] = {ug_[0].data(), ug_[1].data(), dim == 3 ? ug_[2].data() : nullptr};
    parallel_rows(n, [&](Index i) {
      const bool fluid = M.kind[static_cast<std::size_t>(i)] == Momentum::fluid;
      for (int d = 0; d < dim; ++d) {
        const auto sd = static_cast<std::size_t>(d);
        a[dim * i + d] = u[d][i] - g[d][i];
        bh(dim * i + d) = fluid ? base[sd][i] - dt * gp[sd][i] : 0.0;
        xh(dim * i + d) = u[d][i];
      }
    });
    const auto nf = static_cast<Index>(M.stored_fluid.size());
    parallel_rows(nf, [&](Index f) {
      const auto k = static_cast<std::size_t>(M.stored_fluid[static_cast<std::size_t>(f)]);
      const Index i = stored_row[k];
      const Index w_row = M.stored_weight_row[static_cast<std::size_t>(f)];
      const double* wl = grid_.stencils.weights(w_row, gfd::Operator::laplacian);
      const double* wd[3] = {nullptr, nullptr, nullptr};
      for (int d = 0; d < dim; ++d) wd[d] = grid_.stencils.weights(w_row, ops[static_cast<std::size_t>(d)]);
      double ai[3] = {0.0, 0.0, 0.0};
      for (int d = 0; d < dim; ++d) ai[d] = u[d][i] - g[d][i];
      picard_entries(grid_.stencils.row_size(i), dim, wl, wd, ai, nu, dt, values + stored_ptr[k]);
    });
  });
  parallel_rows(static_cast<Index>(boundary_.size()), [&](Index b) {
    const auto sb = static_cast<std::size_t>(b);
    if (boundary_kind_[sb] != BoundaryKind::zero_gradient)
      for (int a = 0; a < dim; ++a) bh(dim * boundary_[sb] + a) = g[sb][a];
  });
  Kokkos::deep_copy(M.b, bh);
  Kokkos::deep_copy(M.x, xh);
  linalg::SolveResult r;
  try {
    r = M.solver->solve(*M.op, M.b, M.x);
  } catch (const NumericalError& e) {  // a Krylov breakdown: the iterate has run away
    fail("momentum", fmt::format("the implicit momentum solve failed: {}; reduce dt", e.message()), -1);
  }
  if (!r.converged) {
    fail("momentum", fmt::format("the implicit momentum solve did not converge: relative residual {:.3e} "
                                 "after {} BiCGStab iterations; reduce dt",
                                 r.relative_residual, r.iterations),
         -1);
  }
  Kokkos::deep_copy(xh, M.x);
  for (int a = 0; a < dim; ++a) v[static_cast<std::size_t>(a)] = VecX(n);
  const bool correct_boundary = params_.boundary_correction;
  const char* raw = M.raw.empty() ? nullptr : M.raw.data();
  parallel_rows(n, [&](Index i) {
    const auto si = static_cast<std::size_t>(i);
    const char k = M.kind[si];
    const bool add = (k == Momentum::fluid || (k == Momentum::velocity && correct_boundary)) && !(raw && raw[si]);
    for (int a = 0; a < dim; ++a) {
      const auto sa = static_cast<std::size_t>(a);
      const double x = xh(dim * i + a);
      v[sa][i] = add ? x + dt * gp[sa][i] : x;
    }
  });
  return r.iterations;
}

VecX ProjectionSolver::divergence() const {
  VecX d;
  divergence_sums(grid_.stencils, grid_.dim, [&](int c, Index col) { return state_.u[static_cast<std::size_t>(c)][col]; }, d);
  return d;
}

std::vector<PartLoad> ProjectionSolver::loads(const Vec3& about) const {
  const int dim = grid_.dim;
  const double nu = 1.0 / params_.reynolds;
  const auto ops = gfd::node_operators(dim);
  const gfd::StencilSet& ts = grid_.traction_stencils;
  std::vector<PartLoad> out;
  for (Index k = 0; k < ts.rows(); ++k) {
    const Index i = ts.node(k);
    const auto si = static_cast<std::size_t>(i);
    const int part = grid_.part[si];
    auto it = std::find_if(out.begin(), out.end(), [&](const PartLoad& l) { return l.part == part; });
    if (it == out.end()) {
      out.push_back(PartLoad{});
      out.back().part = part;
      it = out.end() - 1;
    }
    Mat3 G = Mat3::Zero();  // G(a, c) = d u_a / d x_c, from the fit's full degree
    for (int a = 0; a < dim; ++a)
      for (int c = 0; c < dim; ++c)
        G(a, c) = ts.apply(k, ops[static_cast<std::size_t>(c)], state_.u[static_cast<std::size_t>(a)]);
    const Vec3 n_body = -grid_.normal[si];  // out of the body into the fluid
    const double w = grid_.surface_weight[si];
    const Vec3 fp = -state_.p[i] * n_body * w;
    // Viscous traction: its tangential part only. On a rigidly moving no-slip wall of an
    // incompressible flow the normal part 2ν (n·∇u·n) vanishes exactly (∂u_n/∂n = −∇_s·u_t =
    // 0); the discrete one does not and biased the drag (docs/method.md).
    Vec3 tv = nu * (G + G.transpose()) * n_body;
    tv -= n_body.dot(tv) * n_body;
    const Vec3 fv = tv * w;
    it->force_pressure += fp;
    it->force_viscous += fv;
    it->force += fp + fv;
    it->moment += (grid_.x[si] - about).cross(fp + fv);
  }
  std::sort(out.begin(), out.end(), [](const PartLoad& a, const PartLoad& b) { return a.part < b.part; });
  return out;
}

std::size_t ProjectionSolver::memory_bytes() const {
  const std::size_t n = static_cast<std::size_t>(grid_.size());
  std::size_t b = grid_.stencils.memory_bytes();
  b += n * (sizeof(Vec3) * 2 + sizeof(NodeRole) + sizeof(NodeOrigin) + 2 * sizeof(int) + sizeof(double) + sizeof(Index));
  // u (3 components), p and p^{n+1/2} of the state and the two before it; u^g; the kept
  // boundary momentum terms (3) and divergence (1)
  b += n * sizeof(double) * (3 * (3 + 2) + 3 + 3 + 1);
  const Pressure& P = *pressure_;
  b += P.A.values.size() * (sizeof(double) + sizeof(int)) + P.A.rowptr.size() * sizeof(int);
  if (P.lu) b += P.lu->memory_bytes();
  if (const auto* H = dynamic_cast<const linalg::HybridOperator<>*>(P.op.get())) b += H->memory_bytes();
  b += P.left.size() * sizeof(double);
  return b;
}

}  // namespace flapfsi::flow
