// Factor coding helpers.
#include "core/factor.h"

#include <cassert>
#include <cmath>

namespace fieldtune {

std::string FactorLetter(int index) {
  assert(index >= 0 && index < 26);
  return std::string(1, static_cast<char>('A' + index));
}

Status ValidateFactors(const std::vector<Factor>& factors) {
  if (factors.empty()) return InvalidArgumentError("at least one factor is needed");
  if (factors.size() > 26) return InvalidArgumentError("at most 26 factors are supported");
  for (const Factor& f : factors) {
    if (f.key.empty()) return InvalidArgumentError("a factor has an empty key");
    if (!std::isfinite(f.low) || !std::isfinite(f.high)) {
      return InvalidArgumentError("factor '" + f.key + "': limits must be finite numbers");
    }
    if (!(f.low < f.high)) {
      return InvalidArgumentError("factor '" + f.key + "': low must be less than high");
    }
  }
  for (size_t i = 0; i < factors.size(); ++i) {
    for (size_t j = i + 1; j < factors.size(); ++j) {
      if (factors[i].key == factors[j].key) {
        return InvalidArgumentError("factor key '" + factors[i].key + "' is used twice");
      }
    }
  }
  return Status::Ok();
}

std::vector<double> ToCoded(const std::vector<Factor>& factors, const std::vector<double>& natural) {
  assert(factors.size() == natural.size());
  std::vector<double> out(natural.size());
  for (size_t i = 0; i < natural.size(); ++i) out[i] = factors[i].ToCoded(natural[i]);
  return out;
}

std::vector<double> ToNatural(const std::vector<Factor>& factors, const std::vector<double>& coded) {
  assert(factors.size() == coded.size());
  std::vector<double> out(coded.size());
  for (size_t i = 0; i < coded.size(); ++i) out[i] = factors[i].ToNatural(coded[i]);
  return out;
}

}  // namespace fieldtune
