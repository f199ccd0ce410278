# Install/export rules: flapfsi::<library> targets, flapfsiConfig.cmake with a
# SameMajorVersion version file, and a build-tree export so a consumer can use
# a build directory directly (flapfsi_DIR=<build>).

set(FLAPFSI_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/flapfsi)

install(EXPORT flapfsiTargets
  NAMESPACE flapfsi::
  FILE flapfsiTargets.cmake
  DESTINATION ${FLAPFSI_INSTALL_CMAKEDIR})
export(EXPORT flapfsiTargets
  NAMESPACE flapfsi::
  FILE ${PROJECT_BINARY_DIR}/flapfsiTargets.cmake)

# The consumer finds the very Kokkos flapfsi was built with.
set(FLAPFSI_CONFIG_KOKKOS_DIR "${Kokkos_DIR}")

configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/flapfsiConfig.cmake.in
  ${PROJECT_BINARY_DIR}/flapfsiConfig.cmake
  INSTALL_DESTINATION ${FLAPFSI_INSTALL_CMAKEDIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/flapfsiConfigVersion.cmake
  VERSION ${PROJECT_VERSION}
  COMPATIBILITY SameMajorVersion)

install(FILES
  ${PROJECT_BINARY_DIR}/flapfsiConfig.cmake
  ${PROJECT_BINARY_DIR}/flapfsiConfigVersion.cmake
  ${PROJECT_SOURCE_DIR}/cmake/FindSuiteSparse.cmake
  DESTINATION ${FLAPFSI_INSTALL_CMAKEDIR})
# The build-tree config looks for FindSuiteSparse.cmake next to itself too.
configure_file(${PROJECT_SOURCE_DIR}/cmake/FindSuiteSparse.cmake
  ${PROJECT_BINARY_DIR}/FindSuiteSparse.cmake COPYONLY)
