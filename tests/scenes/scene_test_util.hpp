#pragma once
/// \file
/// Helpers for the scene tests: record a scene into memory, run a method over the samples.

#include <memory>
#include <string>
#include <vector>

#include "framework/core/measures.hpp"
#include "framework/scene.hpp"

namespace wb::testing {

/// Creates the scene `id` from the built-in catalogue with `values` (k -> v strings parsed
/// like the command line).
std::unique_ptr<Scene> MakeScene(const std::string& id,
                                 const std::vector<std::pair<std::string, std::string>>& values);

/// Records every sample of `scene` with `seed`.
std::vector<Sample> RecordAll(Scene& scene, std::uint64_t seed = 1);

/// Scale of a sample's wrenches: ½ Σ (‖f_i‖ + ‖t_o,i‖) with t_o,i = r_i × f_i + t_i [N, N m].
double WrenchMagnitude(const Problem& p);

}  // namespace wb::testing
