flapfsi_add_library(kinematics
  SOURCES fourier_series.cpp wing_kinematics.cpp flapping.cpp morphology.cpp surface_mesh.cpp
  PUBLIC_DEPS flapfsi::core)
