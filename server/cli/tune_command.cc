// fieldtune tune --url URL --token TOKEN --study ID --client NAME [--trials N] [--lease S] [--response KEY] -- COMMAND…
//
// COMMAND gets the run as environment variables (FT_<factor key>=<natural value> for each factor, FT_RUN_ID,
// FT_STUDY_ID, FT_CLIENT, FT_REASON) and as one JSON object on stdin ({study_id, run_id, client, reason, settings:
// {key: value}, coded: {key: value}}), and prints its result on stdout (tune_result.h). The trial is submitted with
// client_id "tune:<client>:run<id>", so a submission retried after a lost connection is stored once.
#include "server/cli/tune_command.h"

#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cstdarg>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>

#include "server/base/decimal_text.h"
#include "server/cli/child_process.h"
#include "server/cli/tune_result.h"
#include "server/http/api_client.h"

namespace fieldtune {
namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

volatile sig_atomic_t g_interrupted = 0;
void OnInterrupt(int) { g_interrupted = 1; }

constexpr int kExitStopped = 0, kExitFailed = 1, kExitUsage = 2, kExitInterrupted = 130;
constexpr int kSubmitAttempts = 12;      // a trial's submission, retried with the same client_id
constexpr double kMaxBackoffS = 5.0;

struct TuneArgs {
  std::string url, token, client, response;
  std::int64_t study = 0, trials = 0;  // trials 0: no limit
  double lease_s = 30, heartbeat_s = 0;  // heartbeat 0: lease / 3
  int timeout_s = 10;
  bool keep_going = false;  // --keep-going: do not stop when the confirmation is done (needs --trials)
  std::vector<std::string> command;
};

const char* kUsage =
    "usage: fieldtune tune --url http://HOST:PORT --token TOKEN --study ID --client NAME [--trials N] [--lease S]\n"
    "                      [--heartbeat S] [--response KEY] [--timeout S] [--keep-going] -- COMMAND [ARGS...]\n"
    "  Claims runs of study ID for client NAME, runs COMMAND for each (settings in FT_<factor> variables and as JSON\n"
    "  on stdin), reads {\"successes\": S, \"attempts\": N}, {\"value\": X} or a number (then optional notes) from its\n"
    "  stdout and submits it. Stops after N trials, when the confirmation replicates are done, or on Ctrl-C.\n"
    "  --token defaults to $FIELDTUNE_TOKEN; --lease 30 s; --heartbeat lease/3; --keep-going runs on after the\n"
    "  confirmation is done, until --trials N.\n";

int Usage(const std::string& problem) {
  if (!problem.empty()) std::fprintf(stderr, "fieldtune tune: %s\n", problem.c_str());
  std::fputs(kUsage, stderr);
  return kExitUsage;
}

bool ParseSeconds(const std::string& text, double* out) {
  char* end = nullptr;
  double v = std::strtod(text.c_str(), &end);
  if (end == text.c_str() || *end != '\0' || !std::isfinite(v)) return false;
  *out = v;
  return true;
}

int ParseArgs(const std::vector<std::string>& args, TuneArgs* out) {
  if (const char* t = std::getenv("FIELDTUNE_TOKEN")) out->token = t;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "--help" || a == "-h") {
      std::fputs(kUsage, stdout);
      return -1;
    }
    if (a == "--keep-going") {
      out->keep_going = true;
      continue;
    }
    if (a == "--") {
      out->command.assign(args.begin() + static_cast<std::ptrdiff_t>(i) + 1, args.end());
      break;
    }
    if (i + 1 >= args.size()) return Usage(a + " needs a value");
    const std::string& v = args[++i];
    std::int64_t n = 0;
    double s = 0;
    if (a == "--url") {
      out->url = v;
    } else if (a == "--token") {
      out->token = v;
    } else if (a == "--client") {
      out->client = v;
    } else if (a == "--response") {
      out->response = v;
    } else if (a == "--study") {
      if (!ParseDecimalDigits(v, 18, &n) || n < 1) return Usage("--study must be a study id");
      out->study = n;
    } else if (a == "--trials") {
      if (!ParseDecimalDigits(v, 9, &n) || n < 1) return Usage("--trials must be a positive integer");
      out->trials = n;
    } else if (a == "--timeout") {
      if (!ParseDecimalDigits(v, 3, &n) || n < 1 || n > 600) return Usage("--timeout must be 1..600 seconds");
      out->timeout_s = static_cast<int>(n);
    } else if (a == "--lease") {
      if (!ParseSeconds(v, &s) || s < 0.5 || s > 86400) return Usage("--lease must be 0.5..86400 seconds");
      out->lease_s = s;
    } else if (a == "--heartbeat") {
      if (!ParseSeconds(v, &s) || s < 0.1 || s > 86400) return Usage("--heartbeat must be 0.1..86400 seconds");
      out->heartbeat_s = s;
    } else {
      return Usage("unknown option " + a);
    }
  }
  if (out->url.empty() || out->study == 0 || out->client.empty()) return Usage("--url, --study and --client are required");
  if (out->client.size() > 200) return Usage("--client is longer than 200 bytes");
  if (out->command.empty()) return Usage("no COMMAND after --");
  if (out->keep_going && out->trials == 0) return Usage("--keep-going needs --trials N");
  if (out->heartbeat_s == 0) out->heartbeat_s = out->lease_s / 3;
  if (out->heartbeat_s >= out->lease_s) return Usage("--heartbeat must be shorter than --lease");
  return 0;
}

class Tuner {
 public:
  explicit Tuner(TuneArgs args) : a_(std::move(args)) {}

  int Run();

 private:
  void Log(const char* fmt, ...) __attribute__((format(printf, 2, 3)));
  std::string StudyPath() const { return "/studies/" + std::to_string(a_.study); }
  // A call retried (with backoff) while no answer arrives or the server answers 503/507 (it asked to retry); only
  // for idempotent requests (a claim: the client's own claim comes back; a trial: its client_id).
  StatusOr<ApiReply> Retried(const std::string& path, const json& body, int attempts);
  std::string ProblemText(const ApiReply& r) const;
  bool ConfirmDone();
  void Release(std::int64_t run_id);
  // Runs COMMAND for `run`, heartbeating; kOk with its output, or why not.
  enum class Ran { kOk, kFailed, kLost, kInterrupted };
  Ran RunCommand(const json& run, std::string* output, int* exit_code);

  TuneArgs a_;
  std::unique_ptr<ApiClient> api_;
  std::string response_;
  std::vector<std::string> factor_keys_;
};

void Tuner::Log(const char* fmt, ...) {
  char buf[2048];
  va_list ap;
  va_start(ap, fmt);
  std::vsnprintf(buf, sizeof buf, fmt, ap);
  va_end(ap);
  std::fprintf(stderr, "tune %s: %s\n", a_.client.c_str(), buf);
}

std::string Tuner::ProblemText(const ApiReply& r) const {
  std::string detail = r.json.is_object() && r.json.contains("detail") && r.json["detail"].is_string()
                           ? r.json["detail"].get<std::string>()
                           : r.body.substr(0, 200);
  return std::to_string(r.status) + " " + detail;
}

StatusOr<ApiReply> Tuner::Retried(const std::string& path, const json& body, int attempts) {
  double backoff = 0.25;
  Status last = Status::Ok();
  for (int i = 0; i < attempts && !g_interrupted; ++i) {
    StatusOr<ApiReply> r = api_->Post(path, body);
    if (r.ok() && r->status != 503 && r->status != 507) return r;
    last = r.ok() ? UnavailableError(ProblemText(*r)) : r.status();
    Log("%s: %s; retrying in %.2g s", path.c_str(), last.message().c_str(), backoff);
    std::this_thread::sleep_for(std::chrono::duration<double>(backoff));
    backoff = std::min(kMaxBackoffS, backoff * 2);
  }
  return last.ok() ? UnavailableError("interrupted") : last;
}

bool Tuner::ConfirmDone() {
  StatusOr<ApiReply> r = api_->Get(StudyPath() + "/suggestions?count=1");
  if (!r.ok() || r->status != 200 || !r->json.is_object()) return false;  // not known: go on
  if (!r->json.value("confirm_done", false)) return false;
  const json& c = r->json["confirmation"];
  if (c.is_object()) {
    Log("the confirmation replicates are done: mean %s of %s runs, %s the prediction interval",
        c.value("mean", json()).dump().c_str(), c.value("m", json()).dump().c_str(),
        c.value("inside", false) ? "inside" : "outside");
  }
  return true;
}

void Tuner::Release(std::int64_t run_id) {
  StatusOr<ApiReply> r = api_->Post(StudyPath() + "/runs/" + std::to_string(run_id) + ":release", {{"client", a_.client}});
  if (r.ok() && r->status == 200) {
    Log("released run %lld", static_cast<long long>(run_id));
  } else {
    Log("could not release run %lld (%s): its lease ends it", static_cast<long long>(run_id),
        r.ok() ? ProblemText(*r).c_str() : r.status().message().c_str());
  }
}

Tuner::Ran Tuner::RunCommand(const json& run, std::string* output, int* exit_code) {
  const std::int64_t run_id = run["id"].get<std::int64_t>();
  std::vector<std::pair<std::string, std::string>> env = {
      {"FT_RUN_ID", std::to_string(run_id)},
      {"FT_STUDY_ID", std::to_string(a_.study)},
      {"FT_CLIENT", a_.client},
      {"FT_REASON", run.value("reason", std::string()).empty() ? "planned" : run["reason"].get<std::string>()}};
  json input = {{"study_id", a_.study}, {"run_id", run_id}, {"client", a_.client}, {"reason", env.back().second},
                {"settings", run["settings"]}, {"coded", run["coded"]}};
  for (const auto& [key, value] : run["settings"].items()) env.push_back({"FT_" + key, value.dump()});
  ChildProcess child;
  Status started = child.Start(a_.command, env, input.dump() + "\n");
  if (!started.ok()) {
    Log("cannot start %s: %s", a_.command[0].c_str(), started.message().c_str());
    return Ran::kFailed;
  }
  // Heartbeats from this thread between reads of the child's stdout (its own connection: keep-alive).
  StatusOr<std::unique_ptr<ApiClient>> beat_api = ApiClient::Create(a_.url, a_.token, a_.timeout_s);
  const auto period = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(a_.heartbeat_s));
  Clock::time_point next_beat = Clock::now() + period;
  const std::string beat_path = StudyPath() + "/runs/" + std::to_string(run_id) + ":heartbeat";
  while (!child.Wait(100)) {
    if (g_interrupted) {
      child.Signal(SIGTERM);
      while (!child.Wait(100)) {
      }
      return Ran::kInterrupted;
    }
    if (Clock::now() < next_beat || !beat_api.ok()) continue;
    next_beat = Clock::now() + period;
    StatusOr<ApiReply> r = (*beat_api)->Post(beat_path, {{"client", a_.client}, {"lease_seconds", a_.lease_s}});
    if (!r.ok()) {
      Log("heartbeat of run %lld: %s (retrying)", static_cast<long long>(run_id), r.status().message().c_str());
    } else if (r->status == 409) {
      // The lease ended (this machine was cut off longer than it) and the run is someone else's or free: stop,
      // submit nothing (a run is not done twice).
      Log("lost run %lld: %s; stopping the command", static_cast<long long>(run_id), ProblemText(*r).c_str());
      child.Signal(SIGTERM);
      while (!child.Wait(100)) {
      }
      return Ran::kLost;
    } else if (r->status != 200) {
      Log("heartbeat of run %lld: %s", static_cast<long long>(run_id), ProblemText(*r).c_str());
    }
  }
  *output = child.output();
  *exit_code = child.exit_code();
  return child.exit_code() == 0 ? Ran::kOk : Ran::kFailed;
}

int Tuner::Run() {
  StatusOr<std::unique_ptr<ApiClient>> api = ApiClient::Create(a_.url, a_.token, a_.timeout_s);
  if (!api.ok()) return Usage(api.status().message());
  api_ = std::move(api).value();
  StatusOr<ApiReply> study = api_->Get(StudyPath());
  if (!study.ok() || study->status != 200 || !study->json.is_object()) {
    Log("cannot read study %lld: %s", static_cast<long long>(a_.study),
        study.ok() ? ProblemText(*study).c_str() : study.status().message().c_str());
    return kExitFailed;
  }
  const json& responses = study->json["responses"];
  response_ = a_.response;
  if (response_.empty()) {
    if (!responses.is_array() || responses.size() != 1) {
      Log("study %lld has %zu responses: give --response KEY", static_cast<long long>(a_.study),
          responses.is_array() ? responses.size() : 0);
      return kExitUsage;
    }
    response_ = responses[0]["key"].get<std::string>();
  }
  Log("study %lld '%s', response '%s', lease %.3g s, heartbeat every %.3g s", static_cast<long long>(a_.study),
      study->json.value("name", std::string()).c_str(), response_.c_str(), a_.lease_s, a_.heartbeat_s);
  std::int64_t done = 0;
  for (;;) {
    if (g_interrupted) return kExitInterrupted;
    if (a_.trials > 0 && done >= a_.trials) {
      Log("stop: %lld trials done (--trials)", static_cast<long long>(done));
      return kExitStopped;
    }
    if (!a_.keep_going && ConfirmDone()) {
      Log("stop: %lld trials done; the suggestions say the confirmation is done", static_cast<long long>(done));
      return kExitStopped;
    }
    StatusOr<ApiReply> claim =
        Retried(StudyPath() + "/runs:claim", {{"client", a_.client}, {"lease_seconds", a_.lease_s}}, kSubmitAttempts);
    if (g_interrupted) return kExitInterrupted;
    if (!claim.ok() || (claim->status != 200 && claim->status != 201)) {
      Log("claim refused: %s", claim.ok() ? ProblemText(*claim).c_str() : claim.status().message().c_str());
      return kExitFailed;
    }
    const json& run = claim->json;
    const std::int64_t run_id = run["id"].get<std::int64_t>();
    Log("claimed run %lld (%s%s, run order %lld) %s until %s", static_cast<long long>(run_id),
        run.value("source", std::string()).c_str(),
        run.value("reason", std::string()).empty() ? "" : (" " + run["reason"].get<std::string>()).c_str(),
        static_cast<long long>(run.value("run_order", 0)), run["settings"].dump().c_str(),
        run.value("lease_expires_at", std::string()).c_str());
    std::string output;
    int exit_code = 0;
    Ran ran = RunCommand(run, &output, &exit_code);
    if (ran == Ran::kInterrupted) {
      Log("interrupted while running run %lld", static_cast<long long>(run_id));
      Release(run_id);
      return kExitInterrupted;
    }
    if (ran == Ran::kLost) continue;
    if (ran == Ran::kFailed) {
      Log("COMMAND failed on run %lld (exit code %d)", static_cast<long long>(run_id), exit_code);
      Release(run_id);
      return kExitFailed;
    }
    StatusOr<TuneResult> result = ParseTuneResult(output);
    if (!result.ok()) {
      Log("run %lld: COMMAND's output is not a result: %s", static_cast<long long>(run_id), result.status().message().c_str());
      Release(run_id);
      return kExitFailed;
    }
    json trial = {{"run_id", run_id},
                  {"responses", {{response_, result->ResponseJson()}}},
                  {"operator", a_.client},
                  {"client", a_.client},
                  {"client_id", "tune:" + a_.client + ":run" + std::to_string(run_id)}};
    if (!result->notes.empty()) trial["notes"] = result->notes;
    StatusOr<ApiReply> stored = Retried(StudyPath() + "/trials", trial, kSubmitAttempts);
    if (g_interrupted && !stored.ok()) {
      Release(run_id);
      return kExitInterrupted;
    }
    if (!stored.ok()) {
      Log("run %lld: the result could not be submitted: %s", static_cast<long long>(run_id), stored.status().message().c_str());
      return kExitFailed;  // the claim's lease ends it; a later tune with this client resubmits nothing twice
    }
    if (stored->status == 409) {
      Log("run %lld: %s; the result is dropped", static_cast<long long>(run_id), ProblemText(*stored).c_str());
      continue;
    }
    if (stored->status != 200 && stored->status != 201) {
      Log("run %lld: the server refused the result: %s", static_cast<long long>(run_id), ProblemText(*stored).c_str());
      Release(run_id);
      return kExitFailed;
    }
    ++done;
    Log("run %lld: %s -> trial %lld%s (%lld done)", static_cast<long long>(run_id), trial["responses"][response_].dump().c_str(),
        static_cast<long long>(stored->json.value("id", 0LL)), stored->status == 200 ? " (replayed)" : "",
        static_cast<long long>(done));
  }
}

}  // namespace

int TuneCommand(const std::vector<std::string>& args) {
  TuneArgs parsed;
  int rc = ParseArgs(args, &parsed);
  if (rc != 0) return rc < 0 ? kExitStopped : rc;
  struct sigaction sa {};
  sa.sa_handler = OnInterrupt;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  signal(SIGPIPE, SIG_IGN);
  return Tuner(std::move(parsed)).Run();
}

}  // namespace fieldtune
