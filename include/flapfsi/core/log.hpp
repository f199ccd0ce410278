// Levelled logging through fmt. The level starts from the environment variable
// FLAPFSI_LOG_LEVEL (trace, debug, info, warn, error, off; default info).
// Messages go to stderr unless a sink is installed (Python does that).
#pragma once

#include <fmt/format.h>

#include <functional>
#include <string>
#include <string_view>
#include <utility>

namespace flapfsi::log {

enum class Level { trace = 0, debug, info, warn, error, off };

void set_level(Level level);
Level level();
bool enabled(Level level);

/// Parses "trace", "debug", "info", "warn", "error" or "off"; throws
/// ConfigError listing the valid names otherwise.
Level parse_level(std::string_view name);
std::string_view level_name(Level level);

/// Receives every message at or above the current level. Pass an empty
/// function to go back to stderr.
using Sink = std::function<void(Level, std::string_view)>;
void set_sink(Sink sink);

/// Writes an already formatted message (thread-safe).
void write(Level level, std::string_view message);

template <typename... Args>
void print(Level lvl, fmt::format_string<Args...> format, Args&&... args) {
  if (enabled(lvl)) {
    write(lvl, fmt::format(format, std::forward<Args>(args)...));
  }
}
template <typename... Args>
void trace(fmt::format_string<Args...> f, Args&&... a) { print(Level::trace, f, std::forward<Args>(a)...); }
template <typename... Args>
void debug(fmt::format_string<Args...> f, Args&&... a) { print(Level::debug, f, std::forward<Args>(a)...); }
template <typename... Args>
void info(fmt::format_string<Args...> f, Args&&... a) { print(Level::info, f, std::forward<Args>(a)...); }
template <typename... Args>
void warn(fmt::format_string<Args...> f, Args&&... a) { print(Level::warn, f, std::forward<Args>(a)...); }
template <typename... Args>
void error(fmt::format_string<Args...> f, Args&&... a) { print(Level::error, f, std::forward<Args>(a)...); }

}  // namespace flapfsi::log
