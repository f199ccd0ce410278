flapfsi_add_library(sim
  SOURCES case_config.cpp output.cpp simulation.cpp trim.cpp
  PUBLIC_DEPS flapfsi::aero
  PRIVATE_DEPS tomlplusplus::tomlplusplus)
