// Command-line parsing for `fieldtune analyze`: factor and response specs, model options, output format.
// Pure functions on value types; thread-safe.
#pragma once

#include <string>
#include <vector>

#include "core/analysis.h"
#include "core/factor.h"
#include "core/status.h"
#include "server/cli/analyze_optimum.h"

namespace fieldtune {

// A factor given as KEY:LOW:HIGH or KEY=COLUMN:LOW:HIGH; `column` is the CSV column (the key when not given).
struct FactorSpec {
  Factor factor;
  std::string column;
};

// A response given as KEY or KEY=COLUMN.
struct ResponseSpec {
  std::string key;
  std::string column;
};

enum class OutputFormat { kText, kJson };

struct AnalyzeArgs {
  std::string csv_path;
  std::vector<FactorSpec> factors;     // in --factor order: letters A, B, C ...
  ResponseSpec response;                // the first of `responses`
  std::vector<ResponseSpec> responses; // every --response, in order (repeatable, or comma-separated)
  std::string block_column;            // empty: no blocks
  AnalysisOptions options;             // model order or term list, reduction, alpha-out
  OutputFormat format = OutputFormat::kText;
  AnalyzeOptimumArgs optimum;          // --goal, --importance, --region, --predict, --suggest
  bool help = false;                   // --help: print the usage and exit 0 (the other fields are unset)
};

// Usage text of `fieldtune analyze`, several lines ending with a newline.
const char* AnalyzeUsage();

// Parses a factor spec "KEY:LOW:HIGH" or "KEY=COLUMN:LOW:HIGH" (LOW < HIGH, both finite).
StatusOr<FactorSpec> ParseFactorSpec(const std::string& spec);
// Parses a response spec "KEY" or "KEY=COLUMN".
StatusOr<ResponseSpec> ParseResponseSpec(const std::string& spec);

// Parses the arguments after `analyze`. Options take their value as the next argument or after '='
// (`--format json`, `--format=json`). Fails with InvalidArgument (one line naming the problem) on an unknown option,
// a missing value, a bad spec, a missing file name, --factor or --response, a response given twice, a column that is
// both a factor (or the block) and a response, or a term list that does not parse. `--response a,b` is the same as
// `--response a --response b`.
// --terms, when given, replaces the term list of --model.
StatusOr<AnalyzeArgs> ParseAnalyzeArgs(const std::vector<std::string>& args);

}  // namespace fieldtune
