// Canonical numbers (issue 13): integral values written as integers whatever their C++ type, coded values to 12
// significant digits. Expected texts are exact (JSON's grammar and the shortest round-trip form of a double).
#include "server/codec/json_numbers.h"

#include <cmath>

#include <gtest/gtest.h>

namespace fieldtune {
namespace {

using nlohmann::json;

TEST(CanonicalJsonTextTest, IntegralDoublesAreIntegers) {
  json v = {{"high", 170.0}, {"low", 140}, {"mid", 3.39}, {"neg", -0.0}, {"big", 1e15}, {"huge", 1e300},
            {"list", {1.0, 2.5, -3.0}}, {"nested", {{"x", 58.0}}}, {"text", "170.0"}};
  EXPECT_EQ(CanonicalJsonText(v),
            R"({"big":1000000000000000,"high":170,"huge":1e+300,"list":[1,2.5,-3],"low":140,"mid":3.39,)"
            R"("neg":0,"nested":{"x":58},"text":"170.0"})");
  EXPECT_EQ(CanonicalJsonText(json{{"a", 0.5}}), R"({"a":0.5})");  // nothing to change: the plain dump
}

TEST(CodedNumberTest, TwelveSignificantDigits) {
  EXPECT_EQ(CodedNumber(0.9999999999999994).get<double>(), 1.0);
  EXPECT_EQ(CodedNumber(-0.9999999999999994).get<double>(), -1.0);
  EXPECT_EQ(CodedNumber(std::sqrt(2.0)).get<double>(), 1.41421356237);
  EXPECT_EQ(CodedNumber(1.0 / 3.0).get<double>(), 0.333333333333);
  EXPECT_TRUE(CodedNumber(std::nan("")).is_null());
}

}  // namespace
}  // namespace fieldtune
