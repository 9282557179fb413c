#include "tests/fuzz/fuzz_targets.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "framework/catalog.hpp"
#include "framework/core/error.hpp"
#include "framework/core/grasp.hpp"
#include "framework/experiment/experiment.hpp"
#include "framework/jsonl/problem_json.hpp"
#include "framework/recording/csv_table.hpp"
#include "framework/recording/recording.hpp"
#include "framework/scene.hpp"

namespace wb::fuzz {
namespace {

[[noreturn]] void Fail(const std::string& what) {
  std::fprintf(stderr, "fuzz invariant broken: %s\n", what.c_str());
  std::abort();
}

// An ok decomposition must be finite and reproduce the object wrench. Relative to the wrench
// scale; beyond 1e150 the products themselves may overflow, and the method must have said so.
void CheckOk(const std::string& id, const Problem& p, const Decomposition& d) {
  if (!d.h_M.allFinite() || !d.h_I.allFinite()) Fail(id + ": ok with non-finite output");
  double scale = 1.0;
  for (Eigen::Index i = 0; i < p.n(); ++i) {
    scale = std::max(scale, p.h.col(i).cwiseAbs().maxCoeff() * (1.0 + p.r.col(i).norm()));
  }
  if (scale > 1e150) return;
  const double err = (ObjectWrench(p.r, d.h_M) - ObjectWrench(p.r, p.h)).cwiseAbs().maxCoeff();
  // Closed-form methods are exact to round-off; `opt` to its certified tolerance (1e-8 relative
  // residual); 1e-6 leaves margin for n up to the JSON line's size.
  if (err > 1e-6 * scale * static_cast<double>(p.n())) {
    Fail(id + ": ok but G h_M != G h, error " + std::to_string(err));
  }
}

const RecordingDescription& FixedDescription() {
  static const RecordingDescription d = ParseRecordingDescription(
      "[[sensor]]\nname = \"a\"\nposition_m = [-0.5, 0, 0]\n"
      "[[sensor]]\nname = \"b\"\nposition_m = [0.5, 0, 0]\n"
      "[motion]\nwindow = 5\norder = 2\n",
      "fuzz.toml");
  return d;
}

}  // namespace

int DecomposeJson(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  ProblemLine line;
  try {
    ParseProblemLine(text, &line);
  } catch (const InputError&) {
    return 0;
  }
  if (line.problem.n() > 64) return 0;  // keep each input fast
  for (const auto& entry : BuiltinMethods()) {
    if (!entry.available || entry.needs_params || !entry.info.capabilities.time_series) continue;
    auto method = entry.create({}, {});
    Decomposition d;
    if (method->Decompose(line.problem, &d) == Status::kOk) {
      CheckOk(entry.info.id, line.problem, d);
    } else if (d.message.empty()) {
      Fail(entry.info.id + ": non-ok status without a message");
    }
  }
  return 0;
}

int RecordingCsv(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const CsvTable table = CsvTable::Parse(text, "fuzz.csv");
    const ProcessedRecording r = ProcessRecording(table, FixedDescription());
    for (const auto& s : r.samples) {
      if (!s.problem.h.allFinite()) Fail("recording produced a non-finite wrench");
    }
  } catch (const InputError&) {
  }
  return 0;
}

int GraspDescription(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    ParseRecordingDescription(text, "fuzz.toml");
  } catch (const InputError&) {
  }
  return 0;
}

int ExperimentToml(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const ExperimentSpec spec = ParseExperiment(text, "fuzz.toml", {});
    const ExperimentPlan plan = PlanExperiment(spec, BuiltinMethods(), BuiltinScenes(), "fuzz");
    (void)plan;
  } catch (const InputError&) {
  }
  return 0;
}

}  // namespace wb::fuzz
