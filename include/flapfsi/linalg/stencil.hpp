// Matrix-free Cartesian stencil operator: A = shift*I - ∇²_h on an nx × ny (× nz)
// grid, the 5-point (2D, nz = 1) or 7-point (3D) Laplacian.
//
// Discretisation (cell-centred): unknown (i, j, k) sits at ((i+½)hx, (j+½)hy,
// (k+½)hz) and has index i + nx (j + ny k). Boundary faces, each set to
//   Dirichlet (u = 0 on the face): ghost = −u, the face adds 2/h² to the diagonal;
//   Neumann (∂u/∂n = 0):           ghost = u, the face adds nothing.
// The operator is symmetric for every combination, positive definite as soon
// as one face is Dirichlet or shift > 0, and with all faces Neumann and
// shift = 0 every row sums to zero and its null space is exactly the constants
// (the grid graph is connected). Inhomogeneous boundary values belong in the
// right-hand side (Dirichlet g: add 2g/h²; Neumann flux q = ∂u/∂n: add q/h).
#pragma once

#include "flapfsi/core/error.hpp"
#include "flapfsi/linalg/operator.hpp"

#include <array>
#include <string>

namespace flapfsi::linalg {

enum class Boundary { dirichlet, neumann };
enum class Face : int { x_lo = 0, x_hi = 1, y_lo = 2, y_hi = 3, z_lo = 4, z_hi = 5 };

/// Grid, spacing, boundary types and shift of a StencilOperator.
struct StencilGrid {
  int nx = 1, ny = 1, nz = 1;  ///< cells per direction; nz = 1 is the 2D 5-point stencil
  double hx = 1.0, hy = 1.0, hz = 1.0;
  std::array<Boundary, 6> bc{Boundary::dirichlet, Boundary::dirichlet, Boundary::dirichlet,
                             Boundary::dirichlet, Boundary::dirichlet, Boundary::dirichlet};
  double shift = 0.0;  ///< A = shift I − ∇²_h (Helmholtz-type for shift > 0)

  /// Unit-cube (unit-square) grid with h = 1/n and every face of type b.
  static StencilGrid cube(int n, int dim, Boundary b);
  StencilGrid& with_boundary(Face f, Boundary b) {
    bc[static_cast<int>(f)] = b;
    return *this;
  }
  StencilGrid& with_shift(double s) {
    shift = s;
    return *this;
  }
  int dim() const { return nz == 1 ? 2 : 3; }
  Index size() const { return static_cast<Index>(nx) * ny * nz; }
  /// All faces that exist (4 in 2D, 6 in 3D) Neumann and shift == 0.
  bool all_neumann() const;
  /// Throws ConfigError on non-positive sizes/spacings or a negative shift.
  void validate() const;
};

/// Plain-data coefficients captured by value in kernels.
struct StencilCoeffs {
  int nx, ny, nz;
  double cx, cy, cz, shift;
  double face[6];  ///< diagonal contribution of each boundary face
};

StencilCoeffs stencil_coeffs(const StencilGrid& grid);
/// The stencil assembled as host CSR (direct solvers, tests).
HostCsr assemble_stencil(const StencilGrid& grid);

namespace detail {
// Diagonal and off-diagonal sum of row (i, j, k) applied to x.
template <class View>
KOKKOS_INLINE_FUNCTION void stencil_row(const StencilCoeffs& c, const View& x, int i, int j, int k,
                                        double& diag, double& offsum) {
  const int sy = c.nx, sz = c.nx * c.ny;
  const int id = i + sy * j + sz * k;
  double d = c.shift, s = 0.0;
  if (i > 0) { d += c.cx; s += c.cx * x(id - 1); } else { d += c.face[0]; }
  if (i < c.nx - 1) { d += c.cx; s += c.cx * x(id + 1); } else { d += c.face[1]; }
  if (j > 0) { d += c.cy; s += c.cy * x(id - sy); } else { d += c.face[2]; }
  if (j < c.ny - 1) { d += c.cy; s += c.cy * x(id + sy); } else { d += c.face[3]; }
  if (k > 0) { d += c.cz; s += c.cz * x(id - sz); } else { d += c.face[4]; }
  if (k < c.nz - 1) { d += c.cz; s += c.cz * x(id + sz); } else { d += c.face[5]; }
  diag = d;
  offsum = s;
}
KOKKOS_INLINE_FUNCTION double stencil_diag(const StencilCoeffs& c, int i, int j, int k) {
  double d = c.shift;
  d += i > 0 ? c.cx : c.face[0];
  d += i < c.nx - 1 ? c.cx : c.face[1];
  d += j > 0 ? c.cy : c.face[2];
  d += j < c.ny - 1 ? c.cy : c.face[3];
  d += k > 0 ? c.cz : c.face[4];
  d += k < c.nz - 1 ? c.cz : c.face[5];
  return d;
}
}  // namespace detail

template <class Space>
using Policy3 = Kokkos::MDRangePolicy<Space, Kokkos::Rank<3>>;

namespace detail {
/// out = A x (residual = false) or out = b − A x (residual = true).
template <class Space, bool residual>
void stencil_kernel(const char* label, const StencilCoeffs& c, const Vector<Space>& b,
                    const Vector<Space>& x, const Vector<Space>& out) {
  if constexpr (host_space_v<Space>) {
    Kokkos::parallel_for(
        label, Kokkos::RangePolicy<Space>(0, c.ny * c.nz), KOKKOS_LAMBDA(const int line) {
          const int j = line % c.ny, k = line / c.ny;
          const int sy = c.nx, sz = c.nx * c.ny, base = sy * j + sz * k;
          // neighbours across y and z are fixed along the line: weight 0 where absent
          const double wjm = j > 0 ? c.cy : 0.0, wjp = j < c.ny - 1 ? c.cy : 0.0;
          const double wkm = k > 0 ? c.cz : 0.0, wkp = k < c.nz - 1 ? c.cz : 0.0;
          const int ojm = j > 0 ? -sy : 0, ojp = j < c.ny - 1 ? sy : 0;
          const int okm = k > 0 ? -sz : 0, okp = k < c.nz - 1 ? sz : 0;
          const double dline = c.shift + (j > 0 ? c.cy : c.face[2]) +
                               (j < c.ny - 1 ? c.cy : c.face[3]) + (k > 0 ? c.cz : c.face[4]) +
                               (k < c.nz - 1 ? c.cz : c.face[5]);
          const double dint = dline + 2.0 * c.cx;
          for (int i = 1; i < c.nx - 1; ++i) {
            const int id = base + i;
            const double ax = dint * x(id) - c.cx * (x(id - 1) + x(id + 1)) -
                              (wjm * x(id + ojm) + wjp * x(id + ojp)) -
                              (wkm * x(id + okm) + wkp * x(id + okp));
            if constexpr (residual) out(id) = b(id) - ax; else out(id) = ax;
          }
          const int ends[2] = {0, c.nx - 1};
          for (int e = 0; e < (c.nx > 1 ? 2 : 1); ++e) {
            double d, s;
            stencil_row(c, x, ends[e], j, k, d, s);
            const int id = base + ends[e];
            const double ax = d * x(id) - s;
            if constexpr (residual) out(id) = b(id) - ax; else out(id) = ax;
          }
        });
  } else {
    Kokkos::parallel_for(
        label, Kokkos::RangePolicy<Space>(0, c.nx * c.ny * c.nz), KOKKOS_LAMBDA(const int id) {
          const int i = id % c.nx, j = (id / c.nx) % c.ny, k = id / (c.nx * c.ny);
          double d, s;
          stencil_row(c, x, i, j, k, d, s);
          const double ax = d * x(id) - s;
          if constexpr (residual) out(id) = b(id) - ax; else out(id) = ax;
        });
  }
}
}  // namespace detail

/// y = A x for the stencil with coefficients c.
template <class Space>
void stencil_apply(const StencilCoeffs& c, const Vector<Space>& x, const Vector<Space>& y) {
  detail::stencil_kernel<Space, false>("flapfsi::linalg::stencil_apply", c, x, x, y);
}

/// r = b − A x (one pass; used by multigrid).
template <class Space>
void stencil_residual(const StencilCoeffs& c, const Vector<Space>& b, const Vector<Space>& x,
                      const Vector<Space>& r) {
  detail::stencil_kernel<Space, true>("flapfsi::linalg::stencil_residual", c, b, x, r);
}

template <class Space>
void stencil_diagonal(const StencilCoeffs& c, const Vector<Space>& dg) {
  Kokkos::parallel_for(
      "flapfsi::linalg::stencil_diagonal", Policy3<Space>({0, 0, 0}, {c.nz, c.ny, c.nx}),
      KOKKOS_LAMBDA(const int k, const int j, const int i) {
        dg(i + c.nx * (j + c.ny * k)) = detail::stencil_diag(c, i, j, k);
      });
}

template <class Space = DefaultSpace>
class StencilOperator final : public LinearOperator<Space> {
 public:
  using vector_type = Vector<Space>;

  explicit StencilOperator(const StencilGrid& grid) : grid_(grid) {
    grid_.validate();
    coeffs_ = stencil_coeffs(grid_);
  }

  Index rows() const override { return grid_.size(); }
  void apply(const vector_type& x, const vector_type& y) const override {
    stencil_apply<Space>(coeffs_, x, y);
  }
  void diagonal(const vector_type& d) const override { stencil_diagonal<Space>(coeffs_, d); }
  HostCsr to_host_csr() const override { return assemble_stencil(grid_); }
  bool has_constant_null_space() const override { return grid_.all_neumann(); }
  std::string describe() const override;

  const StencilGrid& grid() const { return grid_; }
  const StencilCoeffs& coeffs() const { return coeffs_; }

 private:
  StencilGrid grid_;
  StencilCoeffs coeffs_{};
};

std::string describe_stencil(const StencilGrid& grid);

template <class Space>
std::string StencilOperator<Space>::describe() const {
  return describe_stencil(grid_);
}

}  // namespace flapfsi::linalg
