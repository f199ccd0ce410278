// Logging state: level (from FLAPFSI_LOG_LEVEL at start-up) and sink.
#include "flapfsi/core/log.hpp"

#include "flapfsi/core/error.hpp"

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <mutex>

namespace flapfsi::log {
namespace {

constexpr std::string_view names[] = {"trace", "debug", "info", "warn", "error", "off"};

Level initial_level() {
  const char* env = std::getenv("FLAPFSI_LOG_LEVEL");
  if (env == nullptr || *env == '\0') return Level::info;
  for (int i = 0; i < 6; ++i) {
    if (names[i] == env) return static_cast<Level>(i);
  }
  std::fprintf(stderr,
               "[flapfsi warn] FLAPFSI_LOG_LEVEL='%s' is not one of trace, debug, info, warn, "
               "error, off; using info\n",
               env);
  return Level::info;
}

std::atomic<int>& level_storage() {
  static std::atomic<int> lvl{static_cast<int>(initial_level())};
  return lvl;
}

std::mutex& sink_mutex() {
  static std::mutex m;
  return m;
}

Sink& sink_storage() {
  static Sink s;
  return s;
}

}  // namespace

void set_level(Level lvl) { level_storage().store(static_cast<int>(lvl)); }
Level level() { return static_cast<Level>(level_storage().load()); }
bool enabled(Level lvl) {
  return lvl != Level::off && static_cast<int>(lvl) >= level_storage().load();
}

std::string_view level_name(Level lvl) { return names[static_cast<int>(lvl)]; }

Level parse_level(std::string_view name) {
  for (int i = 0; i < 6; ++i) {
    if (names[i] == name) return static_cast<Level>(i);
  }
  FLAPFSI_THROW(ConfigError,
                "unknown log level '{}'; expected one of trace, debug, info, warn, error, off",
                name);
}

void set_sink(Sink sink) {
  std::lock_guard<std::mutex> lock(sink_mutex());
  sink_storage() = std::move(sink);
}

void write(Level lvl, std::string_view message) {
  if (!enabled(lvl)) return;
  std::lock_guard<std::mutex> lock(sink_mutex());
  if (sink_storage()) {
    sink_storage()(lvl, message);
  } else {
    fmt::print(stderr, "[flapfsi {}] {}\n", level_name(lvl), message);
  }
}

}  // namespace flapfsi::log
