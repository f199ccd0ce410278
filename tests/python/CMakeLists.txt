# Python tests (pytest) against the in-tree module.
add_test(NAME test_python
  COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR})
set_tests_properties(test_python PROPERTIES TIMEOUT 600 LABELS python
  ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/bindings/python;FLAPFSI_CLI=$<TARGET_FILE:flapfsi_cli>;FLAPFSI_SOURCE_DIR=${PROJECT_SOURCE_DIR};OMP_PROC_BIND=false")
# pip install . into a fresh virtual environment, then the example scripts.
add_test(NAME test_pip_install
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_pip_install.sh ${PROJECT_SOURCE_DIR} ${Python_EXECUTABLE})
set_tests_properties(test_pip_install PROPERTIES TIMEOUT 1500 LABELS "python;pip")
