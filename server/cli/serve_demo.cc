// The seed demo study (JIA Jiangming et al., Trans. CSAM 2022, 53(5): 86-92).
#include "server/cli/serve_demo.h"

#include <cmath>
#include <limits>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/design.h"
#include "server/codec/csv_reader.h"

namespace fieldtune {

Status LoadDemoStudy(Store& store, const std::string& csv_path) {
  StatusOr<std::vector<Study>> existing = store.ListStudies();
  if (!existing.ok()) return existing.status();
  if (!existing->empty()) return Status::Ok();
  StatusOr<CsvTable> table = ReadCsvFile(csv_path);
  if (!table.ok()) return table.status();

  NewStudy study;
  study.name = "Tea shoot picker (seed paper demo)";
  study.notes = "Box-Behnken design and results of Table 2, JIA Jiangming et al., Trans. CSAM 2022, 53(5): 86-92. "
                "Archive it when done exploring.";
  study.factors = {{"omega", "active finger angular velocity", "rad/s", 2.62, 3.39},
                   {"theta", "active finger rotation angle", "deg", 140, 170},
                   {"lM", "magnet distance", "mm", 40, 58}};
  ResponseDef success;
  success.key = "success";
  success.label = "picking success rate";
  success.unit = "%";
  success.goal = "maximize";
  success.min_value = 0;
  success.max_value = 100;
  study.responses = {success};
  DesignSpec spec;
  spec.type = DesignType::kBoxBehnken;
  spec.k = 3;
  spec.centre_points = 5;
  StatusOr<Design> design = GenerateDesign(spec);
  if (!design.ok()) return design.status();
  study.design_type = "box_behnken";
  study.design_spec = nlohmann::json{{"type", "box_behnken"}, {"centre_points", 5}}.dump();
  for (const DesignRun& d : design->runs) {
    PlannedRun run;
    run.std_order = d.std_order;
    run.run_order = d.run_order;
    run.block = d.block;
    run.settings = ToNatural(study.factors, d.coded);
    study.runs.push_back(run);
  }
  StatusOr<Study> created = store.CreateStudy(study, "demo");
  if (!created.ok()) return created.status();

  std::vector<std::vector<double>> columns;
  for (const char* name : {"omega", "theta", "lM", "success"}) {
    int col = table->ColumnIndex(name);
    if (col < 0) return InvalidArgumentError(csv_path + ": no column '" + name + "'");
    StatusOr<std::vector<double>> values = NumericColumn(*table, col);
    if (!values.ok()) return values.status();
    columns.push_back(std::move(values).value());
  }
  std::vector<bool> used(created->runs.size(), false);
  std::vector<NewTrial> trials;
  for (std::size_t i = 0; i < columns[0].size(); ++i) {
    std::vector<double> coded = ToCoded(created->factors, {columns[0][i], columns[1][i], columns[2][i]});
    std::size_t best = 0;
    double best_distance = std::numeric_limits<double>::infinity();
    for (std::size_t r = 0; r < created->runs.size(); ++r) {
      if (used[r]) continue;
      std::vector<double> run_coded = ToCoded(created->factors, created->runs[r].settings);
      double d = 0;
      for (std::size_t j = 0; j < coded.size(); ++j) d += (coded[j] - run_coded[j]) * (coded[j] - run_coded[j]);
      if (d < best_distance) {
        best_distance = d;
        best = r;
      }
    }
    if (!std::isfinite(best_distance)) break;  // more rows than runs
    used[best] = true;
    NewTrial t;
    t.data.run_id = created->runs[best].id;
    t.data.settings = created->runs[best].settings;
    t.data.responses["success"] = ResponseValue{columns[3][i], std::nullopt, std::nullopt};
    t.data.notes = "seed paper, Table 2";
    t.client_id = "demo-" + std::to_string(i + 1);
    trials.push_back(std::move(t));
  }
  StatusOr<std::vector<TrialWrite>> written = store.AddTrials(created->id, trials, "demo");
  return written.ok() ? Status::Ok() : written.status();
}

}  // namespace fieldtune
