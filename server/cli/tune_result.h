// What a machine's COMMAND printed for one run (fieldtune tune): a JSON object {"successes": S, "attempts": N} or
// {"value": X}, each with an optional "notes" string, or a number followed by optional notes on the same output.
// Pure functions; thread-safe.
#pragma once

#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "core/status.h"

namespace fieldtune {

struct TuneResult {
  std::optional<double> value;                    // a measured value
  std::optional<long long> successes, attempts;  // or successes out of attempts
  std::string notes;
  // The response as POST /trials takes it: a number, or {successes, attempts}.
  nlohmann::json ResponseJson() const;
};

// Parses the whole stdout of COMMAND (surrounding white space ignored). InvalidArgument saying what is wrong: empty
// output, a JSON object without successes+attempts (integers) or value (a finite number), unknown members, a
// non-string notes, or text that does not start with a finite number.
StatusOr<TuneResult> ParseTuneResult(const std::string& output);

}  // namespace fieldtune
