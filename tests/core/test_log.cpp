// Logging: levels, sink, parsing.
#include "catch.hpp"

#include "flapfsi/core/error.hpp"
#include "flapfsi/core/log.hpp"

#include <string>
#include <vector>

using namespace flapfsi;

TEST_CASE("messages below the level are dropped, the rest reach the sink") {
  std::vector<std::string> seen;
  log::set_sink([&](log::Level lvl, std::string_view msg) {
    seen.push_back(std::string(log::level_name(lvl)) + ":" + std::string(msg));
  });
  log::set_level(log::Level::warn);
  log::debug("hidden {}", 1);
  log::info("hidden {}", 2);
  log::warn("shown {}", 3);
  log::error("shown {:.2f}", 4.0);
  log::set_level(log::Level::off);
  log::error("hidden when off");
  log::set_level(log::Level::info);
  log::set_sink({});
  REQUIRE(seen == std::vector<std::string>{"warn:shown 3", "error:shown 4.00"});
  REQUIRE_FALSE(log::enabled(log::Level::debug));
  REQUIRE(log::enabled(log::Level::info));
}

TEST_CASE("log levels parse by name and unknown names are rejected with the valid list") {
  REQUIRE(log::parse_level("debug") == log::Level::debug);
  REQUIRE(log::parse_level("off") == log::Level::off);
  REQUIRE_THROWS_AS(log::parse_level("verbose"), ConfigError);
  REQUIRE_THROWS_WITH(log::parse_level("verbose"),
                      flapfsi_test::contains("trace, debug, info, warn, error, off"));
}
