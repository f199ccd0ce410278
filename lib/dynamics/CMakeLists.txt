flapfsi_add_library(dynamics
  SOURCES multibody.cpp integrators.cpp controllers.cpp
  PUBLIC_DEPS flapfsi::kinematics)
