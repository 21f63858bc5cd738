// F, t, chi-squared and normal distributions through Boost.Math, with NaN (never an exception) for undefined arguments.
#include "core/distributions.h"

#include <cmath>
#include <limits>

// Boost 1.74's unchecked_factorial keeps its table in a non-static constexpr local when it may: g++ then rebuilds the
// 171 long doubles on the stack at every call, and the incomplete beta's BGRAT series calls it in a double loop (a
// quarter of every p-value's cost). Without C++14 constexpr it uses a static table: the same values, built once.
// Only this file includes Boost.Math, so every use of it sees the same definition.
#define BOOST_NO_CXX14_CONSTEXPR
#include <boost/math/distributions/chi_squared.hpp>
#include <boost/math/distributions/fisher_f.hpp>
#include <boost/math/distributions/normal.hpp>
#include <boost/math/distributions/students_t.hpp>

namespace fieldtune {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Boost reports domain errors by returning NaN under this policy instead of throwing, and works in double rather than
// promoting to long double (x87 pow/exp in the incomplete beta made the p-values a third of an analysis' time; double
// keeps about 15 significant digits, beyond what any table or R output here is compared to).
using NoThrowPolicy = boost::math::policies::policy<
    boost::math::policies::domain_error<boost::math::policies::ignore_error>,
    boost::math::policies::overflow_error<boost::math::policies::ignore_error>,
    boost::math::policies::evaluation_error<boost::math::policies::ignore_error>,
    boost::math::policies::promote_double<false>>;

}  // namespace

double FUpperTail(double f, double df1, double df2) {
  if (!std::isfinite(f) || !(df1 > 0) || !(df2 > 0)) return kNaN;
  if (f <= 0) return 1.0;
  boost::math::fisher_f_distribution<double, NoThrowPolicy> dist(df1, df2);
  return boost::math::cdf(boost::math::complement(dist, f));
}

double TTwoSided(double t, double df) {
  if (!std::isfinite(t) || !(df > 0)) return kNaN;
  boost::math::students_t_distribution<double, NoThrowPolicy> dist(df);
  return 2.0 * boost::math::cdf(boost::math::complement(dist, std::fabs(t)));
}

double TQuantile(double q, double df) {
  if (!(q > 0 && q < 1) || !(df > 0)) return kNaN;
  boost::math::students_t_distribution<double, NoThrowPolicy> dist(df);
  return boost::math::quantile(dist, q);
}

double ChiSquaredUpperTail(double x, double df) {
  if (!std::isfinite(x) || !(df > 0)) return kNaN;
  if (x <= 0) return 1.0;
  boost::math::chi_squared_distribution<double, NoThrowPolicy> dist(df);
  return boost::math::cdf(boost::math::complement(dist, x));
}

double NormalTwoSided(double z) {
  if (!std::isfinite(z)) return kNaN;
  // erfc keeps the far tail's relative accuracy (1 - cdf would round to 0 beyond |z| ~ 8).
  return std::erfc(std::fabs(z) / std::sqrt(2.0));
}

double NormalQuantile(double q) {
  if (!(q > 0 && q < 1)) return kNaN;
  boost::math::normal_distribution<double, NoThrowPolicy> dist(0.0, 1.0);
  return boost::math::quantile(dist, q);
}

}  // namespace fieldtune
