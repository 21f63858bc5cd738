// The fieldtune version string.
#include "server/base/version.h"

namespace fieldtune {
const char* Version() { return "0.1.0"; }
}  // namespace fieldtune
