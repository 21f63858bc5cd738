// The fieldtune executable: a table of subcommands. Adding one is one line in kCommands.
#include <cstring>
#include <iostream>
#include <string>
#include <vector>

#include "server/base/version.h"
#include "server/cli/analyze_command.h"
#include "server/cli/restore_command.h"
#include "server/cli/serve_command.h"
#include "server/http/healthcheck_command.h"

namespace {

// A subcommand: its name, a one-line summary for the usage text, and its entry point, which gets the arguments
// after the name and returns the exit code.
struct Command {
  const char* name;
  const char* summary;
  int (*run)(const std::vector<std::string>& args);
};

constexpr Command kCommands[] = {
    {"analyze", "FILE.csv ...  offline RSM analysis of a CSV of runs", fieldtune::AnalyzeCommand},
    {"serve", "[--db PATH] [--port N] ...  the HTTP API and dashboard server", fieldtune::ServeCommand},
    {"restore", "--from BACKUP --db TARGET [--force]  install a backup as a server's database",
     fieldtune::RestoreCommand},
    {"healthcheck", "[--url URL]  exit 0 when the server's /api/v1/health answers ok", fieldtune::HealthcheckCommand},
};

void PrintUsage(std::ostream& out) {
  out << "usage: fieldtune <command> [options]    (fieldtune <command> --help for its options)\n\ncommands:\n";
  for (const Command& c : kCommands) out << "  " << c.name << " " << c.summary << "\n";
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    PrintUsage(std::cerr);
    return fieldtune::kExitUsage;
  }
  const std::string name = argv[1];
  if (name == "--help" || name == "-h" || name == "help") {
    PrintUsage(std::cout);
    return fieldtune::kExitOk;
  }
  if (name == "--version") {
    std::cout << "fieldtune " << fieldtune::Version() << "\n";
    return fieldtune::kExitOk;
  }
  for (const Command& c : kCommands) {
    if (name == c.name) return c.run(std::vector<std::string>(argv + 2, argv + argc));
  }
  std::cerr << "fieldtune: unknown command '" << name << "'\n";
  PrintUsage(std::cerr);
  return fieldtune::kExitUsage;
}
