#include "flapfsi/linalg/hybrid.hpp"

#include <climits>

namespace flapfsi::linalg {

bool VertexLattice::all_neumann() const {
  const int faces = dim() == 3 ? 6 : 4;
  for (int f = 0; f < faces; ++f)
    if (bc[static_cast<std::size_t>(f)] != Boundary::neumann) return false;
  return true;
}

void VertexLattice::validate() const {
  FLAPFSI_CHECK(nx >= 3 && ny >= 3 && (nz == 1 || nz >= 3), ConfigError,
                "VertexLattice: expected at least 3 nodes per direction (nz = 1 for 2-D), got {} x "
                "{} x {}",
                nx, ny, nz);
  FLAPFSI_CHECK(static_cast<double>(nx) * ny * nz < static_cast<double>(INT_MAX), ConfigError,
                "VertexLattice: {} x {} x {} nodes exceed the 32-bit index range", nx, ny, nz);
  FLAPFSI_CHECK(h > 0.0 && std::isfinite(h), ConfigError,
                "VertexLattice: expected a positive spacing h, got {}", h);
}

VertexCoeffs vertex_coeffs(const VertexLattice& g) {
  VertexCoeffs c{};
  c.nx = g.nx;
  c.ny = g.ny;
  c.nz = g.nz;
  c.c = 1.0 / (g.h * g.h);
  for (int f = 0; f < 6; ++f)
    c.dirichlet[f] = (f < 2 * g.dim() && g.bc[static_cast<std::size_t>(f)] == Boundary::dirichlet) ? 1 : 0;
  return c;
}

HostCsr vertex_csr(const VertexCoeffs& c) {
  const Index n = static_cast<Index>(c.nx) * c.ny * c.nz;
  std::vector<Triplet> t;
  t.reserve(static_cast<std::size_t>(n) * 7);
  const int dirs = c.nz > 1 ? 3 : 2;
  const int sy = c.nx, sz = c.nx * c.ny;
  for (int k = 0; k < c.nz; ++k)
    for (int j = 0; j < c.ny; ++j)
      for (int i = 0; i < c.nx; ++i) {
        const Index id = i + static_cast<Index>(sy) * j + static_cast<Index>(sz) * k;
        if (detail::vertex_fixed(c, i, j, k)) {
          t.push_back({id, id, 1.0});
          continue;
        }
        t.push_back({id, id, 2.0 * dirs * c.c});
        // A x = d x_id − c Σ neighbours, a missing neighbour mirrored (the one opposite counts twice).
        auto nb = [&](int m, int n_dir, Index stride, Index here) {
          const Index lo = m > 0 ? here - stride : here + stride;
          const Index hi = m < n_dir - 1 ? here + stride : here - stride;
          t.push_back({id, lo, -c.c});
          t.push_back({id, hi, -c.c});
        };
        nb(i, c.nx, 1, id);
        nb(j, c.ny, sy, id);
        if (c.nz > 1) nb(k, c.nz, sz, id);
      }
  return csr_from_triplets(n, n, t);
}

namespace detail {
std::uint64_t next_operator_id() {
  static std::atomic<std::uint64_t> counter{0};
  return ++counter;
}
}  // namespace detail

void HybridRows::validate() const {
  lattice.validate();
  const Index nl = lattice.size(), n = size();
  FLAPFSI_CHECK(static_cast<Index>(kind.size()) == nl, DimensionError,
                "HybridRows: expected one row kind per lattice node ({}), got {}", nl, kind.size());
  FLAPFSI_CHECK(extra >= 0, DimensionError, "HybridRows: expected extra >= 0, got {}", extra);
  FLAPFSI_CHECK(csr.rows == n && csr.cols == n && static_cast<Index>(csr.rowptr.size()) == n + 1,
                DimensionError,
                "HybridRows: expected the assembled rows as a {} x {} CSR (lattice {} + extra {}), got "
                "{} x {}",
                n, n, nl, extra, csr.rows, csr.cols);
  FLAPFSI_CHECK(stencil_scale != 0.0 && std::isfinite(stencil_scale), ConfigError,
                "HybridRows: expected a finite non-zero stencil_scale, got {}", stencil_scale);
  FLAPFSI_CHECK(lattice_weight.empty() || static_cast<Index>(lattice_weight.size()) == nl,
                DimensionError,
                "HybridRows: expected lattice_weight empty or one per lattice node ({}), got {}", nl,
                lattice_weight.size());
  const int dim = lattice.dim();
  for (Index i = 0; i < n; ++i) {
    const auto s = static_cast<std::size_t>(i);
    const bool empty = csr.rowptr[s] == csr.rowptr[s + 1];
    if (i >= nl) {
      FLAPFSI_CHECK(!empty, ConfigError, "HybridRows: extra unknown {} has no assembled row", i);
      continue;
    }
    const RowKind k = kind[s];
    if (k == RowKind::csr) {
      FLAPFSI_CHECK(!empty, ConfigError,
                    "HybridRows: lattice node {} is a CSR row but has no assembled entries", i);
      continue;
    }
    FLAPFSI_CHECK(empty, ConfigError,
                  "HybridRows: lattice node {} is a {} row and must not have assembled entries", i,
                  k == RowKind::stencil ? "stencil" : "inactive");
    if (k == RowKind::stencil) {
      const Index ii = i % lattice.nx, jj = (i / lattice.nx) % lattice.ny,
                  kk = i / (static_cast<Index>(lattice.nx) * lattice.ny);
      const bool inside = ii > 0 && ii < lattice.nx - 1 && jj > 0 && jj < lattice.ny - 1 &&
                          (dim == 2 || (kk > 0 && kk < lattice.nz - 1));
      FLAPFSI_CHECK(inside, ConfigError,
                    "HybridRows: stencil row {} (lattice ({}, {}, {})) lies on the lattice boundary; "
                    "a stencil row needs all its lattice neighbours — make it a CSR row",
                    i, ii, jj, kk);
    }
  }
}

HostCsr assemble_hybrid(const HybridRows& R) {
  R.validate();
  const Index nl = R.lattice.size();
  const int nx = R.lattice.nx, ny = R.lattice.ny;
  const bool three_d = R.lattice.dim() == 3;
  const double w = R.stencil_scale / (R.lattice.h * R.lattice.h);
  std::vector<Triplet> t;
  t.reserve(static_cast<std::size_t>(R.csr.nnz() + 7 * nl));
  for (Index i = 0; i < R.size(); ++i) {
    const auto s = static_cast<std::size_t>(i);
    for (int q = R.csr.rowptr[s]; q < R.csr.rowptr[s + 1]; ++q)
      t.push_back({i, R.csr.colind[static_cast<std::size_t>(q)], R.csr.values[static_cast<std::size_t>(q)]});
    if (i >= nl) continue;
    if (R.kind[s] == RowKind::inactive) t.push_back({i, i, 1.0});
    if (R.kind[s] != RowKind::stencil) continue;
    const Index off[6] = {-1, 1, -nx, nx, -static_cast<Index>(nx) * ny, static_cast<Index>(nx) * ny};
    const int m = three_d ? 6 : 4;
    for (int d = 0; d < m; ++d) t.push_back({i, i + off[d], w});
    t.push_back({i, i, -m * w});
  }
  return csr_from_triplets(R.size(), R.size(), t);
}

std::vector<double> hybrid_diagonal(const HybridRows& R) {
  const Index nl = R.lattice.size();
  const double w = R.stencil_scale / (R.lattice.h * R.lattice.h);
  const int m = R.lattice.dim() == 3 ? 6 : 4;
  std::vector<double> d(static_cast<std::size_t>(R.size()), 0.0);
  for (Index i = 0; i < R.size(); ++i) {
    const auto s = static_cast<std::size_t>(i);
    if (i < nl && R.kind[s] == RowKind::stencil) d[s] = -m * w;
    else if (i < nl && R.kind[s] == RowKind::inactive) d[s] = 1.0;
    for (int q = R.csr.rowptr[s]; q < R.csr.rowptr[s + 1]; ++q)
      if (R.csr.colind[static_cast<std::size_t>(q)] == i) d[s] += R.csr.values[static_cast<std::size_t>(q)];
  }
  return d;
}

}  // namespace flapfsi::linalg

namespace flapfsi::linalg {

HybridRows hybrid_from_csr(const HostCsr& A, const VertexLattice& lattice, double stencil_scale,
                           double rtol) {
  lattice.validate();
  const Index nl = lattice.size();
  FLAPFSI_CHECK(A.rows == A.cols && A.rows >= nl, DimensionError,
                "hybrid_from_csr: expected a square matrix with at least the lattice's {} unknowns, "
                "got {} x {}",
                nl, A.rows, A.cols);
  const int nx = lattice.nx, ny = lattice.ny, nz = lattice.nz;
  const bool three_d = lattice.dim() == 3;
  const double w = stencil_scale / (lattice.h * lattice.h);
  const double tol = rtol * std::abs(w);
  // columns referenced by rows other than their own
  std::vector<char> referenced(static_cast<std::size_t>(A.rows), 0);
  for (Index i = 0; i < A.rows; ++i)
    for (int q = A.rowptr[static_cast<std::size_t>(i)]; q < A.rowptr[static_cast<std::size_t>(i) + 1]; ++q) {
      const int j = A.colind[static_cast<std::size_t>(q)];
      if (j != i && A.values[static_cast<std::size_t>(q)] != 0.0) referenced[static_cast<std::size_t>(j)] = 1;
    }
  HybridRows R;
  R.lattice = lattice;
  R.stencil_scale = stencil_scale;
  R.extra = A.rows - nl;
  R.kind.assign(static_cast<std::size_t>(nl), RowKind::csr);
  const Index sz = static_cast<Index>(nx) * ny;
  for (Index i = 0; i < nl; ++i) {
    const auto s = static_cast<std::size_t>(i);
    const int b = A.rowptr[s], e = A.rowptr[s + 1];
    if (e - b == 1 && A.colind[static_cast<std::size_t>(b)] == i && A.values[static_cast<std::size_t>(b)] == 1.0 &&
        !referenced[s]) {
      R.kind[s] = RowKind::inactive;
      continue;
    }
    const Index ii = i % nx, jj = (i / nx) % ny, kk = i / sz;
    const bool inside = ii > 0 && ii < nx - 1 && jj > 0 && jj < ny - 1 &&
                        (!three_d || (kk > 0 && kk < nz - 1));
    const int m = three_d ? 6 : 4;
    if (!inside || e - b != m + 1) continue;
    const Index off[6] = {-1, 1, -nx, nx, -sz, sz};
    bool match = true;
    for (int q = b; q < e && match; ++q) {
      const Index j = A.colind[static_cast<std::size_t>(q)];
      const double v = A.values[static_cast<std::size_t>(q)];
      double expect = 0.0;
      if (j == i) {
        expect = -m * w;
      } else {
        bool nb = false;
        for (int d = 0; d < m; ++d) nb = nb || j == i + off[d];
        if (!nb) { match = false; break; }
        expect = w;
      }
      match = std::abs(v - expect) <= tol * (j == i ? m : 1);
    }
    if (match) R.kind[s] = RowKind::stencil;
  }
  std::vector<Triplet> t;
  t.reserve(static_cast<std::size_t>(A.nnz()));
  for (Index i = 0; i < A.rows; ++i) {
    if (i < nl && R.kind[static_cast<std::size_t>(i)] != RowKind::csr) continue;
    for (int q = A.rowptr[static_cast<std::size_t>(i)]; q < A.rowptr[static_cast<std::size_t>(i) + 1]; ++q)
      t.push_back({i, A.colind[static_cast<std::size_t>(q)], A.values[static_cast<std::size_t>(q)]});
  }
  R.csr = csr_from_triplets(A.rows, A.rows, t);
  return R;
}

}  // namespace flapfsi::linalg
