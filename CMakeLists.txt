# flapfsi: C++17 SDK for flapping-wing flight with fluid-structure interaction.
cmake_minimum_required(VERSION 3.20)
project(flapfsi VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Flapping-wing flight with fluid-structure interaction")

list(APPEND CMAKE_MODULE_PATH "${PROJECT_SOURCE_DIR}/cmake")
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# Tests, examples and benchmarks default on only when flapfsi is the top-level
# project, so that add_subdirectory(flapfsi) in a user's tree stays quiet.
if(CMAKE_SOURCE_DIR STREQUAL PROJECT_SOURCE_DIR)
  set(flapfsi_is_top ON)
else()
  set(flapfsi_is_top OFF)
endif()
option(FLAPFSI_BUILD_TESTS "Build the test suite" ${flapfsi_is_top})
option(FLAPFSI_BUILD_EXAMPLES "Build the example drivers" ${flapfsi_is_top})
option(FLAPFSI_BUILD_BENCHMARKS "Build the benchmarks under bench/" ${flapfsi_is_top})
option(FLAPFSI_BUILD_PYTHON "Build the pybind11 Python module" OFF)
option(FLAPFSI_BUILD_APPS "Build the flapfsi command (apps/cli)" ON)
option(FLAPFSI_WERROR "Treat compiler warnings in flapfsi's own code as errors" OFF)
# -march=native: the vector instructions of the building machine's CPU (AVX-512 on the
# development box: the developed sphere step 0.90x the time, docs/benchmarks.md), with
# floating-point contraction off so that flapfsi's loops round as in the portable build. Public
# on flapfsi's targets: code that links them compiles with the same flags (Eigen's fixed-size
# types keep one layout). The binaries then need a CPU with the same instruction sets. The
# release preset turns it on; off by default for add_subdirectory and packaged builds.
option(FLAPFSI_NATIVE_ARCH "Compile for this machine's CPU (-march=native -ffp-contract=off)" OFF)
option(BUILD_SHARED_LIBS "Build shared libraries" ON)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# Installed binaries find flapfsi's own libraries next to them and the
# dependencies (Kokkos from the bootstrap cache) where they were linked from.
set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
set(CMAKE_INSTALL_RPATH_USE_LINK_PATH TRUE)

include(FlapfsiDependencies)
include(FlapfsiHelpers)

# Umbrella target: everything a user needs, `flapfsi::flapfsi`.
add_library(flapfsi_flapfsi INTERFACE)
add_library(flapfsi::flapfsi ALIAS flapfsi_flapfsi)
set_target_properties(flapfsi_flapfsi PROPERTIES EXPORT_NAME flapfsi)
install(TARGETS flapfsi_flapfsi EXPORT flapfsiTargets)

add_subdirectory(lib)
if(FLAPFSI_BUILD_APPS)
  add_subdirectory(apps)
elseif(FLAPFSI_BUILD_TESTS)
  message(FATAL_ERROR "FLAPFSI_BUILD_TESTS=ON needs FLAPFSI_BUILD_APPS=ON (the suite drives the flapfsi command); "
                      "got FLAPFSI_BUILD_APPS=OFF. Turn the tests off or the apps on.")
endif()

if(FLAPFSI_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(FLAPFSI_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(FLAPFSI_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
if(FLAPFSI_BUILD_PYTHON)
  add_subdirectory(bindings)
endif()

include(FlapfsiPackaging)
