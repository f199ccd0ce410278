flapfsi_add_library(aero
  SOURCES quasi_steady.cpp
  PUBLIC_DEPS flapfsi::dynamics)
