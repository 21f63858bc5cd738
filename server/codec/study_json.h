// JSON encoding of studies, runs and trials for the API, and strict decoding of the request bodies that create
// them (shared by the study, trial and CSV import routes). Pure functions; thread-safe.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "server/codec/problem.h"
#include "server/store/types.h"

namespace fieldtune {

nlohmann::json StudyJson(const Study& study);
nlohmann::json RunJson(const Study& study, const PlannedRun& run);
nlohmann::json TrialJson(const Study& study, const Trial& trial);

// Decodes POST /studies: name, notes, model, factors, responses, design (a generated type or custom runs).
std::optional<Problem> DecodeNewStudy(const nlohmann::json& body, NewStudy* out);

// A decoded trial body before its run is resolved.
struct TrialRequest {
  NewTrial trial;
  bool allow_outside = false;
  bool has_settings = false;
};

// Decodes {run_id | settings, responses, operator, notes, client_id, allow_outside} against the study (factor and
// response keys, physical bounds, successes/attempts). `pointer` is where the object sits ("" for the body).
std::optional<Problem> DecodeTrialRequest(const nlohmann::json& body, const Study& study, const std::string& pointer,
                                          TrialRequest* out);

// Resolves run_id (settings from the plan) and checks the region: per factor, coded |x| within the planned runs'
// extent (at least 1), and the study's linear constraints. Outside needs allow_outside and sets the trial's `outside`
// flag.
std::optional<Problem> ResolveTrial(const Study& study, const std::vector<PlannedRun>& runs,
                                    const std::string& pointer, TrialRequest* request);

// Checks one response value against its definition (physical bounds). `pointer` names the field.
std::optional<Problem> CheckResponseValue(const ResponseDef& def, const ResponseValue& value,
                                          const std::string& pointer);

}  // namespace fieldtune
