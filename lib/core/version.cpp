// Version string compiled into the library.
#include "flapfsi/core/version.hpp"

namespace flapfsi {
const char* version() { return FLAPFSI_VERSION_STRING; }
}  // namespace flapfsi
