// libFuzzer target: the CSV paths on arbitrary text. (1) `fieldtune analyze`: ParseCsv, BuildDataset with the seed
// paper's columns (omega, theta, lM -> success; csv_dataset.h), the analysis and its JSON. (2) POST
// /studies/{id}/import: HandleImportCsv (routes_csv.cc) against a real store in a temporary directory holding the
// seed study. The import must be all rows or none: a rejected CSV is a 4xx problem that renders and leaves the
// study's trials unchanged; an accepted one adds exactly the rows it reports. A crash, a sanitizer report, an
// uncaught exception or a broken invariant is a finding.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>

#include "core/analysis.h"
#include "server/cli/analyze_dataset.h"
#include "server/codec/analysis_json.h"
#include "server/codec/csv_reader.h"
#include "server/http/routes.h"
#include "tests/fuzz/fuzz_study.h"

namespace fieldtune {
namespace {

// The CLI's column mapping for tests/data/tea_bbd.csv (JIA et al. 2022, Table 2 factor ranges).
AnalyzeArgs TeaAnalyzeArgs() {
  AnalyzeArgs args;
  const Factor factors[] = {{"omega", "omega", "rad/s", 2.62, 3.39}, {"theta", "theta", "deg", 140, 170},
                            {"lM", "lM", "mm", 40, 58}};
  for (const Factor& f : factors) args.factors.push_back(FactorSpec{f, f.key});
  args.response = ResponseSpec{"success", "success"};
  return args;
}

void FuzzAnalyze(std::string_view text) {
  StatusOr<CsvTable> table = ParseCsv(text);
  if (!table.ok()) return;
  for (std::size_t r = 0; r < table->rows.size(); ++r) {
    if (table->rows[r].size() != table->header.size()) FuzzInvariantFailed("a row with the wrong field count");
  }
  for (int c = 0; c < static_cast<int>(table->header.size()); ++c) (void)NumericColumn(*table, c);
  static const AnalyzeArgs kArgs = TeaAnalyzeArgs();
  StatusOr<Dataset> data = BuildDataset(*table, kArgs);
  if (!data.ok()) return;
  AnalysisOptions options;
  const int parameters = CountModelParameters(options, static_cast<int>(data->factors.size()), 1);
  if (static_cast<int>(data->runs.size()) < parameters || data->runs.size() > 200) return;  // a bounded fit per input
  StatusOr<Analysis> analysis = Analyze(*data, options);
  if (analysis.ok()) (void)AnalysisToJson(*analysis).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

// The trials of the seed study written since the last call (ListTrials after the last cursor seen).
std::vector<Trial> NewTrials(FuzzServer& server) {
  static std::int64_t cursor = 0;
  StatusOr<std::vector<Trial>> trials = server.store->ListTrials(server.study.id, cursor, &cursor);
  if (!trials.ok()) FuzzInvariantFailed("cannot list the imported trials");
  return std::move(trials).value();
}

int ActiveTrials(const FuzzServer& server) { return server.models.Get(server.study.id)->active_trials; }

// What the JSON trial decoder accepts (routes_json.cc): |settings| and |responses| at most 1e15.
constexpr double kApiMaxMagnitude = 1e15;

void FuzzImport(std::string_view text) {
  FuzzServer& server = TheFuzzServer();
  const std::string id = std::to_string(server.study.id);
  httplib::Request req;
  req.method = "POST";
  req.path = "/api/v1/studies/" + id + "/import";
  req.headers.emplace("Content-Type", "text/csv; charset=utf-8");
  req.body.assign(text);
  httplib::Response res;
  Context ctx{server.app, req, res, Principal{Role::kField, "fuzz"}, {id}};
  const int before = ActiveTrials(server);
  Outcome problem = HandleImportCsv(ctx);
  const int after = ActiveTrials(server);
  if (problem) {
    CheckClientProblem(*problem);
    if (after != before) FuzzInvariantFailed("a rejected import changed the study's trials");
    return;
  }
  if (res.status != 201) FuzzInvariantFailed("an accepted import is not 201");
  nlohmann::json reply = nlohmann::json::parse(res.body);
  if (after != before + reply.at("imported").get<int>()) FuzzInvariantFailed("an import added other than it reports");
  for (const Trial& trial : NewTrials(server)) {
    if (trial.data.settings.size() != server.study.factors.size()) FuzzInvariantFailed("an imported trial's settings count");
    for (double x : trial.data.settings) {
      if (!(std::abs(x) <= kApiMaxMagnitude)) FuzzInvariantFailed("an import stored a setting the API rejects");
    }
    for (const auto& [key, value] : trial.data.responses) {
      if (!(std::abs(value.value) <= kApiMaxMagnitude)) FuzzInvariantFailed("an import stored a response the API rejects");
    }
  }
}

}  // namespace
}  // namespace fieldtune

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  fieldtune::FuzzAnalyze(text);
  fieldtune::FuzzImport(text);
  return 0;
}
