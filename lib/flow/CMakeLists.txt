# flapfsi::flow: the projection Navier–Stokes solver on hybrid node sets (paper §2.2).
flapfsi_add_library(flow
  SOURCES flow_grid.cpp projection.cpp output.cpp
  PUBLIC_DEPS flapfsi::gfd flapfsi::linalg)
