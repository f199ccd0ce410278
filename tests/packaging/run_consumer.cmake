# Driven by CTest (see CMakeLists.txt). Fails on the first step that fails.
function(run_step what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "packaging test: ${what} failed (exit ${rc})\n${out}\n${err}")
  endif()
  set(step_output "${out}" PARENT_SCOPE)
endfunction()

file(REMOVE_RECURSE ${WORK_DIR})
if(MODE STREQUAL "install")
  set(prefix ${WORK_DIR}/prefix)
  run_step("install of the flapfsi build tree" ${CMAKE_COMMAND} --install ${FLAPFSI_BINARY_DIR} --prefix ${prefix})
  set(locate -DCMAKE_PREFIX_PATH=${prefix})
else()
  set(locate -Dflapfsi_DIR=${FLAPFSI_BINARY_DIR})
endif()
# No Kokkos_DIR here on purpose: flapfsiConfig.cmake must find the Kokkos
# flapfsi was built with by itself.
run_step("configure of the consumer project" ${CMAKE_COMMAND} -S ${CONSUMER_SOURCE_DIR} -B ${WORK_DIR}/build
  -G ${GENERATOR} -DCMAKE_CXX_COMPILER=${CXX_COMPILER} "-DCMAKE_CXX_FLAGS=${CXX_FLAGS}"
  -DCMAKE_BUILD_TYPE=${BUILD_TYPE} ${locate})
run_step("build of the consumer project" ${CMAKE_COMMAND} --build ${WORK_DIR}/build)
run_step("run of the consumer program" ${WORK_DIR}/build/flapfsi_consumer)
if(NOT step_output MATCHES "flapfsi ${EXPECTED_VERSION}")
  message(FATAL_ERROR "consumer printed\n${step_output}\nexpected 'flapfsi ${EXPECTED_VERSION}'")
endif()
message(STATUS "consumer (${MODE} tree) output:\n${step_output}")
