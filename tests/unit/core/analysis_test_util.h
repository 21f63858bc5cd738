// Helpers for the analysis tests: a small CSV fixture reader, dataset building and "rounds to the printed digits"
// assertions that print expected vs actual. Test-only; thread-compatible.
#pragma once

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/analysis.h"

namespace fieldtune::testing_util {

// A CSV fixture from tests/data: lines starting with '#' are comments, the first other line is the header.
struct Table {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  int Column(const std::string& name) const {
    for (size_t i = 0; i < header.size(); ++i)
      if (header[i] == name) return static_cast<int>(i);
    ADD_FAILURE() << "fixture has no column " << name;
    return 0;
  }
  double Number(size_t row, const std::string& name) const { return std::stod(rows[row][Column(name)]); }
};

inline Table ReadFixture(const std::string& file) {
  Table t;
  std::ifstream in(std::string(FIELDTUNE_TEST_DATA) + "/" + file);
  EXPECT_TRUE(in.good()) << "cannot open fixture " << file;
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> cells;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) cells.push_back(cell);
    if (t.header.empty()) {
      t.header = cells;
    } else {
      t.rows.push_back(cells);
    }
  }
  return t;
}

// Builds a dataset from fixture columns: natural factor values coded with `factors`, optional block column.
inline Dataset MakeDataset(const Table& t, const std::vector<Factor>& factors, const std::vector<std::string>& columns,
                           const std::string& response, const std::string& block_column = "") {
  Dataset d;
  d.factors = factors;
  d.response = response;
  for (size_t r = 0; r < t.rows.size(); ++r) {
    Observation o;
    for (size_t j = 0; j < factors.size(); ++j) o.coded.push_back(factors[j].ToCoded(t.Number(r, columns[j])));
    o.y = t.Number(r, response);
    o.run = static_cast<int>(r) + 1;
    if (!block_column.empty()) {
      const std::string& b = t.rows[r][t.Column(block_column)];
      auto it = std::find(d.block_names.begin(), d.block_names.end(), b);
      if (it == d.block_names.end()) {
        d.block_names.push_back(b);
        it = d.block_names.end() - 1;
      }
      o.block = static_cast<int>(it - d.block_names.begin());
    }
    d.runs.push_back(o);
  }
  return d;
}

inline const AnovaRow* FindRow(const Analysis& a, const std::string& source) {
  for (const AnovaRow& r : a.anova)
    if (r.source == source) return &r;
  ADD_FAILURE() << "no ANOVA row " << source;
  return nullptr;
}

inline const CoefficientRow* FindCoefficient(const Analysis& a, const std::string& term) {
  for (const CoefficientRow& r : a.coefficients)
    if (r.term == term) return &r;
  ADD_FAILURE() << "no coefficient " << term;
  return nullptr;
}

// Asserts that `actual` rounded to `decimals` places prints as `expected` (the published, rounded number). An exact
// tie prints either way: the table rounds the exact value (the seed's B SS is 25^2 / 8 = 78.125, printed 78.13) and a
// floating-point sum lands within kTieSlack on either side of it (78.124999999999901 with exactly coded +-1 runs).
inline void ExpectPrintsAs(const std::string& what, double actual, double expected, int decimals) {
  const double scale = std::pow(10.0, decimals);
  double rounded = std::round(actual * scale) / scale;
  constexpr double kRoundingSlack = 1e-9;  // representation error of the printed decimal only
  constexpr double kTieSlack = 1e-9;       // in units of the last printed place
  const double below = std::floor(actual * scale);
  if (std::abs(actual * scale - below - 0.5) < kTieSlack && std::abs((below + 1) / scale - expected) < kRoundingSlack) {
    rounded = (below + 1) / scale;  // the tie, rounded up as the table did
  }
  EXPECT_NEAR(rounded, expected, kRoundingSlack)
      << what << ": expected " << expected << " (" << decimals << " dp), actual " << actual;
}

// Asserts that `actual` truncated (not rounded) to `decimals` places is `expected` (for tables printed by truncation).
inline void ExpectTruncatesTo(const std::string& what, double actual, double expected, int decimals) {
  const double scale = std::pow(10.0, decimals);
  const double truncated = std::trunc(actual * scale) / scale;
  constexpr double kRoundingSlack = 1e-9;
  EXPECT_NEAR(truncated, expected, kRoundingSlack)
      << what << ": expected " << expected << " (truncated to " << decimals << " dp), actual " << actual;
}

inline void ExpectClose(const std::string& what, double actual, double expected, double tolerance) {
  EXPECT_NEAR(actual, expected, tolerance) << what << ": expected " << expected << ", actual " << actual
                                           << ", tolerance " << tolerance;
}

inline bool HasWarningContaining(const Analysis& a, const std::string& text) {
  for (const std::string& w : a.warnings)
    if (w.find(text) != std::string::npos) return true;
  return false;
}

}  // namespace fieldtune::testing_util
