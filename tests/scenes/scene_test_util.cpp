/// \file
/// Scene test helpers (see scene_test_util.hpp).

#include "tests/scenes/scene_test_util.hpp"

#include <gtest/gtest.h>

namespace wb::testing {

std::unique_ptr<Scene> MakeScene(const std::string& id,
                                 const std::vector<std::pair<std::string, std::string>>& values) {
  const SceneEntry* entry = FindScene(BuiltinScenes(), id);
  if (entry == nullptr) throw InputError("no scene " + id);
  ParamValues pv;
  for (const auto& [k, v] : values) pv[k] = ParseCommandLineValue(v);
  return entry->create(pv, "");
}

std::vector<Sample> RecordAll(Scene& scene, std::uint64_t seed) {
  std::vector<Sample> out;
  scene.Record(seed, [&out](const Sample& s) {
    out.push_back(s);
    return true;
  });
  return out;
}

double WrenchMagnitude(const Problem& p) {
  double sum = 0.0;
  for (Eigen::Index i = 0; i < p.n(); ++i) {
    const Vector3d f = p.h.col(i).head<3>();
    const Vector3d t = p.h.col(i).tail<3>();
    sum += f.norm() + (p.r.col(i).cross(f) + t).norm();
  }
  return 0.5 * sum;
}

}  // namespace wb::testing
