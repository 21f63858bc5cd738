// CSV table -> Dataset for the analyze command.
#include "server/cli/analyze_dataset.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <sstream>

#include "core/terms.h"

namespace fieldtune {
namespace {

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::string ColumnList(const CsvTable& table) {
  std::string out;
  for (size_t i = 0; i < table.header.size(); ++i) out += (i ? ", " : "") + table.header[i];
  return out;
}

StatusOr<int> FindColumn(const CsvTable& table, const std::string& column, const std::string& role) {
  int index = table.ColumnIndex(column);
  if (index < 0) {
    return InvalidArgumentError(role + "column '" + column + "' not found (columns: " + ColumnList(table) + ")");
  }
  return index;
}

// The "trial_id", "std" or "run" column (in that order of preference), or -1. An export of the server
// (GET /studies/{id}/export.csv) numbers its rows by trial_id, as GET /model's diagnostics do.
int RunColumn(const CsvTable& table) {
  for (const char* name : {"trial_id", "std", "run"}) {
    for (size_t i = 0; i < table.header.size(); ++i) {
      if (Lower(table.header[i]) == name) return static_cast<int>(i);
    }
  }
  return -1;
}

std::string Fixed(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

}  // namespace

CsvTable WithoutExcludedRows(const CsvTable& table, int* dropped) {
  *dropped = 0;
  int col = -1;
  for (size_t i = 0; i < table.header.size(); ++i) {
    if (Lower(table.header[i]) == "excluded") col = static_cast<int>(i);
  }
  if (col < 0) return table;
  CsvTable out;
  out.header = table.header;
  for (size_t r = 0; r < table.rows.size(); ++r) {
    if (Lower(table.rows[r][col]) == "true") {
      ++*dropped;
      continue;
    }
    out.rows.push_back(table.rows[r]);
    out.lines.push_back(table.lines[r]);
  }
  return out;
}

StatusOr<Dataset> BuildDataset(const CsvTable& table, const AnalyzeArgs& args) {
  Dataset data;
  data.response = args.response.key;
  std::vector<std::vector<double>> natural;
  for (const FactorSpec& f : args.factors) {
    StatusOr<int> col = FindColumn(table, f.column, "factor '" + f.factor.key + "': ");
    if (!col.ok()) return col.status();
    StatusOr<std::vector<double>> values = NumericColumn(table, *col);
    if (!values.ok()) return values.status();
    if (!values->empty() && std::all_of(values->begin(), values->end(), [&](double v) { return v == values->front(); })) {
      return InvalidArgumentError("factor '" + f.factor.key + "': column '" + f.column + "' has the same value " +
                                  table.rows[0][*col] + " in every run, so the design is singular in " +
                                  f.factor.key + " and no effect of it can be estimated");
    }
    natural.push_back(std::move(values).value());
    data.factors.push_back(f.factor);
  }
  StatusOr<int> y_col = FindColumn(table, args.response.column, "response '" + args.response.key + "': ");
  if (!y_col.ok()) return y_col.status();
  StatusOr<std::vector<double>> y = NumericColumn(table, *y_col);
  if (!y.ok()) return y.status();

  std::vector<int> block_of_row(table.rows.size(), 0);
  if (!args.block_column.empty()) {
    StatusOr<int> b_col = FindColumn(table, args.block_column, "block ");
    if (!b_col.ok()) return b_col.status();
    for (size_t r = 0; r < table.rows.size(); ++r) {
      const std::string& name = table.rows[r][*b_col];
      auto it = std::find(data.block_names.begin(), data.block_names.end(), name);
      block_of_row[r] = static_cast<int>(it - data.block_names.begin());
      if (it == data.block_names.end()) data.block_names.push_back(name);
    }
  }

  const int run_col = RunColumn(table);
  for (size_t r = 0; r < table.rows.size(); ++r) {
    Observation obs;
    for (size_t f = 0; f < data.factors.size(); ++f) obs.coded.push_back(data.factors[f].ToCoded(natural[f][r]));
    obs.y = (*y)[r];
    obs.block = block_of_row[r];
    obs.run = static_cast<int>(r + 1);
    if (run_col >= 0) {
      double run = 0;
      if (!ParseFiniteNumber(table.rows[r][run_col], &run) || run < 1 || run != std::floor(run) || run > 1e9) {
        return InvalidArgumentError("row " + std::to_string(r + 1) + " (line " + std::to_string(table.lines[r]) +
                                    "), column '" + table.header[run_col] + "': '" + table.rows[r][run_col] +
                                    "' is not a run number (a positive integer)");
      }
      obs.run = static_cast<int>(run);
    }
    data.runs.push_back(std::move(obs));
  }
  return data;
}

StatusOr<BinomialDataset> BuildBinomialDataset(const CsvTable& table, const AnalyzeArgs& args, Dataset* base) {
  const size_t n = base->runs.size();
  std::vector<double> attempts(n);
  const int attempts_col = table.ColumnIndex(args.binomial.attempts);
  double constant = 0;
  if (attempts_col >= 0) {
    StatusOr<std::vector<double>> values = NumericColumn(table, attempts_col);
    if (!values.ok()) return values.status();
    attempts = std::move(values).value();
  } else if (ParseFiniteNumber(args.binomial.attempts, &constant)) {
    attempts.assign(n, constant);
  } else {
    return InvalidArgumentError("attempts column '" + args.binomial.attempts + "' not found (columns: " +
                                ColumnList(table) + ")");
  }
  const bool counts = !args.binomial.successes_column.empty();
  BinomialDataset out;
  out.factors = base->factors;
  out.response = base->response;
  for (size_t r = 0; r < n; ++r) {
    Observation& o = base->runs[r];
    const std::string where = "row " + std::to_string(r + 1) + " (line " + std::to_string(table.lines[r]) + ")";
    if (!(attempts[r] > 0)) {
      return InvalidArgumentError(where + ": attempts " + Fixed(attempts[r]) +
                                  ": a run needs at least one attempt (a run with 0 attempts has no rate)");
    }
    const double successes = counts ? o.y : o.y / 100.0 * attempts[r];
    if (successes < 0 || successes > attempts[r] * (1 + 1e-12)) {
      const std::string what = counts ? "successes " + Fixed(successes) : "rate " + Fixed(o.y) + " %";
      const std::string range = counts ? Fixed(attempts[r]) + " attempts" : std::string("100 %");
      return InvalidArgumentError(where + ": " + what + " is outside 0.." + range);
    }
    out.runs.push_back({o.coded, std::min(successes, attempts[r]), attempts[r], o.run});
    if (counts) o.y = 100.0 * successes / attempts[r];
  }
  return out;
}

int CountModelParameters(const AnalysisOptions& options, int k, int blocks) {
  const size_t terms = options.model.terms.empty() ? BuildTerms(options.model.order, k).size()
                                                   : options.model.terms.size();
  return static_cast<int>(terms) + std::max(0, blocks - 1);
}

}  // namespace fieldtune
