// Tail probabilities and quantiles of the F and Student t distributions (Boost.Math inside the .cc). Pure; thread-safe.
// Invalid arguments (non-finite statistic, df <= 0) give NaN instead of throwing.
#pragma once

namespace fieldtune {

// P(F > f) for F ~ F(df1, df2).
double FUpperTail(double f, double df1, double df2);

// Two-sided p-value P(|T| > |t|) for T ~ t(df).
double TTwoSided(double t, double df);

// The q-quantile of t(df), q in (0, 1).
double TQuantile(double q, double df);

}  // namespace fieldtune
