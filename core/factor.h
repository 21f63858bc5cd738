// Continuous factors and the coded <-> natural transform, coded = (x - mid) / half-range. Value types; thread-compatible.
#pragma once

#include <string>
#include <vector>

#include "core/status.h"

namespace fieldtune {

struct Factor {
  std::string key;    // machine name, e.g. "omega"
  std::string label;  // any UTF-8, e.g. "主动手指角速度"; defaults to key
  std::string unit;   // e.g. "rad/s"
  double low = -1.0;  // natural value at coded -1
  double high = 1.0;  // natural value at coded +1

  double Mid() const { return 0.5 * (low + high); }
  double HalfRange() const { return 0.5 * (high - low); }
  double ToCoded(double natural) const { return (natural - Mid()) / HalfRange(); }
  double ToNatural(double coded) const { return Mid() + coded * HalfRange(); }
};

// Letter of the factor at `index` in factor order: A, B, ..., Z (then the letter is not defined; see terms.h).
std::string FactorLetter(int index);

// OK when every factor has a key, finite limits and low < high; otherwise names the first bad factor.
Status ValidateFactors(const std::vector<Factor>& factors);

std::vector<double> ToCoded(const std::vector<Factor>& factors, const std::vector<double>& natural);
std::vector<double> ToNatural(const std::vector<Factor>& factors, const std::vector<double>& coded);

}  // namespace fieldtune
