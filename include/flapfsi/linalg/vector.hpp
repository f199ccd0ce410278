// Kokkos vectors of flapfsi::linalg and the level-1 kernels the Krylov solvers
// are built from: fill, copy, axpby, dot, norm2, sums, zero-mean projection and
// fused update+reduction kernels that save a pass over memory.
//
// Every function is templated on the execution space, which cannot be deduced
// from the View type (Serial and OpenMP share HostSpace): call
// axpby<Space>(...). Kernels capture only Views and scalars (no host pointers),
// so the same code compiles for a CUDA build of Kokkos 4.x.
#pragma once

#include "flapfsi/core/types.hpp"

#include <Kokkos_Core.hpp>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace flapfsi::linalg {

using DefaultSpace = Kokkos::DefaultExecutionSpace;

/// A vector of doubles in the memory space of `Space`.
template <class Space>
using Vector = Kokkos::View<double*, typename Space::memory_space>;

/// True where Space's memory is host-accessible: kernels then walk contiguous
/// blocks or grid lines; on a GPU one thread per element (coalesced).
template <class Space>
inline constexpr bool host_space_v =
    Kokkos::SpaceAccessibility<Kokkos::HostSpace, typename Space::memory_space>::accessible;

/// A copy of host data in memory space `Mem` (operator set-up: CSR arrays, weights, kinds).
template <class T, class Mem>
Kokkos::View<T*, Mem> copy_to_space(const std::string& label, const std::vector<T>& v) {
  Kokkos::View<T*, Mem> d(label, v.size());
  auto h = Kokkos::create_mirror_view(d);
  for (std::size_t i = 0; i < v.size(); ++i) h(i) = v[i];
  Kokkos::deep_copy(d, h);
  return d;
}

/// Several sums in one reduction (used by the fused kernels and reduce_sum).
template <int N>
struct SumN {
  double v[N];
  KOKKOS_INLINE_FUNCTION SumN() {
    for (int i = 0; i < N; ++i) v[i] = 0.0;
  }
  KOKKOS_INLINE_FUNCTION SumN& operator+=(const SumN& o) {
    for (int i = 0; i < N; ++i) v[i] += o.v[i];
    return *this;
  }
};


/// Deterministic reduction: sum over i of f(i, acc) (f may also update
/// vectors at i). The range is cut into a fixed number of chunks that does not
/// depend on the thread count: contiguous blocks where the memory is
/// host-accessible (streams well on a CPU), interleaved (chunk c takes c,
/// c + nc, ...: coalesced) on a GPU. The partial sums are added on the host in
/// a fixed order, so Serial and OpenMP with any thread count give bitwise the
/// same sums, and a solver the same iteration count on either backend.
template <class Space, int N, class F>
SumN<N> reduce_sum(const char* label, size_t n, const F& f) {
  SumN<N> total;
  if (n == 0) return total;
  const size_t nc = std::min<size_t>(std::max<size_t>((n + 255) / 256, 1), 8192);
  Kokkos::View<SumN<N>*, typename Space::memory_space> partial(
      Kokkos::view_alloc(Kokkos::WithoutInitializing, "flapfsi::linalg::partial_sums"), nc);
  const int n_i = static_cast<int>(n), nc_i = static_cast<int>(nc);
  if (host_space_v<Space>) {
    const int len = static_cast<int>((n + nc - 1) / nc);
    Kokkos::parallel_for(
        label, Kokkos::RangePolicy<Space>(0, nc_i), KOKKOS_LAMBDA(const int c) {
          SumN<N> acc;
          const int end = c * len + len < n_i ? c * len + len : n_i;
          for (int i = c * len; i < end; ++i) f(i, acc);
          partial(c) = acc;
        });
  } else {
    Kokkos::parallel_for(
        label, Kokkos::RangePolicy<Space>(0, nc_i), KOKKOS_LAMBDA(const int c) {
          SumN<N> acc;
          for (int i = c; i < n_i; i += nc_i) f(i, acc);
          partial(c) = acc;
        });
  }
  auto h = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), partial);
  for (size_t c = 0; c < nc; ++c) total += h(c);
  return total;
}

template <class Space>
Vector<Space> make_vector(const std::string& label, Index n) {
  return Vector<Space>(label, static_cast<size_t>(n));
}

template <class Space>
void fill(const Vector<Space>& x, double value) {
  Kokkos::deep_copy(x, value);
}

/// dst = src.
template <class Space>
void copy(const Vector<Space>& dst, const Vector<Space>& src) {
  Kokkos::deep_copy(dst, src);
}

/// y = a x + b y; with b = 0, y is not read (the BLAS convention: it may hold anything,
/// e.g. an uninitialised work vector).
template <class Space>
void axpby(double a, const Vector<Space>& x, double b, const Vector<Space>& y) {
  if (b == 0.0) {
    Kokkos::parallel_for(
        "flapfsi::linalg::scale_into", Kokkos::RangePolicy<Space>(0, y.extent(0)),
        KOKKOS_LAMBDA(const int i) { y(i) = a * x(i); });
    return;
  }
  Kokkos::parallel_for(
      "flapfsi::linalg::axpby", Kokkos::RangePolicy<Space>(0, y.extent(0)),
      KOKKOS_LAMBDA(const int i) { y(i) = a * x(i) + b * y(i); });
}

/// y = x * d (elementwise).
template <class Space>
void multiply(const Vector<Space>& d, const Vector<Space>& x, const Vector<Space>& y) {
  Kokkos::parallel_for(
      "flapfsi::linalg::multiply", Kokkos::RangePolicy<Space>(0, y.extent(0)),
      KOKKOS_LAMBDA(const int i) { y(i) = d(i) * x(i); });
}

template <class Space>
double dot(const Vector<Space>& x, const Vector<Space>& y) {
  return reduce_sum<Space, 1>(
             "flapfsi::linalg::dot", x.extent(0),
             KOKKOS_LAMBDA(const int i, SumN<1>& acc) { acc.v[0] += x(i) * y(i); })
      .v[0];
}

template <class Space>
double norm2(const Vector<Space>& x) {
  return std::sqrt(dot<Space>(x, x));
}

template <class Space>
double sum(const Vector<Space>& x) {
  return reduce_sum<Space, 1>(
             "flapfsi::linalg::sum", x.extent(0),
             KOKKOS_LAMBDA(const int i, SumN<1>& acc) { acc.v[0] += x(i); })
      .v[0];
}

/// Removes the mean: x -= mean(x) (projection onto the complement of the
/// constant vector). Returns the mean that was removed.
template <class Space>
double project_zero_mean(const Vector<Space>& x) {
  const size_t n = x.extent(0);
  if (n == 0) return 0.0;
  const double mean = sum<Space>(x) / static_cast<double>(n);
  Kokkos::parallel_for(
      "flapfsi::linalg::project_zero_mean", Kokkos::RangePolicy<Space>(0, n),
      KOKKOS_LAMBDA(const int i) { x(i) -= mean; });
  return mean;
}

/// Fused: y = a x + b y and returns ||y||^2 (one pass instead of two).
template <class Space>
double axpby_dot_self(double a, const Vector<Space>& x, double b, const Vector<Space>& y) {
  return reduce_sum<Space, 1>(
             "flapfsi::linalg::axpby_norm", y.extent(0),
             KOKKOS_LAMBDA(const int i, SumN<1>& acc) {
               const double v = a * x(i) + b * y(i);
               y(i) = v;
               acc.v[0] += v * v;
             })
      .v[0];
}

/// Fused pair of dot products: returns {x.y, x.x}.
template <class Space>
SumN<2> dot_pair(const Vector<Space>& x, const Vector<Space>& y) {
  return reduce_sum<Space, 2>(
      "flapfsi::linalg::dot_pair", x.extent(0), KOKKOS_LAMBDA(const int i, SumN<2>& acc) {
        acc.v[0] += x(i) * y(i);
        acc.v[1] += x(i) * x(i);
      });
}

}  // namespace flapfsi::linalg
