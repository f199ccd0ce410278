# Benchmarks: separate programs that print JSON (never timed tests).
function(flapfsi_add_benchmark name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE flapfsi::flapfsi)
  flapfsi_target_warnings(${name})
endfunction()

flapfsi_add_benchmark(dynamics_bench)
flapfsi_add_benchmark(quasi_steady_bench)
flapfsi_add_benchmark(bench_gfd)
target_include_directories(bench_gfd PRIVATE ${PROJECT_SOURCE_DIR}/tests/gfd ${PROJECT_SOURCE_DIR}/tests/grid)
flapfsi_add_benchmark(bench_solvers)
flapfsi_add_benchmark(bench_flow)
