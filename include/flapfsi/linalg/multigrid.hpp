// Geometric multigrid V-cycle preconditioner for the Cartesian StencilOperator
// (cell-centred grids, DESIGN.md §3: "multigrid on the Cartesian block").
//
// Levels halve every extent (2D: nx, ny; 3D: nx, ny, nz) while all are even
// and the coarse ones stay >= 2; the coarse operators are the same stencil
// rediscretised with 2h (same boundary types and shift). Smoother:
// red-black Gauss–Seidel (pre: red then black; post: black then red, so the
// V-cycle is symmetric and usable with CG). Restriction: full weighting of the
// cell-centred grid (mean of the 4 or 8 children). Prolongation: bi/trilinear
// (weights 3/4, 1/4 per direction) with the boundary's ghost rule (Dirichlet:
// ghost = −u, Neumann: ghost = u). Coarsest level: mg_coarse_sweeps sweeps;
// for the all-Neumann problem its right-hand side and result are projected to
// zero mean.
#pragma once

#include "flapfsi/core/error.hpp"
#include "flapfsi/linalg/hybrid.hpp"
#include "flapfsi/linalg/solver.hpp"
#include "flapfsi/linalg/stencil.hpp"

#include <string>
#include <vector>

namespace flapfsi::linalg {

/// One red-black Gauss–Seidel half sweep on cells with (i + j + k) % 2 == color.
template <class Space>
void rbgs_half_sweep(const StencilCoeffs& c, const Vector<Space>& b, const Vector<Space>& x,
                     int color) {
  if constexpr (host_space_v<Space>) {
    Kokkos::parallel_for(
        "flapfsi::linalg::rbgs", Kokkos::RangePolicy<Space>(0, c.ny * c.nz),
        KOKKOS_LAMBDA(const int line) {
          const int j = line % c.ny, k = line / c.ny;
          for (int i = (j + k + color) & 1; i < c.nx; i += 2) {
            double d, s;
            detail::stencil_row(c, x, i, j, k, d, s);
            const int id = i + c.nx * (j + c.ny * k);
            x(id) = (b(id) + s) / d;
          }
        });
  } else {
    Kokkos::parallel_for(
        "flapfsi::linalg::rbgs", Kokkos::RangePolicy<Space>(0, c.nx * c.ny * c.nz),
        KOKKOS_LAMBDA(const int id) {
          const int i = id % c.nx, j = (id / c.nx) % c.ny, k = id / (c.nx * c.ny);
          if (((i + j + k) & 1) != color) return;
          double d, s;
          detail::stencil_row(c, x, i, j, k, d, s);
          x(id) = (b(id) + s) / d;
        });
  }
}

/// Coarse b = mean of the fine children of r.
template <class Space>
void mg_restrict(const StencilCoeffs& f, const StencilCoeffs& cc, const Vector<Space>& r,
                 const Vector<Space>& bc) {
  const int rz = f.nz == 1 ? 1 : 2;
  const double w = 1.0 / (4.0 * rz);
  Kokkos::parallel_for(
      "flapfsi::linalg::mg_restrict", Policy3<Space>({0, 0, 0}, {cc.nz, cc.ny, cc.nx}),
      KOKKOS_LAMBDA(const int K, const int J, const int I) {
        double s = 0.0;
        for (int c = 0; c < rz; ++c)
          for (int b = 0; b < 2; ++b)
            for (int a = 0; a < 2; ++a)
              s += r((2 * I + a) + f.nx * ((2 * J + b) + f.ny * (rz * K + c)));
        bc(I + cc.nx * (J + cc.ny * K)) = w * s;
      });
}

/// x += P xc (bi/trilinear, cell-centred). neumann[f]: face f is Neumann.
struct MgFaces {
  int neumann[6];
};

template <class Space>
void mg_prolong_add(const StencilCoeffs& f, const StencilCoeffs& cc, const MgFaces faces,
                    const Vector<Space>& xc, const Vector<Space>& x) {
  const bool three_d = f.nz > 1;
  Kokkos::parallel_for(
      "flapfsi::linalg::mg_prolong", Policy3<Space>({0, 0, 0}, {f.nz, f.ny, f.nx}),
      KOKKOS_LAMBDA(const int k, const int j, const int i) {
        // Per direction: parent P, neighbour N (or the parent with a sign outside).
        int idx[3][2];
        double sgn[3][2];
        const int fi[3] = {i, j, k};
        const int nc[3] = {cc.nx, cc.ny, cc.nz};
        const int dims = three_d ? 3 : 2;
        for (int d = 0; d < 3; ++d) {
          if (d >= dims) {
            idx[d][0] = idx[d][1] = 0;
            sgn[d][0] = sgn[d][1] = 0.0;
            continue;
          }
          const int P = fi[d] / 2;
          const int N = (fi[d] & 1) ? P + 1 : P - 1;
          idx[d][0] = P;
          sgn[d][0] = 0.75;
          if (N < 0 || N >= nc[d]) {
            const int face = 2 * d + (N < 0 ? 0 : 1);
            idx[d][1] = P;
            sgn[d][1] = faces.neumann[face] ? 0.25 : -0.25;
          } else {
            idx[d][1] = N;
            sgn[d][1] = 0.25;
          }
        }
        double v = 0.0;
        const int nzc = dims == 3 ? 2 : 1;
        for (int c = 0; c < nzc; ++c) {
          const double wz = dims == 3 ? sgn[2][c] : 1.0;
          for (int b = 0; b < 2; ++b)
            for (int a = 0; a < 2; ++a)
              v += sgn[0][a] * sgn[1][b] * wz *
                   xc(idx[0][a] + cc.nx * (idx[1][b] + cc.ny * idx[2][c]));
        }
        x(i + f.nx * (j + f.ny * k)) += v;
      });
}

template <class Space = DefaultSpace>
class MultigridPreconditioner final : public Preconditioner<Space> {
 public:
  explicit MultigridPreconditioner(const SolverParams& params) : params_(params) {}

  void setup(const LinearOperator<Space>& A) override {
    if (const auto* H = dynamic_cast<const HybridOperator<Space>*>(&A)) {
      if (!hybrid_) hybrid_ = std::make_shared<HybridMultigrid<Space>>(params_);
      hybrid_->setup(*H);
      return;
    }
    hybrid_.reset();
    const auto* S = dynamic_cast<const StencilOperator<Space>*>(&A);
    FLAPFSI_CHECK(S != nullptr, ConfigError,
                  "multigrid preconditioner: expected a StencilOperator or a HybridOperator (a "
                  "Cartesian block), got {}; use preconditioner \"jacobi\" for assembled matrices",
                  A.describe());
    levels_.clear();
    StencilGrid g = S->grid();
    const int max_levels = params_.mg_max_levels > 0 ? params_.mg_max_levels : 64;
    while (true) {
      Level L;
      L.grid = g;
      L.c = stencil_coeffs(g);
      if (!levels_.empty()) {  // level 0 works on the caller's r and z
        L.b = Vector<Space>("mg_b", static_cast<size_t>(g.size()));
        L.x = Vector<Space>("mg_x", static_cast<size_t>(g.size()));
      }
      L.r = Vector<Space>("mg_r", static_cast<size_t>(g.size()));
      levels_.push_back(L);
      const bool even = g.nx % 2 == 0 && g.ny % 2 == 0 && (g.dim() == 2 || g.nz % 2 == 0);
      const bool big = g.nx >= 4 && g.ny >= 4 && (g.dim() == 2 || g.nz >= 4);
      if (!even || !big || static_cast<int>(levels_.size()) >= max_levels) break;
      g.nx /= 2;
      g.ny /= 2;
      g.hx *= 2.0;
      g.hy *= 2.0;
      if (g.dim() == 3) {
        g.nz /= 2;
        g.hz *= 2.0;
      }
    }
    for (int f = 0; f < 6; ++f) faces_.neumann[f] = S->grid().bc[f] == Boundary::neumann ? 1 : 0;
    singular_ = S->grid().all_neumann();
  }

  void apply(const Vector<Space>& r, const Vector<Space>& z) const override {
    if (hybrid_) {
      hybrid_->apply(r, z);
      return;
    }
    FLAPFSI_CHECK(!levels_.empty(), InternalError, "multigrid: apply() before setup()");
    vcycle(0, r, z);
  }
  std::string name() const override { return "multigrid"; }
  int levels() const { return hybrid_ ? hybrid_->levels() : static_cast<int>(levels_.size()); }

 private:
  struct Level {
    StencilGrid grid;
    StencilCoeffs c;
    Vector<Space> b, x, r;
  };

  void smooth(const StencilCoeffs& c, const Vector<Space>& b, const Vector<Space>& x, int sweeps,
              bool reverse) const {
    for (int s = 0; s < sweeps; ++s) {
      rbgs_half_sweep<Space>(c, b, x, reverse ? 1 : 0);
      rbgs_half_sweep<Space>(c, b, x, reverse ? 0 : 1);
    }
  }

  void vcycle(size_t l, const Vector<Space>& b, const Vector<Space>& x) const {
    const Level& L = levels_[l];
    Kokkos::deep_copy(x, 0.0);
    if (l + 1 == levels_.size()) {
      if (singular_ && l > 0) project_zero_mean<Space>(b);
      // symmetric: half the sweeps forward, half backward
      const int half = (params_.mg_coarse_sweeps + 1) / 2;
      smooth(L.c, b, x, half, false);
      smooth(L.c, b, x, half, true);
      if (singular_) project_zero_mean<Space>(x);
      return;
    }
    const Level& C = levels_[l + 1];
    smooth(L.c, b, x, params_.mg_pre_sweeps, false);
    stencil_residual<Space>(L.c, b, x, L.r);
    mg_restrict<Space>(L.c, C.c, L.r, C.b);
    vcycle(l + 1, C.b, C.x);
    mg_prolong_add<Space>(L.c, C.c, faces_, C.x, x);
    smooth(L.c, b, x, params_.mg_post_sweeps, true);
  }

  SolverParams params_;
  std::vector<Level> levels_;
  MgFaces faces_{};
  bool singular_ = false;
  std::shared_ptr<HybridMultigrid<Space>> hybrid_;  // set when preconditioning a HybridOperator
};

}  // namespace flapfsi::linalg
