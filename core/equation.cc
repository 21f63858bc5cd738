// The coded equation as text and its exact expansion into natural units.
#include "core/equation.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>

namespace fieldtune {
namespace {

// Coded coefficients: at least 2 decimals and at least 3 significant digits (Design-Expert shows "+6.63").
constexpr int kCodedMinDecimals = 2;
constexpr int kCodedSignificant = 3;
// Actual coefficients carry more digits: their terms cancel strongly, so 6 significant digits.
constexpr int kActualSignificant = 6;
constexpr int kMaxDecimals = 15;
// Relative nudge so that a decimal tie (6.625 -> 6.63) rounds away from zero as a calculator does,
// not to even as printf does with the exact binary value.
constexpr double kTieNudge = 1e-12;

int MagnitudeOf(double v) { return static_cast<int>(std::floor(std::log10(std::abs(v)))); }

// 10^d for d in 0 .. kMaxDecimals: exact doubles, as std::pow(10.0, d) returns them.
constexpr double kPowersOfTen[kMaxDecimals + 1] = {1e0, 1e1, 1e2,  1e3,  1e4,  1e5,  1e6,  1e7,
                                                   1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15};

// "+6.63" / "-3.13": fixed notation with `decimals` (0 .. kMaxDecimals) decimals, ties away from zero, sign always
// shown. std::to_chars prints exactly what printf's "%.*f" prints, without the format parsing and locale.
std::string FormatSigned(double v, int decimals) {
  if (!std::isfinite(v)) return v != v ? "+nan" : (v > 0 ? "+inf" : "-inf");
  const double p10 = kPowersOfTen[decimals];
  double rounded = std::round(std::abs(v) * p10 * (1 + kTieNudge)) / p10;
  const bool negative = v < 0 && rounded != 0;
  char buf[352];  // the longest fixed form of a double (1.8e308) with 15 decimals, and the sign
  buf[0] = negative ? '-' : '+';
  const std::to_chars_result end = std::to_chars(buf + 1, buf + sizeof buf, rounded, std::chars_format::fixed, decimals);
  return std::string(buf, end.ptr);
}

// x^e for a small exponent: x itself for 0 and 1 (exactly what std::pow gives there), std::pow otherwise.
double SmallPower(double x, int e) { return e == 0 ? 1.0 : e == 1 ? x : std::pow(x, e); }

std::string FormatWithDigits(double v, int significant, int min_decimals) {
  int decimals = min_decimals;
  if (v != 0 && std::isfinite(v)) decimals = std::max(min_decimals, significant - 1 - MagnitudeOf(v));
  if (decimals > kMaxDecimals || (v != 0 && std::abs(v) >= 1e15)) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%+.*e", significant - 1, v);
    return buf;
  }
  return FormatSigned(v, decimals);
}

// "omega", "omega*theta", "omega^2*theta" from powers over factor keys.
std::string NaturalName(const std::vector<int>& powers, const std::vector<Factor>& factors) {
  std::string name;
  for (size_t i = 0; i < powers.size(); ++i) {
    if (powers[i] == 0) continue;
    if (!name.empty()) name += '*';
    name += factors[i].key;
    if (powers[i] > 1) {
      name += '^';
      name += std::to_string(powers[i]);
    }
  }
  return name.empty() ? "Intercept" : name;
}

double Binomial(int n, int r) {
  double c = 1;
  for (int i = 1; i <= r; ++i) c = c * (n - r + i) / i;
  return c;
}

// Powers up to kPackedPowerLimit - 1 over at most kPackedFactors factors pack into one integer per monomial, so that
// the expansion finds its monomials by one comparison each.
constexpr int kPackedPowerBits = 4;
constexpr int kPackedPowerLimit = 1 << kPackedPowerBits;
constexpr size_t kPackedFactors = 64 / kPackedPowerBits;
constexpr std::uint64_t kUnpacked = ~std::uint64_t{0};

std::uint64_t PackPowers(const std::vector<int>& powers) {
  if (powers.size() > kPackedFactors) return kUnpacked;
  std::uint64_t key = 0;
  for (size_t i = 0; i < powers.size(); ++i) {
    if (powers[i] < 0 || powers[i] >= kPackedPowerLimit) return kUnpacked;
    key |= static_cast<std::uint64_t>(powers[i]) << (kPackedPowerBits * i);
  }
  return key;
}

struct Monomial {
  std::vector<int> powers;
  double coefficient = 0;
  bool in_model = false;  // the coded model has a term with these powers
  std::uint64_t key = kUnpacked;  // PackPowers(powers)
};

int FindOrAdd(std::vector<Monomial>& poly, const std::vector<int>& powers) {
  const std::uint64_t key = PackPowers(powers);
  for (size_t i = 0; i < poly.size(); ++i) {
    if (key != kUnpacked ? poly[i].key == key : poly[i].powers == powers) return static_cast<int>(i);
  }
  poly.push_back({powers, 0.0, false, key});
  return static_cast<int>(poly.size()) - 1;
}

// Per factor i, alpha_i^e and beta_i^e (the coded value is alpha_i x_i + beta_i) for e = 0 .. max_power, each computed
// once, as SmallPower gives it.
struct FactorPowers {
  int stride = 0;
  std::vector<double> alpha, beta;  // [i * stride + e]
  FactorPowers(const std::vector<Factor>& factors, int max_power) : stride(max_power + 1) {
    alpha.resize(factors.size() * stride);
    beta.resize(factors.size() * stride);
    for (size_t i = 0; i < factors.size(); ++i) {
      const double a = 1.0 / factors[i].HalfRange();
      const double b = -factors[i].Mid() / factors[i].HalfRange();
      for (int e = 0; e <= max_power; ++e) {
        alpha[i * stride + e] = SmallPower(a, e);
        beta[i * stride + e] = SmallPower(b, e);
      }
    }
  }
};

// Adds estimate * prod_i ((x_i - m_i)/h_i)^p_i, expanded binomially per factor, to `poly`.
void AddExpanded(const std::vector<int>& powers, double estimate, const FactorPowers& pw, std::vector<Monomial>& poly) {
  const size_t k = powers.size();
  std::vector<int> q(k, 0);  // exponent of x_i taken from (alpha_i x_i + beta_i)^p_i
  while (true) {
    double c = estimate;
    for (size_t i = 0; i < k; ++i) {
      c *= Binomial(powers[i], q[i]) * pw.alpha[i * pw.stride + q[i]] * pw.beta[i * pw.stride + powers[i] - q[i]];
    }
    poly[FindOrAdd(poly, q)].coefficient += c;
    size_t i = 0;
    while (i < k && q[i] == powers[i]) q[i++] = 0;
    if (i == k) break;
    ++q[i];
  }
}

}  // namespace

Equation BuildEquation(const std::string& response, const std::vector<Factor>& factors, const std::vector<Term>& terms,
                       const std::vector<double>& estimates) {
  Equation eq;
  const size_t n = std::min(terms.size(), estimates.size());
  const size_t k = factors.size();
  eq.coded = response + " =";
  for (size_t t = 0; t < n; ++t) {
    eq.coded += ' ';
    eq.coded += FormatWithDigits(estimates[t], kCodedSignificant, kCodedMinDecimals);
    if (!terms[t].IsIntercept()) {
      eq.coded += '*';
      eq.coded += terms[t].Name();
    }
  }

  // Natural polynomial: intercept first, then the monomials of the coded terms in model order, then any
  // lower-order monomial the expansion creates that the (non-hierarchical) model does not list.
  std::vector<Monomial> poly;
  poly.push_back({std::vector<int>(k, 0), 0.0, true, PackPowers(std::vector<int>(k, 0))});
  for (size_t t = 0; t < n; ++t) {
    if (terms[t].powers.size() != k) continue;
    poly[FindOrAdd(poly, terms[t].powers)].in_model = true;
  }
  const size_t listed = poly.size();
  int max_power = 0;
  for (size_t t = 0; t < n; ++t) {
    if (terms[t].powers.size() != k) continue;
    for (int p : terms[t].powers) max_power = std::max(max_power, p);
  }
  const FactorPowers powers(factors, max_power);
  for (size_t t = 0; t < n; ++t) {
    if (terms[t].powers.size() != k) continue;
    AddExpanded(terms[t].powers, estimates[t], powers, poly);
  }
  std::vector<Monomial> extra(poly.begin() + static_cast<long>(listed), poly.end());
  poly.resize(listed);
  std::stable_sort(extra.begin(), extra.end(), [](const Monomial& a, const Monomial& b) {
    int da = 0, db = 0;
    for (int p : a.powers) da += p;
    for (int p : b.powers) db += p;
    return da != db ? da < db : a.powers > b.powers;
  });
  for (const Monomial& m : extra) {
    if (m.coefficient != 0) poly.push_back(m);
  }

  eq.actual = response + " =";
  for (const Monomial& m : poly) {
    const std::string name = NaturalName(m.powers, factors);
    eq.actual_terms.push_back(name);
    eq.actual_coefficients.push_back(m.coefficient);
    eq.actual += ' ';
    eq.actual += FormatWithDigits(m.coefficient, kActualSignificant, 0);
    if (name != "Intercept") {
      eq.actual += '*';
      eq.actual += name;
    }
  }
  return eq;
}

}  // namespace fieldtune
