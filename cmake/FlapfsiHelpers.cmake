# flapfsi_add_library(): the one way a flapfsi library target is made.
#
#   flapfsi_add_library(<name> SOURCES a.cpp ... [PUBLIC_DEPS ...] [PRIVATE_DEPS ...])
#
# creates flapfsi_<name> (alias flapfsi::<name>, exported as flapfsi::<name>),
# with public headers in include/flapfsi/<name>/, adds it to the umbrella
# flapfsi::flapfsi and to the install/export set.

function(flapfsi_target_warnings target)
  if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic)
    if(FLAPFSI_WERROR)
      target_compile_options(${target} PRIVATE -Werror)
    endif()
    # GCC 12's AVX-512 intrinsics start from _mm256_undefined_pd(), which -Wmaybe-uninitialized
    # reports wherever Eigen's reductions inline them (GCC bug 105593): off with -march=native.
    if(FLAPFSI_NATIVE_ARCH AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
      target_compile_options(${target} PRIVATE -Wno-maybe-uninitialized)
    endif()
  endif()
endfunction()

# FLAPFSI_NATIVE_ARCH (CMakeLists.txt): checked once, applied to every library, public.
if(FLAPFSI_NATIVE_ARCH)
  include(CheckCXXCompilerFlag)
  check_cxx_compiler_flag("-march=native -ffp-contract=off" FLAPFSI_COMPILER_HAS_MARCH_NATIVE)
  if(NOT FLAPFSI_COMPILER_HAS_MARCH_NATIVE)
    message(FATAL_ERROR "FLAPFSI_NATIVE_ARCH=ON: expected a compiler that accepts -march=native -ffp-contract=off, "
                        "${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION} (${CMAKE_CXX_COMPILER}) does not; "
                        "configure with -DFLAPFSI_NATIVE_ARCH=OFF")
  endif()
endif()

function(flapfsi_add_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  if(NOT ARG_SOURCES)
    message(FATAL_ERROR "flapfsi_add_library(${name}): no SOURCES given; a library target holds real code")
  endif()
  set(target flapfsi_${name})
  add_library(${target} ${ARG_SOURCES})
  add_library(flapfsi::${name} ALIAS ${target})
  set_target_properties(${target} PROPERTIES
    EXPORT_NAME ${name}
    OUTPUT_NAME flapfsi_${name}
    VERSION ${PROJECT_VERSION}
    SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})
  target_compile_features(${target} PUBLIC cxx_std_17)
  target_include_directories(${target} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
    $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(${target} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  flapfsi_target_warnings(${target})
  if(FLAPFSI_NATIVE_ARCH)
    target_compile_options(${target} PUBLIC $<$<COMPILE_LANGUAGE:CXX>:-march=native -ffp-contract=off>)
  endif()
  target_link_libraries(flapfsi_flapfsi INTERFACE ${target})
  install(TARGETS ${target} EXPORT flapfsiTargets
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  if(EXISTS ${PROJECT_SOURCE_DIR}/include/flapfsi/${name})
    install(DIRECTORY ${PROJECT_SOURCE_DIR}/include/flapfsi/${name}
      DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/flapfsi)
  endif()
  if(EXISTS ${PROJECT_BINARY_DIR}/include/flapfsi/${name})
    install(DIRECTORY ${PROJECT_BINARY_DIR}/include/flapfsi/${name}
      DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/flapfsi)
  endif()
endfunction()

# flapfsi_add_test(<name> SOURCES ... [LIBS ...] [LABELS ...] [TIMEOUT s]): one Catch2
# executable registered with CTest under its own name. FLAPFSI_TEST_TIMEOUT_SCALE (the
# asan preset sets 3: its builds run several times slower) multiplies every timeout.
set(FLAPFSI_TEST_TIMEOUT_SCALE 1 CACHE STRING "factor on the C++ tests' CTest timeouts (asan preset: 3)")
function(flapfsi_add_test name)
  cmake_parse_arguments(ARG "" "TIMEOUT" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} flapfsi_test_support)
  flapfsi_target_warnings(${name})
  add_test(NAME ${name} COMMAND ${name})
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 300)
  endif()
  math(EXPR ARG_TIMEOUT "${ARG_TIMEOUT} * ${FLAPFSI_TEST_TIMEOUT_SCALE}")
  set_tests_properties(${name} PROPERTIES TIMEOUT ${ARG_TIMEOUT}
    ENVIRONMENT "OMP_PROC_BIND=false;OMP_NUM_THREADS=2")
  if(ARG_LABELS)
    set_tests_properties(${name} PROPERTIES LABELS "${ARG_LABELS}")
  endif()
endfunction()
