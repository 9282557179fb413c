#include "framework/report/table_format.hpp"

#include <sys/ioctl.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>

#include "framework/core/error.hpp"

namespace wb {
namespace {

/// Display width in columns (UTF-8 continuation bytes take none).
std::size_t Width(const std::string& s) {
  std::size_t w = 0;
  for (unsigned char c : s) w += (c & 0xC0U) != 0x80U ? 1 : 0;
  return w;
}

std::string Pad(const std::string& s, std::size_t width, bool left) {
  const std::string pad(width > Width(s) ? width - Width(s) : 0, ' ');
  return left ? s + pad : pad + s;
}

/// `text` broken at spaces into lines of at most `width` columns (0: one line); a word longer
/// than the width stands alone; continuation lines are indented by two spaces.
std::string Wrap(const std::string& text, std::size_t width) {
  if (width == 0 || Width(text) <= width) return text;
  std::string out, line;
  std::size_t start = 0;
  while (start <= text.size()) {
    std::size_t end = text.find(' ', start);
    if (end == std::string::npos) end = text.size();
    const std::string word = text.substr(start, end - start);
    if (!line.empty() && Width(line) + 1 + Width(word) > width) {
      out += line + "\n";
      line = "  " + word;
    } else {
      line += (line.empty() ? "" : " ") + word;
    }
    start = end + 1;
  }
  return out + line;
}

bool HasSpread(const std::vector<TextCell>& row) {
  return std::any_of(row.begin(), row.end(),
                     [](const TextCell& c) { return !c.sd.empty() || !c.ci.empty(); });
}

/// "1.2 ± 0.03", "1.2 ± 0.03 (95% ± 0.07)" or "1.2" as `style` says; `pm` is the ± sign.
std::string WithSpread(const TextCell& c, SpreadStyle style, const std::string& pm) {
  std::string s = c.value;
  const bool sd = !c.sd.empty() && (style == SpreadStyle::kSd || style == SpreadStyle::kBoth);
  const bool ci = !c.ci.empty() && (style == SpreadStyle::kCi || style == SpreadStyle::kBoth);
  if (sd) s += " " + pm + " " + c.sd;
  if (ci) s += sd ? " (95% " + pm + " " + c.ci + ")" : " " + pm + " " + c.ci;
  return s;
}

/// The caption line that explains the spread, or "" when no row has one.
std::string SpreadCaption(const TextTable& t, SpreadStyle style, const std::string& pm) {
  if (style == SpreadStyle::kNone) return "";
  if (std::none_of(t.rows.begin(), t.rows.end(), HasSpread)) return "";
  std::string text = "mean over a row's runs (seeds, repetitions)";
  if (style == SpreadStyle::kSd || style == SpreadStyle::kBoth) {
    text += "; " + pm + " sd: sample standard deviation";
  }
  if (style == SpreadStyle::kCi || style == SpreadStyle::kBoth) {
    text += "; " + pm + " 95% t: half-width of the 95 % Student-t interval of the mean";
  }
  return text;
}

}  // namespace

MetricHeading HeadingOf(const std::string& metric) {
  static const std::map<std::string, MetricHeading> kHeadings = {
      {"samples", {"samples", ""}},
      {"failures", {"failures", ""}},
      {"not_applicable", {"n/a", ""}},
      {"F_I_mean", {"F_I mean", "N"}},
      {"F_I_max", {"F_I max", "N"}},
      {"T_I_mean", {"T_I mean", "N m"}},
      {"T_I_max", {"T_I max", "N m"}},
      {"F_I_nullspace_mean", {"F_I null mean", "N"}},
      {"F_I_nullspace_max", {"F_I null max", "N"}},
      {"T_I_nullspace_mean", {"T_I null mean", "N m"}},
      {"T_I_nullspace_max", {"T_I null max", "N m"}},
      {"gamma_mean", {"gamma mean", ""}},
      {"cost_mean", {"J(h_M) mean", "N, N m"}},
      {"F_I_truth_mean", {"F_I truth mean", "N"}},
      {"F_I_truth_max", {"F_I truth max", "N"}},
      {"T_I_truth_mean", {"T_I truth mean", "N m"}},
      {"T_I_truth_max", {"T_I truth max", "N m"}},
      {"applied_F_max", {"applied F max", "N"}},
      {"applied_T_max", {"applied T max", "N m"}},
      {"F_I_rmse", {"F_I rmse", "N"}},
      {"T_I_rmse", {"T_I rmse", "N m"}},
      {"F_I_error_max", {"F_I err max", "N"}},
      {"T_I_error_max", {"T_I err max", "N m"}},
      {"F_I_inflation", {"F_I inflation", ""}},
      {"T_I_inflation", {"T_I inflation", ""}},
      {"false_disagreement_rate", {"false disagr", ""}},
      {"F_I_reference_mean", {"F_I ref mean", "N"}},
      {"F_I_reference_max", {"F_I ref max", "N"}},
      {"T_I_reference_mean", {"T_I ref mean", "N m"}},
      {"T_I_reference_max", {"T_I ref max", "N m"}},
      {"F_I_reference_rmse", {"F_I ref rmse", "N"}},
      {"T_I_reference_rmse", {"T_I ref rmse", "N m"}},
      {"plausibility_violation_max", {"plaus viol max", "N, N m"}},
      {"plausibility_violation_mean", {"plaus viol mean", "N, N m"}},
      {"solve_ns_median", {"solve p50", "ns"}},
      {"solve_ns_p95", {"solve p95", "ns"}},
      {"solve_ns_max", {"solve max", "ns"}},
      {"solve_ns_mean", {"solve mean", "ns"}},
      {"iterations_mean", {"iter mean", ""}},
      {"iterations_max", {"iter max", ""}},
      {"iterations_cold_max", {"iter cold max", ""}},
      {"iterations_warm_mean", {"iter warm mean", ""}},
      {"iterations_warm_max", {"iter warm max", ""}},
  };
  const auto it = kHeadings.find(metric);
  return it == kHeadings.end() ? MetricHeading{metric, ""} : it->second;
}

SpreadStyle ParseSpreadStyle(const std::string& text) {
  if (text == "none") return SpreadStyle::kNone;
  if (text == "sd") return SpreadStyle::kSd;
  if (text == "ci") return SpreadStyle::kCi;
  if (text == "both") return SpreadStyle::kBoth;
  throw InputError("unknown spread '" + text + "'", "--spread", "none, sd, ci or both");
}

double StudentT975(int dof) {
  // t_{0.975, ν} for ν = 1…30 (standard tables, 4 significant digits suffice at 4-digit output).
  static const double kTable[30] = {12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306,
                                    2.262,  2.228, 2.201, 2.179, 2.160, 2.145, 2.131, 2.120,
                                    2.110,  2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064,
                                    2.060,  2.056, 2.052, 2.048, 2.045, 2.042};
  if (dof < 1) return std::nan("");
  if (dof <= 30) return kTable[dof - 1];
  // Cornish–Fisher expansion of t in powers of 1/ν around the normal quantile z (Abramowitz &
  // Stegun 26.7.5); its first omitted term is below 1e-4 for ν > 30.
  const double z = 1.959963984540054;
  const double v = dof;
  const double z3 = z * z * z;
  const double z5 = z3 * z * z;
  return z + (z3 + z) / (4.0 * v) + (5.0 * z5 + 16.0 * z3 + 3.0 * z) / (96.0 * v * v);
}

Spread SpreadOf(const std::vector<double>& values) {
  Spread s;
  double sum = 0.0;
  for (double v : values) {
    if (std::isfinite(v)) {
      sum += v;
      ++s.n;
    }
  }
  const double nan = std::nan("");
  s.mean = s.n > 0 ? sum / s.n : nan;
  if (s.n < 2) {
    s.sd = s.ci_low = s.ci_high = nan;
    return s;
  }
  double squares = 0.0;
  for (double v : values) {
    if (std::isfinite(v)) squares += (v - s.mean) * (v - s.mean);
  }
  s.sd = std::sqrt(squares / (s.n - 1));
  const double half = StudentT975(s.n - 1) * s.sd / std::sqrt(static_cast<double>(s.n));
  s.ci_low = s.mean - half;
  s.ci_high = s.mean + half;
  return s;
}

std::size_t TerminalWidth() {
  if (const char* columns = std::getenv("COLUMNS")) {
    char* end = nullptr;
    const long v = std::strtol(columns, &end, 10);
    if (end != columns && *end == '\0' && v > 0) return static_cast<std::size_t>(v);
  }
  if (isatty(STDOUT_FILENO) != 0) {
    winsize size{};
    if (ioctl(STDOUT_FILENO, TIOCGWINSZ, &size) == 0 && size.ws_col > 0) return size.ws_col;
  }
  return 100;
}

void PrintTextTable(const TextTable& t, const TextLayout& layout, bool first, std::ostream& out) {
  const bool show_sd = layout.spread == SpreadStyle::kSd || layout.spread == SpreadStyle::kBoth;
  const bool show_ci = layout.spread == SpreadStyle::kCi || layout.spread == SpreadStyle::kBoth;
  const std::string sd_label = "  \u00b1 sd";
  const std::string ci_label = "  \u00b1 95% t";
  const std::size_t columns = t.headings.size();
  std::vector<std::size_t> widths(columns, 0);
  for (std::size_t k = 0; k < columns; ++k) {
    widths[k] = std::max(Width(t.headings[k].name), Width(t.headings[k].unit) + 2);
    for (const auto& row : t.rows) {
      widths[k] = std::max(widths[k], Width(row[k].value));
      if (show_sd) widths[k] = std::max(widths[k], Width(row[k].sd));
      if (show_ci) widths[k] = std::max(widths[k], Width(row[k].ci));
    }
  }
  bool any_spread = false;
  for (const auto& row : t.rows) any_spread = any_spread || HasSpread(row);
  if (any_spread && show_sd) widths[0] = std::max(widths[0], Width(sd_label));
  if (any_spread && show_ci) widths[0] = std::max(widths[0], Width(ci_label));
  // The label columns always, then the metric columns in order while they fit.
  std::vector<std::size_t> shown;
  std::vector<std::string> left_out;
  std::size_t total = 0;
  for (std::size_t k = 0; k < columns; ++k) {
    const std::size_t add = widths[k] + (k == 0 ? 0 : 2);
    if (k < 2 || layout.width == 0 || total + add <= layout.width) {
      shown.push_back(k);
      total += add;
    } else {
      left_out.push_back(k < t.keys.size() ? t.keys[k] : t.headings[k].name);
    }
  }
  auto line = [&](const std::vector<std::string>& cells) {
    std::string text;
    for (std::size_t s = 0; s < shown.size(); ++s) {
      const std::size_t k = shown[s];
      text += (s == 0 ? "" : "  ") + Pad(cells[k], widths[k], k < 2);
    }
    while (!text.empty() && text.back() == ' ') text.pop_back();
    out << text << '\n';
  };
  out << (first ? "" : "\n") << "== " << t.title << " ==\n";
  for (const auto& c : t.captions) out << Wrap(c, layout.width) << '\n';
  const std::string spread_caption = SpreadCaption(t, layout.spread, "\u00b1");
  if (!spread_caption.empty()) out << Wrap(spread_caption, layout.width) << '\n';
  std::vector<std::string> names, units;
  for (const auto& h : t.headings) {
    names.push_back(h.name);
    units.push_back(h.unit.empty() ? "" : "[" + h.unit + "]");
  }
  line(names);
  if (std::any_of(shown.begin(), shown.end(), [&](std::size_t k) { return !units[k].empty(); })) {
    line(units);
  }
  out << std::string(total, '-') << '\n';
  for (const auto& row : t.rows) {
    std::vector<std::string> cells;
    cells.reserve(row.size());
    for (const auto& c : row) cells.push_back(c.value);
    line(cells);
    if (!HasSpread(row)) continue;
    for (const bool sd : {true, false}) {
      if (sd ? !show_sd : !show_ci) continue;
      std::vector<std::string> spread = {sd ? sd_label : ci_label, ""};
      for (std::size_t k = 2; k < row.size(); ++k) spread.push_back(sd ? row[k].sd : row[k].ci);
      line(spread);
    }
  }
  for (const auto& note : t.notes) out << Wrap(note, layout.width) << '\n';
  if (!left_out.empty()) {
    std::string names_left;
    for (const auto& n : left_out) names_left += (names_left.empty() ? "" : ", ") + n;
    out << Wrap("not shown at " + std::to_string(layout.width) + " columns: " + names_left +
                    " (wider terminal or COLUMNS=N, --wide, or choose with --metrics)",
                layout.width)
        << '\n';
  }
}

void PrintMarkdownTable(const TextTable& t, const TextLayout& layout, bool first,
                        std::ostream& out) {
  out << (first ? "" : "\n") << "### " << t.title << "\n\n";
  std::vector<std::string> captions = t.captions;
  const std::string spread_caption = SpreadCaption(t, layout.spread, "\u00b1");
  if (!spread_caption.empty()) captions.push_back(spread_caption);
  for (const auto& c : captions) out << c << "\n\n";
  out << '|';
  for (const auto& h : t.headings) out << ' ' << h.Label() << " |";
  out << "\n|";
  for (std::size_t k = 0; k < t.headings.size(); ++k) out << (k < 2 ? " :--- |" : " ---: |");
  out << '\n';
  for (const auto& row : t.rows) {
    out << '|';
    for (const auto& cell : row) out << ' ' << WithSpread(cell, layout.spread, "\u00b1") << " |";
    out << '\n';
  }
  if (!t.notes.empty()) out << '\n';
  for (const auto& note : t.notes) out << "- " << note << '\n';
}

std::string LatexEscape(const std::string& text) {
  std::string out;
  for (std::size_t k = 0; k < text.size(); ++k) {
    const char c = text[k];
    switch (c) {
      case '_':
      case '&':
      case '%':
      case '$':
      case '#':
      case '{':
      case '}':
        out += '\\';
        out += c;
        break;
      case '\\':
        out += "\\textbackslash{}";
        break;
      case '~':
        out += "\\textasciitilde{}";
        break;
      case '^':
        out += "\\textasciicircum{}";
        break;
      default:
        // The UTF-8 characters of the report's texts, in math mode.
        if (text.compare(k, 2, "\u00b1") == 0) {
          out += "$\\pm$";
          ++k;
        } else if (text.compare(k, 2, "\u00d7") == 0) {
          out += "$\\times$";
          ++k;
        } else {
          out += c;
        }
    }
  }
  return out;
}

void PrintLatexTable(const TextTable& t, const TextLayout& layout, std::ostream& out) {
  out << "\\begin{table}[htbp]\n\\centering\n\\caption{" << LatexEscape(t.title);
  std::vector<std::string> captions = t.captions;
  const std::string spread_caption = SpreadCaption(t, layout.spread, "\u00b1");
  if (!spread_caption.empty()) captions.push_back(spread_caption);
  for (const auto& c : captions) out << ". " << LatexEscape(c);
  out << "}\n\\begin{tabular}{";
  for (std::size_t k = 0; k < t.headings.size(); ++k) out << (k < 2 ? 'l' : 'r');
  out << "}\n\\toprule\n";
  for (std::size_t k = 0; k < t.headings.size(); ++k) {
    out << (k == 0 ? "" : " & ") << LatexEscape(t.headings[k].Label());
  }
  out << " \\\\\n\\midrule\n";
  for (const auto& row : t.rows) {
    for (std::size_t k = 0; k < row.size(); ++k) {
      out << (k == 0 ? "" : " & ") << LatexEscape(WithSpread(row[k], layout.spread, "\u00b1"));
    }
    out << " \\\\\n";
  }
  out << "\\bottomrule\n\\end{tabular}\n";
  for (const auto& note : t.notes) out << "\\par\\footnotesize " << LatexEscape(note) << "\n";
  out << "\\end{table}\n";
}

}  // namespace wb
