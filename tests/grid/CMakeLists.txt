flapfsi_add_test(test_grid SOURCES test_grid.cpp LIBS flapfsi::grid flapfsi_test_main)
