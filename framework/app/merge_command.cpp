/// \file
/// `bench merge OUT.db IN.db…`: combines shard databases. Rows are matched by their content
/// keys (scene runs, method configurations, cells), so merging twice, or merging overlapping
/// shards, adds no duplicates.

#include <iostream>
#include <memory>

#include "framework/app/cli.hpp"
#include "framework/results/database.hpp"

namespace wb {
namespace {

struct MergeOptions {
  std::string out;
  std::vector<std::string> inputs;
};

int RunMerge(const MergeOptions& opt) {
  ResultsDb out(opt.out, ResultsDb::Mode::kReadWrite);
  for (const auto& in : opt.inputs) {
    const std::int64_t added = out.MergeFrom(in);
    std::cerr << in << ": " << added << " new cell" << (added == 1 ? "" : "s") << '\n';
  }
  return 0;
}

}  // namespace

void AddMergeCommand(CLI::App& app, CliState& state) {
  auto* merge = app.add_subcommand("merge", "Merge results databases (e.g. shards) into one");
  auto opt = std::make_shared<MergeOptions>();
  merge->add_option("out", opt->out, "output database (created if missing)")->required();
  merge->add_option("inputs", opt->inputs, "input databases")->required();
  merge->callback([opt, &state] { state.exit_code = RunMerge(*opt); });
}

}  // namespace wb
