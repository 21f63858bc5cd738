// Tests for server/decimal_text: plain decimal integers only, within the digit limit.
#include "server/base/decimal_text.h"

#include <gtest/gtest.h>

namespace fieldtune {
namespace {

TEST(DecimalTextTest, AcceptsDigitsWithinTheLimit) {
  std::int64_t v = -1;
  EXPECT_TRUE(ParseDecimalDigits("0", 3, &v));
  EXPECT_EQ(v, 0);
  EXPECT_TRUE(ParseDecimalDigits("100", 3, &v));
  EXPECT_EQ(v, 100);
  EXPECT_TRUE(ParseDecimalDigits("999999999999999999", 18, &v));
  EXPECT_EQ(v, 999999999999999999LL);
}

TEST(DecimalTextTest, RejectsAnythingElseAndLeavesTheOutputAlone) {
  for (const char* bad : {"", "1000", "-1", "+1", " 1", "1.0", "1e3", "0x1", "１"}) {
    std::int64_t v = 7;
    EXPECT_FALSE(ParseDecimalDigits(bad, 3, &v)) << "'" << bad << "'";
    EXPECT_EQ(v, 7) << "'" << bad << "'";
  }
}

}  // namespace
}  // namespace fieldtune
