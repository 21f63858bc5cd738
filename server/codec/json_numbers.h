// Canonical numbers in every JSON answer (issue 13): integral values written as integers whatever their C++ type,
// and coded values rounded to 12 significant digits. Pure functions; thread-safe.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

namespace fieldtune {

// Coded values (and natural ones derived from coded values, e.g. an optimum's) carry 12 significant digits: the
// rest is the rounding of (x - mid) / half-range, e.g. 0.9999999999999994 for a factor's high limit.
inline constexpr int kCodedSignificantDigits = 12;

// `value` rounded to kCodedSignificantDigits significant digits, or null when it is NaN or infinite.
nlohmann::json CodedNumber(double value);

// The compact text of `value` with every floating-point number that has an integral value (and |x| < 2^53) written
// as an integer: a factor limit of 170 is `170` on create, on GET and in every listing, never `170.0`. Other numbers
// keep their shortest round-trip form (a stored 3.39 is `3.39`). Invalid UTF-8 in strings is replaced (U+FFFD).
std::string CanonicalJsonText(const nlohmann::json& value);

}  // namespace fieldtune
