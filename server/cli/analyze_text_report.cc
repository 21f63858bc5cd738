// TextReport: fixed-width tables in the layout engineers know from Design-Expert.
#include "server/cli/analyze_text_report.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <vector>

namespace fieldtune {
namespace {

constexpr double kSignificant = 0.05;       // "significant" / one star
constexpr double kHighlySignificant = 0.01;  // two stars
constexpr double kSmallestP = 0.0001;       // printed as "< 0.0001" below this
constexpr double kAdeqPrecisionMin = 4.0;   // Design-Expert: a ratio above 4 is desirable

// Fixed notation with `decimals` decimals; scientific when fixed would hide the value or be very long.
std::string Fixed(double v, int decimals) {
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
constexpr int kMinDecimals = 2;
constexpr int kMaxDecimals = 6;
constexpr int kColumnSignificant = 4;

int ColumnDecimals(const std::vector<double>& values, int significant = kColumnSignificant) {
  double smallest = 0;
  for (double v : values) {
    if (std::isfinite(v) && v != 0 && (smallest == 0 || std::abs(v) < smallest)) smallest = std::abs(v);
  }
  if (smallest == 0) return kMinDecimals;
  const int magnitude = static_cast<int>(std::floor(std::log10(smallest)));
  return std::clamp(significant - 1 - magnitude, kMinDecimals, kMaxDecimals);
}

std::string PValue(double p) {
  if (std::isnan(p)) return "";
  if (p < kSmallestP) return "< 0.0001";
  return Fixed(p, 4);
}

std::string Stars(double p) {
  if (std::isnan(p)) return "";
  if (p < kHighlySignificant) return "**";
  if (p < kSignificant) return "*";
  return "";
}

// Display width of UTF-8 text: one per code point.
size_t Width(const std::string& s) {
  size_t w = 0;
  for (unsigned char c : s) w += (c & 0xC0) != 0x80;
  return w;
}

// "A^2" -> "A²", "A^3" -> "A³" (Design-Expert's spelling).
std::string PrettyTerm(const std::string& term) {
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
std::string Decorated(const char* prefix, int value, const char* suffix) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%s%d%s", prefix, value, suffix);
  return buf;
}

// Factor letter plus key, e.g. "A-omega"; the letter alone when there are no factor names.
std::string FactorName(const Analysis& a, int index) {
  std::string name = FactorLetter(index);
  if (index < static_cast<int>(a.fitted.factors.size())) name += "-" + a.fitted.factors[index].key;
  return name;
}

// Term label in the ANOVA: main effects with their factor name ("A-omega"), others as "AB", "A²".
std::string TermLabel(const Analysis& a, const std::string& term) {
  if (term.size() == 1 && term[0] >= 'A' && term[0] <= 'Z') return FactorName(a, term[0] - 'A');
  return PrettyTerm(term);
}

std::string SourceLabel(const Analysis& a, const std::string& source) {
  if (source == "block") return "Block";
  if (source == "model") return "Model";
  if (source == "residual") return "Residual";
  if (source == "lack_of_fit") return "  Lack of Fit";
  if (source == "pure_error") return "  Pure Error";
  if (source == "total") return "Cor Total";
  return "  " + TermLabel(a, source);
}

std::string Join(const std::vector<std::string>& items, const std::string& sep) {
  std::string out;
  for (size_t i = 0; i < items.size(); ++i) out += (i ? sep : "") + items[i];
  return out;
}

void Header(const Analysis& a, std::ostream& out) {
  out << "Response: " << a.response << "\n";
  out << "Runs: " << a.n << "    Model: " << a.model << "    Terms: " << a.terms.size() << "\n";
  if (!a.fitted.factors.empty()) {
    out << "Factors:\n";
    TextTable t("LLLRR", {"Factor", "Name", "Units", "Low (-1)", "High (+1)"});
    for (size_t i = 0; i < a.fitted.factors.size(); ++i) {
      const Factor& f = a.fitted.factors[i];
      t.Add({FactorLetter(static_cast<int>(i)), f.label.empty() ? f.key : f.label, f.unit, Fixed(f.low, 4),
             Fixed(f.high, 4)});
    }
    t.Render(out);
  }
}

void Anova(const Analysis& a, std::ostream& out) {
  out << "\nANOVA for the " << a.model << " model (Type III partial sums of squares)\n";
  TextTable t("LRRRRRL", {"Source", "Sum of Squares", "df", "Mean Square", "F-value", "p-value", ""});
  std::vector<double> ss, ms;
  for (const AnovaRow& r : a.anova) {
    ss.push_back(r.ss);
    ms.push_back(r.ms);
  }
  const int ss_decimals = ColumnDecimals(ss), ms_decimals = ColumnDecimals(ms);
  for (const AnovaRow& r : a.anova) {
    std::string mark = Stars(r.p);
    if ((r.source == "model" || r.source == "lack_of_fit") && !std::isnan(r.p)) {
      mark = r.p < kSignificant ? "significant" : "not significant";
    }
    t.Add({SourceLabel(a, r.source), Fixed(r.ss, ss_decimals), std::to_string(r.df), Fixed(r.ms, ms_decimals),
           Fixed(r.f, 2),
           PValue(r.p), mark});
  }
  t.Render(out);
  out << "  (** p < 0.01, * p < 0.05)\n";
}

void FitBlock(const Analysis& a, std::ostream& out) {
  out << "\nFit statistics\n";
  const FitStatistics& s = a.fit;
  TextTable t("LRLR");
  const int d = ColumnDecimals({s.std_dev, s.mean, s.press});
  t.Add({"Std. Dev.", Fixed(s.std_dev, d), "R\u00B2", Fixed(s.r2, 4)});
  t.Add({"Mean", Fixed(s.mean, d), "Adjusted R\u00B2", Fixed(s.adj_r2, 4)});
  t.Add({"C.V. %", Fixed(s.cv_pct, 2), "Predicted R\u00B2", std::isnan(s.pred_r2) ? "undefined" : Fixed(s.pred_r2, 4)});
  t.Add({"PRESS", std::isnan(s.press) ? "undefined" : Fixed(s.press, d), "Adeq Precision", Fixed(s.adeq_precision, 4)});
  t.Render(out);
}

void Coefficients(const Analysis& a, std::ostream& out) {
  out << "\nCoefficients in terms of coded factors\n";
  TextTable t("L", {"Term", "Estimate", "Std. Error", "t-value", "p-value", "95% CI Low", "95% CI High", "VIF"});
  for (const CoefficientRow& c : a.coefficients) {
    t.Add({c.term == "Intercept" ? c.term : TermLabel(a, c.term), Fixed(c.estimate, 4), Fixed(c.std_error, 4),
           Fixed(c.t, 2), PValue(c.p), Fixed(c.ci_low, 4), Fixed(c.ci_high, 4), Fixed(c.vif, 2)});
  }
  t.Render(out);
}

void Equations(const Analysis& a, std::ostream& out) {
  const std::string missing = "(not available)";
  out << "\nFinal equation in terms of coded factors\n  " << (a.equation.coded.empty() ? missing : a.equation.coded)
      << "\n";
  out << "\nFinal equation in terms of actual factors\n  "
      << (a.equation.actual.empty() ? missing : a.equation.actual) << "\n";
}

void ContributionBlock(const Analysis& a, std::ostream& out) {
  if (a.contribution.empty()) return;
  out << "\nContribution rate K per factor (rank)\n";
  std::vector<const Contribution*> by_rank;
  for (const Contribution& c : a.contribution) by_rank.push_back(&c);
  std::sort(by_rank.begin(), by_rank.end(), [](const Contribution* x, const Contribution* y) { return x->rank < y->rank; });
  TextTable t("LLRL");
  std::vector<std::string> order;
  for (const Contribution* c : by_rank) {
    std::string letter;
    for (size_t i = 0; i < a.fitted.factors.size(); ++i) {
      if (a.fitted.factors[i].key == c->factor) letter = FactorLetter(static_cast<int>(i));
    }
    t.Add({letter, c->factor, Fixed(c->k, 2), Decorated("(", c->rank, ")")});
    order.push_back(c->factor);
  }
  t.Render(out);
  out << "  Ranking: " << Join(order, " > ") << "\n";
}

void Canonical(const Analysis& a, std::ostream& out) {
  out << "\nCanonical analysis\n";
  const CanonicalAnalysis& c = a.canonical;
  if (!c.available) {
    out << "  Not available: the model has no full quadratic part.\n";
    return;
  }
  TextTable t("L", {"Factor", "Coded", "Actual"});
  for (size_t i = 0; i < c.stationary_coded.size(); ++i) {
    t.Add({FactorName(a, static_cast<int>(i)), Fixed(c.stationary_coded[i], 4),
           i < c.stationary_actual.size() ? Fixed(c.stationary_actual[i], 4) : ""});
  }
  out << "  Stationary point:\n";
  t.Render(out, "    ");
  out << "  Predicted " << a.response << " at the stationary point: " << Fixed(c.predicted, 4) << "\n";
  std::vector<std::string> values;
  for (double v : c.eigenvalues) values.push_back(Fixed(v, 4));
  out << "  Eigenvalues: " << Join(values, ", ") << "\n";
  if (!c.eigenvectors.empty()) {
    std::vector<std::string> header = {"Factor"};
    for (size_t j = 0; j < c.eigenvectors.size(); ++j) header.push_back(Decorated("v", static_cast<int>(j + 1), ""));
    TextTable v("L", header);
    for (size_t i = 0; i < c.eigenvectors[0].size(); ++i) {
      std::vector<std::string> row = {FactorName(a, static_cast<int>(i))};
      for (const std::vector<double>& col : c.eigenvectors) row.push_back(i < col.size() ? Fixed(col[i], 4) : "");
      v.Add(row);
    }
    out << "  Eigenvectors (columns):\n";
    v.Render(out, "    ");
  }
  std::string nature = c.nature == "stationary_ridge" ? "stationary ridge" : c.nature;
  if (c.nature == "saddle") nature = "saddle point";
  out << "  Nature: " << nature << "; the stationary point is "
      << (c.inside_region ? "inside" : "outside") << " the design region (coded cube)\n";
}

void Diagnostics(const Analysis& a, std::ostream& out) {
  if (a.diagnostics.empty()) return;
  out << "\nDiagnostics\n";
  TextTable t("R", {"Run", "Actual", "Predicted", "Residual", "Leverage", "Int. Stud. Resid.", "Ext. Stud. Resid.",
               "Cook's Distance", "DFFITS"});
  std::vector<double> ys;
  for (const RunDiagnostic& d : a.diagnostics) ys.push_back(d.actual);
  const int y_decimals = ColumnDecimals(ys);
  for (const RunDiagnostic& d : a.diagnostics) {
    t.Add({std::to_string(d.run), Fixed(d.actual, y_decimals), Fixed(d.predicted, y_decimals),
           Fixed(d.residual, y_decimals),
           Fixed(d.leverage, 3), Fixed(d.student_internal, 3), Fixed(d.student_external, 3),
           Fixed(d.cooks_distance, 3), Fixed(d.dffits, 3)});
  }
  t.Render(out);
}

// Design-Expert's names of the model orders in the fit summary: "Mean", "Linear", "2FI", "Quadratic", "Cubic".
std::string OrderLabel(const std::string& order) {
  if (order == "2fi") return "2FI";
  std::string label = order;
  if (!label.empty()) label[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(label[0])));
  return label;
}

void FitSummary(const Analysis& a, std::ostream& out) {
  if (a.fit_summary.empty()) return;
  out << "\nFit summary (sequential sums of squares, lack of fit, R\u00B2 per model order)\n";
  TextTable t("LRRRRRRRRL", {"Source", "Sequential SS", "df", "F-value", "p-value", "Lack of Fit p", "R\u00B2", "Adjusted R\u00B2",
               "Predicted R\u00B2", ""});
  std::vector<double> seq;
  for (const FitSummaryRow& r : a.fit_summary) seq.push_back(r.seq_ss);
  const int seq_decimals = ColumnDecimals(seq);
  for (size_t i = 0; i < a.fit_summary.size(); ++i) {
    const FitSummaryRow& r = a.fit_summary[i];
    const std::string source = OrderLabel(r.model) + " vs " + (i == 0 ? "Total" : OrderLabel(a.fit_summary[i - 1].model));
    std::string flag = r.aliased ? "Aliased" : (r.suggested ? "Suggested" : "");
    t.Add({source, Fixed(r.seq_ss, seq_decimals), std::to_string(r.seq_df), Fixed(r.seq_f, 2), PValue(r.seq_p),
           PValue(r.lof_p), Fixed(r.r2, 4), Fixed(r.adj_r2, 4), Fixed(r.pred_r2, 4), flag});
  }
  t.Render(out);
}

void Notes(const Analysis& a, std::ostream& out) {
  if (!a.aliased.empty()) {
    std::vector<std::string> names;
    for (const std::string& s : a.aliased) names.push_back(PrettyTerm(s));
    out << "\nAliased terms (not estimable from these runs, left out): " << Join(names, ", ") << "\n";
  }
  if (!a.removed.empty()) {
    std::vector<std::string> names;
    for (const std::string& s : a.removed) names.push_back(PrettyTerm(s));
    out << "\nRemoved by backward reduction, in order: " << Join(names, ", ") << "\n";
  }
  out << "\nWarnings\n";
  if (a.warnings.empty()) {
    out << "  None.\n";
  } else {
    for (const std::string& w : a.warnings) out << "  - " << w << "\n";
  }
  if (!std::isnan(a.fit.adeq_precision)) {
    out << "\nAdeq Precision " << Fixed(a.fit.adeq_precision, 2)
        << (a.fit.adeq_precision > kAdeqPrecisionMin ? " > 4: the model can navigate the design space.\n"
                                                     : " <= 4: the signal is too weak to navigate the design space.\n");
  }
}

}  // namespace

std::string TextReport(const Analysis& a) {
  std::ostringstream out;
  Header(a, out);
  Anova(a, out);
  FitBlock(a, out);
  Coefficients(a, out);
  Equations(a, out);
  ContributionBlock(a, out);
  Canonical(a, out);
  Diagnostics(a, out);
  FitSummary(a, out);
  Notes(a, out);
  return out.str();
}

}  // namespace fieldtune
