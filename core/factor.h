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
  // Exact at the limits and the centre (low <-> -1, high <-> +1, mid <-> 0): mid + half-range rounds (3.39 came back
  // as 3.3899999999999997 and coded 1 as 0.9999999999999994), so a planned run's natural settings are the factor's
  // own numbers and its coded ones exactly +-1 and 0.
  double ToCoded(double natural) const {
    if (natural == low) return -1.0;
    if (natural == high) return 1.0;
    if (natural == Mid()) return 0.0;
    return (natural - Mid()) / HalfRange();
  }
  double ToNatural(double coded) const {
    if (coded == -1.0) return low;
    if (coded == 1.0) return high;
    if (coded == 0.0) return Mid();
    return Mid() + coded * HalfRange();
  }
};

// Letter of the factor at `index` in factor order: A, B, ..., Z (then the letter is not defined; see terms.h).
std::string FactorLetter(int index);

// OK when every factor has a key, finite limits and low < high; otherwise names the first bad factor.
Status ValidateFactors(const std::vector<Factor>& factors);

std::vector<double> ToCoded(const std::vector<Factor>& factors, const std::vector<double>& natural);
std::vector<double> ToNatural(const std::vector<Factor>& factors, const std::vector<double>& coded);

}  // namespace fieldtune
