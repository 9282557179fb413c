#include "framework/report/html_report.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "framework/core/error.hpp"

namespace wb {
namespace {

using namespace report_detail;

std::string Escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '&':
        out += "&amp;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

/// "exp-beam": an element id from a name (letters, digits, '-' and '_' kept).
std::string Anchor(const std::string& prefix, const std::string& name) {
  std::string out = prefix + "-";
  for (char c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '-' || c == '_';
    out += ok ? c : '_';
  }
  return out;
}

/// Plain styles, no web fonts; tables scroll sideways inside their block when wide.
constexpr const char* kStyle = R"css(
body { font-family: sans-serif; margin: 1.5em auto; max-width: 1200px; padding: 0 1em;
       color: #111; background: #fff; line-height: 1.4; }
h1 { font-size: 1.6em; } h2 { border-bottom: 2px solid #0072B2; padding-bottom: .2em; }
h3 { margin-top: 2em; }
.scroll { overflow-x: auto; }
table { border-collapse: collapse; margin: .5em 0; font-size: .9em; }
th, td { border: 1px solid #bbb; padding: .25em .5em; }
th { background: #eef3f8; text-align: left; }
td.num { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }
caption { caption-side: top; text-align: left; color: #444; font-size: .9em; padding: .2em 0; }
table.provenance th { width: 12em; }
pre { background: #f6f6f6; border: 1px solid #ddd; padding: .6em; overflow-x: auto;
      font-size: .85em; }
figure { margin: 1em 0; }
figure svg { width: 100%; height: auto; max-width: 1000px; display: block; }
figcaption { color: #444; font-size: .85em; }
.note { color: #444; font-size: .9em; }
dt { font-weight: bold; margin-top: .6em; } dd { margin-left: 1.5em; }
)css";

/// The SVG element of a gnuplot SVG file's text, without its XML prolog, with every id (and each
/// reference to one) prefixed by `prefix` so that several figures can share one page.
std::string InlineSvg(const std::string& svg, const std::string& prefix) {
  const auto start = svg.find("<svg");
  if (start == std::string::npos) return "";
  std::string out;
  out.reserve(svg.size());
  for (std::size_t k = start; k < svg.size(); ++k) {
    out += svg[k];
    // id='x' / id="x"  →  id='PREFIXx'; url(#x), href='#x', xlink:href="#x"  →  #PREFIXx.
    const bool id = out.size() >= 4 && (svg[k] == '\'' || svg[k] == '"') &&
                    out.compare(out.size() - 4, 3, "id=") == 0 &&
                    (out.size() == 4 || out[out.size() - 5] == ' ' || out[out.size() - 5] == '\n');
    const bool ref =
        svg[k] == '#' && out.size() >= 2 &&
        (out[out.size() - 2] == '(' || out[out.size() - 2] == '\'' || out[out.size() - 2] == '"');
    if (id || ref) out += prefix;
  }
  return out;
}

/// The provenance record: the newest invocation's build and configuration, every invocation's
/// times and counters, and the effective TOML.
void PrintProvenance(ResultsDb& db, const std::string& experiment, std::ostream& out) {
  const std::vector<InvocationRow> runs = ReadInvocations(db, experiment);
  out << "<h3>Provenance</h3>\n";
  if (runs.empty()) {
    out << "<p class=\"note\">No invocation of this experiment is stored (its cells came from "
           "another database).</p>\n";
    return;
  }
  const InvocationRow& newest = runs.front();
  const std::string dirty = newest.Get("git_dirty") == "1" ? " (uncommitted changes)" : "";
  const std::vector<std::pair<std::string, std::string>> record = {
      {"description", newest.Get("description")},
      {"file", newest.Get("file")},
      {"commit", newest.Get("git_commit") + dirty},
      {"code version", newest.Get("code_version")},
      {"compiler", newest.Get("compiler")},
      {"build type", newest.Get("build_type")},
      {"host", newest.Get("host")},
      {"command line", newest.Get("command_line")},
      {"configuration SHA-256", newest.Get("config_hash")},
  };
  out << "<div class=\"scroll\"><table class=\"provenance\">\n<caption>newest invocation"
      << "</caption>\n";
  for (const auto& [name, value] : record) {
    out << "<tr><th>" << Escape(name) << "</th><td>" << Escape(value) << "</td></tr>\n";
  }
  out << "</table></div>\n<div class=\"scroll\"><table class=\"invocations\">\n<caption>"
         "invocations (times UTC)</caption>\n<tr><th>started</th><th>finished</th><th>status"
         "</th><th>host</th><th>commit</th><th>shard</th><th>jobs</th><th>cells computed</th>"
         "<th>cells skipped</th><th>cells failed</th></tr>\n";
  for (const auto& inv : runs) {
    const std::string shard = std::to_string(std::atoi(inv.Get("shard_index").c_str()) + 1) + "/" +
                              inv.Get("shard_count");
    out << "<tr><td>" << Escape(inv.Get("started_at")) << "</td><td>"
        << Escape(inv.Get("finished_at")) << "</td><td>" << Escape(inv.Get("status")) << "</td><td>"
        << Escape(inv.Get("host")) << "</td><td>" << Escape(inv.Get("git_commit").substr(0, 12))
        << "</td><td class=\"num\">" << Escape(shard) << "</td><td class=\"num\">"
        << Escape(inv.Get("jobs")) << "</td><td class=\"num\">" << Escape(inv.Get("cells_computed"))
        << "</td><td class=\"num\">" << Escape(inv.Get("cells_skipped"))
        << "</td><td class=\"num\">" << Escape(inv.Get("cells_failed")) << "</td></tr>\n";
  }
  out << "</table></div>\n<details><summary>effective TOML of the newest invocation</summary>"
      << "<pre>" << Escape(newest.Get("config_toml")) << "</pre></details>\n";
}

void PrintTable(const TableText& t, std::ostream& out) {
  out << "<div class=\"scroll\"><table class=\"results\">\n";
  if (!t.caption.empty()) out << "<caption>" << Escape(t.caption) << "</caption>\n";
  out << "<thead><tr>";
  for (const auto& h : t.header) out << "<th>" << Escape(h) << "</th>";
  out << "</tr></thead>\n<tbody>\n";
  for (const auto& row : t.rows) {
    out << "<tr>";
    for (std::size_t k = 0; k < row.size(); ++k) {
      out << (k < 2 ? "<td>" : "<td class=\"num\">") << Escape(row[k]) << "</td>";
    }
    out << "</tr>\n";
  }
  out << "</tbody></table></div>\n";
  if (!t.notes.empty()) {
    out << "<ul class=\"note\">\n";
    for (const auto& note : t.notes) out << "<li>" << Escape(note) << "</li>\n";
    out << "</ul>\n";
  }
}

/// A rendered figure: its file stem and its SVG text.
struct SvgFigure {
  std::string name;
  std::string svg;
};

/// Figures by block: (experiment, entry, scenario) → figures in the order rendered.
using FigureIndex =
    std::map<std::tuple<std::string, std::string, std::string>, std::vector<SvgFigure>>;

/// Renders the SVG figures into `directory` and reads them back.
FigureIndex RenderSvgFigures(ResultsDb& db, const ReportOptions& options,
                             const std::string& directory) {
  PlotOptions plot;
  plot.experiment = options.experiment;
  plot.directory = directory;
  plot.formats = {"svg"};
  plot.gnuplot = options.gnuplot;
  FigureIndex index;
  for (const auto& f : RenderFigures(db, plot)) {
    for (const auto& image : f.images) {
      std::ifstream in(image);
      std::stringstream text;
      text << in.rdbuf();
      index[{f.experiment, f.entry, f.scenario}].push_back({f.name, text.str()});
    }
  }
  return index;
}

/// The figures of one block, inlined; `counter` numbers the figures of the page.
void PrintFigures(const FigureIndex& index, const std::string& experiment, const std::string& entry,
                  const std::string& scenario, int* counter, std::ostream& out) {
  const auto it = index.find({experiment, entry, scenario});
  if (it == index.end()) return;
  for (const auto& f : it->second) {
    const std::string svg = InlineSvg(f.svg, "f" + std::to_string(++*counter) + "-");
    if (svg.empty()) continue;
    out << "<figure>\n"
        << svg << "\n<figcaption>" << Escape(f.name) << ".svg</figcaption>\n"
        << "</figure>\n";
  }
}

/// The method ids of the experiments' cells (from `method_configs`), in order of appearance.
std::vector<std::string> MethodIds(ResultsDb& db, const std::set<std::string>& experiments) {
  std::vector<std::string> ids;
  std::set<std::string> seen;
  for (const auto& experiment : experiments) {
    for (const std::string& id : ReadExperimentMethodIds(db, experiment)) {
      if (seen.insert(id).second) ids.push_back(id);
    }
  }
  return ids;
}

void PrintMethods(const std::vector<std::string>& ids, const MethodCatalog& catalog,
                  std::ostream& out) {
  out << "<section id=\"methods\">\n<h2>Methods</h2>\n<p class=\"note\">From the method "
         "catalogue (<code>bench list methods --verbose</code>): what each method computes, "
         "its source, and the invariances it lacks.</p>\n<dl>\n";
  for (const auto& id : ids) {
    const MethodEntry* entry = FindMethod(catalog, id);
    if (entry == nullptr) {
      out << "<dt>" << Escape(id) << "</dt><dd>not in this build's catalogue</dd>\n";
      continue;
    }
    const MethodInfo& m = entry->info;
    out << "<dt>" << Escape(m.id) << " \u2014 " << Escape(m.display_name) << "</dt>\n<dd>"
        << Escape(m.summary) << "<br>source: " << Escape(m.citation)
        << "<br>invariances: " << Escape(m.invariance_note.empty() ? "all hold" : m.invariance_note)
        << "</dd>\n";
  }
  out << "</dl>\n</section>\n";
}

/// A fresh temporary directory, removed on destruction.
class TempDirectory {
 public:
  TempDirectory() {
    std::string pattern = (std::filesystem::temp_directory_path() / "wb_report_XXXXXX").string();
    if (mkdtemp(pattern.data()) == nullptr) {
      throw InputError("cannot create a temporary directory for the figures", "--out",
                       "pass --out DIR");
    }
    path_ = pattern;
  }
  ~TempDirectory() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDirectory(const TempDirectory&) = delete;
  TempDirectory& operator=(const TempDirectory&) = delete;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

}  // namespace

void WriteHtmlPage(ResultsDb& db, const ReportOptions& options,
                   const std::vector<TableText>& tables, std::ostream& out) {
  std::vector<std::string> experiments;
  for (const auto& t : tables) {
    if (std::find(experiments.begin(), experiments.end(), t.experiment) == experiments.end()) {
      experiments.push_back(t.experiment);
    }
  }
  FigureIndex figures;
  std::string figure_error;
  try {
    if (options.plot_directory.empty()) {
      const TempDirectory temp;
      figures = RenderSvgFigures(db, options, temp.path());
    } else {
      figures = RenderSvgFigures(db, options, options.plot_directory);
    }
  } catch (const InputError& e) {
    figure_error = e.what();
  }

  std::string title = "WrenchBench report";
  if (experiments.size() == 1) title += ": " + experiments.front();
  out << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
      << "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n<title>"
      << Escape(title) << "</title>\n<style>" << kStyle << "</style>\n</head>\n<body>\n<h1>"
      << Escape(title) << "</h1>\n<p class=\"note\">Written " << Escape(UtcNow())
      << " by <code>bench report --format html</code>.</p>\n";
  if (!figure_error.empty()) {
    out << "<p class=\"note\">No figures: " << Escape(figure_error) << "</p>\n";
  }
  out << "<nav><ul>\n";
  for (const auto& e : experiments) {
    out << "<li><a href=\"#" << Anchor("exp", e) << "\">" << Escape(e) << "</a></li>\n";
  }
  out << "<li><a href=\"#methods\">Methods</a></li>\n</ul></nav>\n";

  int counter = 0;
  for (const auto& e : experiments) {
    out << "<section class=\"experiment\" id=\"" << Anchor("exp", e) << "\">\n<h2>Experiment "
        << Escape(e) << "</h2>\n";
    PrintProvenance(db, e, out);
    for (const auto& t : tables) {
      if (t.experiment != e) continue;
      out << "<section class=\"entry\">\n<h3>" << Escape(t.title) << "</h3>\n";
      PrintTable(t, out);
      PrintFigures(figures, t.experiment, t.entry, t.scenario, &counter, out);
      out << "</section>\n";
    }
    PrintFigures(figures, e, "", "", &counter, out);
    out << "</section>\n";
  }
  if (options.experiment.empty()) PrintFigures(figures, "", "", "", &counter, out);
  if (options.method_catalog != nullptr) {
    std::set<std::string> names(experiments.begin(), experiments.end());
    PrintMethods(MethodIds(db, names), *options.method_catalog, out);
  }
  out << "</body>\n</html>\n";
}

}  // namespace wb
