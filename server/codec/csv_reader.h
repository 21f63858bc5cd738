// RFC 4180 CSV reading for run tables: quoted fields, CRLF, a UTF-8 BOM, '#' comment lines before the header.
// Pure functions on value types (ReadCsvFile reads one file); thread-safe.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "core/status.h"

namespace fieldtune {

// A parsed table: the header and the data rows, all fields as text.
struct CsvTable {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;  // every row has header.size() fields
  std::vector<int> lines;                      // 1-based line of the file where each row starts

  // Index of the column named `name` (exact match after trimming spaces), or -1.
  int ColumnIndex(std::string_view name) const;
};

// Parses `text`. Lines that start with '#' (and blank lines) before the header are skipped; blank lines after it too.
// Fails with InvalidArgument naming the line on an unterminated quote, text after a closing quote, a missing header,
// or a row whose field count differs from the header's.
StatusOr<CsvTable> ParseCsv(std::string_view text);

// Reads and parses the file at `path`; NotFound when it cannot be opened (the message names the path).
StatusOr<CsvTable> ReadCsvFile(const std::string& path);

// The numeric values of column `column` of `table`. Fails with InvalidArgument naming the row (1-based data row),
// its file line and the column when a value is empty, not a number or not finite.
StatusOr<std::vector<double>> NumericColumn(const CsvTable& table, int column);

// Parses one number (surrounding spaces allowed). False when `text` is not exactly one finite number.
bool ParseFiniteNumber(std::string_view text, double* value);

}  // namespace fieldtune
