/// \file
/// Replays the kept fuzz corpus and every crash reproducer through the fuzz targets, so each
/// input that ever broke a parser stays a regression test in every build.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "tests/fuzz/fuzz_targets.hpp"

namespace wb::fuzz {
namespace {

using Target = int (*)(const std::uint8_t*, std::size_t);

int Replay(const std::string& name, Target target) {
  const std::filesystem::path dir = std::filesystem::path(WB_FUZZ_CORPUS_DIR) / name;
  int count = 0;
  if (!std::filesystem::exists(dir)) return count;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (!entry.is_regular_file()) continue;
    std::ifstream in(entry.path(), std::ios::binary);
    const std::vector<char> bytes((std::istreambuf_iterator<char>(in)), {});
    SCOPED_TRACE(entry.path().string());
    target(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
    ++count;
  }
  return count;
}

TEST(FuzzCorpusTest, DecomposeJson) { EXPECT_GT(Replay("decompose_json", &DecomposeJson), 0); }
TEST(FuzzCorpusTest, RecordingCsv) { EXPECT_GT(Replay("recording_csv", &RecordingCsv), 0); }
TEST(FuzzCorpusTest, GraspDescription) {
  EXPECT_GT(Replay("grasp_description", &GraspDescription), 0);
}
TEST(FuzzCorpusTest, ExperimentToml) { EXPECT_GT(Replay("experiment_toml", &ExperimentToml), 0); }
TEST(FuzzCorpusTest, ExperimentPlanning) {
  EXPECT_GT(Replay("experiment_planning", &ExperimentPlanning), 0);
}
TEST(FuzzCorpusTest, AnalyzeRecording) {
  EXPECT_GT(Replay("analyze_recording", &AnalyzeRecording), 0);
}

}  // namespace
}  // namespace wb::fuzz
