flapfsi_add_test(test_quasi_steady SOURCES test_quasi_steady.cpp LIBS flapfsi::aero flapfsi_test_main)
