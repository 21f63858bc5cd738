// ParseTuneResult: what a machine's COMMAND may print for fieldtune tune, and what it may not (each refusal names
// what is wrong). The accepted forms are those the README and server/cli/tune_result.h document.
#include "server/cli/tune_result.h"

#include <gtest/gtest.h>

namespace fieldtune {
namespace {

TEST(TuneResultTest, CountsWithNotes) {
  StatusOr<TuneResult> r = ParseTuneResult("  {\"successes\": 83, \"attempts\": 100, \"notes\": \"row 14\"}\n");
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_EQ(*r->successes, 83);
  EXPECT_EQ(*r->attempts, 100);
  EXPECT_FALSE(r->value.has_value());
  EXPECT_EQ(r->notes, "row 14");
  EXPECT_EQ(r->ResponseJson(), nlohmann::json({{"successes", 83}, {"attempts", 100}}));
}

TEST(TuneResultTest, ValueObjectAndPlainNumberWithNotes) {
  StatusOr<TuneResult> v = ParseTuneResult("{\"value\": 12.5}");
  ASSERT_TRUE(v.ok());
  EXPECT_EQ(*v->value, 12.5);
  EXPECT_EQ(v->ResponseJson(), nlohmann::json(12.5));
  StatusOr<TuneResult> n = ParseTuneResult("87.25 windy, second row\n");
  ASSERT_TRUE(n.ok()) << n.status().message();
  EXPECT_EQ(*n->value, 87.25);
  EXPECT_EQ(n->notes, "windy, second row");
  StatusOr<TuneResult> bare = ParseTuneResult("-3e2");
  ASSERT_TRUE(bare.ok());
  EXPECT_EQ(*bare->value, -300.0);
  EXPECT_EQ(bare->notes, "");
}

TEST(TuneResultTest, RefusalsSayWhatIsWrong) {
  struct Case {
    const char* output;
    const char* says;
  };
  const Case cases[] = {
      {"", "printed nothing"},
      {"   \n", "printed nothing"},
      {"{\"successes\": 3}", "both successes and attempts"},
      {"{\"successes\": 3.5, \"attempts\": 10}", "'successes' must be an integer"},
      {"{\"successes\": 3, \"attempts\": 10, \"value\": 30}", "not both"},
      {"{\"notes\": \"x\"}", "neither successes and attempts nor value"},
      {"{\"value\": \"high\"}", "'value' must be a finite number"},
      {"{\"value\": 1, \"notes\": 7}", "'notes' must be a string"},
      {"{\"value\": 1, \"extra\": 7}", "unknown member 'extra'"},
      {"{\"value\": 1", "not a JSON object"},
      {"ok", "neither a JSON object nor a number"},
      {"12abc", "followed by 'a'"},
      {"inf", "neither a JSON object nor a number"},
  };
  for (const Case& c : cases) {
    StatusOr<TuneResult> r = ParseTuneResult(c.output);
    ASSERT_FALSE(r.ok()) << "accepted: '" << c.output << "'";
    EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument) << c.output;
    EXPECT_NE(r.status().message().find(c.says), std::string::npos)
        << "'" << c.output << "' -> " << r.status().message() << " (expected it to say: " << c.says << ")";
  }
}

}  // namespace
}  // namespace fieldtune
