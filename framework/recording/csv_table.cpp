#include "framework/recording/csv_table.hpp"

#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

#include "framework/core/error.hpp"

namespace wb {
namespace {

constexpr std::size_t kMaxReportedIssues = 20;

std::string Trimmed(const char* b, const char* e) {
  while (b < e && (*b == ' ' || *b == '\t')) ++b;
  while (e > b && (e[-1] == ' ' || e[-1] == '\t' || e[-1] == '\r')) --e;
  return std::string(b, e);
}

}  // namespace

CsvTable CsvTable::Read(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(InputIssue{path, 0, 0, {}, "cannot open recording", {}});
  std::ostringstream buffer;
  buffer << in.rdbuf();
  return Parse(buffer.str(), path);
}

int CsvTable::Find(const std::string& name) const {
  for (size_t k = 0; k < columns_.size(); ++k) {
    if (columns_[k] == name) return static_cast<int>(k);
  }
  return -1;
}

void CsvTable::ParseHeader(const char* q, const char* eol, std::int64_t line,
                           IssueCollector* issues) {
  while (true) {
    const char* comma = static_cast<const char*>(std::memchr(q, ',', static_cast<size_t>(eol - q)));
    const char* cell_end = comma == nullptr ? eol : comma;
    columns_.push_back(Trimmed(q, cell_end));
    if (columns_.back().empty()) {
      issues->Add(InputIssue{source_,
                             static_cast<int>(line),
                             static_cast<int>(columns_.size()),
                             {},
                             "empty column name in header",
                             {}});
    }
    if (comma == nullptr) break;
    q = comma + 1;
  }
}

void CsvTable::ParseRow(const char* q, const char* eol, std::int64_t line, IssueCollector* issues) {
  const size_t ncol = columns_.size();
  size_t col = 0;
  const size_t base = values_.size();
  values_.resize(base + ncol, 0.0);
  present_.resize(base + ncol, 0);
  lines_.push_back(line);
  bool row_ok = true;
  while (true) {
    const char* comma = static_cast<const char*>(std::memchr(q, ',', static_cast<size_t>(eol - q)));
    const char* cell_end = comma == nullptr ? eol : comma;
    if (col < ncol) {
      const char* b = q;
      const char* e = cell_end;
      while (b < e && (*b == ' ' || *b == '\t')) ++b;
      while (e > b && (e[-1] == ' ' || e[-1] == '\t' || e[-1] == '\r')) --e;
      if (b != e) {
        if (*b == '+') ++b;  // from_chars rejects a leading '+'
        double v = 0.0;
        const auto [ptr, ec] = std::from_chars(b, e, v);
        if (ec != std::errc() || ptr != e || !std::isfinite(v)) {
          if (issues->issues().size() < kMaxReportedIssues) {
            issues->Add(InputIssue{source_, static_cast<int>(line), static_cast<int>(col + 1),
                                   columns_[col],
                                   "'" + std::string(b, e) + "' is not a finite number",
                                   "leave the cell empty where nothing was sampled"});
          }
          row_ok = false;
        } else {
          values_[base + col] = v;
          present_[base + col] = 1;
        }
      }
    }
    ++col;
    if (comma == nullptr) break;
    q = comma + 1;
  }
  if (col != ncol && row_ok && issues->issues().size() < kMaxReportedIssues) {
    issues->Add(
        InputIssue{source_,
                   static_cast<int>(line),
                   0,
                   {},
                   "row has " + std::to_string(col) + " cells, header has " + std::to_string(ncol),
                   {}});
  }
}

CsvTable CsvTable::Parse(const std::string& text, const std::string& source) {
  CsvTable t;
  t.source_ = source;
  IssueCollector issues;
  const char* p = text.data();
  const char* end = p + text.size();
  std::int64_t line = 0;
  bool header = true;
  while (p < end) {
    const char* eol = static_cast<const char*>(std::memchr(p, '\n', static_cast<size_t>(end - p)));
    if (eol == nullptr) eol = end;
    ++line;
    const char* q = p;
    p = eol + 1;
    // Skip blank lines and comment lines starting with '#'.
    const char* first = q;
    while (first < eol && (*first == ' ' || *first == '\t' || *first == '\r')) ++first;
    if (first == eol || *first == '#') continue;
    if (header) {
      header = false;
      t.ParseHeader(q, eol, line, &issues);
    } else {
      t.ParseRow(q, eol, line, &issues);
    }
  }
  if (header) issues.Add(InputIssue{source, 0, 0, {}, "recording has no header row", {}});
  issues.ThrowIfAny();
  return t;
}

}  // namespace wb
