# Test suite. Each test is one executable registered with CTest.
add_library(flapfsi_test_support INTERFACE)
target_include_directories(flapfsi_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(flapfsi_test_support INTERFACE Catch2::Catch2)

add_library(flapfsi_test_main STATIC support/catch_main.cpp)
target_link_libraries(flapfsi_test_main PUBLIC flapfsi_test_support flapfsi::core)
add_library(flapfsi_test_main_plain STATIC support/catch_main_plain.cpp)
target_link_libraries(flapfsi_test_main_plain PUBLIC flapfsi_test_support)

add_subdirectory(core)
add_subdirectory(kinematics)
add_subdirectory(dynamics)
add_subdirectory(aero)
add_subdirectory(sim)
add_subdirectory(cli)
add_subdirectory(packaging)
add_subdirectory(scripts)
