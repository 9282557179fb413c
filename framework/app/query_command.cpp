/// \file
/// `bench query "SQL"`: read-only SQL over the results database. The database is opened
/// read-only and every statement is checked with sqlite3_stmt_readonly before it runs, so a
/// write is refused with a message instead of being attempted. A query is bounded in time
/// (`--timeout`, default 60 s, exit 3) and in the rows it prints (`--max-rows`).

#include <iostream>
#include <limits>
#include <memory>

#include "framework/app/cli.hpp"
#include "framework/core/error.hpp"
#include "framework/results/database.hpp"

namespace wb {
namespace {

struct QueryOptions {
  std::string sql;
  std::string db = "results/results.db";
  std::string format = "table";
  double timeout_s = 60.0;  ///< wall-time limit of the query; 0: none
  long long max_rows = -1;  ///< rows printed at most; 0: all; -1: the format's default
};

/// The default of --max-rows for the table format, which is read by people and held in memory
/// to align its columns; csv and tsv stream and print every row unless --max-rows is given.
constexpr long long kDefaultTableRows = 10000;

/// Thrown from the row callback to stop the query once the row limit is reached.
struct RowLimitReached {};

std::string Csv(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

int RunQuery(const QueryOptions& opt) {
  const long long max_rows =
      opt.max_rows >= 0 ? opt.max_rows : (opt.format == "table" ? kDefaultTableRows : 0);
  ResultsDb db(opt.db, ResultsDb::Mode::kReadOnly);
  long long printed = 0;  // rows handed to the output
  bool cut = false;
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  bool header_printed = false;
  auto flush = [&] {
    if (header.empty()) return;
    if (opt.format == "csv" || opt.format == "tsv") {
      const char sep = opt.format == "csv" ? ',' : '\t';
      if (!header_printed) {
        for (std::size_t k = 0; k < header.size(); ++k) {
          std::cout << (k ? std::string(1, sep) : "") << (sep == ',' ? Csv(header[k]) : header[k]);
        }
        std::cout << '\n';
      }
      for (const auto& row : rows) {
        for (std::size_t k = 0; k < row.size(); ++k) {
          std::cout << (k ? std::string(1, sep) : "") << (sep == ',' ? Csv(row[k]) : row[k]);
        }
        std::cout << '\n';
      }
    } else {
      std::vector<std::size_t> widths(header.size());
      for (std::size_t k = 0; k < header.size(); ++k) widths[k] = header[k].size();
      for (const auto& row : rows) {
        for (std::size_t k = 0; k < row.size(); ++k) widths[k] = std::max(widths[k], row[k].size());
      }
      auto line = [&](const std::vector<std::string>& cells) {
        for (std::size_t k = 0; k < cells.size(); ++k) {
          std::cout << (k ? "  " : "") << cells[k]
                    << std::string(k + 1 < cells.size() ? widths[k] - cells[k].size() : 0, ' ');
        }
        std::cout << '\n';
      };
      line(header);
      std::size_t total = 0;
      for (auto w : widths) total += w + 2;
      std::cout << std::string(total > 2 ? total - 2 : 0, '-') << '\n';
      for (const auto& row : rows) line(row);
      std::cout << "(" << rows.size() << " row" << (rows.size() == 1 ? "" : "s")
                << (cut ? " shown; more rows were cut at --max-rows " + std::to_string(max_rows)
                        : std::string())
                << ")\n";
    }
    header_printed = true;
    rows.clear();
  };
  const auto on_row = [&](const std::vector<std::string>& columns, const std::vector<DbValue>& v) {
    if (max_rows > 0 && printed >= max_rows) {
      cut = true;
      throw RowLimitReached{};
    }
    ++printed;
    if (columns != header) {
      flush();
      header = columns;
      header_printed = false;
    }
    // csv and tsv are read by programs: every digit, and NULL as an empty field.
    const bool exact = opt.format != "table";
    std::vector<std::string> row;
    for (const auto& value : v)
      row.push_back(exact ? FormatDbValueExact(value) : FormatDbValue(value));
    rows.push_back(std::move(row));
    if (opt.format != "table" && rows.size() >= 1000) flush();  // stream large CSV output
  };
  try {
    db.Query(opt.sql, on_row, true, opt.timeout_s);
  } catch (const RowLimitReached&) {
    // The statement is finalised by Query; what was read is printed below.
  } catch (const LimitError&) {
    flush();  // the rows read before the time limit
    throw;
  }
  flush();
  if (cut) {
    std::cerr << "bench query: output cut at " << max_rows << " row" << (max_rows == 1 ? "" : "s")
              << " (--max-rows N prints more, --max-rows 0 all; or add LIMIT/OFFSET to the SQL)\n";
  }
  return 0;
}

}  // namespace

void AddQueryCommand(CLI::App& app, CliState& state) {
  auto* query = app.add_subcommand("query", "Run read-only SQL on the results database");
  auto opt = std::make_shared<QueryOptions>();
  query->add_option("sql", opt->sql, "SQL (e.g. \"SELECT * FROM summary LIMIT 10\")")->required();
  query->add_option("--db", opt->db, "results database")->capture_default_str();
  query->add_option("--format", opt->format, "output format")
      ->check(CLI::IsMember({"table", "csv", "tsv"}))
      ->capture_default_str();
  query
      ->add_option("--timeout", opt->timeout_s,
                   "stop the query after this many seconds of wall time, exit 3 (0: no limit)")
      ->check(CLI::Range(0.0, 1e9))
      ->capture_default_str();
  query
      ->add_option("--max-rows", opt->max_rows,
                   "print at most N rows, say so on stderr when more were cut (0: all; default "
                   "10000 for table, all for csv and tsv, which stream)")
      ->check(CLI::Range(0LL, std::numeric_limits<long long>::max()));
  query->callback([opt, &state] { state.exit_code = RunQuery(*opt); });
}

}  // namespace wb
