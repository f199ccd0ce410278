# Example drivers: small programs users start from.
function(flapfsi_add_example name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE flapfsi::flapfsi)
  flapfsi_target_warnings(${name})
endfunction()

flapfsi_add_example(orientation_integration)
flapfsi_add_example(hawkmoth_wing_inertia)
flapfsi_add_example(pitch_moment_sweep)
