#pragma once
/// \file
/// JSON form of problems and results used by `bench decompose` and spoken to external methods
/// (methods/external). nlohmann_json stays inside problem_json.cpp.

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

/// Writes `p` as one problem line (no trailing newline) that ParseProblemLine reads back exactly
/// (every double in its shortest round-trip form). `id_json` is the "id" value as JSON text.
std::string FormatProblemLine(const std::string& id_json, const Problem& p);

/// Reads a result line (the form FormatResultLine writes) answering a problem with n effectors.
/// Returns false with `error` set when the line is not a JSON object, i.e. it cannot be trusted
/// to answer any particular problem. Otherwise sets `id_json` (the "id" value as JSON text,
/// "null" when absent) and fills `d`: status and message, h_M from "manipulation", iterations,
/// primal_residual, dual_residual, duality_gap and auxiliary when given (the derived keys
/// "internal", "F_I", … are accepted and ignored: the caller recomputes them). A line whose content
/// is wrong (unknown status or key, wrong dimensions, a number that is null, NaN or Infinity)
/// sets d->status = kFailed with the reason. `d` must be sized to n.
bool ParseResultLine(const std::string& text, Eigen::Index n, std::string* id_json,
                     Decomposition* d, std::string* error);

/// Writes an error line: {"id": …, "line": N, "status": "error", "message": …}.
std::string FormatErrorLine(const std::string& id_json, long long line_number,
                            const std::string& message);

}  // namespace wb
