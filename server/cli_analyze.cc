// fieldtune analyze: parse arguments, read the CSV, build the dataset, Analyze(), print.
#include "server/cli_analyze.h"

#include <algorithm>
#include <exception>
#include <iostream>

#include "core/analysis.h"
#include "server/analysis_json.h"
#include "server/cli_args.h"
#include "server/cli_optimum.h"
#include "server/csv_dataset.h"
#include "server/csv_reader.h"
#include "server/text_report.h"

namespace fieldtune {
namespace {

constexpr const char* kPrefix = "fieldtune analyze: ";

int Fail(std::ostream& err, int code, const std::string& message) {
  err << kPrefix << message << "\n";
  return code;
}

std::string ModelDescription(const AnalysisOptions& options) {
  if (!options.model.terms.empty()) return "the given term list";
  return std::string("the ") + ModelOrderName(options.model.order) + " model";
}

int Run(const std::vector<std::string>& argv, std::ostream& out, std::ostream& err) {
  StatusOr<AnalyzeArgs> args = ParseAnalyzeArgs(argv);
  if (!args.ok()) return Fail(err, kExitUsage, args.status().message());
  if (args->help) {
    out << AnalyzeUsage();
    return kExitOk;
  }
  StatusOr<CsvTable> table = ReadCsvFile(args->csv_path);
  if (!table.ok()) return Fail(err, kExitDataError, table.status().message());
  StatusOr<Dataset> data = BuildDataset(*table, *args);
  if (!data.ok()) return Fail(err, kExitDataError, args->csv_path + ": " + data.status().message());

  const int k = static_cast<int>(data->factors.size());
  const int blocks = std::max<int>(1, static_cast<int>(data->block_names.size()));
  const int needed = CountModelParameters(args->options, k, blocks);
  const int n = static_cast<int>(data->runs.size());
  if (n < needed) {
    return Fail(err, kExitDataError,
                args->csv_path + ": " + std::to_string(n) + (n == 1 ? " run" : " runs") + " but " +
                    ModelDescription(args->options) + " has " + std::to_string(needed) +
                    " terms: at least as many runs as terms are needed");
  }
  StatusOr<Analysis> analysis = Analyze(*data, args->options);
  if (!analysis.ok()) return Fail(err, kExitDataError, args->csv_path + ": " + analysis.status().message());

  nlohmann::json extra = nlohmann::json::object();
  if (args->optimum.any()) {
    StatusOr<nlohmann::json> optimum = AnalyzeOptimumJson({*data}, {*analysis}, args->optimum);
    if (!optimum.ok()) {
      const bool usage = optimum.status().code() == StatusCode::kInvalidArgument;
      return Fail(err, usage ? kExitUsage : kExitDataError, optimum.status().message());
    }
    extra = std::move(optimum).value();
  }
  if (args->format == OutputFormat::kJson) {
    nlohmann::json j = AnalysisToJson(*analysis);
    j.update(extra);
    out << j.dump(2) << "\n";
  } else {
    out << TextReport(*analysis) << AnalyzeOptimumText(extra, data->factors);
  }
  out.flush();
  return kExitOk;
}

}  // namespace

int RunAnalyze(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  try {
    return Run(args, out, err);
  } catch (const std::exception& e) {
    return Fail(err, kExitDataError, std::string("internal error: ") + e.what());
  }
}

int AnalyzeCommand(const std::vector<std::string>& args) { return RunAnalyze(args, std::cout, std::cerr); }

}  // namespace fieldtune
