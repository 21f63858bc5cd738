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

// Number of model terms `options` asks for over `k` factors (the term list, or the standard list of the order),
// plus one per block beyond the first: the least number of runs that can estimate the model.
int CountModelParameters(const AnalysisOptions& options, int k, int blocks);

}  // namespace fieldtune
