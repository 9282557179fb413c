#pragma once
/// \file
/// JSON form of problems and results used by `bench decompose`. JSON stays inside
/// framework/app.

#include <string>

#include "framework/core/decomposition.hpp"
#include "framework/core/measures.hpp"
#include "framework/core/problem.hpp"

namespace wb {

/// One parsed input line.
struct ProblemLine {
  std::string id_json;  ///< the "id" value as JSON text ("null" if absent)
  Problem problem;
};

/// Parses one JSON line:
/// `{"id": any, "effectors": [{"position": [3], "force": [3], "torque": [3],
///   "mass": m, "rotational_inertia": [[3],[3],[3]] or [9], "commanded_acceleration": [6]}, …],
///   "object": {"linear_velocity": [3], "angular_velocity": [3]}}`.
/// "torque" defaults to zero; the dynamic fields are optional but all-or-none across effectors.
/// Throws InputError (message without the line number) on malformed JSON, unknown keys, wrong
/// types or lengths, and non-finite numbers; `line->id_json` is set as soon as the id is known,
/// so error lines can echo it.
void ParseProblemLine(const std::string& text, ProblemLine* line);

/// Writes the `bench decompose` result line (no trailing newline).
std::string FormatResultLine(const std::string& id_json, const std::string& method_id,
                             const Problem& p, const Decomposition& d, const SampleMeasures& m,
                             long long solve_ns);

/// Writes an error line: {"id": …, "line": N, "status": "error", "message": …}.
std::string FormatErrorLine(const std::string& id_json, long long line_number,
                            const std::string& message);

}  // namespace wb
