#pragma once
/// \file
/// A strict, fast numeric CSV reader for recordings (`bench analyze`): a header row
/// naming the columns, then one row per time stamp. Cells are numbers or empty ("not sampled at
/// this time stamp", e.g. motion capture at a lower rate than the force sensors). Any other
/// text, NaN or Inf, or a wrong number of cells is an error naming the row (1-based, the header
/// is row 1) and the column.

#include <cstdint>
#include <string>
#include <vector>

#include "framework/core/error.hpp"

namespace wb {

/// A parsed numeric CSV table.
class CsvTable {
 public:
  /// Parses `text` (the whole file). `source` names the file in error messages.
  /// Throws InputError listing up to 20 problems.
  static CsvTable Parse(const std::string& text, const std::string& source);
  /// Reads and parses a file; throws InputError when it cannot be read.
  static CsvTable Read(const std::string& path);

  /// Column names in file order.
  const std::vector<std::string>& columns() const { return columns_; }
  /// Index of column `name`, or -1.
  [[nodiscard]] int Find(const std::string& name) const;
  /// Number of data rows.
  std::size_t rows() const { return present_.size() / std::max<std::size_t>(1, columns_.size()); }
  /// Value at (row, column); meaningful only when present(row, column).
  double at(std::size_t row, int column) const { return values_[row * columns_.size() + column]; }
  /// Whether the cell holds a number (false: empty).
  bool present(std::size_t row, int column) const {
    return present_[row * columns_.size() + column] != 0;
  }
  /// The 1-based file line of a data row (for messages).
  std::int64_t line_of(std::size_t row) const { return lines_[row]; }
  /// Source name given to Parse.
  const std::string& source() const { return source_; }

 private:
  /// Reads the header line [q, eol) (line number `line`) into columns_.
  void ParseHeader(const char* q, const char* eol, std::int64_t line, IssueCollector* issues);
  /// Reads one data line [q, eol) into a new row; cells that are not finite numbers and a
  /// wrong cell count are issues.
  void ParseRow(const char* q, const char* eol, std::int64_t line, IssueCollector* issues);

  std::string source_;
  std::vector<std::string> columns_;
  std::vector<double> values_;
  std::vector<std::uint8_t> present_;
  std::vector<std::int64_t> lines_;
};

}  // namespace wb
