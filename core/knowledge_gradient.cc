// The discrete knowledge gradient (core/knowledge_gradient.h): the upper envelope of the lines a_i + b_i z, then
// E[max] - max a = sum over the envelope's breakpoints c_j of (b_{j+1} - b_j) f(-|c_j|), f(z) = z Phi(z) + phi(z).
#include "core/knowledge_gradient.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <numeric>

namespace fieldtune {
namespace {

double NormalPdf(double z) { return std::exp(-0.5 * z * z) / std::sqrt(2.0 * std::numbers::pi); }
double NormalCdf(double z) { return 0.5 * std::erfc(-z / std::numbers::sqrt2); }

}  // namespace

double DiscreteKnowledgeGradient(const std::vector<double>& a, const std::vector<double>& b) {
  const size_t m = std::min(a.size(), b.size());
  if (m < 2) return 0.0;
  std::vector<size_t> order(m);
  std::iota(order.begin(), order.end(), size_t{0});
  // By slope, and for equal slopes the higher line last (it alone can be on the envelope).
  std::sort(order.begin(), order.end(), [&](size_t i, size_t j) { return b[i] != b[j] ? b[i] < b[j] : a[i] < a[j]; });
  std::vector<size_t> hull;   // lines on the upper envelope, slopes increasing
  std::vector<double> cross;  // cross[j]: the z where hull[j] overtakes hull[j - 1] (cross[0] = -inf)
  for (size_t idx = 0; idx < m; ++idx) {
    const size_t j = order[idx];
    if (idx + 1 < m && b[order[idx + 1]] == b[j]) continue;  // a higher line with the same slope follows
    while (!hull.empty()) {
      const size_t i = hull.back();
      const double c = (a[i] - a[j]) / (b[j] - b[i]);
      if (hull.size() > 1 && c <= cross.back()) {
        hull.pop_back();
        cross.pop_back();
        continue;
      }
      hull.push_back(j);
      cross.push_back(c);
      break;
    }
    if (hull.empty()) {
      hull.push_back(j);
      cross.push_back(-std::numeric_limits<double>::infinity());
    }
  }
  double kg = 0.0;
  for (size_t j = 1; j < hull.size(); ++j) {
    const double z = -std::abs(cross[j]);
    kg += (b[hull[j]] - b[hull[j - 1]]) * (z * NormalCdf(z) + NormalPdf(z));
  }
  return std::max(kg, 0.0);
}

}  // namespace fieldtune
