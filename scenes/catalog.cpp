/// \file
/// The one explicit list of built-in scenes (ARCHITECTURE.md "Plug-ins").

#include "framework/scene.hpp"

namespace wb {

const SceneCatalog& BuiltinScenes() {
  static const SceneCatalog catalog = [] {
    SceneCatalog c;
    return c;
  }();
  return catalog;
}

}  // namespace wb
