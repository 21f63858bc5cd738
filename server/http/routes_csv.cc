// GET /studies/{id}/export.csv and POST /studies/{id}/import (text/csv; all rows or none, with a per-row report).
// The export opens with a UTF-8 BOM (Excel then reads Chinese labels and notes as UTF-8) and two '#' rows above the
// header that give each factor's and response's label and unit in its column ("# label", "# unit"; the CSV reader
// skips '#' lines before the header, so the export imports back and `fieldtune analyze` reads it); its file name is
// the study's name (Content-Disposition filename*, RFC 6266, with an ASCII fallback).
// Columns: std (the planned run's standard order, optional), one per factor key, one per response key (a number,
// or "successes/attempts"), and optional operator, notes, client_id. The export's own columns import back: trial_id
// (a trial of this study with the same result is a replay), source (an added run's std is this study's only), excluded
// and exclusion_reason (stored excluded); run_id, outside_region, version, correction_reason and created_at are ignored.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>
#include <set>
#include <string>

#include "server/base/decimal_text.h"
#include "server/codec/csv_reader.h"
#include "server/codec/json_request.h"
#include "server/codec/study_json.h"
#include "server/http/paging.h"
#include "server/http/routes.h"

namespace fieldtune {
namespace {

constexpr std::size_t kMaxImportRows = 10000;
// The JSON decoders' limit on settings and response values (routes_json.cc): an import accepts what a POST does.

std::string CsvField(const std::string& s) {
  if (s.find_first_of(",\"\r\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

std::string Num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  double back = 0;
  for (int precision = 6; precision <= 17; ++precision) {  // shortest text that reads back exactly
    std::snprintf(buf, sizeof buf, "%.*g", precision, v);
    back = std::strtod(buf, nullptr);
    if (back == v) break;
  }
  return buf;
}

std::string Trim(const std::string& s) {
  std::size_t a = s.find_first_not_of(" \t"), b = s.find_last_not_of(" \t");
  return a == std::string::npos ? "" : s.substr(a, b - a + 1);
}

// A finite number within +-kMaxMagnitude (found by tests/fuzz/csv_import_fuzz: 1e20 was stored, and a POST refuses it).
bool ParseCellNumber(const std::string& text, double* out) {
  return ParseFiniteNumber(text, out) && std::abs(*out) <= kMaxMagnitude;
}

bool ParseInt(const std::string& text, std::int64_t* out) {
  return ParseDecimalDigits(Trim(text), 15, out);
}

// The offset of the first byte that is not well-formed UTF-8 (RFC 3629: no overlong forms, no surrogates, at most
// U+10FFFF), or npos.
std::size_t FirstInvalidUtf8(std::string_view s) {
  std::size_t i = 0;
  while (i < s.size()) {
    unsigned char c = static_cast<unsigned char>(s[i]);
    int n = -1;  // continuation bytes that follow
    if (c < 0x80) n = 0;
    else if (c >= 0xC2 && c <= 0xDF) n = 1;
    else if (c >= 0xE0 && c <= 0xEF) n = 2;
    else if (c >= 0xF0 && c <= 0xF4) n = 3;
    if (n < 0 || i + n >= s.size()) return i;
    unsigned char lo = 0x80, hi = 0xBF;  // the allowed range of the second byte
    if (c == 0xE0) lo = 0xA0;
    if (c == 0xED) hi = 0x9F;
    if (c == 0xF0) lo = 0x90;
    if (c == 0xF4) hi = 0x8F;
    for (int k = 1; k <= n; ++k) {
      unsigned char b = static_cast<unsigned char>(s[i + k]);
      if (b < (k == 1 ? lo : 0x80) || b > (k == 1 ? hi : 0xBF)) return i;
    }
    i += n + 1;
  }
  return std::string_view::npos;
}

// A label or unit for a '#' row: one line (the reader skips '#' rows line by line, before any quote is parsed).
std::string CommentCell(const std::string& s) {
  std::string one_line = s;
  for (char& c : one_line) {
    if (c == '\r' || c == '\n') c = ' ';
  }
  return CsvField(one_line);
}

// Content-Disposition for the study's export: filename* is the name in UTF-8, percent-encoded (RFC 8187), with path
// separators, quotes and control characters as '_' and leading '.', '_' and spaces dropped; filename the same with
// every byte outside [A-Za-z0-9._-] as '_' (runs of them once), or study-<id> when nothing is left. At most the
// name's first 120 bytes, whole characters.
std::string ExportDisposition(const Study& study) {
  std::string ascii, encoded;
  constexpr std::size_t kMaxNameBytes = 120;
  std::size_t cut = std::min(study.name.size(), kMaxNameBytes);
  while (cut > 0 && cut < study.name.size() && (static_cast<unsigned char>(study.name[cut]) & 0xC0) == 0x80) --cut;
  std::string name = study.name.substr(0, cut);
  for (char& c : name) {
    const unsigned char u = static_cast<unsigned char>(c);
    if (u < 0x20 || u == 0x7F || c == '/' || c == '\\' || c == '"') c = '_';
  }
  name.erase(0, name.find_first_not_of("._ "));  // no hidden file, no leading separator left
  for (unsigned char c : name) {
    const bool plain = std::isalnum(c) || c == '.' || c == '_' || c == '-';
    if (plain && c < 0x80) {
      if (c != '_' || ascii.empty() || ascii.back() != '_') ascii += static_cast<char>(c);
      encoded += static_cast<char>(c);
    } else {
      if (ascii.empty() || ascii.back() != '_') ascii += '_';
      char hex[4];
      std::snprintf(hex, sizeof hex, "%%%02X", c);
      encoded += hex;
    }
  }
  while (!ascii.empty() && (ascii.front() == '_' || ascii.front() == '.')) ascii.erase(0, 1);
  while (!ascii.empty() && (ascii.back() == '_' || ascii.back() == '.')) ascii.pop_back();
  if (ascii.empty()) ascii = "study-" + std::to_string(study.id);
  if (encoded.empty()) encoded = ascii;
  return "attachment; filename=\"" + ascii + ".csv\"; filename*=UTF-8''" + encoded + ".csv";
}

}  // namespace

Outcome HandleExportCsv(Context& ctx) {
  std::optional<std::int64_t> id = ctx.Id(0);
  std::shared_ptr<const ModelSnapshot> snapshot = id ? ctx.app.models->Get(*id) : nullptr;
  if (!snapshot) return NotFound("study " + ctx.params[0] + " does not exist");
  const Study& study = *snapshot->study;
  const std::vector<PlannedRun>* runs = &study.runs;
  std::int64_t cursor = 0;
  StatusOr<std::vector<Trial>> trials = ctx.app.store->ListTrials(study.id, 0, &cursor);
  if (!trials.ok()) return ProblemFromStatus(trials.status());
  std::map<std::int64_t, const PlannedRun*> run_of_id;
  for (const PlannedRun& r : *runs) run_of_id[r.id] = &r;
  // The BOM, then each factor's and response's label and unit in its column, then the keys.
  std::string out = "\xEF\xBB\xBF";
  constexpr const char* kTrailing = ",,,,,,,,,\r\n";  // excluded ... created_at
  auto comment_row = [&](const char* first, auto text_of) {
    out += first;
    out += ",,,";
    for (const Factor& f : study.factors) out.append(",").append(CommentCell(text_of(f.label, f.unit)));
    for (const ResponseDef& r : study.responses) out.append(",").append(CommentCell(text_of(r.label, r.unit)));
    out += kTrailing;
  };
  comment_row("# label", [](const std::string& label, const std::string&) { return label; });
  comment_row("# unit", [](const std::string&, const std::string& unit) { return unit; });
  out += "trial_id,run_id,std,source";
  // Cells are appended to `out` one by one (also cheaper than a temporary per cell): `"," + std::string` inlined here
  // draws GCC 12's false -Wrestrict (its bug 105329).
  for (const Factor& f : study.factors) out.append(",").append(CsvField(f.key));
  for (const ResponseDef& r : study.responses) out.append(",").append(CsvField(r.key));
  out += ",excluded,exclusion_reason,outside_region,operator,notes,client_id,version,correction_reason,created_at\r\n";
  for (const Trial& t : *trials) {
    out += std::to_string(t.id) + ",";
    // The run's provenance: a design run, or one added later (whose std a study of the same design lacks).
    auto run = t.data.run_id ? run_of_id.find(*t.data.run_id) : run_of_id.end();
    if (run != run_of_id.end()) {
      out.append(std::to_string(run->second->id)).append(",").append(std::to_string(run->second->std_order));
      out.append(",").append(CsvField(run->second->source));
    } else {
      out += ",,";
    }
    for (double x : t.data.settings) out.append(",").append(Num(x));
    for (const ResponseDef& r : study.responses) {
      out += ",";
      auto it = t.data.responses.find(r.key);
      if (it == t.data.responses.end()) continue;
      const ResponseValue& v = it->second;
      out += v.successes && v.attempts ? std::to_string(*v.successes) + "/" + std::to_string(*v.attempts) : Num(v.value);
    }
    out += std::string(",") + (t.excluded ? "true" : "false") + "," + CsvField(t.exclusion_reason) + "," +
           (t.data.outside ? "true" : "false") + "," + CsvField(t.data.operator_name) + "," +
           CsvField(t.data.notes) + "," + CsvField(t.client_id) + "," + std::to_string(t.version) + "," +
           CsvField(t.correction_reason) + "," + t.created_at + "\r\n";
  }
  ctx.res.set_header("Content-Disposition", ExportDisposition(study));
  ctx.res.set_content(out, "text/csv; charset=utf-8");
  return std::nullopt;
}

Outcome HandleImportCsv(Context& ctx) {
  std::optional<std::int64_t> id = ctx.Id(0);
  std::shared_ptr<const ModelSnapshot> snapshot = id ? ctx.app.models->Get(*id) : nullptr;
  if (!snapshot) return NotFound("study " + ctx.params[0] + " does not exist");
  const Study& study = *snapshot->study;
  std::string type = ctx.req.get_header_value("Content-Type");
  type = type.substr(0, type.find(';'));
  for (char& c : type) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (Trim(type) != "text/csv") {
    return Problem{ProblemKind::kUnsupportedMediaType, "the body must be text/csv, not '" + type + "'", "", nullptr};
  }
  bool allow_outside = false;
  if (auto p = BoolParam(ctx, "allow_outside", false, &allow_outside)) return p;
  if (std::size_t bad = FirstInvalidUtf8(ctx.req.body); bad != std::string_view::npos) {
    return Problem{ProblemKind::kInvalidCsv, "the CSV is not valid UTF-8 (at byte " + std::to_string(bad) + ")", "",
                   {{"errors", nlohmann::json::array()}}};
  }
  StatusOr<CsvTable> table = ParseCsv(ctx.req.body);
  if (!table.ok()) {
    return Problem{ProblemKind::kInvalidCsv, table.status().message(), "", {{"errors", nlohmann::json::array()}}};
  }
  if (table->rows.size() > kMaxImportRows) {
    return Problem{ProblemKind::kPayloadTooLarge, "at most 10000 rows per import", "", nullptr};
  }
  nlohmann::json errors = nlohmann::json::array();
  auto error = [&](int row, int line, const std::string& column, const std::string& detail) {
    errors.push_back({{"row", row}, {"line", line}, {"column", column}, {"detail", detail}});
  };
  static const std::set<std::string> kIgnored = {"run_id", "outside_region", "version", "correction_reason",
                                                 "created_at"};
  std::set<std::string> known = {"std", "source", "operator", "notes", "client_id", "trial_id", "excluded",
                                 "exclusion_reason"};
  for (const Factor& f : study.factors) known.insert(f.key);
  for (const ResponseDef& r : study.responses) known.insert(r.key);
  for (const std::string& raw : table->header) {
    std::string h = Trim(raw);
    if (!known.count(h) && !kIgnored.count(h)) error(0, 0, h, "unknown column '" + h + "'");
  }
  int std_col = table->ColumnIndex("std");
  const int source_col = table->ColumnIndex("source"), trial_col = table->ColumnIndex("trial_id");
  const int excluded_col = table->ColumnIndex("excluded"), reason_col = table->ColumnIndex("exclusion_reason");
  std::vector<int> factor_cols;
  int present = 0;
  for (const Factor& f : study.factors) {
    factor_cols.push_back(table->ColumnIndex(f.key));
    present += factor_cols.back() >= 0 ? 1 : 0;
  }
  if (present != 0 && present != static_cast<int>(study.factors.size())) {
    error(0, 0, "", "give a column for every factor, or none (settings from the std column)");
  }
  if (present == 0 && std_col < 0) error(0, 0, "std", "without factor columns a std column is needed");
  const std::vector<PlannedRun>* runs = &study.runs;
  std::vector<NewTrial> trials;
  if (errors.empty()) {
    for (std::size_t i = 0; i < table->rows.size(); ++i) {
      const auto& row = table->rows[i];
      const int n = static_cast<int>(i) + 1, line = table->lines[i];
      std::size_t before = errors.size();
      TrialRequest request;
      request.allow_outside = allow_outside;
      // An added run's std is its own study's (another study of the same design lacks it, or has another run
      // there): with factor columns such a row keeps the run only when it is an added run of this study at the same
      // settings, else it is imported by its settings.
      const bool added_run = source_col >= 0 && Trim(row[source_col]) == "added" && present > 0;
      const PlannedRun* added_candidate = nullptr;
      if (std_col >= 0 && !Trim(row[std_col]).empty() && added_run) {
        std::int64_t std_order = 0;
        if (ParseInt(row[std_col], &std_order)) {
          for (const PlannedRun& r : *runs) {
            if (r.std_order == std_order && r.source == "added") added_candidate = &r;
          }
        }
      } else if (std_col >= 0 && !Trim(row[std_col]).empty()) {
        std::int64_t std_order = 0;
        const PlannedRun* run = nullptr;
        if (ParseInt(row[std_col], &std_order)) {
          for (const PlannedRun& r : *runs) {
            if (r.std_order == std_order) run = &r;
          }
        }
        if (!run) {
          error(n, line, "std", "'" + row[std_col] + "' is not the std order of a planned run");
        } else {
          request.trial.data.run_id = run->id;
        }
      }
      if (present > 0) {
        request.has_settings = true;
        for (std::size_t j = 0; j < study.factors.size(); ++j) {
          double x = 0;
          if (!ParseCellNumber(row[factor_cols[j]], &x)) {
            error(n, line, study.factors[j].key, "'" + row[factor_cols[j]] + "' is not a number within +-1e15");
          }
          request.trial.data.settings.push_back(x);
        }
        if (added_candidate && added_candidate->settings == request.trial.data.settings) {
          request.trial.data.run_id = added_candidate->id;
        }
      } else if (!request.trial.data.run_id && errors.size() == before) {
        error(n, line, "std", "no settings and no planned run");
      }
      for (const ResponseDef& def : study.responses) {
        int col = table->ColumnIndex(def.key);
        if (col < 0 || Trim(row[col]).empty()) continue;
        std::string cell = Trim(row[col]);
        ResponseInput input;
        std::size_t slash = cell.find('/');
        if (slash != std::string::npos) {
          input.counts = true;
          if (!ParseInt(cell.substr(0, slash), &input.successes) || !ParseInt(cell.substr(slash + 1), &input.attempts)) {
            error(n, line, def.key, "'" + cell + "' is not successes/attempts (two whole numbers)");
            continue;
          }
        } else if (!ParseCellNumber(cell, &input.number)) {
          error(n, line, def.key, "'" + cell + "' is not a number within +-1e15");
          continue;
        }
        ResponseValue value;
        if (auto p = DecodeResponseValue(def, input, "", &value)) {
          error(n, line, def.key, p->detail);
          continue;
        }
        request.trial.data.responses[def.key] = value;
      }
      if (request.trial.data.responses.empty() && errors.size() == before) {
        error(n, line, "", "the row has no response value");
      }
      // The limits of the JSON fields (server/codec/trial_values.h).
      auto text = [&](const char* name, std::size_t max_length, std::string* out) {
        int col = table->ColumnIndex(name);
        if (col < 0) return;
        if (row[col].size() > max_length) {
          error(n, line, name, std::string(name) + " is longer than " + std::to_string(max_length) + " bytes");
        } else {
          *out = row[col];
        }
      };
      text("operator", kMaxOperatorLength, &request.trial.data.operator_name);
      text("notes", kMaxStringLength, &request.trial.data.notes);
      text("client_id", kMaxClientIdLength, &request.trial.client_id);
      // The export's trial_id: a row that is that very trial of this study, unchanged, is a replay (stores nothing).
      if (trial_col >= 0 && !Trim(row[trial_col]).empty()) {
        std::int64_t trial_id = 0;
        if (!ParseInt(row[trial_col], &trial_id) || trial_id < 1) {
          error(n, line, "trial_id", "'" + row[trial_col] + "' is not a trial id");
        } else {
          request.trial.same_as = trial_id;
        }
      }
      if (excluded_col >= 0) {
        const std::string flag = Trim(row[excluded_col]);
        if (flag == "true") {
          std::string reason = reason_col >= 0 ? Trim(row[reason_col]) : "";
          request.trial.exclusion_reason = reason.empty() ? std::string("excluded in the imported CSV") : reason;
        } else if (!flag.empty() && flag != "false") {
          error(n, line, "excluded", "'" + flag + "' is not true or false");
        }
      }
      if (errors.size() == before) {
        if (auto p = ResolveTrial(study, *runs, "", &request)) {
          error(n, line, p->pointer.empty() ? "" : p->pointer.substr(p->pointer.rfind('/') + 1), p->detail);
        }
      }
      trials.push_back(std::move(request.trial));
    }
  }
  if (!errors.empty()) {
    return Problem{ProblemKind::kInvalidCsv,
                   std::to_string(errors.size()) + " problem(s) in the CSV; nothing was imported", "",
                   {{"errors", errors}}};
  }
  if (trials.empty()) return Problem{ProblemKind::kInvalidCsv, "the CSV has no rows", "", {{"errors", errors}}};
  StatusOr<std::vector<TrialWrite>> written = ctx.app.store->AddTrials(study.id, trials, ctx.who.name);
  if (!written.ok()) return ProblemFromStatus(written.status());
  for (const TrialWrite& w : *written) {
    if (w.key_reused) return IdempotencyKeyReused(w.trial.client_id, w.trial.id);
  }
  nlohmann::json ids = nlohmann::json::array();
  int replays = 0;
  for (const TrialWrite& w : *written) {
    ids.push_back(w.trial.id);
    replays += w.replay ? 1 : 0;
  }
  nlohmann::json out = {{"study_id", study.id}, {"imported", written->size() - replays}, {"replayed", replays},
                        {"trial_ids", ids}};
  if (auto s = ctx.app.models->Get(study.id)) out["model_version"] = s->version;
  return ReplyJson(ctx, 201, out);
}

}  // namespace fieldtune
