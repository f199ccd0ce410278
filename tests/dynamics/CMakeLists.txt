flapfsi_add_test(test_dynamics SOURCES test_dynamics.cpp LIBS flapfsi::dynamics flapfsi_test_main)
flapfsi_add_test(test_fsi_stepper SOURCES test_fsi_stepper.cpp LIBS flapfsi::dynamics flapfsi_test_main)
flapfsi_add_test(test_controllers SOURCES test_controllers.cpp LIBS flapfsi::dynamics flapfsi_test_main)
