// Decoding, encoding and core conversion of a study's region, constraints and engineering limits.
#include "server/codec/study_limits_json.h"

#include <cmath>
#include <string>

#include "server/codec/analysis_json.h"
#include "server/codec/json_request.h"

namespace fieldtune {
namespace {

using nlohmann::json;

constexpr double kRelativeTolerance = 1e-9;  // a planned run computed from coded values still satisfies a constraint

Problem Invalid(std::string pointer, std::string detail) {
  return Problem{ProblemKind::kInvalidValue, std::move(detail), std::move(pointer), nullptr};
}

std::string Text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

// lhs - rhs of a "<=" (rhs - lhs of a ">="), with the scale of its terms for a relative tolerance.
double Residual(const std::vector<Factor>& factors, const StudyConstraint& c, const std::vector<double>& x,
                double* scale) {
  double lhs = 0.0, s = std::abs(c.rhs);
  for (std::size_t j = 0; j < factors.size() && j < x.size(); ++j) {
    auto it = c.terms.find(factors[j].key);
    if (it == c.terms.end()) continue;
    lhs += it->second * x[j];
    s += std::abs(it->second * x[j]);
  }
  *scale = s;
  return c.op == ">=" ? c.rhs - lhs : lhs - c.rhs;
}

std::optional<Problem> DecodeConstraint(const json& v, const std::string& pointer, const NewStudy& study,
                                        StudyConstraint* c) {
  JsonReader r(v, pointer);
  const json* terms = r.Object("terms", true);
  r.String("op", &c->op, true, 2);
  r.Number("rhs", &c->rhs, true, -kMaxMagnitude, kMaxMagnitude);
  if (!r.Finish()) return r.problem();
  if (c->op != "<=" && c->op != ">=") return Invalid(r.PointerTo("op"), "op must be \"<=\" or \">=\"");
  const std::string tp = r.PointerTo("terms");
  if (terms->empty()) return Invalid(tp, "a constraint needs at least one term");
  JsonReader tr(*terms, tp);
  bool nonzero = false;
  for (const Factor& f : study.factors) {
    std::optional<double> a;
    tr.OptionalNumber(f.key.c_str(), &a, -kMaxMagnitude, kMaxMagnitude);
    if (a) {
      c->terms[f.key] = *a;
      nonzero = nonzero || *a != 0.0;
    }
  }
  if (!tr.ok()) return tr.problem();
  for (const auto& [key, value] : terms->items()) {
    if (!c->terms.count(key)) {
      return Invalid(JsonPointerAppend(tp, key), "'" + key + "' is not a factor of this study");
    }
  }
  if (!nonzero) return Invalid(tp, "a constraint needs a nonzero coefficient");
  // Feasible where the design is: the centre of the factors' ranges and every planned run.
  std::vector<double> centre;
  for (const Factor& f : study.factors) centre.push_back(f.Mid());
  double scale = 0.0;
  const double at_centre = Residual(study.factors, *c, centre, &scale);
  if (at_centre > kRelativeTolerance * scale) {
    return Invalid(pointer, "the constraint excludes the design centre (" + Text(at_centre) + " beyond its rhs)");
  }
  for (const PlannedRun& run : study.runs) {
    const double g = Residual(study.factors, *c, run.settings, &scale);
    if (g > kRelativeTolerance * scale) {
      return Invalid(pointer, "the constraint excludes planned run " + std::to_string(run.std_order) + " (" +
                                  Text(g) + " beyond its rhs)");
    }
  }
  return std::nullopt;
}

// One factor's engineering limits: finite, enclosing low..high and every planned run's setting.
std::optional<Problem> DecodeEngineeringLimits(const json& v, const std::string& pointer, const NewStudy& study,
                                               std::size_t j, std::optional<double>* low,
                                               std::optional<double>* high) {
  JsonReader r(v, pointer);  // only these two fields: DecodeFactor checks the others
  r.OptionalNumber("engineering_low", low, -kMaxMagnitude, kMaxMagnitude);
  r.OptionalNumber("engineering_high", high, -kMaxMagnitude, kMaxMagnitude);
  if (!r.ok()) return r.problem();
  const Factor& f = study.factors[j];
  double run_low = f.low, run_high = f.high;
  for (const PlannedRun& run : study.runs) {
    if (j < run.settings.size()) {
      run_low = std::min(run_low, run.settings[j]);
      run_high = std::max(run_high, run.settings[j]);
    }
  }
  if (*low && **low > run_low) {
    return Invalid(r.PointerTo("engineering_low"), "engineering_low " + Text(**low) + " must not exceed the lowest " +
                                                       "design setting " + Text(run_low));
  }
  if (*high && **high < run_high) {
    return Invalid(r.PointerTo("engineering_high"), "engineering_high " + Text(**high) +
                                                        " must not be below the highest design setting " +
                                                        Text(run_high));
  }
  return std::nullopt;
}

json Opt(const std::optional<double>& v) { return v ? JsonNumber(*v) : json(nullptr); }

}  // namespace

std::optional<Problem> DecodeStudyLimits(const json& body, NewStudy* out) {
  StudyLimits& limits = out->limits;
  if (const auto it = body.find("region"); it != body.end()) {
    if (!it->is_string() || (*it != "cube" && *it != "sphere")) {
      return Invalid("/region", "region must be \"cube\" or \"sphere\"");
    }
    limits.region = it->get<std::string>();
  }
  const json& factors = body.at("factors");
  limits.engineering_low.assign(out->factors.size(), std::nullopt);
  limits.engineering_high.assign(out->factors.size(), std::nullopt);
  for (std::size_t j = 0; j < out->factors.size() && j < factors.size(); ++j) {
    if (auto p = DecodeEngineeringLimits(factors[j], "/factors/" + std::to_string(j), *out, j,
                                         &limits.engineering_low[j], &limits.engineering_high[j])) {
      return p;
    }
  }
  const auto it = body.find("constraints");
  if (it == body.end()) return std::nullopt;
  if (!it->is_array()) {
    return Problem{ProblemKind::kWrongType, "constraints must be an array, not " + std::string(JsonTypeName(*it)),
                   "/constraints", nullptr};
  }
  if (it->size() > kMaxConstraints) {
    return Problem{ProblemKind::kOutOfRange, "at most " + std::to_string(kMaxConstraints) + " constraints",
                   "/constraints", nullptr};
  }
  for (std::size_t i = 0; i < it->size(); ++i) {
    StudyConstraint c;
    if (auto p = DecodeConstraint((*it)[i], "/constraints/" + std::to_string(i), *out, &c)) return p;
    limits.constraints.push_back(std::move(c));
  }
  return std::nullopt;
}

void AddStudyLimitsJson(const Study& study, json* out) {
  const StudyLimits& limits = study.limits;
  (*out)["region"] = limits.region;
  json constraints = json::array();
  for (const StudyConstraint& c : limits.constraints) {
    json terms = json::object();
    for (const auto& [key, a] : c.terms) terms[key] = JsonNumber(a);
    constraints.push_back({{"terms", std::move(terms)}, {"op", c.op}, {"rhs", JsonNumber(c.rhs)}});
  }
  (*out)["constraints"] = std::move(constraints);
  json& factors = (*out)["factors"];
  for (std::size_t j = 0; j < factors.size(); ++j) {
    factors[j]["engineering_low"] = j < limits.engineering_low.size() ? Opt(limits.engineering_low[j]) : nullptr;
    factors[j]["engineering_high"] = j < limits.engineering_high.size() ? Opt(limits.engineering_high[j]) : nullptr;
    factors[j]["step"] = j < limits.step.size() ? Opt(limits.step[j]) : nullptr;
  }
}

std::optional<std::size_t> ViolatedConstraint(const Study& study, const std::vector<double>& settings) {
  for (std::size_t i = 0; i < study.limits.constraints.size(); ++i) {
    double scale = 0.0;
    if (Residual(study.factors, study.limits.constraints[i], settings, &scale) > kRelativeTolerance * scale) return i;
  }
  return std::nullopt;
}

std::vector<LinearConstraint> CoreConstraints(const std::vector<Factor>& factors,
                                              const std::vector<StudyConstraint>& constraints) {
  std::vector<LinearConstraint> out;
  for (const StudyConstraint& c : constraints) {
    const double sign = c.op == ">=" ? -1.0 : 1.0;
    LinearConstraint lc;
    for (const Factor& f : factors) {
      auto it = c.terms.find(f.key);
      lc.a.push_back(it == c.terms.end() ? 0.0 : sign * it->second);
    }
    lc.b = sign * c.rhs;
    out.push_back(std::move(lc));
  }
  return out;
}

}  // namespace fieldtune
