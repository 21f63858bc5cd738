// ChildProcess: fork, exec, pipes, poll.
#include "server/cli/child_process.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

extern char** environ;

namespace fieldtune {

ChildProcess::~ChildProcess() {
  if (pid_ > 0 && !exited_) {
    kill(pid_, SIGKILL);
    waitpid(pid_, nullptr, 0);
  }
  if (out_fd_ >= 0) close(out_fd_);
}

Status ChildProcess::Start(const std::vector<std::string>& argv,
                           const std::vector<std::pair<std::string, std::string>>& env, const std::string& input) {
  if (argv.empty()) return InvalidArgumentError("no command");
  int in_pipe[2], out_pipe[2];
  if (pipe2(in_pipe, O_CLOEXEC) != 0) return UnavailableError(std::string("pipe: ") + std::strerror(errno));
  if (pipe2(out_pipe, O_CLOEXEC) != 0) {
    close(in_pipe[0]);
    close(in_pipe[1]);
    return UnavailableError(std::string("pipe: ") + std::strerror(errno));
  }
  // Everything exec needs is built before fork (the child only calls async-signal-safe functions).
  std::vector<std::string> env_text;
  for (char** e = environ; *e != nullptr; ++e) {
    std::string entry = *e;
    bool replaced = false;
    for (const auto& [k, v] : env) replaced = replaced || entry.rfind(k + "=", 0) == 0;
    if (!replaced) env_text.push_back(entry);
  }
  for (const auto& [k, v] : env) env_text.push_back(k + "=" + v);
  std::vector<char*> envp, args;
  for (std::string& e : env_text) envp.push_back(e.data());
  envp.push_back(nullptr);
  std::vector<std::string> argv_copy = argv;
  for (std::string& a : argv_copy) args.push_back(a.data());
  args.push_back(nullptr);
  pid_ = fork();
  if (pid_ < 0) return UnavailableError(std::string("fork: ") + std::strerror(errno));
  if (pid_ == 0) {
    dup2(in_pipe[0], STDIN_FILENO);
    dup2(out_pipe[1], STDOUT_FILENO);
    signal(SIGPIPE, SIG_DFL);
    execvpe(args[0], args.data(), envp.data());
    _exit(127);
  }
  close(in_pipe[0]);
  close(out_pipe[1]);
  out_fd_ = out_pipe[0];
  // The input is small (one run's settings): it fits the pipe's buffer. A command that never reads it gets EPIPE
  // on our side, which is ignored (SIGPIPE is ignored by fieldtune tune).
  std::size_t off = 0;
  while (off < input.size()) {
    ssize_t n = write(in_pipe[1], input.data() + off, input.size() - off);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    off += static_cast<std::size_t>(n);
  }
  close(in_pipe[1]);
  return Status::Ok();
}

bool ChildProcess::Wait(int timeout_ms) {
  if (exited_) return true;
  if (out_fd_ >= 0) {
    pollfd p{out_fd_, POLLIN, 0};
    int r = poll(&p, 1, timeout_ms);
    if (r > 0) {
      char buf[4096];
      ssize_t n = read(out_fd_, buf, sizeof buf);
      if (n > 0) {
        output_.append(buf, static_cast<std::size_t>(n));
        return false;
      }
      if (n == 0 || (n < 0 && errno != EINTR && errno != EAGAIN)) {
        close(out_fd_);
        out_fd_ = -1;
      }
    }
    if (out_fd_ >= 0) return false;
  }
  int status = 0;
  pid_t got = waitpid(pid_, &status, WNOHANG);
  if (got == 0) {
    if (timeout_ms > 0) usleep(static_cast<useconds_t>(std::min(timeout_ms, 100)) * 1000);
    return false;
  }
  if (got < 0 && errno == EINTR) return false;
  exited_ = true;
  exit_code_ = got < 0 ? 1 : WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return true;
}

void ChildProcess::Signal(int sig) {
  if (pid_ > 0 && !exited_) kill(pid_, sig);
}

}  // namespace fieldtune
