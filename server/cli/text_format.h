// Plain-text formatting shared by the analyze reports: numbers with a fixed number of decimals, p-values and stars,
// Design-Expert's term spelling and an auto-sized text table. Header-only, pure; thread-safe.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ostream>
#include <string>
#include <vector>

namespace fieldtune::text_format {

inline constexpr double kSignificant = 0.05;       // "significant" / one star
inline constexpr double kHighlySignificant = 0.01;  // two stars
inline constexpr double kSmallestP = 0.0001;       // printed as "< 0.0001" below this
inline constexpr double kAdeqPrecisionMin = 4.0;   // Design-Expert: a ratio above 4 is desirable

// Fixed notation with `decimals` decimals; scientific when fixed would hide the value or be very long.
inline std::string Fixed(double v, int decimals) {
  if (std::isnan(v)) return "";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[64];
  const double a = std::abs(v);
  if (a != 0 && (a < 0.5 * std::pow(10.0, -decimals) || a >= 1e10)) {
    std::snprintf(buf, sizeof buf, "%.3e", v);
  } else {
    std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  }
  return buf;
}

// Decimals that show `significant` digits of the smallest non-zero |value| in `values` (at least kMinDecimals,
// at most kMaxDecimals), so a column of sums of squares reads the same whatever the response's scale.
inline constexpr int kMinDecimals = 2;
inline constexpr int kMaxDecimals = 6;
inline constexpr int kColumnSignificant = 4;

inline int ColumnDecimals(const std::vector<double>& values, int significant = kColumnSignificant) {
  double smallest = 0;
  for (double v : values) {
    if (std::isfinite(v) && v != 0 && (smallest == 0 || std::abs(v) < smallest)) smallest = std::abs(v);
  }
  if (smallest == 0) return kMinDecimals;
  const int magnitude = static_cast<int>(std::floor(std::log10(smallest)));
  return std::clamp(significant - 1 - magnitude, kMinDecimals, kMaxDecimals);
}

inline std::string PValue(double p) {
  if (std::isnan(p)) return "";
  if (p < kSmallestP) return "< 0.0001";
  return Fixed(p, 4);
}

inline std::string Stars(double p) {
  if (std::isnan(p)) return "";
  if (p < kHighlySignificant) return "**";
  if (p < kSignificant) return "*";
  return "";
}

// Display width of UTF-8 text: one per code point.
inline size_t Width(const std::string& s) {
  size_t w = 0;
  for (unsigned char c : s) w += (c & 0xC0) != 0x80;
  return w;
}

// "A^2" -> "A²", "A^3" -> "A³" (Design-Expert's spelling).
inline std::string PrettyTerm(const std::string& term) {
  std::string out;
  for (size_t i = 0; i < term.size(); ++i) {
    if (term[i] == '^' && i + 1 < term.size() && (term[i + 1] == '2' || term[i + 1] == '3')) {
      out += term[i + 1] == '2' ? "\u00B2" : "\u00B3";
      ++i;
    } else {
      out += term[i];
    }
  }
  return out;
}

// A table with auto-sized columns. `align` has one letter per column, 'L' (left) or 'R' (right); columns past its
// end are right-aligned. No header row when `header` is empty.
class TextTable {
 public:
  explicit TextTable(std::string align, std::vector<std::string> header = {}) : align_(std::move(align)) {
    if (!header.empty()) rows_.push_back(std::move(header));
  }
  void Add(std::vector<std::string> row) { rows_.push_back(std::move(row)); }

  void Render(std::ostream& out, const std::string& indent = "  ") const {
    std::vector<size_t> widths;
    for (const auto& row : rows_) {
      if (widths.size() < row.size()) widths.resize(row.size(), 0);
      for (size_t c = 0; c < row.size(); ++c) widths[c] = std::max(widths[c], Width(row[c]));
    }
    for (const auto& row : rows_) {
      std::string line = indent;
      for (size_t c = 0; c < row.size(); ++c) {
        const std::string pad(widths[c] - Width(row[c]), ' ');
        if (c > 0) line += "  ";
        const bool left = c < align_.size() && align_[c] == 'L';
        line += left ? row[c] + pad : pad + row[c];
      }
      while (!line.empty() && line.back() == ' ') line.pop_back();
      out << line << '\n';
    }
  }

 private:
  std::string align_;
  std::vector<std::vector<std::string>> rows_;
};

// Integer as text with a prefix and suffix, e.g. Decorated("(", 1, ")") = "(1)".
inline std::string Decorated(const char* prefix, int value, const char* suffix) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%s%d%s", prefix, value, suffix);
  return buf;
}

}  // namespace fieldtune::text_format
