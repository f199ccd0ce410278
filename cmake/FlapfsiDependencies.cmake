# Finds flapfsi's dependencies. The same list is found again for consumers by
# flapfsiConfig.cmake (cmake/flapfsiConfig.cmake.in); keep the two in step.

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(fmt REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(SuiteSparse REQUIRED COMPONENTS UMFPACK CHOLMOD KLU)
find_package(tomlplusplus 3 REQUIRED)   # case files (flapfsi::sim)
find_package(CLI11 2 REQUIRED)          # the flapfsi command (apps/cli)
# nanoflann (k-d tree neighbour search in flapfsi::gfd): header-only; Debian's
# libnanoflann-dev ships no CMake config, so only the header is looked for. Private to
# flapfsi_gfd (no installed header includes it), hence not in flapfsiConfig.cmake.in.
find_path(NANOFLANN_INCLUDE_DIR nanoflann.hpp REQUIRED
  DOC "directory holding nanoflann.hpp (Debian: libnanoflann-dev)")

# Kokkos >= 3.4. No version in find_package: Kokkos 4.x's version file only
# accepts requests for its own major version, and we must accept both.
# Default to the Kokkos scripts/bootstrap built (also for `pip install .`).
if(NOT Kokkos_ROOT AND NOT Kokkos_DIR AND NOT DEFINED ENV{Kokkos_ROOT}
   AND EXISTS ${PROJECT_SOURCE_DIR}/.deps/kokkos/.flapfsi-stamp)
  set(Kokkos_ROOT ${PROJECT_SOURCE_DIR}/.deps/kokkos)
endif()
find_package(Kokkos REQUIRED)
if(Kokkos_VERSION VERSION_LESS 3.4)
  message(FATAL_ERROR
    "flapfsi needs Kokkos >= 3.4, found ${Kokkos_VERSION} at ${Kokkos_DIR}. "
    "Run scripts/bootstrap (it builds Kokkos 3.4 with OpenMP into .deps/) or "
    "point Kokkos_ROOT at a newer installation.")
endif()
# Installed flapfsi libraries find this Kokkos even where it lives inside the
# source tree (.deps/kokkos), which CMAKE_INSTALL_RPATH_USE_LINK_PATH skips.
get_filename_component(FLAPFSI_KOKKOS_LIBDIR "${Kokkos_DIR}/../.." ABSOLUTE)
if(NOT FLAPFSI_KOKKOS_LIBDIR MATCHES "^/usr/lib")
  list(APPEND CMAKE_INSTALL_RPATH "${FLAPFSI_KOKKOS_LIBDIR}")
endif()
# The backend is whatever this Kokkos was built with; there is no second switch.
set(FLAPFSI_KOKKOS_DEVICES "")
foreach(dev SERIAL OPENMP THREADS CUDA HIP SYCL)
  if(Kokkos_ENABLE_${dev})
    list(APPEND FLAPFSI_KOKKOS_DEVICES ${dev})
  endif()
endforeach()
message(STATUS "flapfsi: Kokkos ${Kokkos_VERSION} (${Kokkos_DIR}), backends: ${FLAPFSI_KOKKOS_DEVICES}")

if(FLAPFSI_BUILD_TESTS)
  # Debian 12 ships Catch2 v2; v3 is accepted too (tests/support/catch.hpp).
  # Both provide Catch2::Catch2; our own main (tests/support) serves both.
  find_package(Catch2 REQUIRED)
  message(STATUS "flapfsi: Catch2 ${Catch2_VERSION}")
endif()

# pybind11 only for the Python module. Python is found first with CMake's
# FindPython (pybind11's legacy search trips over pyenv shims).
if(FLAPFSI_BUILD_PYTHON)
  find_package(Python 3.8 REQUIRED COMPONENTS Interpreter Development.Module)
  set(PYBIND11_FINDPYTHON ON)
  find_package(pybind11 2.6 CONFIG REQUIRED)
  message(STATUS "flapfsi: pybind11 ${pybind11_VERSION}, Python ${Python_VERSION} (${Python_EXECUTABLE})")
endif()
