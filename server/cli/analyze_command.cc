// fieldtune analyze: parse arguments, read the CSV, build the dataset, Analyze(), print.
#include "server/cli/analyze_command.h"

#include <algorithm>
#include <exception>
#include <iostream>
#include <vector>

#include "core/analysis.h"
#include "server/cli/analyze_args.h"
#include "server/cli/analyze_dataset.h"
#include "server/cli/analyze_optimum.h"
#include "server/cli/analyze_text_report.h"
#include "server/codec/analysis_json.h"
#include "server/codec/csv_reader.h"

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

  // One dataset and analysis per response, in --response order.
  std::vector<Dataset> data;
  std::vector<Analysis> analyses;
  for (const ResponseSpec& response : args->responses) {
    AnalyzeArgs one = *args;
    one.response = response;
    StatusOr<Dataset> d = BuildDataset(*table, one);
    if (!d.ok()) return Fail(err, kExitDataError, args->csv_path + ": " + d.status().message());
    const int k = static_cast<int>(d->factors.size());
    const int blocks = std::max<int>(1, static_cast<int>(d->block_names.size()));
    const int needed = CountModelParameters(args->options, k, blocks);
    const int n = static_cast<int>(d->runs.size());
    if (n < needed) {
      return Fail(err, kExitDataError,
                  args->csv_path + ": " + std::to_string(n) + (n == 1 ? " run" : " runs") + " but " +
                      ModelDescription(args->options) + " has " + std::to_string(needed) +
                      " terms: at least as many runs as terms are needed");
    }
    StatusOr<Analysis> analysis = Analyze(*d, args->options);
    if (!analysis.ok()) {
      const std::string which = args->responses.size() > 1 ? "response '" + response.key + "': " : "";
      return Fail(err, kExitDataError, args->csv_path + ": " + which + analysis.status().message());
    }
    data.push_back(std::move(d).value());
    analyses.push_back(std::move(analysis).value());
  }

  nlohmann::json extra = nlohmann::json::object();
  if (args->optimum.any()) {
    StatusOr<nlohmann::json> optimum = AnalyzeOptimumJson(data, analyses, args->optimum);
    if (!optimum.ok()) {
      const bool usage = optimum.status().code() == StatusCode::kInvalidArgument;
      return Fail(err, usage ? kExitUsage : kExitDataError, optimum.status().message());
    }
    extra = std::move(optimum).value();
  }
  if (args->format == OutputFormat::kJson) {
    // One response: its analysis at the top level. Several: {"responses": [analysis, ...]} in --response order.
    nlohmann::json j;
    if (analyses.size() == 1) {
      j = AnalysisToJson(analyses.front());
    } else {
      j = {{"responses", nlohmann::json::array()}};
      for (const Analysis& a : analyses) j["responses"].push_back(AnalysisToJson(a));
    }
    j.update(extra);
    out << j.dump(2) << "\n";
  } else {
    for (size_t i = 0; i < analyses.size(); ++i) {
      if (analyses.size() > 1) {
        out << (i > 0 ? "\n" : "") << "=== Response " << (i + 1) << " of " << analyses.size() << ": "
            << analyses[i].response << " ===\n";
      }
      out << TextReport(analyses[i]);
    }
    out << AnalyzeOptimumText(extra, data.front().factors);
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
