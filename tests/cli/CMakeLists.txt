# The flapfsi command, driven as a user would.
add_test(NAME test_cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_cli.sh $<TARGET_FILE:flapfsi_cli> ${PROJECT_SOURCE_DIR})
set_tests_properties(test_cli PROPERTIES TIMEOUT 300 LABELS cli)
