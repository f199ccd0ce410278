flapfsi_add_library(sim
  SOURCES case_config.cpp output.cpp simulation.cpp trim.cpp flow_case.cpp
  PUBLIC_DEPS flapfsi::aero flapfsi::flow
  PRIVATE_DEPS tomlplusplus::tomlplusplus)
