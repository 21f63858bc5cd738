// Response values from either codec: counts or numbers, magnitude, physical bounds.
#include "server/codec/trial_values.h"

#include <cmath>

#include "server/codec/json_request.h"

namespace fieldtune {

std::optional<Problem> DecodeResponseValue(const ResponseDef& def, const ResponseInput& input,
                                           const std::string& pointer, ResponseValue* out) {
  ResponseValue value;
  if (input.counts) {
    if (input.attempts < 1 || input.attempts > kMaxAttempts) {
      return Problem{ProblemKind::kOutOfRange,
                     "'" + def.key + "': attempts must be 1 to " + std::to_string(kMaxAttempts),
                     pointer.empty() ? pointer : pointer + "/attempts", nullptr};
    }
    if (input.successes < 0 || input.successes > input.attempts) {
      return Problem{ProblemKind::kOutOfRange, "'" + def.key + "': successes must be 0 to attempts (" +
                                                   std::to_string(input.attempts) + ")",
                     pointer.empty() ? pointer : pointer + "/successes", nullptr};
    }
    value = ResponseValue::FromCounts(input.successes, input.attempts);
  } else if (def.kind == "proportion") {
    return Problem{ProblemKind::kInvalidValue,
                   "'" + def.key + "' is a proportion: give {\"successes\": S, \"attempts\": N} (CSV: S/N)", pointer,
                   nullptr};
  } else {
    if (!std::isfinite(input.number) || std::abs(input.number) > kMaxMagnitude) {
      return Problem{ProblemKind::kOutOfRange, "'" + def.key + "' is too large", pointer, nullptr};
    }
    value.value = input.number;
  }
  if (auto p = CheckResponseValue(def, value, pointer)) return p;
  *out = value;
  return std::nullopt;
}

std::optional<Problem> CheckResponseValue(const ResponseDef& def, const ResponseValue& value,
                                          const std::string& pointer) {
  bool below = def.min_value && value.value < *def.min_value;
  bool above = def.max_value && value.value > *def.max_value;
  if (below || above) {
    // Appended piece by piece: "[" + std::string inlined here draws GCC 12's false -Wrestrict (bug 105329).
    std::string range = "[";
    range += def.min_value ? std::to_string(*def.min_value) : std::string("-inf");
    range += ", ";
    range += def.max_value ? std::to_string(*def.max_value) : std::string("inf");
    range += ']';
    return Problem{ProblemKind::kOutsideBounds,
                   "'" + def.key + "' = " + std::to_string(value.value) + " is outside its physical bounds " + range,
                   pointer, nullptr};
  }
  return std::nullopt;
}

}  // namespace fieldtune
