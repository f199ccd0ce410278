// Error root: the message plus where it was raised.
#include "flapfsi/core/error.hpp"

namespace flapfsi {

namespace detail {
std::string short_source_path(const char* file) {
  const std::string path = file == nullptr ? std::string("?") : std::string(file);
  // Keep the part from the last lib/, include/, apps/ or bindings/ of our tree.
  for (const char* anchor : {"/lib/", "/include/flapfsi/", "/apps/", "/bindings/", "/tests/",
                             "/examples/", "/bench/"}) {
    const auto pos = path.rfind(anchor);
    if (pos != std::string::npos) {
      return path.substr(pos + 1);
    }
  }
  return path;
}
}  // namespace detail

Error::Error(const std::string& message, const char* file, int line)
    : std::runtime_error(message + " [" + detail::short_source_path(file) + ":" +
                         std::to_string(line) + "]"),
      message_(message),
      file_(detail::short_source_path(file)),
      line_(line) {}

}  // namespace flapfsi
