flapfsi_add_test(test_linalg_operators SOURCES test_linalg_operators.cpp
  LIBS flapfsi::linalg flapfsi_test_main LABELS linalg)
flapfsi_add_test(test_linalg_solvers SOURCES test_linalg_solvers.cpp
  LIBS flapfsi::linalg flapfsi_test_main LABELS linalg)
flapfsi_add_test(test_linalg_hybrid SOURCES test_linalg_hybrid.cpp
  LIBS flapfsi::linalg flapfsi_test_main LABELS linalg)
