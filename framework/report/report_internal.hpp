#pragma once
/// \file
/// Pieces shared by the report's tables (report.cpp), plots (plots.cpp) and HTML page
/// (html_report.cpp): the cells of an experiment with their aggregates, grouped by scene entry
/// and scenario, and the tables as formatted text. Not part of the public interface.

#include <limits>
#include <map>
#include <string>
#include <vector>

#include "framework/report/report.hpp"
#include "framework/results/database.hpp"
#include "framework/results/reader.hpp"

namespace wb::report_detail {

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// A number from a stored value (text that parses as one, too); NaN otherwise.
double ToReal(const DbValue& v);
/// The mean of the finite values, NaN when there are none.
double MeanFinite(const std::vector<double>& values);
/// "beam" when the entry is named after its scene (or `beam#2`), else "sweep (scene beam)".
std::string EntryTitle(const std::string& entry, const std::string& scene);

/// One cell with its aggregates.
using CellRow = ExperimentCellRow;

/// Cells grouped by (experiment, scene entry, scenario), groups in order of first appearance.
std::vector<std::vector<const CellRow*>> GroupCells(const std::vector<CellRow>& cells);

/// Scene parameters of runs: run id → name → value text.
using RunParams = std::map<long long, std::map<std::string, std::string>>;

/// One comparison table as the human formats show it.
struct TableText {
  std::string experiment, entry, scene, scenario;
  std::string title;                           ///< "beam / sweep (scene beam) / squeeze"
  std::string caption;                         ///< the noise floor, or ""
  std::vector<std::string> header;             ///< column names
  std::vector<std::vector<std::string>> rows;  ///< formatted cells, one vector per row
  std::vector<std::string> notes;              ///< lines below the table
};

/// The images of one plot and the table block (experiment, entry, scenario) it belongs to;
/// entry and scenario are empty for a figure of a whole experiment, all three for `bench
/// timing`'s.
struct Figure {
  std::string experiment, entry, scenario;
  std::string name;                 ///< file stem in the plot directory
  std::vector<std::string> images;  ///< one file per format
};

/// Renders the plots as WritePlots does; returns them with the block each belongs to.
std::vector<Figure> RenderFigures(ResultsDb& db, const PlotOptions& options);

}  // namespace wb::report_detail
