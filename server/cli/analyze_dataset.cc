// CSV table -> Dataset for the analyze command.
#include "server/cli/analyze_dataset.h"

#include <algorithm>
#include <cctype>
#include <cmath>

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

// The "std" or "run" column (in that order of preference), or -1.
int RunColumn(const CsvTable& table) {
  for (const char* name : {"std", "run"}) {
    for (size_t i = 0; i < table.header.size(); ++i) {
      if (Lower(table.header[i]) == name) return static_cast<int>(i);
    }
  }
  return -1;
}

}  // namespace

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

int CountModelParameters(const AnalysisOptions& options, int k, int blocks) {
  const size_t terms = options.model.terms.empty() ? BuildTerms(options.model.order, k).size()
                                                   : options.model.terms.size();
  return static_cast<int>(terms) + std::max(0, blocks - 1);
}

}  // namespace fieldtune
