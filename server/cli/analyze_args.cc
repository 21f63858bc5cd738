// Argument parsing for `fieldtune analyze`.
#include "server/cli/analyze_args.h"

#include "core/terms.h"
#include "server/codec/csv_reader.h"

namespace fieldtune {
namespace {

Status CheckNotEmpty(const std::string& value, const std::string& what, const std::string& spec) {
  if (value.empty()) return InvalidArgumentError("bad " + what + " '" + spec + "': empty name");
  return Status::Ok();
}

// Splits "KEY=COLUMN" into key and column (the column is the key when there is no '=').
Status SplitKeyColumn(const std::string& text, const std::string& what, const std::string& spec, std::string* key,
                      std::string* column) {
  size_t eq = text.find('=');
  *key = text.substr(0, eq);
  *column = eq == std::string::npos ? *key : text.substr(eq + 1);
  FIELDTUNE_RETURN_IF_ERROR(CheckNotEmpty(*key, what, spec));
  return CheckNotEmpty(*column, what, spec);
}

}  // namespace

const char* AnalyzeUsage() {
  static const std::string usage = std::string(
         "usage: fieldtune analyze FILE.csv --factor KEY[=COLUMN]:LOW:HIGH ... --response KEY[=COLUMN][,KEY...] ...\n"
         "                         [--model mean|linear|2fi|quadratic|cubic] [--terms \"A,B,AB,A^2\"]\n"
         "                         [--reduce] [--alpha-out 0.10] [--block COLUMN] [--format text|json]\n"
         "  Factor letters A, B, C ... follow the order of --factor. Lines starting with '#' before the\n"
         "  header are comments. A 'std' or 'run' column, when present, numbers the runs.\n"
         "  Several responses (repeat --response or separate them by commas) are analysed one by one and\n"
         "  optimised together (one optimum block; desirability over every response with a goal).\n"
         "  Exit status: 0 success, 1 bad data or an analysis that cannot be done, 2 bad usage.\n") +
      AnalyzeOptimumUsage();
  return usage.c_str();
}

StatusOr<FactorSpec> ParseFactorSpec(const std::string& spec) {
  // Split from the right, so a column name may itself contain ':'.
  size_t second = spec.rfind(':');
  size_t first = second == std::string::npos || second == 0 ? std::string::npos : spec.rfind(':', second - 1);
  if (first == std::string::npos) {
    return InvalidArgumentError("bad --factor '" + spec + "': expected KEY:LOW:HIGH or KEY=COLUMN:LOW:HIGH");
  }
  FactorSpec out;
  FIELDTUNE_RETURN_IF_ERROR(SplitKeyColumn(spec.substr(0, first), "--factor", spec, &out.factor.key, &out.column));
  const std::string low_text = spec.substr(first + 1, second - first - 1);
  const std::string high_text = spec.substr(second + 1);
  if (!ParseFiniteNumber(low_text, &out.factor.low)) {
    return InvalidArgumentError("bad --factor '" + spec + "': low '" + low_text + "' is not a number");
  }
  if (!ParseFiniteNumber(high_text, &out.factor.high)) {
    return InvalidArgumentError("bad --factor '" + spec + "': high '" + high_text + "' is not a number");
  }
  if (!(out.factor.low < out.factor.high)) {
    return InvalidArgumentError("factor '" + out.factor.key + "': low " + low_text + " must be less than high " +
                                high_text);
  }
  out.factor.label = out.factor.key;
  return out;
}

StatusOr<ResponseSpec> ParseResponseSpec(const std::string& spec) {
  ResponseSpec out;
  FIELDTUNE_RETURN_IF_ERROR(SplitKeyColumn(spec, "--response", spec, &out.key, &out.column));
  return out;
}

StatusOr<AnalyzeArgs> ParseAnalyzeArgs(const std::vector<std::string>& args) {
  AnalyzeArgs out;
  std::string model_name = "quadratic";
  std::string terms_text;
  bool have_terms = false;
  for (size_t i = 0; i < args.size(); ++i) {
    std::string arg = args[i];
    if (arg == "--help" || arg == "-h") {
      AnalyzeArgs help;
      help.help = true;
      return help;
    }
    if (arg.size() < 2 || arg.compare(0, 2, "--") != 0 || arg == "--") {
      if (arg == "--" && i + 1 < args.size()) arg = args[++i];
      if (!out.csv_path.empty()) {
        return InvalidArgumentError("unexpected argument '" + arg + "' (the CSV file is already '" + out.csv_path +
                                    "')");
      }
      if (arg.empty()) return InvalidArgumentError("empty file name");
      out.csv_path = arg;
      continue;
    }
    std::string name = arg, value;
    bool has_inline_value = false;
    if (size_t eq = arg.find('='); eq != std::string::npos) {
      name = arg.substr(0, eq);
      value = arg.substr(eq + 1);
      has_inline_value = true;
    }
    if (name == "--reduce") {
      if (has_inline_value) return InvalidArgumentError("option --reduce takes no value");
      out.options.reduce = true;
      continue;
    }
    static const char* const kValued[] = {"--factor", "--response", "--model", "--terms",
                                          "--alpha-out", "--block", "--format"};
    bool known = IsAnalyzeOptimumOption(name);
    for (const char* k : kValued) known = known || name == k;
    if (!known) return InvalidArgumentError("unknown option '" + name + "' (see fieldtune analyze --help)");
    if (!has_inline_value) {
      if (i + 1 >= args.size()) return InvalidArgumentError("option " + name + " needs a value");
      value = args[++i];
    }
    if (IsAnalyzeOptimumOption(name)) {
      FIELDTUNE_RETURN_IF_ERROR(ParseAnalyzeOptimumOption(name, value, &out.optimum));
    } else if (name == "--factor") {
      StatusOr<FactorSpec> f = ParseFactorSpec(value);
      if (!f.ok()) return f.status();
      for (const FactorSpec& g : out.factors) {
        if (g.factor.key == f->factor.key) {
          return InvalidArgumentError("factor '" + g.factor.key + "' is given twice");
        }
      }
      out.factors.push_back(std::move(f).value());
    } else if (name == "--response") {
      size_t start = 0;
      while (true) {
        const size_t comma = value.find(',', start);
        StatusOr<ResponseSpec> r = ParseResponseSpec(value.substr(start, comma - start));
        if (!r.ok()) return r.status();
        for (const ResponseSpec& g : out.responses) {
          if (g.key == r->key) return InvalidArgumentError("response '" + g.key + "' is given twice");
        }
        out.responses.push_back(std::move(r).value());
        if (comma == std::string::npos) break;
        start = comma + 1;
      }
    } else if (name == "--model") {
      model_name = value;
    } else if (name == "--terms") {
      terms_text = value;
      have_terms = true;
    } else if (name == "--alpha-out") {
      double a = 0;
      if (!ParseFiniteNumber(value, &a) || !(a > 0 && a < 1)) {
        return InvalidArgumentError("bad --alpha-out '" + value + "': expected a number between 0 and 1");
      }
      out.options.alpha_out = a;
    } else if (name == "--block") {
      if (value.empty()) return InvalidArgumentError("option --block needs a column name");
      out.block_column = value;
    } else if (name == "--format") {
      if (value == "text") {
        out.format = OutputFormat::kText;
      } else if (value == "json") {
        out.format = OutputFormat::kJson;
      } else {
        return InvalidArgumentError("bad --format '" + value + "': expected text or json");
      }
    }
  }
  if (out.csv_path.empty()) return InvalidArgumentError("no CSV file given (see fieldtune analyze --help)");
  if (out.factors.empty()) return InvalidArgumentError("no --factor given (at least one is needed)");
  if (out.factors.size() > 26) return InvalidArgumentError("at most 26 factors are supported");
  if (out.responses.empty()) return InvalidArgumentError("no --response given");
  out.response = out.responses.front();
  for (const FactorSpec& f : out.factors) {
    for (const ResponseSpec& r : out.responses) {
      if (f.column == r.column) {
        return InvalidArgumentError("column '" + f.column + "' is both a factor and the response");
      }
    }
    if (!out.block_column.empty() && f.column == out.block_column) {
      return InvalidArgumentError("column '" + f.column + "' is both a factor and the block column");
    }
  }
  for (const ResponseSpec& r : out.responses) {
    if (!out.block_column.empty() && out.block_column == r.column) {
      return InvalidArgumentError("column '" + out.block_column + "' is both the response and the block column");
    }
  }
  StatusOr<ModelOrder> order = ParseModelOrder(model_name);
  if (!order.ok()) return InvalidArgumentError("bad --model: " + order.status().message());
  out.options.model.order = *order;
  if (have_terms) {
    StatusOr<std::vector<Term>> terms = ParseTermList(terms_text, static_cast<int>(out.factors.size()));
    if (!terms.ok()) return InvalidArgumentError("bad --terms '" + terms_text + "': " + terms.status().message());
    out.options.model.terms = std::move(terms).value();
  }
  return out;
}

}  // namespace fieldtune
