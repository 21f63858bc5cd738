// JSON of a study's optimisation region, linear factor constraints and engineering limits (POST /studies fields
// region, constraints[{terms, op, rhs}], factors[i].engineering_low/high; echoed by GET /studies/{id}), and their
// conversion to the core's Region. Pure functions; thread-safe.
#pragma once

#include <optional>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/region.h"
#include "server/codec/problem.h"
#include "server/store/types.h"

namespace fieldtune {

// Decodes region, constraints and the factors' engineering limits from a POST /studies `body` into out->limits;
// `out` already holds the decoded factors and planned runs. Checks: region cube|sphere; at most kMaxConstraints
// constraints, each with terms over known factor keys (finite, not all zero), op "<=" or ">=" and a finite rhs,
// satisfied at the design centre and at every planned run; engineering limits finite and enclosing the factor's
// low..high and every planned run. The problem names the field (JSON pointer).
std::optional<Problem> DecodeStudyLimits(const nlohmann::json& body, NewStudy* out);

// Adds "region", "constraints" and factors[i].engineering_low/high and step (null when unset) to a study's JSON `out`
// (as built by StudyJson, with its "factors" array in factor order).
void AddStudyLimitsJson(const Study& study, nlohmann::json* out);

// The index of the first of the study's constraints that natural `settings` (factor order) violate beyond a relative
// rounding tolerance, or nullopt when they satisfy all.
std::optional<std::size_t> ViolatedConstraint(const Study& study, const std::vector<double>& settings);

// The constraints in the core's form a·x <= b over the factors in order (">=" is negated; absent keys are 0).
std::vector<LinearConstraint> CoreConstraints(const std::vector<Factor>& factors,
                                              const std::vector<StudyConstraint>& constraints);

inline constexpr std::size_t kMaxConstraints = 20;

}  // namespace fieldtune
