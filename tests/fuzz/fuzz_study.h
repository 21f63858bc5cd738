// The study the fuzz targets decode trials and import CSV rows against: the seed paper's tea-shoot picker
// Box-Behnken design (3 factors, 17 runs) with one bounded percentage response and one unbounded response, created
// in a real store in a temporary directory (removed at exit). Helpers are thread-compatible (one fuzzing thread).
#pragma once

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "server/codec/problem.h"
#include "server/codec/study_json.h"
#include "server/http/routes.h"
#include "server/store/store.h"

namespace fieldtune {

// POST /studies body of the seed study (JIA et al. 2022, Table 2 factor ranges), plus a second response.
inline constexpr const char* kFuzzStudyJson = R"json({
  "name": "Tea shoot picker (fuzz)",
  "factors": [{"key": "omega", "unit": "rad/s", "low": 2.62, "high": 3.39},
              {"key": "theta", "unit": "deg", "low": 140, "high": 170},
              {"key": "lM", "unit": "mm", "low": 40, "high": 58}],
  "responses": [{"key": "success", "unit": "%", "goal": "maximize", "min_value": 0, "max_value": 100},
                {"key": "damage", "goal": "minimize"}],
  "design": {"type": "box_behnken", "centre_points": 5}
})json";

// Stops the fuzzer with a report: an invariant of the code under test does not hold.
[[noreturn]] inline void FuzzInvariantFailed(const char* what) {
  std::fprintf(stderr, "fuzz invariant failed: %s\n", what);
  std::abort();
}

// A decoding problem must be a client error (4xx) whose problem+json renders as a JSON object.
inline void CheckClientProblem(const Problem& problem) {
  const int status = HttpStatus(problem.kind);
  if (status < 400 || status >= 500) FuzzInvariantFailed("a decoding problem is not a 4xx");
  if (!nlohmann::json::parse(ProblemBody(problem)).is_object()) FuzzInvariantFailed("problem body is not an object");
}

// The decoded seed study (aborts if it does not decode: the fuzz target would test nothing).
inline NewStudy DecodeFuzzStudy() {
  NewStudy study;
  if (DecodeNewStudy(nlohmann::json::parse(kFuzzStudyJson), &study)) FuzzInvariantFailed("the fuzz study is invalid");
  return study;
}

// The server's pieces around a fresh store holding the seed study, as `fieldtune serve` wires them.
struct FuzzServer {
  std::filesystem::path dir;
  Metrics metrics;
  ModelCache models{&metrics};
  Auth auth;
  std::unique_ptr<Store> store;
  App app;
  Study study;  // the seed study as stored (run ids, created_at)

  FuzzServer() {
    std::string pattern = (std::filesystem::temp_directory_path() / "fieldtune-fuzz-XXXXXX").string();
    if (!mkdtemp(pattern.data())) FuzzInvariantFailed("mkdtemp failed");
    dir = pattern;
    StatusOr<std::unique_ptr<Store>> opened = Store::Open((dir / "fuzz.db").string(), Store::Options{});
    if (!opened.ok()) FuzzInvariantFailed("cannot open the store");
    store = std::move(opened).value();
    store->SetCommitListener([this](const std::vector<Change>& changes) { models.Apply(changes); });
    StatusOr<Study> created = store->CreateStudy(DecodeFuzzStudy(), "fuzz");
    if (!created.ok()) FuzzInvariantFailed("cannot create the fuzz study");
    study = std::move(created).value();
    if (!models.Get(study.id)) models.Load(study, {});
    app.store = store.get();
    app.models = &models;
    app.auth = &auth;
    app.metrics = &metrics;
  }
};

// The process's FuzzServer, made on first use; it lives for the whole run (the store's threads with it) and its
// directory is removed at exit.
inline FuzzServer& TheFuzzServer() {
  static FuzzServer* server = [] {
    auto* s = new FuzzServer();
    std::atexit([] {
      std::error_code ignored;
      std::filesystem::remove_all(TheFuzzServer().dir, ignored);
    });
    return s;
  }();
  return *server;
}

}  // namespace fieldtune
