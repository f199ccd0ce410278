# flapfsi::linalg: Kokkos operators, Krylov solvers, preconditioners (headers,
# templated on the execution space) and the host-side pieces (CSR assembly,
# parameter checks, SuiteSparse direct solvers, the threaded supernodal solve).
# SuiteSparse and OpenMP stay private: no installed header includes them (a
# Kokkos without the OpenMP backend does not bring -fopenmp along).
flapfsi_add_library(linalg
  SOURCES csr.cpp stencil.cpp params.cpp direct.cpp incomplete_lu.cpp hybrid.cpp
  PUBLIC_DEPS flapfsi::core
  PRIVATE_DEPS SuiteSparse::UMFPACK SuiteSparse::CHOLMOD OpenMP::OpenMP_CXX)
