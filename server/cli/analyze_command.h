// The `fieldtune analyze` subcommand: CSV of runs in, the analysis out as a text report or JSON.
// Thread-compatible (writes only to the streams it is given).
#pragma once

#include <ostream>
#include <string>
#include <vector>

namespace fieldtune {

// Exit codes of the subcommands.
constexpr int kExitOk = 0;
constexpr int kExitDataError = 1;  // unreadable file, bad data, or an analysis that cannot be done
constexpr int kExitUsage = 2;      // bad command line

// Runs `fieldtune analyze` with `args` (the arguments after "analyze"). The result goes to `out`; on failure `out`
// gets nothing and `err` gets one line starting "fieldtune analyze: " that names the problem.
int RunAnalyze(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

// RunAnalyze on std::cout / std::cerr: the entry in the executable's command table.
int AnalyzeCommand(const std::vector<std::string>& args);

}  // namespace fieldtune
