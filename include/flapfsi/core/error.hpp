// Error hierarchy of flapfsi and the check macros used by every library.
// FLAPFSI_CHECK always runs (user input); FLAPFSI_ASSERT only in debug builds
// (internal invariants). Messages say what was expected, what came, what to do.
#pragma once

#include <fmt/format.h>

#include <stdexcept>
#include <string>

namespace flapfsi {

/// Root of every exception flapfsi throws; carries the source location.
class Error : public std::runtime_error {
 public:
  Error(const std::string& message, const char* file, int line);

  /// The message without the source location.
  const std::string& message() const noexcept { return message_; }
  /// Source file (path relative to the flapfsi tree where recognisable).
  const std::string& file() const noexcept { return file_; }
  int line() const noexcept { return line_; }

 private:
  std::string message_;
  std::string file_;
  int line_;
};

/// Bad input in a case file, a builder parameter or an argument.
class ConfigError : public Error {
 public:
  using Error::Error;
};
/// Sizes or shapes that do not fit together.
class DimensionError : public Error {
 public:
  using Error::Error;
};
/// A computation that failed: singular matrix, divergence, no convergence.
class NumericalError : public Error {
 public:
  using Error::Error;
};
/// A feature that this build of flapfsi does not contain.
class NotAvailable : public Error {
 public:
  using Error::Error;
};
/// A broken internal invariant: a bug in flapfsi, please report it.
class InternalError : public Error {
 public:
  using Error::Error;
};

namespace detail {
/// Trims an absolute __FILE__ to the part below the flapfsi tree.
std::string short_source_path(const char* file);
}  // namespace detail

}  // namespace flapfsi

/// Throws ErrorType with a fmt-formatted message and the current file:line.
#define FLAPFSI_THROW(ErrorType, ...) \
  throw ErrorType(::fmt::format(__VA_ARGS__), __FILE__, __LINE__)

/// Always-on check of user input: FLAPFSI_CHECK(m > 0, ConfigError, "...", m).
#define FLAPFSI_CHECK(cond, ErrorType, ...) \
  do {                                      \
    if (!(cond)) {                          \
      FLAPFSI_THROW(ErrorType, __VA_ARGS__); \
    }                                       \
  } while (false)

/// Debug-only check of an internal invariant (compiled out with NDEBUG).
#ifdef NDEBUG
// sizeof keeps `cond` compiled (and its variables used) but never evaluated.
#define FLAPFSI_ASSERT(cond, ...)          \
  do {                                     \
    (void)sizeof((cond) ? true : false);   \
  } while (false)
#else
#define FLAPFSI_ASSERT(cond, ...)                                                     \
  do {                                                                                \
    if (!(cond)) {                                                                    \
      throw ::flapfsi::InternalError(                                                 \
          ::fmt::format("internal invariant '{}' violated: {}", #cond,               \
                        ::fmt::format(__VA_ARGS__)),                                  \
          __FILE__, __LINE__);                                                        \
    }                                                                                 \
  } while (false)
#endif
