# flapfsi._core (pybind11) and the pure-Python package around it.
# In-tree: build/<preset>/bindings/python/flapfsi is an importable package
# (tests put build/<preset>/bindings/python on PYTHONPATH). pip install .:
# scikit-build-core installs the COMPONENT python into the wheel.
pybind11_add_module(_core MODULE NO_EXTRAS
  src/module.cpp src/kinematics.cpp src/dynamics_aero.cpp src/sim.cpp)
target_link_libraries(_core PRIVATE flapfsi::flapfsi)
target_include_directories(_core PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
set(flapfsi_py_dir ${CMAKE_CURRENT_BINARY_DIR}/flapfsi)
set_target_properties(_core PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${flapfsi_py_dir})

file(GLOB flapfsi_py_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/flapfsi/*)
add_custom_target(flapfsi_python_package ALL
  COMMAND ${CMAKE_COMMAND} -E make_directory ${flapfsi_py_dir}
  COMMAND ${CMAKE_COMMAND} -E copy_if_different ${flapfsi_py_sources} ${flapfsi_py_dir}
  DEPENDS ${flapfsi_py_sources}
  COMMENT "Copying the flapfsi Python package next to _core")
add_dependencies(_core flapfsi_python_package)

install(TARGETS _core LIBRARY DESTINATION flapfsi COMPONENT python)
