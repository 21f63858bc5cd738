// The default family of a response (server/live/binomial_surface.h DefaultFamily, issue 15's "implied" clause): the
// quasi-binomial logit surface for a declared proportion, or for an undeclared one with at least one active trial and
// every active trial successes out of attempts; least squares otherwise. (The model cache's per-version kinds, and that
// the implied default turns exactly when the logit surface can no longer be fitted: model_cache_test.cc.)
#include <optional>
#include <string>

#include <gtest/gtest.h>

#include "server/live/binomial_surface.h"

namespace fieldtune {
namespace {

ResponseDef Response(const std::string& kind) {
  ResponseDef r;
  r.key = "success";
  r.goal = "maximize";
  r.kind = kind;
  return r;
}

TEST(DefaultFamilyTest, DeclaredProportionIsTheQuasiBinomialWhateverTheTrials) {
  EXPECT_EQ(DefaultFamily(Response("proportion"), ResponseValueKinds{}), BinomialFamily::kQuasiBinomial);
  EXPECT_EQ(DefaultFamily(Response("proportion"), ResponseValueKinds{17, 0}), BinomialFamily::kQuasiBinomial);
}

TEST(DefaultFamilyTest, ValueWithEveryTrialACountIsTheQuasiBinomial) {
  EXPECT_EQ(DefaultFamily(Response("value"), ResponseValueKinds{1, 0}), BinomialFamily::kQuasiBinomial);
  EXPECT_EQ(DefaultFamily(Response("value"), ResponseValueKinds{17, 0}), BinomialFamily::kQuasiBinomial);
}

TEST(DefaultFamilyTest, ValueWithOnePlainNumberIsLeastSquares) {
  EXPECT_EQ(DefaultFamily(Response("value"), ResponseValueKinds{16, 1}), std::nullopt);
  EXPECT_EQ(DefaultFamily(Response("value"), ResponseValueKinds{0, 17}), std::nullopt);
}

TEST(DefaultFamilyTest, ValueWithoutTrialsIsLeastSquares) {
  EXPECT_EQ(DefaultFamily(Response("value"), ResponseValueKinds{}), std::nullopt);
}

}  // namespace
}  // namespace fieldtune
