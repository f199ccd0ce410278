# flapfsi::gfd: GFD stencil weights. nanoflann (header-only, no CMake config in Debian's
# package) is used only inside neighbours.cpp, so it stays a private build dependency.
flapfsi_add_library(gfd
  SOURCES taylor_basis.cpp stencil.cpp least_squares.cpp neighbours.cpp builder.cpp cartesian.cpp
    rigid.cpp
  PUBLIC_DEPS flapfsi::core
  PRIVATE_DEPS OpenMP::OpenMP_CXX)
target_include_directories(flapfsi_gfd SYSTEM PRIVATE ${NANOFLANN_INCLUDE_DIR})
