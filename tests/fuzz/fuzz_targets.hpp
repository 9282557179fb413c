#pragma once
/// \file
/// Fuzz targets for the four parsers and two deeper paths (planning, recording analysis): each takes arbitrary bytes, must
/// either reject them with InputError or accept them, and must never crash, hang or return a
/// decomposition marked ok that breaks its invariants. The same functions run under libFuzzer
/// (scripts/fuzz.sh) and, over the kept corpus and crash reproducers, as regression tests.

#include <cstddef>
#include <cstdint>

namespace wb::fuzz {

/// `bench decompose` JSON Lines: parses one line; when it parses, runs every fast method of the
/// catalogue on it and checks the invariants of every ok result.
int DecomposeJson(const std::uint8_t* data, std::size_t size);

/// `bench analyze` recordings: parses a CSV and processes it against a fixed two-sensor grasp.
int RecordingCsv(const std::uint8_t* data, std::size_t size);

/// `bench analyze` grasp descriptions (TOML).
int GraspDescription(const std::uint8_t* data, std::size_t size);

/// `bench run` experiment files (TOML): parses, validates and plans against the built-in
/// catalogues (no simulation runs).
int ExperimentToml(const std::uint8_t* data, std::size_t size);

/// `bench run --dry-run` on a shipped experiment: the first byte picks one of experiments/*.toml,
/// every further line is a `--set` override; parses, validates and plans the cells (no
/// simulation runs) and checks the plan's invariants. Starting from valid experiments, it reaches
/// the planner's scene and method creation, which random TOML rarely does.
int ExperimentPlanning(const std::uint8_t* data, std::size_t size);

/// Separates the grasp description (before) from the recording CSV (after) in the input of
/// AnalyzeRecording.
inline constexpr const char* kAnalyzeSeparator = "\n----\n";

/// `bench analyze` without the database: parses a grasp description and a recording (split at
/// kAnalyzeSeparator), processes them (frames, motion filter, interpolation, handle
/// compensation, Newton-Euler residual), checks the processed samples, then runs every fast
/// method and the measures on a few samples.
int AnalyzeRecording(const std::uint8_t* data, std::size_t size);

}  // namespace wb::fuzz
