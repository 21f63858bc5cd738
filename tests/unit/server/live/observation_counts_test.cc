// Successes out of attempts stay data from the store's ResponseValue down to core's Observation (issue 11): the
// live model's dataset carries the counts, and the value is exactly 100 * successes / attempts (an identity).

#include <gtest/gtest.h>

#include "server/live/model_cache.h"
#include "server/live/trial_log.h"

namespace fieldtune {
namespace {

Study CountStudy() {
  Study study;
  study.id = 1;
  study.factors = {Factor{"omega", "", "", 2.62, 3.39}};
  ResponseDef success, force;
  success.key = "success";
  force.key = "force";
  study.responses = {success, force};
  return study;
}

Trial TrialWith(std::int64_t id, double omega, ResponseValue success) {
  Trial t;
  t.id = id;
  t.study_id = 1;
  t.data.settings = {omega};
  t.data.responses["success"] = success;
  t.data.responses["force"] = ResponseValue{12.5, std::nullopt, std::nullopt};
  return t;
}

TEST(ObservationCountsTest, CountsReachTheDatasetAndValuesAreTheirPercentage) {
  EXPECT_EQ(ResponseValue::FromCounts(37, 100).value, 37.0);
  EXPECT_EQ(ResponseValue::FromCounts(221, 300).value, 100.0 * 221.0 / 300.0);
  TrialLog log;
  log.Append(TrialWith(1, 2.62, ResponseValue::FromCounts(221, 300)));
  log.Append(TrialWith(2, 3.39, ResponseValue::FromCounts(0, 300)));
  log.Append(TrialWith(3, 3.00, ResponseValue{55.0, std::nullopt, std::nullopt}));
  const TrialLog::View trials = log.view();
  const Dataset success = BuildDataset(CountStudy(), trials, "success");
  ASSERT_EQ(success.runs.size(), 3u);
  EXPECT_EQ(success.runs[0].successes, 221.0);
  EXPECT_EQ(success.runs[0].attempts, 300.0);
  EXPECT_EQ(success.runs[0].y, 100.0 * 221.0 / 300.0);
  EXPECT_EQ(success.runs[1].successes, 0.0);
  EXPECT_EQ(success.runs[1].attempts, 300.0);
  EXPECT_EQ(success.runs[2].attempts, 0.0) << "a plain value has no counts";
  EXPECT_EQ(success.runs[2].y, 55.0);
  const Dataset force = BuildDataset(CountStudy(), trials, "force");
  for (const Observation& o : force.runs) EXPECT_EQ(o.attempts, 0.0);
}

}  // namespace
}  // namespace fieldtune
