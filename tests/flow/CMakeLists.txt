flapfsi_add_test(test_flow_taylor_green SOURCES test_flow_taylor_green.cpp LIBS flapfsi::flow flapfsi_test_main)
flapfsi_add_test(test_flow_cavity SOURCES test_flow_cavity.cpp LIBS flapfsi::flow flapfsi_test_main)
target_compile_definitions(test_flow_cavity PRIVATE
  FLAPFSI_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/examples/validation/reference")
flapfsi_add_test(test_flow_solver SOURCES test_flow_solver.cpp LIBS flapfsi::flow flapfsi_test_main)
flapfsi_add_test(test_flow_momentum_operator SOURCES test_flow_momentum_operator.cpp LIBS flapfsi::flow flapfsi::linalg flapfsi_test_main)
