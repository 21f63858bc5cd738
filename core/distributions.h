// Tail probabilities and quantiles of the F, Student t, chi-squared and normal distributions (Boost.Math inside the .cc). Pure; thread-safe.
// Invalid arguments (non-finite statistic, df <= 0) give NaN instead of throwing.
#pragma once

namespace fieldtune {

// P(F > f) for F ~ F(df1, df2).
double FUpperTail(double f, double df1, double df2);

// Two-sided p-value P(|T| > |t|) for T ~ t(df).
double TTwoSided(double t, double df);

// The q-quantile of t(df), q in (0, 1).
double TQuantile(double q, double df);

// P(X > x) for X ~ chi-squared(df).
double ChiSquaredUpperTail(double x, double df);

// Two-sided p-value P(|Z| > |z|) for Z ~ N(0, 1).
double NormalTwoSided(double z);

// The q-quantile of N(0, 1), q in (0, 1).
double NormalQuantile(double q);

}  // namespace fieldtune
