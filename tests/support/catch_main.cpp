// Test main: one Kokkos runtime for the whole run, then Catch2.
#define CATCH_CONFIG_RUNNER
#include "catch.hpp"

#include "flapfsi/core/kokkos_runtime.hpp"
#include "flapfsi/core/log.hpp"

int main(int argc, char* argv[]) {
  flapfsi::KokkosRuntime kokkos;
  flapfsi::log::info("tests run on {}", flapfsi::KokkosRuntime::describe());
  return Catch::Session().run(argc, argv);
}
