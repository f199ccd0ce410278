# Command-line programs.
add_subdirectory(cli)
