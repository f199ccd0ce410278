#include "flapfsi/linalg/stencil.hpp"

#include <fmt/format.h>

#include <climits>

namespace flapfsi::linalg {

StencilGrid StencilGrid::cube(int n, int dim, Boundary b) {
  FLAPFSI_CHECK(dim == 2 || dim == 3, ConfigError, "StencilGrid::cube: expected dim 2 or 3, got {}",
                dim);
  FLAPFSI_CHECK(n > 0, ConfigError, "StencilGrid::cube: expected n > 0 cells, got {}", n);
  StencilGrid g;
  g.nx = g.ny = n;
  g.nz = dim == 3 ? n : 1;
  g.hx = g.hy = g.hz = 1.0 / n;
  g.bc.fill(b);
  return g;
}

bool StencilGrid::all_neumann() const {
  if (shift != 0.0) return false;
  const int faces = dim() == 3 ? 6 : 4;
  for (int f = 0; f < faces; ++f)
    if (bc[f] != Boundary::neumann) return false;
  return true;
}

void StencilGrid::validate() const {
  FLAPFSI_CHECK(nx > 0 && ny > 0 && nz > 0, ConfigError,
                "StencilGrid: expected positive cell counts, got {} x {} x {}", nx, ny, nz);
  FLAPFSI_CHECK(static_cast<double>(nx) * ny * nz < static_cast<double>(INT_MAX), ConfigError,
                "StencilGrid: {} x {} x {} cells exceed the 32-bit index range", nx, ny, nz);
  FLAPFSI_CHECK(hx > 0.0 && hy > 0.0 && (hz > 0.0 || nz == 1), ConfigError,
                "StencilGrid: expected positive spacings, got hx = {}, hy = {}, hz = {}", hx, hy, hz);
  FLAPFSI_CHECK(shift >= 0.0, ConfigError,
                "StencilGrid: expected shift >= 0 (A = shift I - Laplacian stays positive "
                "semi-definite), got {}",
                shift);
}

StencilCoeffs stencil_coeffs(const StencilGrid& g) {
  StencilCoeffs c{};
  c.nx = g.nx;
  c.ny = g.ny;
  c.nz = g.nz;
  c.cx = 1.0 / (g.hx * g.hx);
  c.cy = 1.0 / (g.hy * g.hy);
  c.cz = g.dim() == 3 ? 1.0 / (g.hz * g.hz) : 0.0;
  c.shift = g.shift;
  const double cc[6] = {c.cx, c.cx, c.cy, c.cy, c.cz, c.cz};
  for (int f = 0; f < 6; ++f) c.face[f] = g.bc[f] == Boundary::dirichlet ? 2.0 * cc[f] : 0.0;
  return c;
}

HostCsr assemble_stencil(const StencilGrid& g) {
  g.validate();
  const StencilCoeffs c = stencil_coeffs(g);
  std::vector<Triplet> t;
  t.reserve(static_cast<size_t>(g.size()) * 7);
  for (int k = 0; k < c.nz; ++k)
    for (int j = 0; j < c.ny; ++j)
      for (int i = 0; i < c.nx; ++i) {
        const Index id = i + static_cast<Index>(c.nx) * (j + static_cast<Index>(c.ny) * k);
        const Index sy = c.nx, sz = static_cast<Index>(c.nx) * c.ny;
        t.push_back({id, id, detail::stencil_diag(c, i, j, k)});
        if (i > 0) t.push_back({id, id - 1, -c.cx});
        if (i < c.nx - 1) t.push_back({id, id + 1, -c.cx});
        if (j > 0) t.push_back({id, id - sy, -c.cy});
        if (j < c.ny - 1) t.push_back({id, id + sy, -c.cy});
        if (k > 0) t.push_back({id, id - sz, -c.cz});
        if (k < c.nz - 1) t.push_back({id, id + sz, -c.cz});
      }
  return csr_from_triplets(g.size(), g.size(), t);
}

std::string describe_stencil(const StencilGrid& g) {
  auto name = [](Boundary b) { return b == Boundary::dirichlet ? "D" : "N"; };
  return fmt::format("{}-point stencil {} x {} x {}, h = ({}, {}, {}), faces x {}{} y {}{} z {}{}, shift {}",
                     g.dim() == 3 ? 7 : 5, g.nx, g.ny, g.nz, g.hx, g.hy, g.hz, name(g.bc[0]),
                     name(g.bc[1]), name(g.bc[2]), name(g.bc[3]), name(g.bc[4]), name(g.bc[5]),
                     g.shift);
}

}  // namespace flapfsi::linalg
