// Model terms: naming, parsing, standard lists, hierarchy and model-matrix rows.
#include "core/terms.h"

#include <algorithm>
#include <cassert>
#include <cctype>
#include <cmath>
#include <map>
#include <memory>
#include <mutex>
#include <utility>

#include "core/factor.h"

namespace fieldtune {
namespace {

Term MakeTerm(int k, std::initializer_list<std::pair<int, int>> factor_powers) {
  Term t;
  t.powers.assign(k, 0);
  for (auto [factor, power] : factor_powers) t.powers[factor] += power;
  return t;
}

}  // namespace

int Term::Degree() const {
  int d = 0;
  for (int p : powers) d += p;
  return d;
}

std::string Term::Name() const {
  if (IsIntercept()) return "Intercept";
  std::string name;
  for (size_t i = 0; i < powers.size(); ++i) {
    if (powers[i] == 0) continue;
    name += FactorLetter(static_cast<int>(i));
    if (powers[i] > 1) {
      name += '^';  // appended: "^" + std::to_string(...) draws GCC 12's false -Wrestrict (bug 105329)
      name += std::to_string(powers[i]);
    }
  }
  return name;
}

double Term::Evaluate(const std::vector<double>& coded) const {
  assert(coded.size() == powers.size());
  double v = 1.0;
  for (size_t i = 0; i < powers.size(); ++i) {
    for (int p = 0; p < powers[i]; ++p) v *= coded[i];
  }
  return v;
}

bool Term::Contains(const Term& other) const {
  assert(other.powers.size() == powers.size());
  for (size_t i = 0; i < powers.size(); ++i) {
    if (other.powers[i] > powers[i]) return false;
  }
  return true;
}

const char* ModelOrderName(ModelOrder order) {
  switch (order) {
    case ModelOrder::kMean: return "mean";
    case ModelOrder::kLinear: return "linear";
    case ModelOrder::kTwoFactorInteraction: return "2fi";
    case ModelOrder::kQuadratic: return "quadratic";
    case ModelOrder::kCubic: return "cubic";
  }
  return "unknown";
}

StatusOr<ModelOrder> ParseModelOrder(const std::string& name) {
  for (ModelOrder o : {ModelOrder::kMean, ModelOrder::kLinear, ModelOrder::kTwoFactorInteraction,
                       ModelOrder::kQuadratic, ModelOrder::kCubic}) {
    if (name == ModelOrderName(o)) return o;
  }
  return InvalidArgumentError("unknown model '" + name + "' (mean, linear, 2fi, quadratic, cubic)");
}

std::vector<Term> BuildTerms(ModelOrder order, int k) {
  std::vector<Term> terms;
  terms.push_back(MakeTerm(k, {}));
  if (order == ModelOrder::kMean) return terms;
  for (int i = 0; i < k; ++i) terms.push_back(MakeTerm(k, {{i, 1}}));
  if (order == ModelOrder::kLinear) return terms;
  for (int i = 0; i < k; ++i)
    for (int j = i + 1; j < k; ++j) terms.push_back(MakeTerm(k, {{i, 1}, {j, 1}}));
  if (order == ModelOrder::kTwoFactorInteraction) return terms;
  for (int i = 0; i < k; ++i) terms.push_back(MakeTerm(k, {{i, 2}}));
  if (order == ModelOrder::kQuadratic) return terms;
  // Cubic (Design-Expert order): three-factor interactions, then A^2B, A^2C, AB^2, ..., then pure cubes.
  for (int i = 0; i < k; ++i)
    for (int j = i + 1; j < k; ++j)
      for (int l = j + 1; l < k; ++l) terms.push_back(MakeTerm(k, {{i, 1}, {j, 1}, {l, 1}}));
  // Then, per first factor i: A^2B, A^2C, ... (i squared), then AB^2, AC^2, ... (the later factor squared).
  for (int i = 0; i < k; ++i) {
    for (int j = i + 1; j < k; ++j) terms.push_back(MakeTerm(k, {{i, 2}, {j, 1}}));
    for (int j = i + 1; j < k; ++j) terms.push_back(MakeTerm(k, {{i, 1}, {j, 2}}));
  }
  for (int i = 0; i < k; ++i) terms.push_back(MakeTerm(k, {{i, 3}}));
  return terms;
}

const std::vector<Term>& StandardTerms(ModelOrder order, int k) {
  static std::mutex mu;
  static std::map<std::pair<ModelOrder, int>, std::unique_ptr<const std::vector<Term>>> lists;
  std::lock_guard<std::mutex> lock(mu);
  std::unique_ptr<const std::vector<Term>>& list = lists[{order, k}];
  if (!list) list = std::make_unique<const std::vector<Term>>(BuildTerms(order, k));
  return *list;  // never moved: the map holds it by pointer
}

StatusOr<Term> ParseTerm(const std::string& raw, int k) {
  std::string name;
  for (char c : raw)
    if (!std::isspace(static_cast<unsigned char>(c))) name += c;
  Term t;
  t.powers.assign(k, 0);
  if (name == "1" || name == "Intercept" || name == "intercept") return t;
  if (name.empty()) return InvalidArgumentError("empty term name");
  size_t i = 0;
  while (i < name.size()) {
    char c = name[i];
    if (c < 'A' || c >= 'A' + k) {
      return InvalidArgumentError("term '" + raw + "': '" + std::string(1, c) +
                                  "' is not a factor letter (A.." + FactorLetter(k - 1) + ")");
    }
    int factor = c - 'A';
    ++i;
    int power = 1;
    if (i < name.size() && name[i] == '^') {
      ++i;
      size_t start = i;
      while (i < name.size() && std::isdigit(static_cast<unsigned char>(name[i]))) ++i;
      if (i == start) return InvalidArgumentError("term '" + raw + "': '^' must be followed by a power");
      power = std::stoi(name.substr(start, i - start));
      if (power < 1 || power > 9) return InvalidArgumentError("term '" + raw + "': power out of range");
    }
    t.powers[factor] += power;
  }
  return t;
}

StatusOr<std::vector<Term>> ParseTermList(const std::string& list, int k) {
  std::vector<Term> terms;
  std::string token;
  auto flush = [&]() -> Status {
    if (token.empty()) return Status::Ok();
    StatusOr<Term> t = ParseTerm(token, k);
    token.clear();
    if (!t.ok()) return t.status();
    if (std::find(terms.begin(), terms.end(), *t) != terms.end()) {
      return InvalidArgumentError("term '" + t->Name() + "' is listed twice");
    }
    terms.push_back(*t);
    return Status::Ok();
  };
  for (char c : list) {
    if (c == ',' || c == ' ' || c == '+' || c == ';') {
      FIELDTUNE_RETURN_IF_ERROR(flush());
    } else {
      token += c;
    }
  }
  FIELDTUNE_RETURN_IF_ERROR(flush());
  Term intercept;
  intercept.powers.assign(k, 0);
  auto it = std::find(terms.begin(), terms.end(), intercept);
  if (it == terms.end()) {
    terms.insert(terms.begin(), intercept);
  } else if (it != terms.begin()) {
    terms.erase(it);
    terms.insert(terms.begin(), intercept);
  }
  return terms;
}

std::vector<Term> MakeHierarchical(const std::vector<Term>& terms) {
  std::vector<Term> out;
  auto add = [&](const Term& t, auto&& self) -> void {
    if (std::find(out.begin(), out.end(), t) != out.end()) return;
    // Add every parent obtained by lowering one power by one, first.
    for (size_t i = 0; i < t.powers.size(); ++i) {
      if (t.powers[i] == 0) continue;
      Term parent = t;
      parent.powers[i] -= 1;
      self(parent, self);
    }
    out.push_back(t);
  };
  for (const Term& t : terms) add(t, add);
  return out;
}

std::vector<double> ModelRow(const std::vector<Term>& terms, const std::vector<double>& coded) {
  std::vector<double> row(terms.size());
  for (size_t j = 0; j < terms.size(); ++j) row[j] = terms[j].Evaluate(coded);
  return row;
}

}  // namespace fieldtune
