#pragma once
/// \file
/// `bench report --format html`: one self-contained page (no script, no external file, readable
/// offline) with the comparison tables, the plots as inline SVG, each experiment's provenance
/// record and the catalogue entries of its methods.

#include <ostream>
#include <vector>

#include "framework/report/report.hpp"
#include "framework/report/report_internal.hpp"
#include "framework/results/database.hpp"

namespace wb {

/// Writes the page for `tables` (formatted as the text formats show them): per experiment its
/// provenance (effective TOML, commit, compiler, host, start and end times of each stored
/// invocation from the `experiments` table), then per scene entry and scenario its table, notes
/// and figures; then the methods' catalogue entries (name, citation, summary, invariance note).
/// The figures are rendered with gnuplot as SVG into options.plot_directory (a temporary
/// directory when empty) and inlined, their element ids prefixed so that they stay distinct;
/// a page whose figures cannot be rendered says why in place of them. Throws InputError when
/// the page cannot be written.
void WriteHtmlPage(ResultsDb& db, const ReportOptions& options,
                   const std::vector<report_detail::TableText>& tables, std::ostream& out);

}  // namespace wb
