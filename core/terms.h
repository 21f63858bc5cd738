// Polynomial model terms (A, AB, A^2, A^2B, ABC, ...) and model-matrix rows in coded units. Value types;
// thread-compatible (StandardTerms is thread-safe).
#pragma once

#include <string>
#include <vector>

#include "core/status.h"

namespace fieldtune {

// One monomial: powers[i] is the exponent of factor i. All zeros is the intercept.
struct Term {
  std::vector<int> powers;

  int Degree() const;
  bool IsIntercept() const { return Degree() == 0; }
  // "Intercept", "A", "AB", "A^2", "A^2B", "ABC" (letters in factor order, exponent after '^').
  std::string Name() const;
  double Evaluate(const std::vector<double>& coded) const;
  // True when every factor power of `other` is <= this one's (other "is contained in" this term).
  bool Contains(const Term& other) const;
  bool operator==(const Term& other) const { return powers == other.powers; }
};

enum class ModelOrder { kMean, kLinear, kTwoFactorInteraction, kQuadratic, kCubic };

const char* ModelOrderName(ModelOrder order);  // "mean", "linear", "2fi", "quadratic", "cubic"
StatusOr<ModelOrder> ParseModelOrder(const std::string& name);

// The standard term list for `order` over `k` factors, in Design-Expert order:
// Intercept; A, B, ...; AB, AC, ..., BC, ...; A^2, B^2, ...; ABC, A^2B, A^2C, AB^2, ..., A^3, B^3, ...
std::vector<Term> BuildTerms(ModelOrder order, int k);
// The same list, built once per (order, k) and kept for the life of the program (an analysis looks the standard
// lists up many times). Thread-safe.
const std::vector<Term>& StandardTerms(ModelOrder order, int k);

// Parses "A^2B" (or "Intercept"/"1") for `k` factors.
StatusOr<Term> ParseTerm(const std::string& name, int k);
// Parses a comma- or space-separated list; the intercept is added first when missing.
StatusOr<std::vector<Term>> ParseTermList(const std::string& list, int k);

// Adds the lower-order terms each term needs (hierarchy), keeping the given order and
// putting added terms before the first term that needs them. Returns the hierarchical list.
std::vector<Term> MakeHierarchical(const std::vector<Term>& terms);

// One row of the model matrix for coded settings `coded`.
std::vector<double> ModelRow(const std::vector<Term>& terms, const std::vector<double>& coded);

}  // namespace fieldtune
