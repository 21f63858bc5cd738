// fieldtune tune: a machine in the loop. Claims the next run of a study (POST /studies/{id}/runs:claim), runs
// COMMAND with the run's settings, heartbeats while it runs, submits what it printed as the run's trial, and again,
// until --trials N are done, GET /suggestions says the confirmation replicates are done, or SIGINT (the claim is
// released). Progress on stderr. Not thread-safe (one per process: it installs signal handlers).
#pragma once

#include <string>
#include <vector>

namespace fieldtune {

// Exit codes: 0 stopped as asked (trials, confirmation done), 130 interrupted (SIGINT/SIGTERM, claim released),
// 1 a failure (the server refused, COMMAND failed or printed no result), 2 bad usage.
int TuneCommand(const std::vector<std::string>& args);

}  // namespace fieldtune
