// Rounding settings to a factor's resolution (core/setting_step.h).
#include "core/setting_step.h"

#include <algorithm>
#include <cmath>

namespace fieldtune {
namespace {

constexpr int kMaxDecimals = 12;
constexpr double kGridTolerance = 1e-9;  // relative to the step: a typed 2.62 is on the 0.01 grid
// A step times 10^d this close to a whole number has d decimals: far above the rounding of a typed decimal (0.01 * 100
// is 1 + 2e-16), far below a step without a short decimal (1/3 * 10^d is always a third away).
constexpr double kDecimalTolerance = 1e-6;

}  // namespace

int StepDecimals(double step) {
  if (!std::isfinite(step) || !(step > 0)) return -1;
  double scale = 1.0;
  for (int d = 0; d <= kMaxDecimals; ++d, scale *= 10.0) {
    const double scaled = step * scale;
    if (std::abs(scaled - std::round(scaled)) <= kDecimalTolerance) return d;
  }
  return -1;
}

double RoundToStep(double natural, double step) {
  if (!std::isfinite(step) || !(step > 0) || !std::isfinite(natural)) return natural;
  const double multiples = std::round(natural / step);
  const int d = StepDecimals(step);
  if (d < 0) return multiples * step;
  // multiples * (step in units of 10^-d) is an integer exactly representable here; one division by the exact power
  // of ten then gives the double nearest the decimal (IEEE division is correctly rounded).
  const double scale = std::pow(10.0, d);
  const double units = std::round(step * scale);
  const double integer = multiples * units;
  if (std::abs(integer) >= 9007199254740992.0) return multiples * step;  // beyond 2^53: no exact integer
  return integer / scale;
}

bool OnStepGrid(double natural, double step) {
  if (!std::isfinite(step) || !(step > 0) || !std::isfinite(natural)) return false;
  const double multiples = natural / step;
  return std::abs(multiples - std::round(multiples)) <= kGridTolerance * std::max(1.0, std::abs(multiples));
}

}  // namespace fieldtune
