flapfsi_add_test(test_grid SOURCES test_grid.cpp LIBS flapfsi::grid flapfsi_test_main)
flapfsi_add_test(test_grid_gfd SOURCES test_grid_gfd.cpp LIBS flapfsi::grid flapfsi_test_main)
# grid_test_util.hpp uses the gfd tests' helpers (manufactured solution, observed order).
target_include_directories(test_grid PRIVATE ${PROJECT_SOURCE_DIR}/tests/gfd)
target_include_directories(test_grid_gfd PRIVATE ${PROJECT_SOURCE_DIR}/tests/gfd)
