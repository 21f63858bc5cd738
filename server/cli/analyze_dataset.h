// Builds the core Dataset of `fieldtune analyze` from a parsed CSV table and the factor/response/block columns
// named on the command line. Pure; thread-safe.
#pragma once

#include <string>

#include "core/analysis.h"
#include "server/cli/analyze_args.h"
#include "server/codec/csv_reader.h"

namespace fieldtune {

// Factors in the order of args.factors (letters A, B, C ...), values coded with each factor's low/high; the run
// number of each row from a "std" or "run" column (case-insensitive) when there is one, else the 1-based row number;
// blocks from args.block_column (distinct values in order of first appearance).
// Fails with InvalidArgument naming the column (and the row, for a bad value) when a column is missing, a value is
// not a number, a factor has the same value in every run (a singular design) or a run number is not a positive
// integer.
StatusOr<Dataset> BuildDataset(const CsvTable& table, const AnalyzeArgs& args);

// The table less the rows whose "excluded" column (case-insensitive; the server's export has one) is "true", the
// trials the live model leaves out; `*dropped` gets their number. The table itself when it has no such column.
CsvTable WithoutExcludedRows(const CsvTable& table, int* dropped);

// The runs of `base` (BuildDataset's, same rows) as successes out of attempts for --family binomial: attempts from the
// --attempts column, or that number for every run when no column has the name; successes from the --successes
// column (BuildDataset read it as the response), or the response (a rate in %) x attempts / 100. With --successes,
// base's response becomes the rate 100 x successes / attempts. InvalidArgument naming the row for attempts that are
// not positive (a run with 0 attempts has no rate) or successes outside 0..attempts.
StatusOr<BinomialDataset> BuildBinomialDataset(const CsvTable& table, const AnalyzeArgs& args, Dataset* base);

// Number of model terms `options` asks for over `k` factors (the term list, or the standard list of the order),
// plus one per block beyond the first: the least number of runs that can estimate the model.
int CountModelParameters(const AnalysisOptions& options, int k, int blocks);

}  // namespace fieldtune
