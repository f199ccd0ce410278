// Shared declarations of the pybind11 bindings: one init function per library.
#pragma once

#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <flapfsi/core/error.hpp>

#include <vector>

namespace flapfsi::python {

void init_kinematics(pybind11::module_& m);
void init_dynamics(pybind11::module_& m);
void init_aero(pybind11::module_& m);
void init_sim(pybind11::module_& m);

/// A 1-D float64 array of `values`, owning the data (moved, no copy).
inline pybind11::array_t<double> to_numpy(std::vector<double>&& values) {
  auto* owned = new std::vector<double>(std::move(values));
  pybind11::capsule free_when_done(owned, [](void* p) { delete static_cast<std::vector<double>*>(p); });
  const std::vector<pybind11::ssize_t> shape{static_cast<pybind11::ssize_t>(owned->size())};
  const std::vector<pybind11::ssize_t> strides{static_cast<pybind11::ssize_t>(sizeof(double))};
  return pybind11::array_t<double>(shape, strides, owned->data(), free_when_done);
}

/// Checks a float64 array's shape: `cols` < 0 means 1-D of any length.
inline void check_shape(const pybind11::array_t<double>& a, const char* name, long cols) {
  if (cols < 0) {
    FLAPFSI_CHECK(a.ndim() == 1, DimensionError, "{} must be a 1-D array, got {} dimensions", name, a.ndim());
  } else {
    FLAPFSI_CHECK(a.ndim() == 2 && a.shape(1) == cols, DimensionError,
                  "{} must have shape (N, {}), got {}", name, cols,
                  a.ndim() == 2 ? fmt::format("({}, {})", a.shape(0), a.shape(1))
                                : fmt::format("{} dimensions", a.ndim()));
  }
}

}  // namespace flapfsi::python
