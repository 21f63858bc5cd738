// Canonical JSON numbers.
#include "server/codec/json_numbers.h"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>

namespace fieldtune {
namespace {

constexpr double kLargestExactInteger = 9007199254740992.0;  // 2^53: every integer below is a double exactly

void IntegralToInteger(nlohmann::json* v) {
  if (v->is_number_float()) {
    double d = v->get<double>();
    if (std::isfinite(d) && std::trunc(d) == d && std::abs(d) < kLargestExactInteger) {
      *v = static_cast<std::int64_t>(d);  // -0.0 becomes 0
    }
  } else if (v->is_structured()) {
    for (auto& child : *v) IntegralToInteger(&child);
  }
}

bool HasIntegralFloat(const nlohmann::json& v) {
  if (v.is_number_float()) {
    double d = v.get<double>();
    return std::isfinite(d) && std::trunc(d) == d;
  }
  if (v.is_structured()) {
    for (const auto& child : v) {
      if (HasIntegralFloat(child)) return true;
    }
  }
  return false;
}

}  // namespace

nlohmann::json CodedNumber(double value) {
  if (!std::isfinite(value)) return nullptr;
  char text[32];
  std::snprintf(text, sizeof text, "%.*g", kCodedSignificantDigits, value);
  return std::strtod(text, nullptr);
}

std::string CanonicalJsonText(const nlohmann::json& value) {
  if (!HasIntegralFloat(value)) return value.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  nlohmann::json copy = value;
  IntegralToInteger(&copy);
  return copy.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

}  // namespace fieldtune
