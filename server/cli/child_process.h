// One child process for fieldtune tune: COMMAND with extra environment variables and a text on its stdin, its
// stdout collected (its stderr passes through). POSIX (fork/exec, pipes). Thread-compatible.
#pragma once

#include <sys/types.h>

#include <string>
#include <utility>
#include <vector>

#include "core/status.h"

namespace fieldtune {

class ChildProcess {
 public:
  ChildProcess() = default;
  ~ChildProcess();  // kills (SIGKILL) and reaps a child still running
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  // Starts argv[0] (searched in PATH) with the environment plus `env`, writes `input` to its stdin and closes it.
  // Unavailable when it cannot be started (an exec failure shows as exit code 127).
  Status Start(const std::vector<std::string>& argv, const std::vector<std::pair<std::string, std::string>>& env,
               const std::string& input);
  // Reads its stdout for up to `timeout_ms`; true once it has exited (and its stdout is closed).
  bool Wait(int timeout_ms);
  void Signal(int sig);  // to the child, while it runs

  // After Wait returned true: the exit code (128 + signal when killed by one).
  int exit_code() const { return exit_code_; }
  const std::string& output() const { return output_; }

 private:
  pid_t pid_ = -1;
  int out_fd_ = -1;
  bool exited_ = false;
  int exit_code_ = -1;
  std::string output_;
};

}  // namespace fieldtune
