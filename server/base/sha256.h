// SHA-256 (FIPS 180-4) for hashing API tokens at rest, and a constant-time comparison. Pure functions; thread-safe.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <string_view>

namespace fieldtune {

using Sha256Digest = std::array<std::uint8_t, 32>;

Sha256Digest Sha256(std::string_view data);
std::string ToHex(const Sha256Digest& digest);

// True when a == b; the time taken does not depend on where they differ.
bool ConstantTimeEqual(const Sha256Digest& a, const Sha256Digest& b);

}  // namespace fieldtune
