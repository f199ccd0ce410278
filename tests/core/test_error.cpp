// Error hierarchy and check macros.
#include "catch.hpp"

#include "flapfsi/core/error.hpp"

#include <stdexcept>

using namespace flapfsi;

namespace {
void check_mass(double m) {
  FLAPFSI_CHECK(m > 0.0, ConfigError, "mass_kg must be > 0, got {}; give the mass in kg", m);
}
}  // namespace

TEST_CASE("FLAPFSI_CHECK throws the named type with message and file:line") {
  REQUIRE_NOTHROW(check_mass(1.0));
  try {
    check_mass(-2.5);
    FAIL("expected ConfigError");
  } catch (const ConfigError& e) {
    REQUIRE(e.message() == "mass_kg must be > 0, got -2.5; give the mass in kg");
    REQUIRE(e.file() == "tests/core/test_error.cpp");
    REQUIRE(e.line() == 12);
    REQUIRE(std::string(e.what()) ==
            "mass_kg must be > 0, got -2.5; give the mass in kg [tests/core/test_error.cpp:12]");
  }
}

TEST_CASE("every flapfsi error is a flapfsi::Error and a std::runtime_error") {
  REQUIRE_THROWS_AS(check_mass(0.0), Error);
  REQUIRE_THROWS_AS(check_mass(0.0), std::runtime_error);
  REQUIRE_THROWS_AS(FLAPFSI_THROW(DimensionError, "expected {} rows, got {}", 3, 4), DimensionError);
  REQUIRE_THROWS_AS(FLAPFSI_THROW(NumericalError, "x"), Error);
  REQUIRE_THROWS_AS(FLAPFSI_THROW(NotAvailable, "x"), Error);
  REQUIRE_THROWS_AS(FLAPFSI_THROW(InternalError, "x"), Error);
}

TEST_CASE("FLAPFSI_ASSERT checks only in debug builds") {
  int evaluations = 0;
  auto failing = [&] {
    ++evaluations;
    return false;
  };
#ifdef NDEBUG
  REQUIRE_NOTHROW([&] { FLAPFSI_ASSERT(failing(), "never evaluated in release"); }());
  REQUIRE(evaluations == 0);
#else
  REQUIRE_THROWS_AS([&] { FLAPFSI_ASSERT(failing(), "value {}", 3); }(), InternalError);
  REQUIRE(evaluations == 1);
#endif
}

TEST_CASE("source paths are shortened to the flapfsi tree") {
  REQUIRE(detail::short_source_path("/home/u/src/flapfsi/lib/core/x.cpp") == "lib/core/x.cpp");
  REQUIRE(detail::short_source_path("/x/include/flapfsi/core/a.hpp") == "include/flapfsi/core/a.hpp");
  REQUIRE(detail::short_source_path("other.cpp") == "other.cpp");
  REQUIRE(detail::short_source_path(nullptr) == "?");
}
