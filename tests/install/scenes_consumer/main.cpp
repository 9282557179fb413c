/// \file
/// Simulates 1 s of the walker scene (Bullet) from the installed libraries and decomposes
/// each sample with pinv; prints the sample count and the largest |G h_M − G h|.

#include <algorithm>
#include <cstdio>
#include <memory>
#include <string>

#include "framework/catalog.hpp"
#include "framework/core/grasp.hpp"
#include "framework/scene.hpp"

int main() {
  wb::ParamValues params;
  params["duration_s"] = wb::SourcedValue{1.0, "", 0, 0};
  params["ramp_s"] = wb::SourcedValue{0.2, "", 0, 0};
  const wb::SceneEntry* walker = wb::FindScene(wb::BuiltinScenes(), "walker");
  if (walker == nullptr) return 1;
  const std::unique_ptr<wb::Scene> scene = walker->create(params, "");
  const std::unique_ptr<wb::Method> pinv = wb::CreateMethod(wb::BuiltinMethods(), "pinv", {});
  wb::Decomposition d;
  long ok = 0;
  double residual = 0.0;
  const std::int64_t samples = scene->Record(1, [&](const wb::Sample& s) {
    if (pinv->Decompose(s.problem, &d) == wb::Status::kOk) ++ok;
    residual = std::max(residual, (wb::ObjectWrench(s.problem.r, d.h_M) -
                                   wb::ObjectWrench(s.problem.r, s.problem.h))
                                      .cwiseAbs()
                                      .maxCoeff());
    return true;
  });
  std::printf("walker: %lld samples, %ld ok, max |G h_M - G h| = %.3g\n",
              static_cast<long long>(samples), ok, residual);
  return samples > 0 && ok == samples ? 0 : 1;
}
