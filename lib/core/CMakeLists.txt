configure_file(version.hpp.in ${PROJECT_BINARY_DIR}/include/flapfsi/core/version.hpp @ONLY)

flapfsi_add_library(core
  SOURCES error.cpp kokkos_runtime.cpp log.cpp rotation.cpp transform.cpp version.cpp
  PUBLIC_DEPS Eigen3::Eigen fmt::fmt Kokkos::kokkos)
