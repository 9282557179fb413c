/// \file
/// The one explicit list of built-in scenes (ARCHITECTURE.md "Plug-ins").

#include "framework/scene.hpp"
#include "scenes/beam/beam_scene.hpp"
#include "scenes/cooperative_arms/cooperative_arms_scene.hpp"
#include "scenes/grasp/grasp_scene.hpp"
#include "scenes/random/random_scene.hpp"
#include "scenes/snapshots/snapshots_scene.hpp"
#include "scenes/ur5_plate/ur5_plate_scene.hpp"
#include "scenes/walker/walker_scene.hpp"

namespace wb {

const SceneCatalog& BuiltinScenes() {
  static const SceneCatalog catalog = [] {
    SceneCatalog c;
    c.push_back(MakeSceneEntry<WalkerScene>());
    c.push_back(MakeSceneEntry<BeamScene>());
    c.push_back(MakeSceneEntry<RandomScene>());
    c.push_back(MakeSceneEntry<SnapshotsScene>());
    c.push_back(MakeSceneEntry<CooperativeArmsScene>());
    c.push_back(MakeSceneEntry<GraspScene>());
    c.push_back(MakeSceneEntry<Ur5PlateScene>());
    return c;
  }();
  return catalog;
}

}  // namespace wb
