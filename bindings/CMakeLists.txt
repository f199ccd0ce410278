# Language bindings.
add_subdirectory(python)
