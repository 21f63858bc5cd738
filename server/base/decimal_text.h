// Parsing of plain non-negative decimal integers ("0".."999…") from query parameters, CSV cells and flags. Pure; thread-safe.
#pragma once

#include <cstdint>
#include <string>

namespace fieldtune {

// True and *out set when `text` is 1..max_digits ASCII digits (max_digits <= 18, so the value fits in int64);
// false otherwise (empty, a sign, a space, a decimal point, too long), and *out is left unchanged.
inline bool ParseDecimalDigits(const std::string& text, size_t max_digits, std::int64_t* out) {
  if (text.empty() || text.size() > max_digits || text.find_first_not_of("0123456789") != std::string::npos) {
    return false;
  }
  *out = std::stoll(text);
  return true;
}

}  // namespace fieldtune
