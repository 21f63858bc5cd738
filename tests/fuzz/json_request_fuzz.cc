// libFuzzer target: the strict JSON request decoding of the API on arbitrary bodies. Each input goes through
// ParseJsonBody (syntax, UTF-8, depth, NaN/Infinity, overflow), then the POST /studies decoder (factors, responses,
// design generation) and the trial decoder of POST /studies/{id}/trials and PUT .../trials/{tid} (settings or
// run_id, responses, successes/attempts, bounds, region) against the seed study. A rejected body must give a 4xx
// problem that renders; an accepted one must keep the decoders' guarantees and encode back to JSON. A crash, a
// sanitizer report, an uncaught exception or a broken invariant is a finding.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "server/codec/json_request.h"
#include "tests/fuzz/fuzz_study.h"

namespace fieldtune {
namespace {

void FuzzStudyDecoder(const nlohmann::json& body) {
  NewStudy request;
  if (std::optional<Problem> problem = DecodeNewStudy(body, &request)) {
    CheckClientProblem(*problem);
    return;
  }
  if (request.factors.empty() || request.responses.empty()) FuzzInvariantFailed("a study without factors or responses");
  for (const Factor& f : request.factors) {
    if (!(f.low < f.high)) FuzzInvariantFailed("a factor with low >= high");
  }
  for (const PlannedRun& run : request.runs) {
    if (run.settings.size() != request.factors.size()) FuzzInvariantFailed("a planned run with the wrong setting count");
  }
  (void)nlohmann::json::parse(request.design_spec);  // stored as text, read back by GET /studies/{id}
}

void FuzzTrialDecoder(const nlohmann::json& body, const Study& study) {
  TrialRequest request;
  std::optional<Problem> problem = DecodeTrialRequest(body, study, "", &request);
  if (!problem) problem = ResolveTrial(study, study.runs, "", &request);
  if (problem) {
    CheckClientProblem(*problem);
    return;
  }
  const TrialData& data = request.trial.data;
  if (data.settings.size() != study.factors.size()) FuzzInvariantFailed("a trial with the wrong setting count");
  if (data.responses.empty()) FuzzInvariantFailed("a trial without responses");
  for (const auto& [key, value] : data.responses) {
    if (!std::isfinite(value.value)) FuzzInvariantFailed("a non-finite response value");
    if (value.successes && !(*value.successes >= 0 && *value.successes <= *value.attempts)) {
      FuzzInvariantFailed("successes outside [0, attempts]");
    }
  }
  if (data.outside && !request.allow_outside) FuzzInvariantFailed("an outside trial without allow_outside");
  Trial trial;
  trial.data = data;
  trial.client_id = request.trial.client_id;
  (void)TrialJson(study, trial).dump();
}

}  // namespace
}  // namespace fieldtune

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace fieldtune;
  static const Study& kStudy = TheFuzzServer().study;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  nlohmann::json body;
  if (std::optional<Problem> problem = ParseJsonBody("application/json; charset=utf-8", text, &body)) {
    CheckClientProblem(*problem);
    return 0;
  }
  FuzzStudyDecoder(body);
  FuzzTrialDecoder(body, kStudy);
  return 0;
}
