// JSON encoding of studies, runs and trials for the API, and strict decoding of the request bodies that create
// them (shared by the study, trial and CSV import routes). Pure functions; thread-safe.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "server/codec/problem.h"
#include "server/codec/trial_values.h"
#include "server/store/types.h"

namespace fieldtune {

nlohmann::json StudyJson(const Study& study);
nlohmann::json RunJson(const Study& study, const PlannedRun& run);
nlohmann::json TrialJson(const Study& study, const Trial& trial);

// Decodes POST /studies: name, notes, model, factors, responses, design (a generated type or custom runs).
std::optional<Problem> DecodeNewStudy(const nlohmann::json& body, NewStudy* out);

// POST /designs:preview: the runs POST /studies would store for the same factors and design (nothing stored).
struct DesignPreview {
  std::vector<Factor> factors;
  std::vector<std::optional<double>> steps;  // per factor (unset: none); generated runs are at their multiples
  std::string design_type;
  std::vector<PlannedRun> runs;  // standard order; run_order as POST /studies gives it (randomised when asked)
  double alpha = 0;              // a CCD's axial distance before the inscribed scaling; 0 for other types
  int blocks = 1;
  std::string defining_relation;  // "I = ABCDE" for a half fraction
};

// Decodes {factors, design} with the decoders and validation of POST /studies (the same problems, pointers too).
std::optional<Problem> DecodeDesignPreview(const nlohmann::json& body, DesignPreview* out);
// {design: {type, blocks, alpha?, defining_relation?}, n, outside_range, runs: [{std_order, run_order, block,
// settings, coded, outside_range}]}; a run is outside_range when a setting leaves its factor's typed [low, high]
// (coded |x| > 1 beyond rounding: a CCD's axial runs unless alpha <= 1 or inscribed).
nlohmann::json DesignPreviewJson(const DesignPreview& preview);

// A decoded trial body before its run is resolved.
struct TrialRequest {
  NewTrial trial;
  bool allow_outside = false;
  bool has_settings = false;
};

// Decodes {run_id | settings, responses, operator, notes, client_id, client, allow_outside} against the study (factor and
// response keys, physical bounds, successes/attempts). `pointer` is where the object sits ("" for the body).
std::optional<Problem> DecodeTrialRequest(const nlohmann::json& body, const Study& study, const std::string& pointer,
                                          TrialRequest* out);

// Resolves run_id (settings from the plan) and checks the region: per factor, coded |x| within the planned runs'
// extent (at least 1), and the study's linear constraints. Outside needs allow_outside and sets the trial's `outside`
// flag.
std::optional<Problem> ResolveTrial(const Study& study, const std::vector<PlannedRun>& runs,
                                    const std::string& pointer, TrialRequest* request);

}  // namespace fieldtune
