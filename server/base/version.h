// The fieldtune version string. Thread-safe.
#pragma once

namespace fieldtune {
const char* Version();
}  // namespace fieldtune
