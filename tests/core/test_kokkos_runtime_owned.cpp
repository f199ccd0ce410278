// KokkosRuntime when flapfsi initialises Kokkos: nested guards, finalisation
// by the last guard, and a clear error on a second initialisation.
#include "catch.hpp"

#include "flapfsi/core/error.hpp"
#include "flapfsi/core/kokkos_runtime.hpp"

#include <optional>

using flapfsi::KokkosRuntime;

TEST_CASE("the guard initialises, reports and finalises Kokkos") {
  REQUIRE_FALSE(KokkosRuntime::is_initialized());
  REQUIRE_THROWS_AS(KokkosRuntime::info(), flapfsi::Error);
  REQUIRE_THROWS_AS(KokkosRuntime(KokkosRuntime::Options{0}), flapfsi::ConfigError);
  REQUIRE_FALSE(KokkosRuntime::is_initialized());
  {
    KokkosRuntime outer(KokkosRuntime::Options{2});
    REQUIRE(KokkosRuntime::is_initialized());
    const auto info = KokkosRuntime::info();
    REQUIRE(info.initialized_by_flapfsi);
    REQUIRE(info.concurrency >= 1);
    REQUIRE_FALSE(info.backend.empty());
    REQUIRE_FALSE(info.kokkos_version.empty());
    {
      KokkosRuntime inner;
      REQUIRE(KokkosRuntime::is_initialized());
    }
    // The inner guard did not finalise what the outer one still uses.
    REQUIRE(KokkosRuntime::is_initialized());
  }
  REQUIRE_FALSE(KokkosRuntime::is_initialized());
  // Kokkos cannot be initialised twice in one process: say so clearly.
  REQUIRE_THROWS_WITH(KokkosRuntime(), flapfsi_test::contains("cannot be initialised again"));
}
