// The one set of value rules both trial codecs (JSON bodies, CSV rows) apply: counts, magnitude, physical bounds.
#include "server/codec/trial_values.h"

#include <gtest/gtest.h>

namespace fieldtune {
namespace {

ResponseDef Rate() {
  ResponseDef def;
  def.key = "success";
  def.min_value = 0.0;
  def.max_value = 100.0;
  return def;
}

ResponseInput Counts(std::int64_t successes, std::int64_t attempts) {
  ResponseInput in;
  in.counts = true;
  in.successes = successes;
  in.attempts = attempts;
  return in;
}

ResponseInput Number(double x) {
  ResponseInput in;
  in.number = x;
  return in;
}

TEST(TrialValuesTest, CountsAreKeptAndTheirValueIsThePercentage) {
  ResponseValue v;
  ASSERT_FALSE(DecodeResponseValue(Rate(), Counts(221, 300), "/responses/success", &v));
  EXPECT_EQ(v.value, 100.0 * 221.0 / 300.0);
  EXPECT_EQ(v.successes, 221);
  EXPECT_EQ(v.attempts, 300);
  ASSERT_FALSE(DecodeResponseValue(Rate(), Counts(0, 1), "", &v));
  EXPECT_EQ(v.value, 0.0);
  ASSERT_FALSE(DecodeResponseValue(Rate(), Counts(kMaxAttempts, kMaxAttempts), "", &v));
  EXPECT_EQ(v.value, 100.0);
}

TEST(TrialValuesTest, ImpossibleCountsAreRefusedAtTheFieldThatIsWrong) {
  ResponseValue v{12.0, std::nullopt, std::nullopt};
  std::optional<Problem> more = DecodeResponseValue(Rate(), Counts(301, 300), "/responses/success", &v);
  ASSERT_TRUE(more);
  EXPECT_EQ(more->kind, ProblemKind::kOutOfRange);
  EXPECT_EQ(more->pointer, "/responses/success/successes");
  std::optional<Problem> none = DecodeResponseValue(Rate(), Counts(0, 0), "/responses/success", &v);
  ASSERT_TRUE(none);
  EXPECT_EQ(none->pointer, "/responses/success/attempts");
  EXPECT_TRUE(DecodeResponseValue(Rate(), Counts(-1, 10), "", &v));
  EXPECT_TRUE(DecodeResponseValue(Rate(), Counts(1, kMaxAttempts + 1), "", &v));
  EXPECT_EQ(v.value, 12.0) << "nothing is written on a refusal";
}

TEST(TrialValuesTest, NumbersWithinMagnitudeAndPhysicalBounds) {
  ResponseValue v;
  ASSERT_FALSE(DecodeResponseValue(Rate(), Number(58.0), "", &v));
  EXPECT_EQ(v.value, 58.0);
  EXPECT_FALSE(v.attempts.has_value());
  std::optional<Problem> above = DecodeResponseValue(Rate(), Number(150.0), "/responses/success", &v);
  ASSERT_TRUE(above);
  EXPECT_EQ(above->kind, ProblemKind::kOutsideBounds);
  EXPECT_EQ(above->pointer, "/responses/success");
  ResponseDef free;
  free.key = "force";
  EXPECT_FALSE(DecodeResponseValue(free, Number(-1e15), "", &v));
  EXPECT_EQ(DecodeResponseValue(free, Number(1.5e15), "", &v)->kind, ProblemKind::kOutOfRange);
  EXPECT_TRUE(DecodeResponseValue(free, Number(std::nan("")), "", &v));
}

}  // namespace
}  // namespace fieldtune
