// RFC 4180 CSV parsing with the tolerances spreadsheets need (BOM, CRLF, comment lines before the header).
#include "server/codec/csv_reader.h"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

namespace fieldtune {
namespace {

constexpr std::string_view kUtf8Bom = "\xEF\xBB\xBF";

std::string_view Trim(std::string_view s) {
  size_t b = 0, e = s.size();
  while (b < e && (s[b] == ' ' || s[b] == '\t')) ++b;
  while (e > b && (s[e - 1] == ' ' || s[e - 1] == '\t')) --e;
  return s.substr(b, e - b);
}

// One physical record: its fields and the line it started on.
struct Record {
  std::vector<std::string> fields;
  int line = 0;
  bool blank = false;  // the record is an empty line
};

// Splits `text` into records. A quoted field may hold commas, doubled quotes and line breaks.
// `first_line` is the file line `text` starts on.
StatusOr<std::vector<Record>> SplitRecords(std::string_view text, int first_line) {
  std::vector<Record> records;
  size_t i = 0;
  int line = first_line;
  const size_t n = text.size();
  while (i < n) {
    Record rec;
    rec.line = line;
    std::string field;
    bool field_was_quoted = false;
    bool any_char = false;
    while (true) {
      if (i >= n) {
        rec.fields.push_back(std::move(field));
        break;
      }
      char c = text[i];
      if (c == '"' && !field_was_quoted && Trim(field).empty()) {
        // Quoted field: read to the closing quote.
        field.clear();
        field_was_quoted = true;
        any_char = true;
        const int quote_line = line;
        ++i;
        bool closed = false;
        while (i < n) {
          char q = text[i];
          if (q == '"') {
            if (i + 1 < n && text[i + 1] == '"') {
              field += '"';
              i += 2;
              continue;
            }
            ++i;
            closed = true;
            break;
          }
          if (q == '\n') ++line;
          field += q;
          ++i;
        }
        if (!closed) {
          return InvalidArgumentError("line " + std::to_string(quote_line) + ": a quoted field is never closed");
        }
        while (i < n && (text[i] == ' ' || text[i] == '\t')) ++i;
        if (i < n && text[i] != ',' && text[i] != '\n' && text[i] != '\r') {
          return InvalidArgumentError("line " + std::to_string(line) + ": unexpected text after a closing quote");
        }
        continue;
      }
      if (c == ',') {
        rec.fields.push_back(std::move(field));
        field.clear();
        field_was_quoted = false;
        any_char = true;
        ++i;
        continue;
      }
      if (c == '\r' || c == '\n') {
        if (c == '\r' && i + 1 < n && text[i + 1] == '\n') ++i;
        ++i;
        ++line;
        rec.fields.push_back(std::move(field));
        break;
      }
      if (field_was_quoted) {
        return InvalidArgumentError("line " + std::to_string(line) + ": unexpected text after a closing quote");
      }
      field += c;
      any_char = true;
      ++i;
    }
    rec.blank = !any_char || (rec.fields.size() == 1 && !field_was_quoted && Trim(rec.fields[0]).empty());
    records.push_back(std::move(rec));
  }
  return records;
}

}  // namespace

int CsvTable::ColumnIndex(std::string_view name) const {
  for (size_t i = 0; i < header.size(); ++i) {
    if (header[i] == Trim(name)) return static_cast<int>(i);
  }
  return -1;
}

StatusOr<CsvTable> ParseCsv(std::string_view text) {
  if (text.substr(0, kUtf8Bom.size()) == kUtf8Bom) text.remove_prefix(kUtf8Bom.size());
  // Comment lines are recognised on raw lines before the header, so a quote inside a comment does not matter.
  size_t pos = 0;
  int line = 1;
  while (pos < text.size()) {
    size_t end = text.find('\n', pos);
    std::string_view raw = text.substr(pos, end == std::string_view::npos ? std::string_view::npos : end - pos);
    std::string_view trimmed = Trim(raw);
    if (!trimmed.empty() && trimmed.back() == '\r') trimmed = Trim(trimmed.substr(0, trimmed.size() - 1));
    if (!trimmed.empty() && trimmed.front() != '#') break;
    if (end == std::string_view::npos) {
      pos = text.size();
      break;
    }
    pos = end + 1;
    ++line;
  }
  StatusOr<std::vector<Record>> records = SplitRecords(text.substr(pos), line);
  if (!records.ok()) return records.status();
  CsvTable table;
  bool have_header = false;
  for (Record& rec : *records) {
    if (rec.blank) continue;
    const int file_line = rec.line;
    if (!have_header) {
      for (std::string& f : rec.fields) table.header.emplace_back(Trim(f));
      have_header = true;
      continue;
    }
    if (rec.fields.size() != table.header.size()) {
      return InvalidArgumentError("row " + std::to_string(table.rows.size() + 1) + " (line " +
                                  std::to_string(file_line) + ") has " + std::to_string(rec.fields.size()) +
                                  " fields but the header has " + std::to_string(table.header.size()));
    }
    table.rows.push_back(std::move(rec.fields));
    table.lines.push_back(file_line);
  }
  if (!have_header) return InvalidArgumentError("the file has no header row");
  return table;
}

StatusOr<CsvTable> ReadCsvFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return NotFoundError("cannot open '" + path + "': " + std::strerror(errno));
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) return NotFoundError("cannot read '" + path + "'");
  StatusOr<CsvTable> table = ParseCsv(buffer.str());
  if (!table.ok()) return InvalidArgumentError(path + ": " + table.status().message());
  return table;
}

bool ParseFiniteNumber(std::string_view text, double* value) {
  std::string_view t = Trim(text);
  if (t.empty()) return false;
  if (t.size() > 1 && t[0] == '+' && t[1] != '-') t.remove_prefix(1);
  double v = 0;
  auto [ptr, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
  if (ec != std::errc() || ptr != t.data() + t.size() || !std::isfinite(v)) return false;
  *value = v;
  return true;
}

StatusOr<std::vector<double>> NumericColumn(const CsvTable& table, int column) {
  std::vector<double> values;
  values.reserve(table.rows.size());
  for (size_t r = 0; r < table.rows.size(); ++r) {
    const std::string& text = table.rows[r][column];
    double v = 0;
    if (!ParseFiniteNumber(text, &v)) {
      std::string what = Trim(text).empty() ? "is empty" : "'" + text + "' is not a number";
      return InvalidArgumentError("row " + std::to_string(r + 1) + " (line " + std::to_string(table.lines[r]) +
                                  "), column '" + table.header[column] + "': " + what);
    }
    values.push_back(v);
  }
  return values;
}

}  // namespace fieldtune
