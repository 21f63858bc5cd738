// Strict decoding of JSON request bodies: content type, syntax, depth, NaN/Infinity, unknown and missing fields,
// wrong types and ranges, each reported as a Problem with the JSON pointer of the field. Thread-compatible.
#pragma once

#include <cstdint>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "server/codec/problem.h"

namespace fieldtune {

inline constexpr int kMaxJsonDepth = 32;
inline constexpr std::size_t kMaxStringLength = 10000;
// The largest magnitude of a natural value the API and the CSV import accept (factor ranges, settings, responses,
// limits, constraint coefficients): far beyond any machine setting, and small enough that squares and sums of
// squares in the analysis stay finite. One limit for every way in (a CSV row stored what a POST refused once).
inline constexpr double kMaxMagnitude = 1e15;

// Parses a request body that must be application/json (415 otherwise), valid UTF-8 JSON (400), at most
// kMaxJsonDepth deep, with no NaN/Infinity literals and no number too large for a double. Returns the problem or
// nothing (with `*out` set).
std::optional<Problem> ParseJsonBody(std::string_view content_type, std::string_view body, nlohmann::json* out);

// Reads the fields of one JSON object. Each getter records a problem for its field and returns false (true when the
// field is fine or absent and optional); it goes on after a problem, so every field's problem is recorded (issue
// 13: all body errors in one answer). Finish() reports every field nobody asked for.
class JsonReader {
 public:
  // `pointer` is the object's JSON pointer ("" for the root). A non-object value records a kWrongType problem.
  JsonReader(const nlohmann::json& value, std::string pointer);

  bool ok() const { return problems_.empty(); }
  // Every problem recorded, combined (CombineProblems); only when !ok().
  Problem problem() const { return CombineProblems(problems_); }
  const std::vector<Problem>& problems() const { return problems_; }

  // Required fields fail with kMissingField when absent; optional ones leave `*out` unchanged.
  bool String(const char* key, std::string* out, bool required, std::size_t max_length = kMaxStringLength);
  bool Number(const char* key, double* out, bool required, double min = -1e300, double max = 1e300);
  // Absent or null: *out untouched (unset).
  bool OptionalNumber(const char* key, std::optional<double>* out, double min = -1e300, double max = 1e300);
  bool Integer(const char* key, std::int64_t* out, bool required, std::int64_t min, std::int64_t max);
  bool Bool(const char* key, bool* out, bool required);
  // The member (object or array as asked) or nullptr when absent/wrong (a problem is recorded when wrong or required).
  const nlohmann::json* Object(const char* key, bool required);
  const nlohmann::json* Array(const char* key, bool required);
  // Any member without type checks (marks it as known); nullptr when absent.
  const nlohmann::json* Any(const char* key, bool required);

  // Records every unknown field; true when no problem was recorded at all.
  bool Finish();
  void Fail(ProblemKind kind, const std::string& key, std::string detail);
  void Fail(Problem problem);
  std::string PointerTo(const std::string& key) const { return JsonPointerAppend(pointer_, key); }

 private:
  const nlohmann::json* Find(const char* key, bool required);

  const nlohmann::json& value_;
  std::string pointer_;
  std::set<std::string> known_;
  std::vector<Problem> problems_;
};

// A description of a JSON value's type for error messages: "string", "number", "object", ...
const char* JsonTypeName(const nlohmann::json& value);

}  // namespace fieldtune
