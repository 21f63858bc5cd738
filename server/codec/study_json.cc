// Encoding and strict decoding of API resources.
#include "server/codec/study_json.h"

#include <algorithm>
#include <cmath>
#include <set>

#include "core/design.h"
#include "core/setting_step.h"
#include "core/terms.h"
#include "server/codec/analysis_json.h"
#include "server/codec/json_numbers.h"
#include "server/codec/json_request.h"
#include "server/codec/study_limits_json.h"

namespace fieldtune {

using nlohmann::json;

namespace {

constexpr double kRegionTolerance = 1e-9;
constexpr double kCountValueTolerance = 1e-9;  // relative: a returned value is 100 * s / a printed to 17 digits
constexpr std::size_t kMaxKeyLength = 64;

json Opt(const std::optional<double>& v) { return v ? JsonNumber(*v) : json(nullptr); }

bool ValidKey(const std::string& key) {
  if (key.empty() || key.size() > kMaxKeyLength) return false;
  for (char c : key) {
    bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
    if (!ok) return false;
  }
  return !(key[0] >= '0' && key[0] <= '9');
}

Problem Invalid(std::string pointer, std::string detail) {
  return Problem{ProblemKind::kInvalidValue, std::move(detail), std::move(pointer), nullptr};
}

std::string StepText(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

// A factor, and its resolution `step` (optional): above 0, at most high - low, with low and high its multiples (so
// every multiple nearest a setting inside low..high is inside too).
std::optional<Problem> DecodeFactor(const json& v, const std::string& pointer, Factor* f, std::optional<double>* step) {
  JsonReader r(v, pointer);
  r.String("key", &f->key, true, kMaxKeyLength);
  r.String("label", &f->label, false, 200);
  r.String("unit", &f->unit, false, 50);
  r.Number("low", &f->low, true, -kMaxMagnitude, kMaxMagnitude);
  r.Number("high", &f->high, true, -kMaxMagnitude, kMaxMagnitude);
  r.OptionalNumber("step", step, 0, kMaxMagnitude);
  r.Any("engineering_low", false);  // decoded by DecodeStudyLimits
  r.Any("engineering_high", false);
  if (!r.Finish()) return r.problem();
  if (!ValidKey(f->key)) return Invalid(r.PointerTo("key"), "a key is letters, digits and '_', not starting with a digit");
  if (!(f->low < f->high)) return Invalid(r.PointerTo("high"), "high must be greater than low");
  if (f->label.empty()) f->label = f->key;
  if (*step) {
    const std::string sp = r.PointerTo("step");
    if (!(**step > 0)) return Invalid(sp, "step must be greater than 0");
    if (**step > f->high - f->low) {
      return Invalid(sp, "step " + StepText(**step) + " must not exceed the range high - low = " +
                             StepText(f->high - f->low));
    }
    for (const double limit : {f->low, f->high}) {
      if (!OnStepGrid(limit, **step)) {
        return Invalid(sp, "low and high must be multiples of step " + StepText(**step) + "; " + StepText(limit) +
                               " is not");
      }
    }
  }
  return std::nullopt;
}

// Generated design runs at the factors' steps (custom runs stay as typed): the settings the study stores and the
// preview shows are those a field worker can set.
void RoundRunsToSteps(const std::vector<std::optional<double>>& steps, std::vector<PlannedRun>* runs) {
  for (PlannedRun& run : *runs) {
    for (std::size_t j = 0; j < run.settings.size() && j < steps.size(); ++j) {
      if (steps[j]) run.settings[j] = RoundToStep(run.settings[j], *steps[j]);
    }
  }
}

std::optional<Problem> DecodeResponse(const json& v, const std::string& pointer, ResponseDef* d) {
  JsonReader r(v, pointer);
  r.String("key", &d->key, true, kMaxKeyLength);
  r.String("label", &d->label, false, 200);
  r.String("unit", &d->unit, false, 50);
  r.String("goal", &d->goal, false, 20);
  r.OptionalNumber("lower", &d->lower, -kMaxMagnitude, kMaxMagnitude);
  r.OptionalNumber("upper", &d->upper, -kMaxMagnitude, kMaxMagnitude);
  r.OptionalNumber("target", &d->target, -kMaxMagnitude, kMaxMagnitude);
  r.Number("weight", &d->weight, false, 0.1, 10);
  std::int64_t importance = d->importance;
  r.Integer("importance", &importance, false, 1, 5);
  d->importance = static_cast<int>(importance);
  r.OptionalNumber("min_value", &d->min_value, -kMaxMagnitude, kMaxMagnitude);
  r.OptionalNumber("max_value", &d->max_value, -kMaxMagnitude, kMaxMagnitude);
  r.String("kind", &d->kind, false, 20);
  if (!r.Finish()) return r.problem();
  if (!ValidKey(d->key)) return Invalid(r.PointerTo("key"), "a key is letters, digits and '_', not starting with a digit");
  static const std::set<std::string> kGoals = {"maximize", "minimize", "target", "in_range", "none"};
  if (!kGoals.count(d->goal)) {
    return Invalid(r.PointerTo("goal"), "goal must be maximize, minimize, target, in_range or none");
  }
  if (d->kind != "value" && d->kind != "proportion") {
    return Invalid(r.PointerTo("kind"), "kind must be value or proportion");
  }
  if (d->kind == "proportion") {  // a success rate in percent: its physical bounds unless given
    if (!d->min_value) d->min_value = 0.0;
    if (!d->max_value) d->max_value = 100.0;
  }
  if (d->min_value && d->max_value && !(*d->min_value < *d->max_value)) {
    return Invalid(r.PointerTo("max_value"), "max_value must be greater than min_value");
  }
  if (d->lower && d->upper && !(*d->lower <= *d->upper)) {
    return Invalid(r.PointerTo("upper"), "upper must not be below lower");
  }
  if (d->label.empty()) d->label = d->key;
  return std::nullopt;
}

// Decodes /design and builds its runs from the design registry (core/designs) into study->runs; `generated`, when
// given, receives the generated design (empty for custom runs).
std::optional<Problem> DecodeDesign(const json& v, NewStudy* study, Design* generated = nullptr) {
  const std::string pointer = "/design";
  JsonReader r(v, pointer);
  std::string type;
  r.String("type", &type, true, 40);
  std::int64_t centre = 0, replicates = 1, blocks = 1, seed = 0, axial_centre = 0, points = 0;
  bool randomize = false, inscribed = false;
  std::string alpha_kind = "rotatable", fraction = "full";
  double alpha_value = 0;
  const json* runs = nullptr;
  if (type == "custom") {
    runs = r.Array("runs", true);
  } else {
    r.Integer("centre_points", &centre, false, 0, 100);
    r.Integer("axial_centre_points", &axial_centre, false, 0, 100);
    r.Integer("points", &points, false, 0, 1000);  // core's registry says how many a design type takes
    r.Integer("replicates", &replicates, false, 1, 20);
    r.Integer("blocks", &blocks, false, 1, 64);
    r.Bool("randomize", &randomize, false);
    r.Integer("seed", &seed, false, 0, INT64_MAX);
    r.String("alpha", &alpha_kind, false, 20);
    r.Number("alpha_value", &alpha_value, false, 0, 100);
    r.Bool("inscribed", &inscribed, false);
    r.String("fraction", &fraction, false, 10);
  }
  if (!r.Finish()) return r.problem();
  study->design_type = type;
  study->design_spec = v.dump();
  const int k = static_cast<int>(study->factors.size());
  if (type == "custom") {
    if (runs->size() > 10000) return Problem{ProblemKind::kOutOfRange, "at most 10000 runs", pointer + "/runs", nullptr};
    for (std::size_t i = 0; i < runs->size(); ++i) {
      std::string p = pointer + "/runs/" + std::to_string(i);
      JsonReader rr((*runs)[i], p);
      PlannedRun run;
      run.std_order = run.run_order = static_cast<int>(i) + 1;
      for (const Factor& f : study->factors) {
        double x = 0;
        rr.Number(f.key.c_str(), &x, true, -kMaxMagnitude, kMaxMagnitude);
        run.settings.push_back(x);
      }
      if (!rr.Finish()) return rr.problem();
      study->runs.push_back(std::move(run));
    }
    return std::nullopt;
  }
  DesignSpec spec;
  StatusOr<DesignType> parsed = ParseDesignType(type);
  if (!parsed.ok()) return Invalid(pointer + "/type", parsed.status().message());
  spec.type = *parsed;
  spec.k = k;
  spec.centre_points = static_cast<int>(centre);
  spec.axial_centre_points = static_cast<int>(axial_centre);
  spec.points = static_cast<int>(points);
  spec.replicates = static_cast<int>(replicates);
  spec.blocks = static_cast<int>(blocks);
  spec.randomize = randomize;
  spec.seed = static_cast<std::uint64_t>(seed);
  spec.inscribed = inscribed;
  spec.alpha_value = alpha_value;
  StatusOr<AlphaKind> alpha = ParseAlphaKind(alpha_kind);
  if (!alpha.ok()) return Invalid(pointer + "/alpha", alpha.status().message());
  spec.alpha_kind = *alpha;
  StatusOr<Fraction> frac = ParseFraction(fraction);
  if (!frac.ok()) return Invalid(pointer + "/fraction", frac.status().message());
  spec.fraction = *frac;
  StatusOr<Design> design = GenerateDesign(spec);
  if (!design.ok()) return Invalid(pointer, design.status().message());
  if (generated) *generated = *design;
  for (const DesignRun& d : design->runs) {
    PlannedRun run;
    run.std_order = d.std_order;
    run.run_order = d.run_order;
    run.block = d.block;
    run.settings = ToNatural(study->factors, d.coded);
    study->runs.push_back(std::move(run));
  }
  RoundRunsToSteps(study->limits.step, &study->runs);
  return std::nullopt;
}

// /factors: 1 to 12 factors with distinct keys (added to `keys`) and their steps (one per factor, unset when none);
// the problems of every factor.
std::optional<Problem> DecodeFactors(const json& factors, std::set<std::string>* keys, std::vector<Factor>* out,
                                     std::vector<std::optional<double>>* steps) {
  if (factors.empty() || factors.size() > 12) return Invalid("/factors", "a study has 1 to 12 factors");
  std::vector<Problem> problems;
  for (std::size_t i = 0; i < factors.size(); ++i) {
    Factor f;
    std::optional<double> step;
    std::string p = "/factors/" + std::to_string(i);
    if (auto problem = DecodeFactor(factors[i], p, &f, &step)) {
      problems.push_back(std::move(*problem));
    } else if (!keys->insert(f.key).second) {
      problems.push_back(Invalid(p + "/key", "duplicate key '" + f.key + "'"));
    } else {
      out->push_back(f);
      steps->push_back(step);
    }
  }
  if (!problems.empty()) return CombineProblems(problems);
  return std::nullopt;
}

json RunSettingsJson(const std::vector<Factor>& factors, const PlannedRun& run, json* coded) {
  json settings = json::object();
  *coded = json::object();
  for (std::size_t i = 0; i < factors.size() && i < run.settings.size(); ++i) {
    settings[factors[i].key] = run.settings[i];
    (*coded)[factors[i].key] = CodedNumber(factors[i].ToCoded(run.settings[i]));
  }
  return settings;
}

}  // namespace

json StudyJson(const Study& s) {
  json factors = json::array();
  for (std::size_t i = 0; i < s.factors.size(); ++i) {
    const Factor& f = s.factors[i];
    factors.push_back({{"key", f.key}, {"label", f.label}, {"unit", f.unit}, {"low", f.low}, {"high", f.high},
                       {"letter", FactorLetter(static_cast<int>(i))}});
  }
  json responses = json::array();
  for (const ResponseDef& r : s.responses) {
    responses.push_back({{"key", r.key}, {"label", r.label}, {"unit", r.unit}, {"goal", r.goal},
                         {"lower", Opt(r.lower)}, {"upper", Opt(r.upper)}, {"target", Opt(r.target)},
                         {"weight", r.weight}, {"importance", r.importance}, {"min_value", Opt(r.min_value)},
                         {"max_value", Opt(r.max_value)}, {"kind", r.kind}});
  }
  json design = json::parse(s.design_spec.empty() ? "{}" : s.design_spec, nullptr, false);
  if (design.is_discarded() || !design.is_object()) design = json::object();
  design.erase("runs");
  design["type"] = s.design_type;
  json out = {{"id", s.id},           {"name", s.name},       {"notes", s.notes},
              {"archived", s.archived}, {"model", s.model_order}, {"factors", factors},
              {"responses", responses}, {"design", design},     {"created_at", s.created_at},
              {"updated_at", s.updated_at}};
  AddStudyLimitsJson(s, &out);
  return out;
}

json RunJson(const Study& study, const PlannedRun& run) {
  json coded;
  json settings = RunSettingsJson(study.factors, run, &coded);
  json out = {{"id", run.id},     {"std_order", run.std_order}, {"run_order", run.run_order}, {"block", run.block},
              {"settings", settings}, {"coded", coded}, {"source", run.source}, {"reason", run.reason}};
  if (!run.status.empty()) {
    out["status"] = run.status;
    out["trial_ids"] = run.trial_ids;
    // The work queue: who holds the run and until when (null when nobody does).
    out["claimed_by"] = run.claimed_by.empty() ? json(nullptr) : json(run.claimed_by);
    out["lease_expires_at"] = run.lease_expires_at.empty() ? json(nullptr) : json(run.lease_expires_at);
  }
  return out;
}

json TrialJson(const Study& study, const Trial& t) {
  json settings = json::object();
  for (std::size_t i = 0; i < study.factors.size() && i < t.data.settings.size(); ++i) {
    settings[study.factors[i].key] = t.data.settings[i];
  }
  json responses = json::object();
  for (const auto& [key, v] : t.data.responses) {
    if (v.successes && v.attempts) {
      responses[key] = {{"successes", *v.successes}, {"attempts", *v.attempts}, {"value", v.value}};
    } else {
      responses[key] = v.value;
    }
  }
  return {{"id", t.id},
          {"study_id", t.study_id},
          {"version", t.version},
          {"cursor", t.cursor},
          {"run_id", t.data.run_id ? json(*t.data.run_id) : json(nullptr)},
          {"settings", settings},
          {"responses", responses},
          {"outside_region", t.data.outside},
          {"operator", t.data.operator_name},
          {"notes", t.data.notes},
          {"client_id", t.client_id.empty() ? json(nullptr) : json(t.client_id)},
          {"excluded", t.excluded},
          {"exclusion_reason", t.exclusion_reason},
          {"correction_reason", t.correction_reason},
          {"created_by", t.created_by},
          {"created_at", t.created_at},
          {"updated_at", t.updated_at}};
}

std::optional<Problem> DecodeNewStudy(const json& body, NewStudy* out) {
  JsonReader r(body, "");
  r.String("name", &out->name, true, 200);
  r.String("notes", &out->notes, false);
  r.String("model", &out->model_order, false, 20);
  const json* factors = r.Array("factors", true);
  const json* responses = r.Array("responses", true);
  const json* design = r.Object("design", true);
  r.Any("constraints", false);  // decoded by DecodeStudyLimits
  r.Any("region", false);
  // Every problem of the top level, the factors and the responses in one answer; the design (built from the
  // factors) and the limits (checked against its runs) once those are sound.
  r.Finish();
  std::vector<Problem> problems = r.problems();
  if (!body.is_object()) return CombineProblems(problems);
  if (body.contains("name") && body["name"].is_string() && out->name.empty()) {
    problems.push_back(Invalid("/name", "name must not be empty"));
  }
  if (!ParseModelOrder(out->model_order).ok()) {
    problems.push_back(Invalid("/model", "model must be mean, linear, 2fi, quadratic or cubic"));
  }
  std::set<std::string> keys;
  if (factors) {
    if (auto problem = DecodeFactors(*factors, &keys, &out->factors, &out->limits.step)) {
      problems.push_back(std::move(*problem));
    }
  }
  if (responses && (responses->empty() || responses->size() > 20)) {
    problems.push_back(Invalid("/responses", "a study has 1 to 20 responses"));
  } else if (responses) {
    for (std::size_t i = 0; i < responses->size(); ++i) {
      ResponseDef d;
      std::string p = "/responses/" + std::to_string(i);
      if (auto problem = DecodeResponse((*responses)[i], p, &d)) {
        problems.push_back(std::move(*problem));
      } else if (!keys.insert(d.key).second) {
        problems.push_back(Invalid(p + "/key", "duplicate key '" + d.key + "'"));
      } else {
        out->responses.push_back(d);
      }
    }
  }
  if (!problems.empty()) return CombineProblems(problems);
  if (auto problem = DecodeDesign(*design, out)) return problem;
  return DecodeStudyLimits(body, out);
}

std::optional<Problem> DecodeDesignPreview(const json& body, DesignPreview* out) {
  JsonReader r(body, "");
  const json* factors = r.Array("factors", true);
  const json* design = r.Object("design", true);
  if (!r.Finish()) return r.problem();
  std::set<std::string> keys;
  NewStudy study;
  if (auto problem = DecodeFactors(*factors, &keys, &study.factors, &study.limits.step)) return problem;
  Design generated;
  if (auto problem = DecodeDesign(*design, &study, &generated)) return problem;
  out->factors = std::move(study.factors);
  out->steps = std::move(study.limits.step);
  out->design_type = std::move(study.design_type);
  out->runs = std::move(study.runs);
  std::stable_sort(out->runs.begin(), out->runs.end(),
                   [](const PlannedRun& a, const PlannedRun& b) { return a.std_order < b.std_order; });
  out->alpha = generated.alpha;
  out->blocks = generated.blocks;
  out->defining_relation = generated.defining_relation;
  return std::nullopt;
}

json DesignPreviewJson(const DesignPreview& preview) {
  json runs = json::array();
  int outside = 0;
  for (const PlannedRun& run : preview.runs) {
    json coded;
    json settings = RunSettingsJson(preview.factors, run, &coded);
    bool outside_range = false;
    for (std::size_t i = 0; i < preview.factors.size() && i < run.settings.size(); ++i) {
      outside_range = outside_range || std::abs(preview.factors[i].ToCoded(run.settings[i])) > 1.0 + kRegionTolerance;
    }
    outside += outside_range ? 1 : 0;
    runs.push_back({{"std_order", run.std_order}, {"run_order", run.run_order}, {"block", run.block},
                    {"settings", settings}, {"coded", coded}, {"outside_range", outside_range}});
  }
  json design = {{"type", preview.design_type}, {"blocks", preview.blocks}};
  if (preview.alpha > 0) design["alpha"] = preview.alpha;
  if (!preview.defining_relation.empty()) design["defining_relation"] = preview.defining_relation;
  return {{"design", design}, {"n", preview.runs.size()}, {"outside_range", outside}, {"runs", runs}};
}

std::optional<Problem> DecodeTrialRequest(const json& body, const Study& study, const std::string& pointer,
                                          TrialRequest* out) {
  // Every problem of the body is collected (issue 13): the top level's, the settings' and each response's.
  JsonReader r(body, pointer);
  std::int64_t run_id = 0;
  r.Integer("run_id", &run_id, false, 1, INT64_MAX);
  const json* settings = r.Object("settings", false);
  const json* responses = r.Object("responses", true);
  r.String("operator", &out->trial.data.operator_name, false, kMaxOperatorLength);
  r.String("notes", &out->trial.data.notes, false);
  r.String("client_id", &out->trial.client_id, false, kMaxClientIdLength);
  r.String("client", &out->trial.claim_client, false, kMaxClientIdLength);
  r.Bool("allow_outside", &out->allow_outside, false);
  r.Finish();
  std::vector<Problem> problems = r.problems();
  if (!body.is_object()) return CombineProblems(problems);
  if (run_id > 0) out->trial.data.run_id = run_id;
  if (run_id > 0 && settings) {
    problems.push_back(Invalid(pointer + "/settings", "give run_id or settings, not both"));
  }
  if (run_id == 0 && !settings && !body.contains("settings") && !body.contains("run_id")) {
    problems.push_back(
        Problem{ProblemKind::kMissingField, "a trial needs run_id or settings", pointer + "/settings", nullptr});
  }
  if (settings) {
    out->has_settings = true;
    std::string sp = pointer + "/settings";
    JsonReader sr(*settings, sp);
    for (const Factor& f : study.factors) {
      double x = 0;
      sr.Number(f.key.c_str(), &x, true, -kMaxMagnitude, kMaxMagnitude);
      out->trial.data.settings.push_back(x);
    }
    sr.Finish();
    problems.insert(problems.end(), sr.problems().begin(), sr.problems().end());
  }
  if (responses) {
    std::string rp = pointer + "/responses";
    if (responses->empty()) problems.push_back(Invalid(rp, "a trial needs at least one response"));
    JsonReader rr(*responses, rp);
    for (const ResponseDef& def : study.responses) {
      const json* v = rr.Any(def.key.c_str(), false);
      if (!v) continue;
      std::string vp = JsonPointerAppend(rp, def.key);
      ResponseInput input;
      std::optional<double> given_value;
      if (v->is_number()) {
        input.number = v->get<double>();
      } else if (v->is_object()) {
        JsonReader cr(*v, vp);
        input.counts = true;
        cr.Integer("successes", &input.successes, true, 0, kMaxAttempts);
        cr.Integer("attempts", &input.attempts, true, 1, kMaxAttempts);
        cr.OptionalNumber("value", &given_value);  // a trial's own `value`, as GET /trials returns it, may come back
        if (!cr.Finish()) {
          problems.insert(problems.end(), cr.problems().begin(), cr.problems().end());
          continue;
        }
      } else {
        problems.push_back(Problem{ProblemKind::kWrongType,
                                   "'" + def.key + "' must be a number or {successes, attempts}, not " +
                                       JsonTypeName(*v),
                                   vp, nullptr});
        continue;
      }
      ResponseValue value;
      if (auto p = DecodeResponseValue(def, input, vp, &value)) {
        problems.push_back(std::move(*p));
        continue;
      }
      if (given_value &&
          std::abs(*given_value - value.value) > kCountValueTolerance * std::max(1.0, std::abs(value.value))) {
        problems.push_back(Problem{ProblemKind::kInvalidValue,
                                   "value must be 100 * successes / attempts (or be left out)", vp + "/value",
                                   nullptr});
        continue;
      }
      out->trial.data.responses[def.key] = value;
    }
    rr.Finish();
    problems.insert(problems.end(), rr.problems().begin(), rr.problems().end());
  }
  if (!problems.empty()) return CombineProblems(problems);
  return std::nullopt;
}

std::optional<Problem> ResolveTrial(const Study& study, const std::vector<PlannedRun>& runs,
                                    const std::string& pointer, TrialRequest* request) {
  TrialData& data = request->trial.data;
  if (data.run_id && !request->has_settings) {
    const PlannedRun* found = nullptr;
    for (const PlannedRun& r : runs) {
      if (r.id == *data.run_id) found = &r;
    }
    if (!found) {
      return Problem{ProblemKind::kNotFound,
                     "run " + std::to_string(*data.run_id) + " is not a run of study " + std::to_string(study.id),
                     pointer + "/run_id", nullptr};
    }
    data.settings = found->settings;
    data.outside = false;
    return std::nullopt;
  }
  data.outside = false;
  for (std::size_t j = 0; j < study.factors.size(); ++j) {
    double extent = 1.0;
    for (const PlannedRun& r : runs) {
      if (j < r.settings.size()) extent = std::max(extent, std::abs(study.factors[j].ToCoded(r.settings[j])));
    }
    double coded = study.factors[j].ToCoded(data.settings[j]);
    if (std::abs(coded) > extent + kRegionTolerance) {
      if (!request->allow_outside) {
        const Factor& f = study.factors[j];
        return Problem{ProblemKind::kOutsideRegion,
                       "'" + f.key + "' = " + std::to_string(data.settings[j]) + " is outside the design region [" +
                           std::to_string(f.ToNatural(-extent)) + ", " + std::to_string(f.ToNatural(extent)) +
                           "]; send allow_outside: true to store it (flagged)",
                       JsonPointerAppend(pointer + "/settings", f.key), nullptr};
      }
      data.outside = true;
    }
  }
  if (std::optional<std::size_t> violated = ViolatedConstraint(study, data.settings)) {
    if (!request->allow_outside) {
      return Problem{ProblemKind::kOutsideRegion,
                     "the settings violate constraint " + std::to_string(*violated + 1) +
                         " of the study; send allow_outside: true to store them (flagged)",
                     pointer + "/settings", nullptr};
    }
    data.outside = true;
  }
  return std::nullopt;
}

}  // namespace fieldtune
