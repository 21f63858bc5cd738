// --goal / --importance / --region / --predict / --suggest of `fieldtune analyze`: parsing and the JSON they add.
#include "server/cli/analyze_optimum.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>

#include "core/suggest.h"
#include "core/suggestion_target.h"
#include "server/codec/csv_reader.h"
#include "server/codec/optimum_json.h"
#include "core/trial_desirability.h"

namespace fieldtune {
namespace {

constexpr int kMaxSuggestions = 100;

std::vector<std::string> Split(const std::string& text, char sep) {
  std::vector<std::string> parts;
  size_t start = 0;
  while (true) {
    size_t end = text.find(sep, start);
    parts.push_back(text.substr(start, end == std::string::npos ? std::string::npos : end - start));
    if (end == std::string::npos) return parts;
    start = end + 1;
  }
}

Status BadValue(const std::string& option, const std::string& value, const std::string& why) {
  return InvalidArgumentError("bad " + option + " '" + value + "': " + why);
}

// NAME=VALUE with a non-empty name.
Status SplitNameValue(const std::string& option, const std::string& text, std::string* name, std::string* value) {
  size_t eq = text.find('=');
  if (eq == std::string::npos || eq == 0) return BadValue(option, text, "expected NAME=VALUE");
  *name = text.substr(0, eq);
  *value = text.substr(eq + 1);
  return Status::Ok();
}

Status ParseGoalOption(const std::string& text, AnalyzeOptimumArgs* out) {
  std::string name, rest;
  FIELDTUNE_RETURN_IF_ERROR(SplitNameValue("--goal", text, &name, &rest));
  for (const auto& g : out->goals) {
    if (g.first == name) return InvalidArgumentError("--goal for '" + name + "' is given twice");
  }
  std::vector<std::string> parts = Split(rest, ':');
  StatusOr<Goal> goal = fieldtune::ParseGoal(parts[0]);
  if (!goal.ok()) return BadValue("--goal", text, goal.status().message());
  std::vector<double> numbers;
  for (size_t i = 1; i < parts.size(); ++i) {
    double v = 0;
    if (!ParseFiniteNumber(parts[i], &v)) return BadValue("--goal", text, "'" + parts[i] + "' is not a number");
    numbers.push_back(v);
  }
  DesirabilitySpec spec;
  spec.goal = *goal;
  const size_t n = numbers.size();
  switch (*goal) {
    case Goal::kMaximize:
    case Goal::kMinimize:
      if (n != 0 && n != 2 && n != 3) return BadValue("--goal", text, "expected GOAL[:LOW:HIGH[:WEIGHT]]");
      if (n >= 2) spec.lower = numbers[0], spec.upper = numbers[1];
      if (n == 3) spec.weight = numbers[2];
      break;
    case Goal::kTarget:
      if (n < 3 || n > 5) return BadValue("--goal", text, "expected target:LOW:TARGET:HIGH[:WEIGHT[:WEIGHT_UPPER]]");
      spec.lower = numbers[0], spec.target = numbers[1], spec.upper = numbers[2];
      if (n >= 4) spec.weight = spec.weight_upper = numbers[3];
      if (n == 5) spec.weight_upper = numbers[4];
      break;
    case Goal::kInRange:
      if (n != 2) return BadValue("--goal", text, "expected in_range:LOW:HIGH");
      spec.lower = numbers[0], spec.upper = numbers[1];
      break;
    case Goal::kNone:
      if (n != 0) return BadValue("--goal", text, "none takes no limits");
      break;
  }
  out->goals.emplace_back(name, spec);
  return Status::Ok();
}

Status ParseImportance(const std::string& text, AnalyzeOptimumArgs* out) {
  std::string name, value;
  FIELDTUNE_RETURN_IF_ERROR(SplitNameValue("--importance", text, &name, &value));
  double v = 0;
  if (!ParseFiniteNumber(value, &v) || v != std::floor(v) || v < kMinImportance || v > kMaxImportance) {
    return BadValue("--importance", text, "expected an integer from 1 to 5");
  }
  out->importance.emplace_back(name, static_cast<int>(v));
  return Status::Ok();
}

// "[COEF*]KEY +|- [COEF*]KEY ... <=|>= RHS".
Status ParseConstraint(const std::string& text, AnalyzeOptimumArgs* out) {
  std::string compact;
  for (char c : text) {
    if (c != ' ') compact += c;
  }
  const size_t le = compact.find("<="), ge = compact.find(">=");
  if ((le == std::string::npos) == (ge == std::string::npos)) {
    return BadValue("--constraint", text, "expected one '<=' or '>='");
  }
  const size_t op = le != std::string::npos ? le : ge;
  ConstraintSpec spec;
  spec.at_least = ge != std::string::npos;
  if (!ParseFiniteNumber(compact.substr(op + 2), &spec.rhs)) {
    return BadValue("--constraint", text, "the right-hand side is not a number");
  }
  const std::string lhs = compact.substr(0, op);
  size_t i = 0;
  while (i < lhs.size()) {
    double sign = 1.0;
    if (lhs[i] == '+' || lhs[i] == '-') {
      sign = lhs[i] == '-' ? -1.0 : 1.0;
      ++i;
    } else if (i > 0) {
      return BadValue("--constraint", text, "expected '+' or '-' between terms");
    }
    double coefficient = 1.0;
    if (i < lhs.size() && (std::isdigit(static_cast<unsigned char>(lhs[i])) || lhs[i] == '.')) {
      const size_t star = lhs.find('*', i);
      if (star == std::string::npos || !ParseFiniteNumber(lhs.substr(i, star - i), &coefficient)) {
        return BadValue("--constraint", text, "expected COEF*KEY");
      }
      i = star + 1;
    }
    size_t end = i;
    while (end < lhs.size() && (std::isalnum(static_cast<unsigned char>(lhs[end])) || lhs[end] == '_')) ++end;
    if (end == i) return BadValue("--constraint", text, "expected a factor key");
    spec.terms.emplace_back(lhs.substr(i, end - i), sign * coefficient);
    i = end;
  }
  if (spec.terms.empty()) return BadValue("--constraint", text, "no terms");
  out->constraints.push_back(std::move(spec));
  return Status::Ok();
}

// The --constraint half-spaces in factor order as a·x <= b; InvalidArgument for an unknown factor, all-zero
// coefficients or a constraint the design centre violates.
StatusOr<std::vector<LinearConstraint>> HalfSpaces(const std::vector<Factor>& factors,
                                                   const std::vector<ConstraintSpec>& specs) {
  std::vector<LinearConstraint> out;
  for (const ConstraintSpec& spec : specs) {
    const double sign = spec.at_least ? -1.0 : 1.0;
    LinearConstraint c;
    c.a.assign(factors.size(), 0.0);
    c.b = sign * spec.rhs;
    for (const auto& [key, a] : spec.terms) {
      auto f = std::find_if(factors.begin(), factors.end(), [&](const Factor& x) { return x.key == key; });
      if (f == factors.end()) return InvalidArgumentError("--constraint: no factor '" + key + "'");
      c.a[static_cast<size_t>(f - factors.begin())] += sign * a;
    }
    double at_centre = -c.b, scale = std::abs(c.b);
    bool nonzero = false;
    for (size_t j = 0; j < factors.size(); ++j) {
      at_centre += c.a[j] * factors[j].Mid();
      scale += std::abs(c.a[j] * factors[j].Mid());
      nonzero = nonzero || c.a[j] != 0.0;
    }
    if (!nonzero) return InvalidArgumentError("--constraint: every coefficient is zero");
    if (at_centre > 1e-9 * scale) return InvalidArgumentError("--constraint: excludes the design centre");
    out.push_back(std::move(c));
  }
  return out;
}

Status ParsePredict(const std::string& text, AnalyzeOptimumArgs* out) {
  std::vector<std::pair<std::string, double>> point;
  for (const std::string& part : Split(text, ',')) {
    std::string key, value;
    FIELDTUNE_RETURN_IF_ERROR(SplitNameValue("--predict", part, &key, &value));
    double v = 0;
    if (!ParseFiniteNumber(value, &v)) return BadValue("--predict", text, "'" + value + "' is not a number");
    point.emplace_back(key, v);
  }
  out->predict.push_back(std::move(point));
  return Status::Ok();
}

// Natural settings of one --predict point in factor order.
StatusOr<std::vector<double>> PredictPoint(const std::vector<Factor>& factors,
                                           const std::vector<std::pair<std::string, double>>& point) {
  std::vector<double> natural(factors.size(), 0.0);
  std::vector<bool> given(factors.size(), false);
  for (const auto& [key, value] : point) {
    auto f = std::find_if(factors.begin(), factors.end(), [&](const Factor& x) { return x.key == key; });
    if (f == factors.end()) return InvalidArgumentError("--predict: no factor '" + key + "'");
    const size_t j = static_cast<size_t>(f - factors.begin());
    if (given[j]) return InvalidArgumentError("--predict: factor '" + key + "' is given twice");
    given[j] = true;
    natural[j] = value;
  }
  for (size_t j = 0; j < factors.size(); ++j) {
    if (!given[j]) return InvalidArgumentError("--predict: factor '" + factors[j].key + "' is missing");
  }
  return natural;
}

// The region of --region: the cube, or the sphere through the farthest design point.
Region RegionOf(const AnalyzeOptimumArgs& args, const FittedModel& model) {
  if (args.region.value_or(RegionShape::kCube) == RegionShape::kSphere) return SphereThrough(model.design_points);
  return Region{};
}

std::string Number(const nlohmann::json& v) {
  if (!v.is_number()) return "-";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v.get<double>());
  return buf;
}

std::string Interval(const nlohmann::json& v) {
  return v.is_array() && v.size() == 2 ? "[" + Number(v[0]) + ", " + Number(v[1]) + "]" : "-";
}

std::string Settings(const nlohmann::json& settings, const std::vector<Factor>& factors) {
  std::string out;
  for (const Factor& f : factors) {
    out += (out.empty() ? "" : ", ") + f.key + " " + Number(settings["actual"].value(f.key, nlohmann::json()));
  }
  return out;
}

std::string Flags(const nlohmann::json& flags) {
  std::string out;
  for (const auto& [key, value] : flags.items()) {
    if (value.is_boolean() && value.get<bool>()) out += (out.empty() ? "" : ", ") + key;
  }
  return out.empty() ? "" : "  flags: " + out;
}

// "predicted 75.08  SE 6.05  95 % CI [..]  PI [..]" of a prediction-shaped object.
std::string PredictionText(const nlohmann::json& p) {
  return "predicted " + Number(p["predicted"]) + "  SE " + Number(p["se"]) + "  CI " + Interval(p["ci"]) + "  PI " +
         Interval(p["pi"]);
}

}  // namespace

const char* AnalyzeOptimumUsage() {
  return "  Optimum: [--goal NAME=maximize|minimize[:LOW:HIGH[:WEIGHT]]] [--goal NAME=target:LOW:TARGET:HIGH]\n"
         "           [--goal NAME=in_range:LOW:HIGH] [--importance NAME=1..5] [--region cube|sphere]\n"
         "           [--predict KEY=VALUE,KEY=VALUE...] (repeatable) [--suggest N]\n"
         "           [--constraint \"omega+0.01*theta<=4.9\"] (repeatable; natural units)\n"
         "  Unset goal limits default to the observed range (Design-Expert); the JSON gains optimum,\n"
         "  predictions and suggestions.\n";
}

bool IsAnalyzeOptimumOption(const std::string& name) {
  return name == "--goal" || name == "--importance" || name == "--region" || name == "--predict" ||
         name == "--suggest" || name == "--constraint";
}

Status ParseAnalyzeOptimumOption(const std::string& name, const std::string& value, AnalyzeOptimumArgs* out) {
  if (name == "--goal") return ParseGoalOption(value, out);
  if (name == "--importance") return ParseImportance(value, out);
  if (name == "--predict") return ParsePredict(value, out);
  if (name == "--constraint") return ParseConstraint(value, out);
  if (name == "--region") {
    StatusOr<RegionShape> shape = ParseRegionShape(value);
    if (!shape.ok()) return BadValue("--region", value, "expected cube or sphere");
    out->region = *shape;
    return Status::Ok();
  }
  if (name == "--suggest") {
    double v = 0;
    if (!ParseFiniteNumber(value, &v) || v != std::floor(v) || v < 1 || v > kMaxSuggestions) {
      return BadValue("--suggest", value, "expected an integer from 1 to 100");
    }
    out->suggest = static_cast<int>(v);
    return Status::Ok();
  }
  return InvalidArgumentError("unknown option '" + name + "'");
}

StatusOr<Region> AnalyzeRegion(const AnalyzeOptimumArgs& args, const FittedModel& model) {
  Region region = RegionOf(args, model);
  StatusOr<std::vector<LinearConstraint>> constraints = HalfSpaces(model.factors, args.constraints);
  if (!constraints.ok()) return constraints.status();
  region.constraints = std::move(constraints).value();
  return region;
}

StatusOr<nlohmann::json> AnalyzeOptimumJson(const std::vector<Dataset>& data, const std::vector<Analysis>& analyses,
                                            const AnalyzeOptimumArgs& args) {
  nlohmann::json out = nlohmann::json::object();
  if (analyses.empty() || data.size() != analyses.size()) return out;
  const FittedModel& first = analyses.front().fitted;
  const std::vector<Factor>& factors = first.factors;
  StatusOr<Region> region_or = AnalyzeRegion(args, first);
  if (!region_or.ok()) return region_or.status();
  const Region region = std::move(region_or).value();

  std::vector<ResponseGoal> responses;
  for (size_t i = 0; i < analyses.size(); ++i) {
    ResponseGoal r;
    r.name = analyses[i].response;
    r.model = analyses[i].fitted;
    for (const Observation& o : data[i].runs) {
      r.observed_min = std::isnan(r.observed_min) ? o.y : std::min(r.observed_min, o.y);
      r.observed_max = std::isnan(r.observed_max) ? o.y : std::max(r.observed_max, o.y);
    }
    responses.push_back(std::move(r));
  }
  auto find = [&](const std::string& name) -> ResponseGoal* {
    for (ResponseGoal& r : responses) {
      if (r.name == name) return &r;
    }
    return nullptr;
  };
  for (const auto& [name, spec] : args.goals) {
    ResponseGoal* r = find(name);
    if (!r) return InvalidArgumentError("--goal: no response '" + name + "'");
    const int importance = r->desirability.importance;
    r->desirability = spec;
    r->desirability.importance = importance;
  }
  for (const auto& [name, importance] : args.importance) {
    ResponseGoal* r = find(name);
    if (!r) return InvalidArgumentError("--importance: no response '" + name + "'");
    r->desirability.importance = importance;
  }

  if (!args.goals.empty() || args.region || !args.constraints.empty()) {
    OptimumRequest request;
    request.region = region;
    StatusOr<nlohmann::json> optimum = OptimumJson(responses, request);
    if (!optimum.ok()) return optimum.status();
    out["optimum"] = std::move(optimum).value();
  }
  if (!args.predict.empty()) {
    nlohmann::json predictions = nlohmann::json::array();
    for (const auto& point : args.predict) {
      StatusOr<std::vector<double>> natural = PredictPoint(factors, point);
      if (!natural.ok()) return natural.status();
      const std::vector<double> coded = ToCoded(factors, *natural);
      for (const ResponseGoal& r : responses) predictions.push_back(PredictionJson(r.name, r.model, coded, 1, 0.95));
    }
    out["predictions"] = std::move(predictions);
  }
  if (args.suggest > 0) {
    StudyState state;
    state.factors = factors;
    state.region = region;
    nlohmann::json served = nlohmann::json::array();
    std::vector<Goal> goals;
    for (const ResponseGoal& r : responses) goals.push_back(r.desirability.goal);
    const SuggestionTarget target = ChooseSuggestionTarget(goals);
    if (target.desirability) {
      // Several goals: Suggest explores the runs' overall desirability D, as GET /suggestions does.
      std::vector<DesirabilitySpec> specs;
      std::vector<std::vector<double>> values;
      for (int i : target.responses) {
        if (data[i].runs.size() != data.front().runs.size()) {
          return InvalidArgumentError("--suggest: the responses have different runs");
        }
        specs.push_back(responses[i].desirability);
        values.emplace_back();
        for (const Observation& o : data[i].runs) values.back().push_back(o.y);
        served.push_back(responses[i].name);
      }
      StatusOr<std::optional<std::vector<double>>> d = TrialDesirability(specs, values);
      if (!d.ok()) return d.status();
      state.response = "desirability";
      state.goal = Goal::kMaximize;
      for (size_t r = 0; d->has_value() && r < data.front().runs.size(); ++r) {
        state.trials.push_back({data.front().runs[r].coded, (**d)[r], false});
      }
    } else {
      const int index = target.responses.front();
      state.response = responses[index].name;
      state.goal = target.goal;
      for (const Observation& o : data[index].runs) state.trials.push_back({o.coded, o.y, false});
      state.analysis = analyses[index];
      served.push_back(state.response);
    }
    StatusOr<SuggestResult> result = Suggest(state, args.suggest);
    if (!result.ok()) return result.status();
    nlohmann::json suggestions = nlohmann::json::array();
    for (const Suggestion& s : result->suggestions) suggestions.push_back(SuggestionJson(factors, s));
    out["suggestions"] = std::move(suggestions);
    nlohmann::json summary = SuggestSummaryJson(factors, state.response, *result);
    summary["response"] = state.response;
    summary["responses"] = std::move(served);
    out["suggest"] = std::move(summary);
  }
  return out;
}

std::string AnalyzeOptimumText(const nlohmann::json& extra, const std::vector<Factor>& factors) {
  std::string out;
  if (extra.contains("optimum")) {
    const nlohmann::json& o = extra["optimum"];
    out += "\nOptimum over the " + o["region"]["shape"].get<std::string>() + " (95 % CI and PI)\n";
    for (const auto& m : o["model_optima"]) {
      out += "  " + m["response"].get<std::string>() + " model " + m["goal"].get<std::string>() + " at " +
             Settings(m["settings"], factors) + ": " + PredictionText(m) + Flags(m["flags"]) + "\n";
    }
    const nlohmann::json& d = o["desirability"];
    if (!d["solutions"].empty()) {
      const nlohmann::json& s = d["solutions"][0];
      out += "  desirability D " + Number(s["desirability"]) + " at " + Settings(s["settings"], factors) + Flags(s["flags"]) + "\n";
      for (const auto& r : s["responses"]) {
        out += "    " + r["response"].get<std::string>() + " d " + Number(r["desirability"]) + ": " + PredictionText(r) +
               "\n";
      }
    }
    if (d["capped"].get<bool>()) {
      out += "  capped: a desirability limit lies below what the model reaches (" + d["capped_responses"].dump() +
             "); see the model optimum above\n";
    }
  }
  if (extra.contains("predictions")) {
    out += "\nPredictions\n";
    for (const auto& p : extra["predictions"]) {
      out += "  " + p["response"].get<std::string>() + " at " + Settings(p["settings"], factors) + ": " + PredictionText(p) +
             Flags(p["flags"]) + "\n";
    }
  }
  if (extra.contains("suggestions")) {
    out += "\nSuggestions (" + extra["suggest"]["model"].get<std::string>() + " model)\n";
    int i = 0;
    for (const auto& s : extra["suggestions"]) {
      out += "  " + std::to_string(++i) + ". " + s["reason"].get<std::string>() + " at " + Settings(s["settings"], factors) +
             ": " + PredictionText(s) + "\n     " + s["explanation"].get<std::string>() + "\n";
    }
  }
  return out;
}

}  // namespace fieldtune
