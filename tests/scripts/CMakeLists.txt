# Tests of the set-up scripts.
add_test(NAME test_bootstrap_failure_message
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_bootstrap_failure.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(test_bootstrap_failure_message PROPERTIES TIMEOUT 180 LABELS scripts)
