// ParseTuneResult.
#include "server/cli/tune_result.h"

#include <cmath>
#include <cstdlib>

namespace fieldtune {

nlohmann::json TuneResult::ResponseJson() const {
  if (successes && attempts) return {{"successes", *successes}, {"attempts", *attempts}};
  return value.value_or(0.0);
}

namespace {

std::string Trim(const std::string& s) {
  const char* ws = " \t\r\n";
  std::size_t b = s.find_first_not_of(ws);
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(ws) - b + 1);
}

StatusOr<TuneResult> FromObject(const nlohmann::json& j) {
  TuneResult r;
  for (const auto& [key, v] : j.items()) {
    if (key == "successes" || key == "attempts") {
      if (!v.is_number_integer()) return InvalidArgumentError("'" + key + "' must be an integer");
      (key == "successes" ? r.successes : r.attempts) = v.get<long long>();
    } else if (key == "value") {
      if (!v.is_number() || !std::isfinite(v.get<double>())) return InvalidArgumentError("'value' must be a finite number");
      r.value = v.get<double>();
    } else if (key == "notes") {
      if (!v.is_string()) return InvalidArgumentError("'notes' must be a string");
      r.notes = v.get<std::string>();
    } else {
      return InvalidArgumentError("unknown member '" + key + "' (expected successes and attempts, or value; notes)");
    }
  }
  const bool counts = r.successes.has_value() || r.attempts.has_value();
  if (counts && !(r.successes && r.attempts)) return InvalidArgumentError("give both successes and attempts");
  if (counts && r.value) return InvalidArgumentError("give successes and attempts, or value, not both");
  if (!counts && !r.value) return InvalidArgumentError("the object has neither successes and attempts nor value");
  return r;
}

}  // namespace

StatusOr<TuneResult> ParseTuneResult(const std::string& output) {
  const std::string text = Trim(output);
  if (text.empty()) return InvalidArgumentError("the command printed nothing");
  if (text.front() == '{') {
    nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
    if (j.is_discarded() || !j.is_object()) return InvalidArgumentError("the output starts with '{' but is not a JSON object");
    return FromObject(j);
  }
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end == text.c_str() || !std::isfinite(v)) {
    return InvalidArgumentError("the output is neither a JSON object nor a number: '" + text.substr(0, 60) + "'");
  }
  if (*end != '\0' && *end != ' ' && *end != '\t' && *end != '\n' && *end != '\r') {
    return InvalidArgumentError("the number is followed by '" + std::string(1, *end) + "', not white space");
  }
  TuneResult r;
  r.value = v;
  r.notes = Trim(std::string(end));
  return r;
}

}  // namespace fieldtune
