# Packaging: install the build into a scratch prefix, then configure, build and
# run an outside project against (a) the install tree, (b) the build tree.
foreach(mode install build)
  add_test(NAME test_packaging_consumer_${mode}
    COMMAND ${CMAKE_COMMAND}
      -DMODE=${mode}
      -DFLAPFSI_BINARY_DIR=${PROJECT_BINARY_DIR}
      -DCONSUMER_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
      -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/${mode}
      -DGENERATOR=${CMAKE_GENERATOR}
      -DCXX_COMPILER=${CMAKE_CXX_COMPILER}
      -DCXX_FLAGS=${CMAKE_CXX_FLAGS}
      -DBUILD_TYPE=${CMAKE_BUILD_TYPE}
      -DEXPECTED_VERSION=${PROJECT_VERSION}
      -P ${CMAKE_CURRENT_SOURCE_DIR}/run_consumer.cmake)
  set_tests_properties(test_packaging_consumer_${mode} PROPERTIES TIMEOUT 600 LABELS packaging)
endforeach()
# Both write into the build's install step; run them one after the other.
set_tests_properties(test_packaging_consumer_build PROPERTIES DEPENDS test_packaging_consumer_install)
