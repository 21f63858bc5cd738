// Strict JSON request decoding and the problem+json shape: each bad input gets its own kind, HTTP status and
// JSON pointer (RFC 6901 escaping), with the statuses RFC 9110 assigns (413, 415, 422, ...).
#include "server/codec/json_request.h"

#include <string>
#include <vector>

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

// Issue 13: every field's problem is recorded, not only the first, and combined into one problem whose top is the
// first 400 (shape) one; the body lists every problem in `errors`.
TEST(JsonReaderTest, EveryFieldProblemIsRecordedAndCombined) {
  json body = json::parse(R"({"low": 50, "count": "two", "flag": 1, "extra": 1})");
  JsonReader r(body, "");
  double low = 0;
  std::int64_t count = 0;
  bool flag = false;
  std::string name;
  EXPECT_FALSE(r.Number("low", &low, true, 0, 10));  // 422 out-of-range, found first
  EXPECT_FALSE(r.Integer("count", &count, true, 0, 10));
  EXPECT_FALSE(r.Bool("flag", &flag, false));
  EXPECT_FALSE(r.String("name", &name, true));
  EXPECT_TRUE(r.String("label", &name, false));  // absent and optional: fine despite the others
  EXPECT_FALSE(r.Finish());
  ASSERT_EQ(r.problems().size(), 5u);
  Problem p = r.problem();
  EXPECT_EQ(p.kind, ProblemKind::kWrongType);  // the first 400 one, not the earlier 422
  EXPECT_EQ(p.pointer, "/count");
  json out = json::parse(ProblemBody(p));
  EXPECT_EQ(out["status"], 400);
  std::vector<std::string> pointers;
  for (const json& e : out["errors"]) pointers.push_back(e["pointer"]);
  EXPECT_EQ(pointers, (std::vector<std::string>{"/count", "/low", "/flag", "/name", "/extra"}));
  EXPECT_EQ(out["errors"][1]["type"], "urn:fieldtune:problem:out-of-range");
  EXPECT_EQ(out["errors"][0]["detail"], out["detail"]);
}

TEST(ProblemTest, CombinedProblemsFlattenAndKeepExtensions) {
  Problem shape{ProblemKind::kUnknownField, "unknown field 'x'", "/x", nullptr};
  Problem value{ProblemKind::kOutOfRange, "'y' must be within [0, 1]", "/y", nullptr};
  Problem reused = IdempotencyKeyReused("k", 7);
  // Only 422s: the first one on top, with its extension member.
  Problem only_values = CombineProblems({reused, value});
  EXPECT_EQ(only_values.kind, ProblemKind::kIdempotencyKeyReused);
  EXPECT_EQ(only_values.extra["trial_id"], 7);
  EXPECT_EQ(only_values.extra["errors"].size(), 2u);
  // A combined problem inside another contributes its items, not itself.
  Problem all = CombineProblems({only_values, shape});
  EXPECT_EQ(all.kind, ProblemKind::kUnknownField);
  ASSERT_EQ(all.extra["errors"].size(), 3u);
  EXPECT_EQ(all.extra["errors"][0]["pointer"], "/x");
  EXPECT_EQ(all.extra["errors"][1]["pointer"], "/client_id");
  EXPECT_EQ(all.extra["errors"][2]["pointer"], "/y");
  // One problem with a pointer lists itself; one without a pointer (a query parameter) has no errors.
  EXPECT_EQ(json::parse(ProblemBody(value))["errors"].size(), 1u);
  EXPECT_FALSE(json::parse(ProblemBody({ProblemKind::kInvalidParameter, "bad", "", nullptr})).contains("errors"));
}

TEST(ProblemTest, StatusesAndBody) {
  // RFC 9110 status codes for each kind.
  EXPECT_EQ(HttpStatus(ProblemKind::kMalformedJson), 400);
  EXPECT_EQ(HttpStatus(ProblemKind::kUnauthorized), 401);
  EXPECT_EQ(HttpStatus(ProblemKind::kForbidden), 403);
  EXPECT_EQ(HttpStatus(ProblemKind::kNotFound), 404);
  EXPECT_EQ(HttpStatus(ProblemKind::kMethodNotAllowed), 405);
  EXPECT_EQ(HttpStatus(ProblemKind::kStaleVersion), 412);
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
