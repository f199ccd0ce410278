// The hybrid operator of the reference method's pressure system (DESIGN.md §3): a
// matrix-free Laplacian on the rows of a uniform vertex lattice (the Cartesian block) plus
// CSR rows for everything else (box-boundary rows, Cartesian interface rows, meshless rows),
// and the vertex-centred geometric multigrid that preconditions its Cartesian block.
//
// Unknowns: the lattice nodes first, in lattice order (node (i, j, k) has index
// i + nx (j + ny k)), then `extra` unknowns that have no lattice node (meshless nodes).
// Every lattice node is one of
//   RowKind::stencil   y_i = stencil_scale · (∇²_h x)_i, the 5-/7-point Laplacian with all
//                      lattice neighbours (the node must not lie on the lattice boundary);
//   RowKind::csr       an assembled row (any columns);
//   RowKind::inactive  y_i = x_i (a hole: a lattice node covered by a solid or a cloud).
// Extra unknowns always have assembled rows.
//
// The multigrid works on the whole lattice with the discrete Laplacian A_L = −∇²_h
// (vertex-centred: a Neumann face mirrors the interior neighbour, u_{−1} = u_1; a Dirichlet
// face makes its nodes identity rows). As a preconditioner of the hybrid operator it maps
// the residual of lattice row i into A_L's units with a weight `lattice_weight[i]`
// (−1/stencil_scale on stencil rows; 2/h on a one-sided Neumann row n·∇p = g, which is what
// the mirror row (2p₀ − 2p₁)/h² ≈ (2/h) ∂p/∂n says; 0 hands the row to Jacobi), runs one
// V-cycle on the lattice, reads the correction back on the lattice rows it fed and applies
// Jacobi (z_i = r_i / A_ii) on every other row, then (mg_block_direct, default) solves the
// block B of assembled rows that the V-cycle does not see (weight 0, more than one entry:
// meshless, surface and extra unknowns) exactly, z_B += A_BB⁻¹ (r − A z)_B, with a host LU
// factorised once per operator (hole systems 2-D 257²: 58 -> 23 BiCGStab iterations; a CUDA
// build copies r and z to the host for it) — or approximately with an incomplete LU
// (mg_block_factor = "ilut", IncompleteLu) where the exact factors would not fit in memory —
// then mg_assembled_sweeps damped Jacobi sweeps (mg_assembled_omega) of the true assembled
// rows on z, which reconciles the V-cycle's mirror boundary rows with the one-sided ones and smooths the meshless rows against their
// lattice neighbours (default 2 sweeps, omega 0.6: 35–45 % fewer BiCGStab iterations on the
// flow cases measured; 1 sweep with omega 1 was worse than none). Inactive lattice nodes are fluid to the
// multigrid (a fictitious-domain approximation): the Krylov method corrects the difference.
// When every lattice face is Neumann the lattice problem is singular (constants); solve the
// singular hybrid system itself with a compatible right-hand side (b in the range of A, as the
// flow solver makes it) rather than a pinned one: the V-cycle returns zero-mean corrections and
// the Krylov space stays in the range of A. (Pinning a node instead puts a point source at the
// pin into every incompatible Krylov vector, which no lattice smoother represents; measured:
// BiCGStab diverges.)
#pragma once

#include "flapfsi/core/error.hpp"
#include "flapfsi/core/log.hpp"
#include "flapfsi/linalg/direct.hpp"
#include "flapfsi/linalg/incomplete_lu.hpp"
#include "flapfsi/linalg/operator.hpp"
#include "flapfsi/linalg/solver.hpp"
#include "flapfsi/linalg/stencil.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

namespace flapfsi::linalg {

/// A uniform vertex lattice: nx × ny (× nz) nodes with spacing h, a boundary type per face.
struct VertexLattice {
  int nx = 3, ny = 3, nz = 1;  ///< nodes per direction; nz = 1 is 2-D
  double h = 1.0;
  std::array<Boundary, 6> bc{Boundary::neumann, Boundary::neumann, Boundary::neumann,
                             Boundary::neumann, Boundary::neumann, Boundary::neumann};

  int dim() const { return nz == 1 ? 2 : 3; }
  Index size() const { return static_cast<Index>(nx) * ny * nz; }
  bool all_neumann() const;
  /// ConfigError for fewer than 3 nodes per direction (nz: 1 or >= 3) or h <= 0.
  void validate() const;
};

/// Plain-data form captured by kernels.
struct VertexCoeffs {
  int nx, ny, nz;
  double c;          ///< 1 / h²
  int dirichlet[6];  ///< face f is Dirichlet
};

VertexCoeffs vertex_coeffs(const VertexLattice& lattice);
/// A_L of detail::vertex_row assembled (mirrored neighbours summed, identity on Dirichlet
/// nodes): the coarsest multigrid level's matrix for its direct solve.
HostCsr vertex_csr(const VertexCoeffs& c);

namespace detail {
KOKKOS_INLINE_FUNCTION bool vertex_fixed(const VertexCoeffs& c, int i, int j, int k) {
  return (i == 0 && c.dirichlet[0]) || (i == c.nx - 1 && c.dirichlet[1]) ||
         (j == 0 && c.dirichlet[2]) || (j == c.ny - 1 && c.dirichlet[3]) ||
         (c.nz > 1 && ((k == 0 && c.dirichlet[4]) || (k == c.nz - 1 && c.dirichlet[5])));
}

/// Row (i, j, k) of A_L = −∇²_h: A x = d x_id − s.
template <class View>
KOKKOS_INLINE_FUNCTION void vertex_row(const VertexCoeffs& c, const View& x, int i, int j, int k,
                                       double& d, double& s) {
  if (vertex_fixed(c, i, j, k)) {
    d = 1.0;
    s = 0.0;
    return;
  }
  const int sy = c.nx, sz = c.nx * c.ny;
  const int id = i + sy * j + sz * k;
  double acc = (i > 0 ? x(id - 1) : x(id + 1)) + (i < c.nx - 1 ? x(id + 1) : x(id - 1)) +
               (j > 0 ? x(id - sy) : x(id + sy)) + (j < c.ny - 1 ? x(id + sy) : x(id - sy));
  int dirs = 2;
  if (c.nz > 1) {
    acc += (k > 0 ? x(id - sz) : x(id + sz)) + (k < c.nz - 1 ? x(id + sz) : x(id - sz));
    dirs = 3;
  }
  d = 2.0 * dirs * c.c;
  s = c.c * acc;
}

KOKKOS_INLINE_FUNCTION int vertex_mirror(int i, int n) { return i < 0 ? -i : (i >= n ? 2 * (n - 1) - i : i); }
}  // namespace detail

namespace detail {
/// Whether line (j, k) lies inside the lattice (not on a y or z face): its nodes 0 < i < nx − 1
/// are plain rows with all neighbours present.
KOKKOS_INLINE_FUNCTION bool vertex_interior_line(const VertexCoeffs& c, int j, int k) {
  return j > 0 && j < c.ny - 1 && (c.nz == 1 || (k > 0 && k < c.nz - 1));
}
/// vertex_row's s / c for a node with all neighbours present, summed in vertex_row's order.
template <class View>
KOKKOS_INLINE_FUNCTION double vertex_interior_sum(const View& x, int id, int sy, int sz, bool three_d) {
  double acc = x(id - 1) + x(id + 1) + x(id - sy) + x(id + sy);
  if (three_d) acc += x(id - sz) + x(id + sz);
  return acc;
}
}  // namespace detail

namespace detail {
/// The nodes of lattice line `line` (j = line % ny, k = line / ny) with (i + j + k) % 2 == color
/// of a red-black Gauss–Seidel half sweep of A_L x = b. Lines inside the lattice skip
/// vertex_row's face tests on their interior nodes (the same sums in the same order, so the
/// same result bitwise). from_zero: the other colour's nodes hold zeros, so x = (b + 0) / d
/// without reading x (what the sweep gives on a zeroed x, bitwise; x need not be zeroed).
template <class Space>
KOKKOS_INLINE_FUNCTION void vertex_rbgs_line(const VertexCoeffs& c, const Vector<Space>& b,
                                             const Vector<Space>& x, int line, int color,
                                             bool from_zero = false) {
  const int j = line % c.ny, k = line / c.ny;
  const int first = (j + k + color) & 1;
  if (from_zero) {
    const double d = 2.0 * (c.nz > 1 ? 3 : 2) * c.c;  // vertex_row's d off the Dirichlet nodes
    for (int i = first; i < c.nx; i += 2) {
      const int id = i + c.nx * line;
      x(id) = (b(id) + 0.0) / (vertex_fixed(c, i, j, k) ? 1.0 : d);
    }
    return;
  }
  auto row = [&](int i) {
    double d, s;
    vertex_row(c, x, i, j, k, d, s);
    const int id = i + c.nx * line;
    x(id) = (b(id) + s) / d;
  };
  if (!vertex_interior_line(c, j, k)) {
    for (int i = first; i < c.nx; i += 2) row(i);
    return;
  }
  const bool three_d = c.nz > 1;
  const int sy = c.nx, sz = c.nx * c.ny;
  const double d = 2.0 * (three_d ? 3 : 2) * c.c;
  int i = first;
  if (i == 0) {
    row(0);
    i = 2;
  }
  for (; i < c.nx - 1; i += 2) {
    const int id = i + c.nx * line;
    x(id) = (b(id) + c.c * vertex_interior_sum(x, id, sy, sz, three_d)) / d;
  }
  if (i == c.nx - 1) row(i);
}
}  // namespace detail

/// One red-black Gauss–Seidel half sweep of A_L x = b on nodes with (i + j + k) % 2 == color.
/// from_zero: as on a zeroed x (see detail::vertex_rbgs_line).
template <class Space>
void vertex_rbgs_half_sweep(const VertexCoeffs& c, const Vector<Space>& b, const Vector<Space>& x,
                            int color, bool from_zero = false) {
  Kokkos::parallel_for(
      "flapfsi::linalg::vertex_rbgs", Kokkos::RangePolicy<Space>(0, c.ny * c.nz),
      KOKKOS_LAMBDA(const int line) { detail::vertex_rbgs_line<Space>(c, b, x, line, color, from_zero); });
}

/// One red-black Gauss–Seidel sweep of A_L x = b: the half sweep of colour `first`, then that of
/// 1 − first; bitwise what the two half sweeps give. from_zero: as on a zeroed x, whatever x
/// holds (every node is written: the V-cycle's first sweep needs no zero fill). On host spaces
/// by planes (k = const in 3-D, lines in 2-D), in one pass: each thread takes a block of planes and updates plane p's first
/// colour, then plane p − 1's second (which reads only first-colour nodes of planes p − 2..p, all
/// updated by then; plane p + 1's first colour still reads plane p's old second colour); the
/// second colour of each block's first and last plane, which read the neighbouring block's
/// planes, follows after all blocks. x and b are so read once per sweep instead of twice (the
/// smoother was 9 % of a developed flow step at 2·10⁶ nodes). Device spaces, and lattices with
/// fewer than 8 planes per thread, run the two half sweeps.
template <class Space>
void vertex_rbgs_sweep(const VertexCoeffs& c, const Vector<Space>& b, const Vector<Space>& x,
                       int first, bool from_zero = false) {
  const int second = 1 - first;
  if constexpr (host_space_v<Space>) {
    const int planes = c.nz > 1 ? c.nz : c.ny;
    const int lines_per_plane = c.nz > 1 ? c.ny : 1;
    const int blocks = std::min(static_cast<int>(Space().concurrency()), planes / 8);
    if (blocks >= 1) {
      auto plane = [=](int p, int color) {
        const bool zero = from_zero && color == first;
        for (int l = 0; l < lines_per_plane; ++l)
          detail::vertex_rbgs_line<Space>(c, b, x, p * lines_per_plane + l, color, zero);
      };
      auto block = [=](int t, int& p0, int& p1) {
        p0 = static_cast<int>(static_cast<long>(planes) * t / blocks);
        p1 = static_cast<int>(static_cast<long>(planes) * (t + 1) / blocks);
      };
      Kokkos::parallel_for(
          "flapfsi::linalg::vertex_rbgs_planes", Kokkos::RangePolicy<Space>(0, blocks), [=](const int t) {
            int p0, p1;
            block(t, p0, p1);
            for (int p = p0; p < p1; ++p) {
              plane(p, first);
              if (p - 1 > p0) plane(p - 1, second);
            }
          });
      Kokkos::parallel_for(
          "flapfsi::linalg::vertex_rbgs_block_ends", Kokkos::RangePolicy<Space>(0, blocks), [=](const int t) {
            int p0, p1;
            block(t, p0, p1);
            plane(p0, second);
            if (p1 - 1 > p0) plane(p1 - 1, second);
          });
      return;
    }
  }
  vertex_rbgs_half_sweep<Space>(c, b, x, first, from_zero);
  vertex_rbgs_half_sweep<Space>(c, b, x, second);
}

/// r = b − A_L x.
template <class Space>
void vertex_residual(const VertexCoeffs& c, const Vector<Space>& b, const Vector<Space>& x,
                     const Vector<Space>& r) {
  Kokkos::parallel_for(
      "flapfsi::linalg::vertex_residual", Kokkos::RangePolicy<Space>(0, c.ny * c.nz),
      KOKKOS_LAMBDA(const int line) {
        const int j = line % c.ny, k = line / c.ny;
        auto row = [&](int i) {
          double d, s;
          detail::vertex_row(c, x, i, j, k, d, s);
          const int id = i + c.nx * line;
          r(id) = b(id) - (d * x(id) - s);
        };
        if (!detail::vertex_interior_line(c, j, k)) {
          for (int i = 0; i < c.nx; ++i) row(i);
          return;
        }
        const bool three_d = c.nz > 1;
        const int sy = c.nx, sz = c.nx * c.ny;
        const double d = 2.0 * (three_d ? 3 : 2) * c.c;
        row(0);
        for (int i = 1; i < c.nx - 1; ++i) {
          const int id = i + c.nx * line;
          r(id) = b(id) - (d * x(id) - c.c * detail::vertex_interior_sum(x, id, sy, sz, three_d));
        }
        row(c.nx - 1);
      });
}

/// Coarse b = full weighting (1/4, 1/2, 1/4 per direction, mirrored at the faces) of r;
/// zero on Dirichlet nodes. By coarse lines: nodes off the faces take their 9 or 27 fine
/// neighbours at fixed offsets (the same products summed in the same order as the mirrored
/// form, so the same result bitwise; the per-node index arithmetic of the mirrored form made
/// this 3.7 % of a developed flow step at 2·10⁶ nodes).
template <class Space>
void vertex_restrict(const VertexCoeffs& f, const VertexCoeffs& cc, const Vector<Space>& r,
                     const Vector<Space>& bc) {
  Kokkos::parallel_for(
      "flapfsi::linalg::vertex_restrict", Kokkos::RangePolicy<Space>(0, cc.ny * cc.nz),
      KOKKOS_LAMBDA(const int cline) {
        const int J = cline % cc.ny, K = cline / cc.ny;
        const double w[3] = {0.25, 0.5, 0.25};
        const int kr = f.nz > 1 ? 1 : 0;
        // Σ over the 3 (x 3) x 3 fine neighbours (a, b, c) of fine_index(a, b, c), in one order
        auto weighted = [&](const auto& fine_index) {
          double s = 0.0;
          for (int c = -kr; c <= kr; ++c) {
            const double wz = kr ? w[c + 1] : 1.0;
            for (int b = -1; b <= 1; ++b)
              for (int a = -1; a <= 1; ++a) s += wz * w[b + 1] * w[a + 1] * r(fine_index(a, b, c));
          }
          return s;
        };
        auto mirrored = [&](int I) {
          const int id = I + cc.nx * cline;
          bc(id) = detail::vertex_fixed(cc, I, J, K) ? 0.0 : weighted([&](int a, int b, int c) {
            return detail::vertex_mirror(2 * I + a, f.nx) +
                   f.nx * (detail::vertex_mirror(2 * J + b, f.ny) + f.ny * detail::vertex_mirror(2 * K + c, f.nz));
          });
        };
        if (!detail::vertex_interior_line(cc, J, K)) {
          for (int I = 0; I < cc.nx; ++I) mirrored(I);
          return;
        }
        mirrored(0);
        const int sy = f.nx, sz = f.nx * f.ny;
        for (int I = 1; I < cc.nx - 1; ++I) {
          const int centre = 2 * I + f.nx * (2 * J + f.ny * 2 * K);
          bc(I + cc.nx * cline) = weighted([&](int a, int b, int c) { return centre + a + sy * b + sz * c; });
        }
        mirrored(cc.nx - 1);
      });
}

/// x += P xc (linear interpolation: coincident nodes copy, midpoints average).
template <class Space>
void vertex_prolong_add(const VertexCoeffs& f, const VertexCoeffs& cc, const Vector<Space>& xc,
                        const Vector<Space>& x) {
  Kokkos::parallel_for(
      "flapfsi::linalg::vertex_prolong", Kokkos::RangePolicy<Space>(0, f.ny * f.nz),
      KOKKOS_LAMBDA(const int line) {
        const int j = line % f.ny, k = line / f.ny;
        const int J0 = j / 2, J1 = (j & 1) ? J0 + 1 : J0;
        const int K0 = k / 2, K1 = (k & 1) ? K0 + 1 : K0;
        const double wj = (j & 1) ? 0.5 : 1.0, wk = (k & 1) ? 0.5 : 1.0;
        const int nj = (j & 1) ? 2 : 1, nk = (k & 1) ? 2 : 1;
        // the coarse lines' starts; even i = 2I copies coarse node I, odd i averages I and I + 1
        // (per term in the order c, b, a, as the general form sums them: the same values)
        int start[2][2];
        for (int c = 0; c < 2; ++c)
          for (int b = 0; b < 2; ++b) start[c][b] = cc.nx * ((b ? J1 : J0) + cc.ny * (c ? K1 : K0));
        const int base = f.nx * line;
        for (int I = 0; 2 * I < f.nx; ++I) {
          double v = 0.0;
          for (int c = 0; c < nk; ++c)
            for (int b = 0; b < nj; ++b) v += xc(start[c][b] + I);
          x(base + 2 * I) += 1.0 * wj * wk * v;
          if (2 * I + 1 < f.nx) {
            double u = 0.0;
            for (int c = 0; c < nk; ++c)
              for (int b = 0; b < nj; ++b) {
                u += xc(start[c][b] + I);
                u += xc(start[c][b] + I + 1);
              }
            x(base + 2 * I + 1) += 0.5 * wj * wk * u;
          }
        }
      });
}

/// Kind of a lattice row of the HybridOperator.
enum class RowKind : std::uint8_t { stencil = 0, csr = 1, inactive = 2 };

namespace detail {
/// y_i = scale ∇²_h x on stencil rows, x_i on inactive rows, 0 on CSR rows (hybrid_csr_apply
/// writes those after). Lines off the y and z faces compute the stencil on every interior
/// node and keep it by the row's kind, a loop without branches that the compiler vectorises
/// (with a branch per node this product ran at a third of the memory bandwidth); the stencil
/// rows get the same sums as before, bitwise.
template <class Space>
void hybrid_lattice_apply(const VertexCoeffs& c, double scale,
                          const Kokkos::View<const std::uint8_t*, typename Space::memory_space>& kind,
                          const Vector<Space>& x, const Vector<Space>& y) {
  Kokkos::parallel_for(
      "flapfsi::linalg::hybrid_lattice_apply", Kokkos::RangePolicy<Space>(0, c.ny * c.nz),
      KOKKOS_LAMBDA(const int line) {
        const int sy = c.nx, sz = c.nx * c.ny;
        const double w = scale * c.c;
        const double wc = -2.0 * (c.nz > 1 ? 3.0 : 2.0) * w;
        const bool three_d = c.nz > 1;
        auto row = [&](int i) {
          const int id = i + c.nx * line;
          const std::uint8_t kd = kind(id);
          if (kd == 0) {
            double s = x(id - 1) + x(id + 1) + x(id - sy) + x(id + sy);
            if (three_d) s += x(id - sz) + x(id + sz);
            y(id) = w * s + wc * x(id);
          } else {
            y(id) = kd == 2 ? x(id) : 0.0;
          }
        };
        const int j = line % c.ny, k = line / c.ny;
        if (!detail::vertex_interior_line(c, j, k) || c.nx < 3) {
          for (int i = 0; i < c.nx; ++i) row(i);
          return;
        }
        row(0);
        const int base = c.nx * line;
        auto interior = [&](auto three) {  // (the dimension at compile time: no branch in the loop)
          for (int i = 1; i < c.nx - 1; ++i) {
            const int id = base + i;
            double s = x(id - 1) + x(id + 1) + x(id - sy) + x(id + sy);
            if constexpr (decltype(three)::value) s += x(id - sz) + x(id + sz);  // (as row(): the z pair summed first)
            const double st = w * s + wc * x(id);
            const std::uint8_t kd = kind(id);
            y(id) = kd == 0 ? st : (kd == 2 ? x(id) : 0.0);
          }
        };
        if (three_d) interior(std::true_type{});
        else interior(std::false_type{});
        row(c.nx - 1);
      });
}

template <class Space>
void hybrid_csr_apply(const Kokkos::View<const int*, typename Space::memory_space>& row_of,
                      const Kokkos::View<const int*, typename Space::memory_space>& rowptr,
                      const Kokkos::View<const int*, typename Space::memory_space>& colind,
                      const Kokkos::View<const double*, typename Space::memory_space>& values,
                      const Vector<Space>& x, const Vector<Space>& y) {
  Kokkos::parallel_for(
      "flapfsi::linalg::hybrid_csr_apply", Kokkos::RangePolicy<Space>(0, row_of.extent(0)),
      KOKKOS_LAMBDA(const int r) {
        double s = 0.0;
        for (int k = rowptr(r); k < rowptr(r + 1); ++k) s += values(k) * x(colind(k));
        y(row_of(r)) = s;
      });
}

}  // namespace detail

/// The rows of a HybridOperator as given on the host.
struct HybridRows {
  VertexLattice lattice;
  double stencil_scale = -1.0;      ///< stencil rows are stencil_scale · ∇²_h (−1: A = −∇²_h)
  std::vector<RowKind> kind;        ///< one per lattice node
  Index extra = 0;                  ///< unknowns after the lattice (meshless nodes)
  /// The assembled rows: CSR of size (lattice + extra) square; rows of stencil/inactive
  /// lattice nodes must be empty.
  HostCsr csr;
  /// Preconditioner weights (one per lattice node), see the file comment; empty: −1 /
  /// stencil_scale on stencil rows, A_L's diagonal / A_ii on CSR rows with off-diagonal
  /// entries, 0 (Jacobi) on rows that are only a diagonal entry. Nodes on a Dirichlet face of
  /// the lattice always get Jacobi.
  std::vector<double> lattice_weight;

  Index size() const { return lattice.size() + extra; }
  /// ConfigError / DimensionError naming the first inconsistency.
  void validate() const;
};

template <class Space = DefaultSpace>
class HybridOperator final : public LinearOperator<Space> {
 public:
  using memory_space = typename Space::memory_space;
  using vector_type = Vector<Space>;

  explicit HybridOperator(HybridRows rows) : rows_(std::move(rows)), id_(detail::next_operator_id()) {
    rows_.validate();
    coeffs_ = vertex_coeffs(rows_.lattice);
    std::vector<std::uint8_t> k(rows_.kind.size());
    for (std::size_t i = 0; i < k.size(); ++i) k[i] = static_cast<std::uint8_t>(rows_.kind[i]);
    kind_ = copy_to_space<std::uint8_t, memory_space>("flapfsi::linalg::hybrid_kind", k);
    // compact CSR of the non-empty rows
    std::vector<int> row_of, rowptr{0}, colind;
    std::vector<double> values;
    const HostCsr& A = rows_.csr;
    for (Index i = 0; i < A.rows; ++i) {
      const int b = A.rowptr[static_cast<std::size_t>(i)], e = A.rowptr[static_cast<std::size_t>(i) + 1];
      if (b == e) continue;
      row_of.push_back(static_cast<int>(i));
      for (int q = b; q < e; ++q) {
        colind.push_back(A.colind[static_cast<std::size_t>(q)]);
        values.push_back(A.values[static_cast<std::size_t>(q)]);
      }
      rowptr.push_back(static_cast<int>(colind.size()));
    }
    csr_rows_ = static_cast<Index>(row_of.size());
    row_of_ = copy_to_space<int, memory_space>("flapfsi::linalg::hybrid_row_of", row_of);
    rowptr_ = copy_to_space<int, memory_space>("flapfsi::linalg::hybrid_rowptr", rowptr);
    colind_ = copy_to_space<int, memory_space>("flapfsi::linalg::hybrid_colind", colind);
    values_ = copy_to_space<double, memory_space>("flapfsi::linalg::hybrid_values", values);
  }

  Index rows() const override { return rows_.size(); }
  void apply(const vector_type& x, const vector_type& y) const override {
    detail::hybrid_lattice_apply<Space>(coeffs_, rows_.stencil_scale, kind_, x, y);
    if (csr_rows_ > 0) detail::hybrid_csr_apply<Space>(row_of_, rowptr_, colind_, values_, x, y);
  }
  void diagonal(const vector_type& d) const override {
    Kokkos::deep_copy(d, copy_to_space<double, memory_space>("flapfsi::linalg::hybrid_diag", host_diagonal()));
  }
  HostCsr to_host_csr() const override;
  std::string describe() const override {
    return fmt::format("hybrid operator: {}-D lattice {}x{}x{} (h = {:.4g}) + {} extra unknowns, "
                       "{} assembled rows",
                       rows_.lattice.dim(), rows_.lattice.nx, rows_.lattice.ny, rows_.lattice.nz,
                       rows_.lattice.h, rows_.extra, csr_rows_);
  }

  const HybridRows& host_rows() const { return rows_; }
  /// Distinguishes operators for preconditioner caching (unique per construction).
  std::uint64_t id() const { return id_; }
  std::uint64_t values_id() const override { return id_; }
  Index assembled_rows() const { return csr_rows_; }
  /// The assembled rows in compact CSR (row k is unknown assembled_row_of()(k)).
  Kokkos::View<const int*, memory_space> assembled_row_of() const { return row_of_; }
  Kokkos::View<const int*, memory_space> assembled_rowptr() const { return rowptr_; }
  Kokkos::View<const int*, memory_space> assembled_colind() const { return colind_; }
  Kokkos::View<const double*, memory_space> assembled_values() const { return values_; }
  Index assembled_nonzeros() const { return static_cast<Index>(values_.extent(0)); }
  /// Bytes held on the device: kinds, compact CSR.
  std::size_t memory_bytes() const {
    return kind_.extent(0) + 4 * (row_of_.extent(0) + rowptr_.extent(0) + colind_.extent(0)) +
           8 * values_.extent(0);
  }
  std::vector<double> host_diagonal() const;

 private:
  HybridRows rows_;
  std::uint64_t id_;
  VertexCoeffs coeffs_{};
  Index csr_rows_ = 0;
  Kokkos::View<const std::uint8_t*, memory_space> kind_;
  Kokkos::View<const int*, memory_space> row_of_, rowptr_, colind_;
  Kokkos::View<const double*, memory_space> values_;
};

/// An assembled square matrix whose unknowns are the lattice's nodes (lattice order) followed
/// by others, split into hybrid rows: a lattice row equal to stencil_scale · ∇²_h (centre and
/// its 4/6 lattice neighbours, to `rtol` relative) becomes a stencil row, a lattice row that is
/// exactly the identity and that no other row refers to becomes inactive, everything else stays
/// assembled. lattice_weight is left empty (the defaults).
HybridRows hybrid_from_csr(const HostCsr& A, const VertexLattice& lattice, double stencil_scale,
                           double rtol = 1e-12);

/// The hybrid operator's rows assembled (host; tests and direct solvers).
HostCsr assemble_hybrid(const HybridRows& rows);
/// Its diagonal (host).
std::vector<double> hybrid_diagonal(const HybridRows& rows);

template <class Space>
HostCsr HybridOperator<Space>::to_host_csr() const {
  return assemble_hybrid(rows_);
}
template <class Space>
std::vector<double> HybridOperator<Space>::host_diagonal() const {
  return hybrid_diagonal(rows_);
}

/// Vertex-centred multigrid V-cycle for A_L on a VertexLattice: levels halve the intervals
/// while every direction has an even number of them and the coarse lattice keeps >= 3 nodes
/// per direction; coarse operators rediscretised with 2h; red-black Gauss–Seidel smoothing
/// (pre: red, black; post: black, red); full-weighting restriction, linear prolongation;
/// mg_coarse_sweeps sweeps on the coarsest level, or its exact LU solve when it has at least
/// mg_coarse_direct_min nodes and a Dirichlet face. All-Neumann: the coarsest right-hand side
/// is made compatible with A_L's left null vector (the trapezoidal weights) and its result
/// shifted to zero mean.
template <class Space = DefaultSpace>
class VertexMultigrid {
 public:
  VertexMultigrid() = default;
  VertexMultigrid(const VertexLattice& lattice, const SolverParams& params) { setup(lattice, params); }

  void setup(const VertexLattice& lattice, const SolverParams& params) {
    lattice.validate();
    params_ = params;
    levels_.clear();
    VertexLattice g = lattice;
    const int max_levels = params.mg_max_levels > 0 ? params.mg_max_levels : 64;
    while (true) {
      Level L;
      L.c = vertex_coeffs(g);
      L.b = Vector<Space>("flapfsi::linalg::vmg_b", static_cast<std::size_t>(g.size()));
      L.x = Vector<Space>("flapfsi::linalg::vmg_x", static_cast<std::size_t>(g.size()));
      L.r = Vector<Space>("flapfsi::linalg::vmg_r", static_cast<std::size_t>(g.size()));
      levels_.push_back(L);
      auto halves = [](int n) { return (n - 1) % 2 == 0 && (n - 1) / 2 + 1 >= 3; };
      const bool ok = halves(g.nx) && halves(g.ny) && (g.dim() == 2 || halves(g.nz));
      if (!ok || static_cast<int>(levels_.size()) >= max_levels) break;
      g.nx = (g.nx - 1) / 2 + 1;
      g.ny = (g.ny - 1) / 2 + 1;
      if (g.dim() == 3) g.nz = (g.nz - 1) / 2 + 1;
      g.h *= 2.0;
    }
    singular_ = lattice.all_neumann();
    coarse_lu_.reset();
    const VertexCoeffs& coarsest = levels_.back().c;
    if (!singular_ && params.mg_coarse_direct_min > 0 &&
        static_cast<Index>(coarsest.nx) * coarsest.ny * coarsest.nz >= params.mg_coarse_direct_min) {
      coarse_lu_ = std::make_shared<const SparseLu>(vertex_csr(coarsest));
      log::debug("vertex multigrid: coarsest level {} x {} x {} solved by LU ({:.1f} MB)", coarsest.nx,
                 coarsest.ny, coarsest.nz, static_cast<double>(coarse_lu_->memory_bytes()) / 1e6);
    }
    if (singular_) {
      const VertexCoeffs& c = levels_.back().c;
      std::vector<double> w(static_cast<std::size_t>(c.nx) * c.ny * c.nz);
      for (int k = 0; k < c.nz; ++k)
        for (int j = 0; j < c.ny; ++j)
          for (int i = 0; i < c.nx; ++i) {
            double v = 1.0;
            if (i == 0 || i == c.nx - 1) v *= 0.5;
            if (j == 0 || j == c.ny - 1) v *= 0.5;
            if (c.nz > 1 && (k == 0 || k == c.nz - 1)) v *= 0.5;
            w[static_cast<std::size_t>(i + c.nx * (j + c.ny * k))] = v;
          }
      double sw = 0.0;
      for (double v : w) sw += v;
      for (double& v : w) v /= sw;
      coarse_left_ = copy_to_space<double, typename Space::memory_space>("flapfsi::linalg::vmg_left", w);
    }
  }

  int levels() const { return static_cast<int>(levels_.size()); }
  /// The finest level's right-hand side / solution buffers (callers fill b, read x).
  const Vector<Space>& rhs() const { return levels_.front().b; }
  const Vector<Space>& solution() const { return levels_.front().x; }
  /// One V-cycle from x = 0 on the finest level: solution() ≈ A_L⁻¹ rhs().
  void vcycle() const { vcycle(0, nullptr); }
  /// The same with the finest level's solution in x (its first entries; extent ≥ the finest
  /// level's size) instead of solution(): the hybrid preconditioner's z, so that its lattice
  /// part needs no copy (hybrid_from_lattice was 2 % of a developed flow step at 2·10⁶ nodes).
  void vcycle_into(const Vector<Space>& x) const {
    FLAPFSI_CHECK(x.extent(0) >= levels_.front().x.extent(0), DimensionError,
                  "vertex multigrid: expected a solution vector of at least {} entries, got {}",
                  levels_.front().x.extent(0), x.extent(0));
    const Vector<Space> fine = Kokkos::subview(x, std::make_pair(std::size_t{0}, levels_.front().x.extent(0)));
    vcycle(0, &fine);
  }
  std::size_t memory_bytes() const {
    std::size_t s = coarse_lu_ ? coarse_lu_->memory_bytes() : 0;
    for (const auto& L : levels_) s += 3 * 8 * L.b.extent(0);
    return s;
  }
  /// Whether the coarsest level is solved by LU (SolverParams::mg_coarse_direct_min).
  bool coarse_direct() const { return coarse_lu_ != nullptr; }

 private:
  struct Level {
    VertexCoeffs c;
    Vector<Space> b, x, r;
  };

  // from_zero: the first sweep as on x = 0 (x is not read, so it need not be zeroed first).
  void smooth(const Level& L, const Vector<Space>& x, int sweeps, bool reverse, bool from_zero = false) const {
    for (int s = 0; s < sweeps; ++s) vertex_rbgs_sweep<Space>(L.c, L.b, x, reverse ? 1 : 0, from_zero && s == 0);
  }

  // x_fine: the finest level's solution vector when not its own (vcycle_into).
  void vcycle(std::size_t l, const Vector<Space>* x_fine) const {
    const Level& L = levels_[l];
    const Vector<Space>& X = l == 0 && x_fine != nullptr ? *x_fine : L.x;
    if (l + 1 == levels_.size() && coarse_lu_) {  // exact (host) solve of the coarsest level
      auto bh = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), L.b);
      const std::vector<double> xh = coarse_lu_->solve(std::vector<double>(bh.data(), bh.data() + bh.extent(0)),
                                                       /*refine=*/false);
      Kokkos::View<const double*, Kokkos::HostSpace, Kokkos::MemoryTraits<Kokkos::Unmanaged>> xv(xh.data(), xh.size());
      Kokkos::deep_copy(X, xv);
      return;
    }
    const bool coarsest = l + 1 == levels_.size();
    if (coarsest || params_.mg_pre_sweeps == 0) Kokkos::deep_copy(X, 0.0);
    if (coarsest) {
      if (singular_) {
        const double m = dot<Space>(coarse_left_, L.b);
        Kokkos::View<double*, typename Space::memory_space> b = L.b;
        Kokkos::parallel_for(
            "flapfsi::linalg::vmg_compatible", Kokkos::RangePolicy<Space>(0, b.extent(0)),
            KOKKOS_LAMBDA(const int i) { b(i) -= m; });
      }
      const int half = (params_.mg_coarse_sweeps + 1) / 2;
      smooth(L, X, half, false);
      smooth(L, X, half, true);
      if (singular_) project_zero_mean<Space>(X);
      return;
    }
    const Level& C = levels_[l + 1];
    smooth(L, X, params_.mg_pre_sweeps, false, /*from_zero=*/true);  // (x = 0 not filled: see smooth)
    vertex_residual<Space>(L.c, L.b, X, L.r);
    vertex_restrict<Space>(L.c, C.c, L.r, C.b);
    vcycle(l + 1, nullptr);
    vertex_prolong_add<Space>(L.c, C.c, C.x, X);
    smooth(L, X, params_.mg_post_sweeps, true);
  }

  SolverParams params_;
  std::vector<Level> levels_;
  bool singular_ = false;
  Vector<Space> coarse_left_;
  std::shared_ptr<const SparseLu> coarse_lu_;  ///< the coarsest level's factors (mg_coarse_direct_min)
};

namespace detail {
/// b_L = w ⊙ r on the lattice (w = 0: not fed).
template <class Space>
void hybrid_to_lattice(const Vector<Space>& w, const Vector<Space>& r, const Vector<Space>& bl) {
  Kokkos::parallel_for(
      "flapfsi::linalg::hybrid_to_lattice", Kokkos::RangePolicy<Space>(0, bl.extent(0)),
      KOKKOS_LAMBDA(const int i) { bl(i) = w(i) * r(i); });
}
/// z_i = r_i / A_ii on the rows the lattice multigrid does not feed (w = 0, and the extra
/// unknowns); the others hold its solution (vcycle_into).
template <class Space>
void hybrid_jacobi_rows(const Kokkos::View<const int*, typename Space::memory_space>& rows,
                        const Vector<Space>& inv_diag, const Vector<Space>& r, const Vector<Space>& z) {
  Kokkos::parallel_for(
      "flapfsi::linalg::hybrid_jacobi_rows", Kokkos::RangePolicy<Space>(0, rows.extent(0)),
      KOKKOS_LAMBDA(const int k) {
        const int i = rows(k);
        z(i) = inv_diag(i) * r(i);
      });
}
/// One damped Jacobi sweep of the assembled rows on z (all rows read the old z):
/// z_i += omega (r − A z)_i / A_ii for i = row_of(k).
template <class Space>
void hybrid_assembled_jacobi(const Kokkos::View<const int*, typename Space::memory_space>& row_of,
                             const Kokkos::View<const int*, typename Space::memory_space>& rowptr,
                             const Kokkos::View<const int*, typename Space::memory_space>& colind,
                             const Kokkos::View<const double*, typename Space::memory_space>& values,
                             const Vector<Space>& inv_diag, double omega, const Vector<Space>& r,
                             const Vector<Space>& z, const Vector<Space>& delta) {
  Kokkos::parallel_for(
      "flapfsi::linalg::hybrid_assembled_jacobi", Kokkos::RangePolicy<Space>(0, row_of.extent(0)),
      KOKKOS_LAMBDA(const int k) {
        const int i = row_of(k);
        double s = 0.0;
        for (int q = rowptr(k); q < rowptr(k + 1); ++q) s += values(q) * z(colind(q));
        delta(k) = omega * inv_diag(i) * (r(i) - s);
      });
  Kokkos::parallel_for(
      "flapfsi::linalg::hybrid_assembled_update", Kokkos::RangePolicy<Space>(0, row_of.extent(0)),
      KOKKOS_LAMBDA(const int k) { z(row_of(k)) += delta(k); });
}
}  // namespace detail

/// Multigrid on the Cartesian block + Jacobi on the other rows of a HybridOperator (see the
/// file comment). Built once per operator (cached by HybridOperator::id()).
template <class Space = DefaultSpace>
class HybridMultigrid {
 public:
  explicit HybridMultigrid(const SolverParams& params) : params_(params) {}

  void setup(const HybridOperator<Space>& A) {
    if (A.id() == built_for_) return;
    const HybridRows& R = A.host_rows();
    mg_.setup(R.lattice, params_);
    if (mg_.levels() < 3 && params_.mg_max_levels != mg_.levels())
      log::warn("multigrid preconditioner: only {} level(s) on the {}x{}x{} lattice (coarsening "
                "needs an even number of intervals per direction); choose cell counts divisible by "
                "a power of 2 (e.g. 32, 48, 64, 96) or expect many iterations",
                mg_.levels(), R.lattice.nx, R.lattice.ny, R.lattice.nz);
    const std::vector<double> diag = A.host_diagonal();
    const Index nl = R.lattice.size();
    std::vector<double> w(static_cast<std::size_t>(nl), 0.0), inv(diag.size(), 0.0);
    const VertexCoeffs c = vertex_coeffs(R.lattice);
    for (std::size_t i = 0; i < diag.size(); ++i) {
      FLAPFSI_CHECK(diag[i] != 0.0 && std::isfinite(diag[i]), NumericalError,
                    "multigrid preconditioner (hybrid operator): expected a non-zero finite "
                    "diagonal, row {} has {}; fix the matrix or use preconditioner \"none\"",
                    i, diag[i]);
      inv[i] = 1.0 / diag[i];
    }
    for (Index i = 0; i < nl; ++i) {
      const auto s = static_cast<std::size_t>(i);
      // Nodes on a Dirichlet face are identity rows of A_L (correction 0): Jacobi, whatever
      // weight was given.
      if (detail::vertex_fixed(c, static_cast<int>(i % c.nx), static_cast<int>((i / c.nx) % c.ny),
                               static_cast<int>(i / (static_cast<Index>(c.nx) * c.ny))))
        continue;
      if (!R.lattice_weight.empty()) {
        w[s] = R.lattice_weight[s];
      } else if (R.kind[s] == RowKind::stencil) {
        w[s] = -1.0 / R.stencil_scale;
      } else if (R.kind[s] == RowKind::csr && R.csr.rowptr[s + 1] - R.csr.rowptr[s] > 1) {
        w[s] = 2.0 * R.lattice.dim() * c.c / diag[s];
      }
    }
    std::vector<int> jacobi_rows;
    for (std::size_t i = 0; i < diag.size(); ++i)
      if (static_cast<Index>(i) >= nl || w[i] == 0.0) jacobi_rows.push_back(static_cast<int>(i));
    jacobi_rows_ = copy_to_space<int, typename Space::memory_space>("flapfsi::linalg::hmg_jacobi_rows", jacobi_rows);
    weight_ = copy_to_space<double, typename Space::memory_space>("flapfsi::linalg::hmg_weight", w);
    inv_diag_ = copy_to_space<double, typename Space::memory_space>("flapfsi::linalg::hmg_inv_diag", inv);
    row_of_ = A.assembled_row_of();
    rowptr_ = A.assembled_rowptr();
    colind_ = A.assembled_colind();
    values_ = A.assembled_values();
    delta_ = Vector<Space>("flapfsi::linalg::hmg_delta", row_of_.extent(0));
    block_.reset();
    if (params_.mg_block_direct) setup_block(A, w, nl);
    built_for_ = A.id();
  }

  void apply(const Vector<Space>& r, const Vector<Space>& z) const {
    detail::hybrid_to_lattice<Space>(weight_, r, mg_.rhs());
    mg_.vcycle_into(z);  // z = x_L where w != 0 (its lattice part)
    detail::hybrid_jacobi_rows<Space>(jacobi_rows_, inv_diag_, r, z);
    if (block_) block_->solve(r, z);
    for (int k = 0; k < params_.mg_assembled_sweeps; ++k)
      detail::hybrid_assembled_jacobi<Space>(row_of_, rowptr_, colind_, values_, inv_diag_,
                                             params_.mg_assembled_omega, r, z, delta_);
  }
  int levels() const { return mg_.levels(); }
  std::size_t memory_bytes() const {
    return mg_.memory_bytes() + 8 * (weight_.extent(0) + inv_diag_.extent(0) + delta_.extent(0)) + 4 * jacobi_rows_.extent(0) +
           (block_ ? block_->memory_bytes() : 0);
  }

 private:
  SolverParams params_;
  VertexMultigrid<Space> mg_;
  Vector<Space> weight_, inv_diag_;
  Kokkos::View<const int*, typename Space::memory_space> row_of_, rowptr_, colind_;
  Kokkos::View<const int*, typename Space::memory_space> jacobi_rows_;  ///< hybrid_jacobi_rows' rows
  Kokkos::View<const double*, typename Space::memory_space> values_;
  Vector<Space> delta_;
  std::uint64_t built_for_ = 0;

  // The block of assembled rows with MG weight 0 and more than one entry, its LU (host).
  struct Block {
    std::vector<int> unknown;               // block row -> unknown
    std::vector<int> rowptr, colind;        // full rows (all columns) of the block rows
    std::vector<double> values;
    std::unique_ptr<SupernodalLu> lu;    // mg_block_factor "lu"
    std::unique_ptr<IncompleteLu> ilu;   // "ilut"
    std::size_t memory_bytes() const {
      return (lu ? lu->memory_bytes() : ilu->memory_bytes()) + 4 * (unknown.size() + rowptr.size() + colind.size()) +
             8 * values.size();
    }
    // z_B += A_BB⁻¹ (r − A z)_B.
    void solve(const Vector<Space>& r, const Vector<Space>& z) const {
      auto rh = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), r);
      auto zh = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), z);
      std::vector<double> res(unknown.size());
      for (std::size_t b = 0; b < unknown.size(); ++b) {
        double s = rh(unknown[b]);
        for (int q = rowptr[b]; q < rowptr[b + 1]; ++q) s -= values[static_cast<std::size_t>(q)] * zh(colind[static_cast<std::size_t>(q)]);
        res[b] = s;
      }
      const std::vector<double> d = lu ? lu->solve(res) : ilu->solve(res);
      for (std::size_t b = 0; b < unknown.size(); ++b) zh(unknown[b]) += d[b];
      Kokkos::deep_copy(z, zh);
    }
  };
  std::unique_ptr<Block> block_;

  void setup_block(const HybridOperator<Space>& A, const std::vector<double>& lattice_weight, Index nl) {
    auto row_of = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), A.assembled_row_of());
    auto rowptr = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), A.assembled_rowptr());
    auto colind = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), A.assembled_colind());
    auto values = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), A.assembled_values());
    auto blk = std::make_unique<Block>();
    std::vector<int> index(static_cast<std::size_t>(A.rows()), -1);
    std::vector<int> rows_k;
    for (std::size_t k = 0; k < row_of.extent(0); ++k) {
      const int i = row_of(k);
      const bool seen_by_mg = i < nl && lattice_weight[static_cast<std::size_t>(i)] != 0.0;
      if (seen_by_mg || rowptr(k + 1) - rowptr(k) <= 1) continue;
      index[static_cast<std::size_t>(i)] = static_cast<int>(blk->unknown.size());
      blk->unknown.push_back(i);
      rows_k.push_back(static_cast<int>(k));
    }
    if (blk->unknown.empty()) return;
    std::vector<Triplet> t;
    blk->rowptr.push_back(0);
    for (std::size_t b = 0; b < rows_k.size(); ++b) {
      const int k = rows_k[b];
      for (int q = rowptr(k); q < rowptr(k + 1); ++q) {
        blk->colind.push_back(colind(q));
        blk->values.push_back(values(q));
        const int jb = index[static_cast<std::size_t>(colind(q))];
        if (jb >= 0) t.push_back({static_cast<Index>(b), jb, values(q)});
      }
      blk->rowptr.push_back(static_cast<int>(blk->colind.size()));
    }
    const auto nb = static_cast<Index>(blk->unknown.size());
    const HostCsr B = csr_from_triplets(nb, nb, t);
    if (params_.mg_block_factor == "ilut") {
      blk->ilu = std::make_unique<IncompleteLu>(B, params_.mg_block_ilut_droptol, params_.mg_block_ilut_fill);
      log::debug("hybrid multigrid: incomplete block solve of {} assembled rows ({} entries, ILUT <= {:.1f} MB)", nb,
                 t.size(), static_cast<double>(blk->ilu->memory_bytes()) / 1e6);
    } else {
      blk->lu = std::make_unique<SupernodalLu>(SparseLu(B));
      log::debug("hybrid multigrid: exact block solve of {} assembled rows ({} entries, LU {:.1f} MB in {} + {} "
                 "supernodes, {:.1f} % explicit zeros, {:.0f} % of it on two threads)",
                 nb, t.size(), static_cast<double>(blk->lu->memory_bytes()) / 1e6, blk->lu->supernodes_u(),
                 blk->lu->supernodes_l(), 100.0 * blk->lu->zero_fraction(), 100.0 * blk->lu->parallel_fraction());
    }
    block_ = std::move(blk);
  }
};

}  // namespace flapfsi::linalg
