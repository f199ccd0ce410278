# A project outside flapfsi that uses only find_package(flapfsi) and flapfsi::flapfsi.
cmake_minimum_required(VERSION 3.20)
project(flapfsi_consumer LANGUAGES CXX)
find_package(flapfsi 0.1 REQUIRED)
add_executable(flapfsi_consumer main.cpp)
target_link_libraries(flapfsi_consumer PRIVATE flapfsi::flapfsi)
