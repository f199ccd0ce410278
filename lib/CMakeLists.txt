# One subdirectory per library, in dependency order (DESIGN.md §2).
add_subdirectory(core)
add_subdirectory(kinematics)
add_subdirectory(dynamics)
add_subdirectory(aero)
add_subdirectory(sim)
add_subdirectory(gfd)
add_subdirectory(grid)
add_subdirectory(linalg)
