// Strict JSON request decoding.
#include "server/codec/json_request.h"

#include <cctype>
#include <cmath>

namespace fieldtune {
namespace {

std::string Lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

// Scans outside strings: the nesting depth and bare NaN/Infinity words. Returns a problem or nothing.
std::optional<Problem> Prescan(std::string_view body) {
  int depth = 0;
  bool in_string = false;
  for (std::size_t i = 0; i < body.size(); ++i) {
    char c = body[i];
    if (in_string) {
      if (c == '\\') {
        ++i;
      } else if (c == '"') {
        in_string = false;
      }
      continue;
    }
    if (c == '"') {
      in_string = true;
    } else if (c == '{' || c == '[') {
      if (++depth > kMaxJsonDepth) {
        return Problem{ProblemKind::kMalformedJson,
                       "JSON nested deeper than " + std::to_string(kMaxJsonDepth) + " levels", "", nullptr};
      }
    } else if (c == '}' || c == ']') {
      --depth;
    } else if (c == 'N' || c == 'I' || c == 'n' || c == 'i') {
      std::string_view rest = body.substr(i);
      bool nan = rest.substr(0, 3) == "NaN" || rest.substr(0, 3) == "nan";
      bool inf = rest.substr(0, 8) == "Infinity" || rest.substr(0, 3) == "inf";
      if (nan || inf) {
        return Problem{ProblemKind::kNonFiniteNumber,
                       "NaN and Infinity are not JSON numbers (at byte " + std::to_string(i) + ")", "", nullptr};
      }
    }
  }
  return std::nullopt;
}

// Finds a non-finite number (from an overflowing literal such as 1e999) and returns its pointer.
std::optional<std::string> FindNonFinite(const nlohmann::json& v, const std::string& pointer) {
  if (v.is_number_float() && !std::isfinite(v.get<double>())) return pointer.empty() ? std::string("/") : pointer;
  if (v.is_object()) {
    for (const auto& [key, child] : v.items()) {
      if (auto p = FindNonFinite(child, JsonPointerAppend(pointer, key))) return p;
    }
  } else if (v.is_array()) {
    for (std::size_t i = 0; i < v.size(); ++i) {
      if (auto p = FindNonFinite(v[i], pointer + "/" + std::to_string(i))) return p;
    }
  }
  return std::nullopt;
}

}  // namespace

const char* JsonTypeName(const nlohmann::json& value) {
  switch (value.type()) {
    case nlohmann::json::value_t::null: return "null";
    case nlohmann::json::value_t::object: return "object";
    case nlohmann::json::value_t::array: return "array";
    case nlohmann::json::value_t::string: return "string";
    case nlohmann::json::value_t::boolean: return "boolean";
    case nlohmann::json::value_t::number_integer:
    case nlohmann::json::value_t::number_unsigned:
    case nlohmann::json::value_t::number_float: return "number";
    default: return "unknown";
  }
}

std::optional<Problem> ParseJsonBody(std::string_view content_type, std::string_view body, nlohmann::json* out) {
  std::string type = Lower(content_type.substr(0, content_type.find(';')));
  while (!type.empty() && std::isspace(static_cast<unsigned char>(type.back()))) type.pop_back();
  if (type != "application/json") {
    return Problem{ProblemKind::kUnsupportedMediaType,
                   "the body must be application/json, not '" + std::string(content_type) + "'", "", nullptr};
  }
  if (auto p = Prescan(body)) return p;
  nlohmann::json parsed;
  try {
    parsed = nlohmann::json::parse(body);
  } catch (const nlohmann::json::parse_error& e) {
    // nlohmann's message names the byte and the token; "number overflow" is a number too large for a double.
    std::string what = e.what();
    std::size_t overflow = what.find("number overflow");
    if (overflow != std::string::npos) {
      return Problem{ProblemKind::kOutOfRange, what.substr(overflow), "", nullptr};
    }
    return Problem{ProblemKind::kMalformedJson,
                   "the body is not valid JSON or not valid UTF-8 (at byte " + std::to_string(e.byte) + ")", "",
                   nullptr};
  } catch (const nlohmann::json::out_of_range& e) {  // 406: "number overflow parsing '1e999'"
    std::string what = e.what();
    std::size_t at = what.find("number overflow");
    return Problem{ProblemKind::kOutOfRange, at == std::string::npos ? "a number is out of range" : what.substr(at),
                   "", nullptr};
  }
  if (auto p = FindNonFinite(parsed, "")) {
    return Problem{ProblemKind::kOutOfRange, "a number is too large for a double", *p, nullptr};
  }
  *out = std::move(parsed);
  return std::nullopt;
}

JsonReader::JsonReader(const nlohmann::json& value, std::string pointer) : value_(value), pointer_(std::move(pointer)) {
  if (!value_.is_object()) {
    problems_.push_back(Problem{ProblemKind::kWrongType, std::string("expected an object, got ") + JsonTypeName(value_),
                                pointer_.empty() ? "/" : pointer_, nullptr});
  }
}

void JsonReader::Fail(ProblemKind kind, const std::string& key, std::string detail) {
  Fail(Problem{kind, std::move(detail), key.empty() ? pointer_ : PointerTo(key), nullptr});
}

void JsonReader::Fail(Problem problem) { problems_.push_back(std::move(problem)); }

const nlohmann::json* JsonReader::Find(const char* key, bool required) {
  known_.insert(key);
  if (!value_.is_object()) return nullptr;
  auto it = value_.find(key);
  if (it == value_.end()) {
    if (required) Fail(ProblemKind::kMissingField, key, std::string("'") + key + "' is required");
    return nullptr;
  }
  return &*it;
}

bool JsonReader::String(const char* key, std::string* out, bool required, std::size_t max_length) {
  const nlohmann::json* v = Find(key, required);
  if (!v) return !required;
  if (!v->is_string()) {
    Fail(ProblemKind::kWrongType, key, std::string("'") + key + "' must be a string, not " + JsonTypeName(*v));
    return false;
  }
  const std::string& s = v->get_ref<const std::string&>();
  if (s.size() > max_length) {
    Fail(ProblemKind::kOutOfRange, key,
         std::string("'") + key + "' is longer than " + std::to_string(max_length) + " bytes");
    return false;
  }
  *out = s;
  return true;
}

bool JsonReader::Number(const char* key, double* out, bool required, double min, double max) {
  std::optional<double> v;
  if (!OptionalNumber(key, &v, min, max)) return false;
  if (!v) {
    if (required && value_.is_object()) {
      Fail(ProblemKind::kMissingField, key, std::string("'") + key + "' is required");
    }
    return !required;
  }
  *out = *v;
  return true;
}

bool JsonReader::OptionalNumber(const char* key, std::optional<double>* out, double min, double max) {
  const nlohmann::json* v = Find(key, false);
  if (!v || v->is_null()) return true;  // null is unset, as a study's GET returns it (the document's [number, null])
  if (!v->is_number()) {
    Fail(ProblemKind::kWrongType, key, std::string("'") + key + "' must be a number, not " + JsonTypeName(*v));
    return false;
  }
  double d = v->get<double>();
  if (!(d >= min && d <= max)) {
    Fail(ProblemKind::kOutOfRange, key, std::string("'") + key + "' must be within [" + std::to_string(min) + ", " +
                                            std::to_string(max) + "]");
    return false;
  }
  *out = d;
  return true;
}

bool JsonReader::Integer(const char* key, std::int64_t* out, bool required, std::int64_t min, std::int64_t max) {
  const nlohmann::json* v = Find(key, required);
  if (!v) return !required;
  if (!v->is_number_integer()) {
    Fail(ProblemKind::kWrongType, key, std::string("'") + key + "' must be an integer, not " + JsonTypeName(*v));
    return false;
  }
  if (v->is_number_unsigned() && v->get<std::uint64_t>() > static_cast<std::uint64_t>(INT64_MAX)) {
    Fail(ProblemKind::kOutOfRange, key, std::string("'") + key + "' is too large");
    return false;
  }
  std::int64_t i = v->get<std::int64_t>();
  if (i < min || i > max) {
    Fail(ProblemKind::kOutOfRange, key, std::string("'") + key + "' must be within [" + std::to_string(min) + ", " +
                                            std::to_string(max) + "]");
    return false;
  }
  *out = i;
  return true;
}

bool JsonReader::Bool(const char* key, bool* out, bool required) {
  const nlohmann::json* v = Find(key, required);
  if (!v) return !required;
  if (!v->is_boolean()) {
    Fail(ProblemKind::kWrongType, key, std::string("'") + key + "' must be true or false, not " + JsonTypeName(*v));
    return false;
  }
  *out = v->get<bool>();
  return true;
}

const nlohmann::json* JsonReader::Object(const char* key, bool required) {
  const nlohmann::json* v = Find(key, required);
  if (v && !v->is_object()) {
    Fail(ProblemKind::kWrongType, key, std::string("'") + key + "' must be an object, not " + JsonTypeName(*v));
    return nullptr;
  }
  return v;
}

const nlohmann::json* JsonReader::Array(const char* key, bool required) {
  const nlohmann::json* v = Find(key, required);
  if (v && !v->is_array()) {
    Fail(ProblemKind::kWrongType, key, std::string("'") + key + "' must be an array, not " + JsonTypeName(*v));
    return nullptr;
  }
  return v;
}

const nlohmann::json* JsonReader::Any(const char* key, bool required) { return Find(key, required); }

bool JsonReader::Finish() {
  if (value_.is_object()) {
    for (const auto& [key, v] : value_.items()) {
      if (!known_.count(key)) Fail(ProblemKind::kUnknownField, key, "unknown field '" + key + "'");
    }
  }
  return ok();
}

}  // namespace fieldtune
