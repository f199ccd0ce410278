flapfsi_add_test(test_gfd_weights SOURCES test_gfd_weights.cpp LIBS flapfsi::gfd flapfsi_test_main)
flapfsi_add_test(test_gfd_order SOURCES test_gfd_order.cpp LIBS flapfsi::gfd flapfsi_test_main)
flapfsi_add_test(test_gfd_lattice SOURCES test_gfd_lattice.cpp LIBS flapfsi::gfd flapfsi_test_main)
