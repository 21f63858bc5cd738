// Strict JSON request decoding and the problem+json shape: each bad input gets its own kind, HTTP status and
// JSON pointer (RFC 6901 escaping), with the statuses RFC 9110 assigns (413, 415, 422, ...).
#include "server/codec/json_request.h"

#include <string>

#include <gtest/gtest.h>

#include "server/codec/problem.h"

namespace fieldtune {
namespace {

using nlohmann::json;

std::optional<Problem> Parse(const std::string& body, const std::string& type = "application/json") {
  json out;
  return ParseJsonBody(type, body, &out);
}

TEST(ParseJsonBodyTest, EachSyntaxProblemHasItsOwnKind) {
  EXPECT_FALSE(Parse(R"({"a": 1})").has_value());
  EXPECT_FALSE(Parse(R"({"a": 1})", "application/json; charset=utf-8").has_value());
  EXPECT_EQ(Parse(R"({"a": 1})", "text/plain")->kind, ProblemKind::kUnsupportedMediaType);
  EXPECT_EQ(Parse(R"({"a": NaN})")->kind, ProblemKind::kNonFiniteNumber);
  EXPECT_EQ(Parse(R"({"a": -Infinity})")->kind, ProblemKind::kNonFiniteNumber);
  EXPECT_FALSE(Parse(R"({"a": "NaN in a string is fine"})").has_value());
  EXPECT_EQ(Parse(R"({"a": 1e999})")->kind, ProblemKind::kOutOfRange);
  EXPECT_EQ(Parse(R"({"a": )")->kind, ProblemKind::kMalformedJson);
  EXPECT_EQ(Parse("{\"a\": \"\xff\"}")->kind, ProblemKind::kMalformedJson);  // invalid UTF-8
  EXPECT_EQ(Parse(std::string(kMaxJsonDepth + 1, '[') + std::string(kMaxJsonDepth + 1, ']'))->kind,
            ProblemKind::kMalformedJson);
  EXPECT_FALSE(Parse(std::string(kMaxJsonDepth, '[') + std::string(kMaxJsonDepth, ']')).has_value());
}

TEST(JsonReaderTest, FieldsAreCheckedWithPointers) {
  json body = json::parse(R"({"name": "x", "low": 1, "count": 2.5, "flag": "yes", "extra": 1})");
  {
    JsonReader r(body, "/factors/0");
    std::string name;
    double low = 0;
    EXPECT_TRUE(r.String("name", &name, true));
    EXPECT_TRUE(r.Number("low", &low, true));
    EXPECT_EQ(low, 1.0);
    std::int64_t count = 0;
    EXPECT_FALSE(r.Integer("count", &count, true, 0, 10));
    EXPECT_EQ(r.problem().kind, ProblemKind::kWrongType);
    EXPECT_EQ(r.problem().pointer, "/factors/0/count");
  }
  {
    JsonReader r(body, "");
    double high = 0;
    EXPECT_FALSE(r.Number("high", &high, true));
    EXPECT_EQ(r.problem().kind, ProblemKind::kMissingField);
    EXPECT_EQ(r.problem().pointer, "/high");
  }
  {
    JsonReader r(body, "");
    std::string name;
    double low = 0;
    r.String("name", &name, true);
    r.Number("low", &low, true, 2, 3);
    EXPECT_EQ(r.problem().kind, ProblemKind::kOutOfRange);
  }
  {
    JsonReader r(body, "");
    std::string name;
    double low = 0;
    bool flag = false;
    r.String("name", &name, true);
    r.Number("low", &low, true);
    r.Any("count", true);
    r.Bool("flag", &flag, false);
    EXPECT_EQ(r.problem().kind, ProblemKind::kWrongType);  // "yes" is not a boolean
    EXPECT_EQ(r.problem().pointer, "/flag");
  }
  {
    JsonReader r(body, "");
    for (const char* key : {"name", "low", "count", "flag"}) r.Any(key, true);
    EXPECT_FALSE(r.Finish());
    EXPECT_EQ(r.problem().kind, ProblemKind::kUnknownField);
    EXPECT_EQ(r.problem().pointer, "/extra");
  }
  JsonReader not_object(json::array(), "/settings");
  EXPECT_EQ(not_object.problem().kind, ProblemKind::kWrongType);
}

TEST(ProblemTest, StatusesAndBody) {
  // RFC 9110 status codes for each kind.
  EXPECT_EQ(HttpStatus(ProblemKind::kMalformedJson), 400);
  EXPECT_EQ(HttpStatus(ProblemKind::kUnauthorized), 401);
  EXPECT_EQ(HttpStatus(ProblemKind::kForbidden), 403);
  EXPECT_EQ(HttpStatus(ProblemKind::kNotFound), 404);
  EXPECT_EQ(HttpStatus(ProblemKind::kMethodNotAllowed), 405);
  EXPECT_EQ(HttpStatus(ProblemKind::kStaleVersion), 409);
  EXPECT_EQ(HttpStatus(ProblemKind::kPayloadTooLarge), 413);
  EXPECT_EQ(HttpStatus(ProblemKind::kUnsupportedMediaType), 415);
  EXPECT_EQ(HttpStatus(ProblemKind::kOutsideRegion), 422);
  EXPECT_EQ(HttpStatus(ProblemKind::kPreconditionRequired), 428);
  EXPECT_EQ(HttpStatus(ProblemKind::kInternal), 500);
  EXPECT_EQ(ProblemFromStatus(NotFoundError("study 3 does not exist")).kind, ProblemKind::kNotFound);
  EXPECT_EQ(ProblemFromStatus(AbortedError("stale")).kind, ProblemKind::kStaleVersion);
  // An internal error's message never reaches the client.
  EXPECT_EQ(ProblemFromStatus(InternalError("disk I/O error in /var/x.db")).detail.find("x.db"), std::string::npos);
  json body = json::parse(ProblemBody({ProblemKind::kUnknownField, "unknown field 'a/b'", "/a~1b", nullptr}));
  EXPECT_EQ(body["type"], "urn:fieldtune:problem:unknown-field");
  EXPECT_EQ(body["status"], 400);
  EXPECT_EQ(body["pointer"], "/a~1b");
  EXPECT_TRUE(body.contains("title"));
  EXPECT_EQ(JsonPointerAppend("/responses", "a/b~c"), "/responses/a~1b~0c");
}

}  // namespace
}  // namespace fieldtune
