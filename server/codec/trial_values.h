// The rules a trial's values obey whichever codec read them (a JSON body or a CSV row): a response given as a number
// or as successes out of attempts, its magnitude and physical bounds, and the lengths of the text fields. The JSON
// and CSV decoders only parse their syntax into these inputs. Pure functions; thread-safe.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

#include "server/codec/problem.h"
#include "server/store/types.h"

namespace fieldtune {

inline constexpr std::size_t kMaxOperatorLength = 200;
inline constexpr std::size_t kMaxClientIdLength = 200;
inline constexpr std::int64_t kMaxAttempts = 1000000000;

// One response as sent: a number, or successes out of attempts.
struct ResponseInput {
  double number = 0;
  bool counts = false;
  std::int64_t successes = 0;
  std::int64_t attempts = 0;
};

// The stored value of `input` for response `def`: counts need 0 <= successes <= attempts and 1 <= attempts <=
// kMaxAttempts (the value is their percentage), a number at most kMaxMagnitude in size; either within the response's
// physical bounds. `pointer` names the field in the problem.
std::optional<Problem> DecodeResponseValue(const ResponseDef& def, const ResponseInput& input,
                                           const std::string& pointer, ResponseValue* out);

// Checks one response value against its definition (physical bounds). `pointer` names the field.
std::optional<Problem> CheckResponseValue(const ResponseDef& def, const ResponseValue& value,
                                          const std::string& pointer);

}  // namespace fieldtune
