#include "framework/catalog.hpp"

#include "framework/scene.hpp"

namespace wb {

const MethodEntry* FindMethod(const MethodCatalog& catalog, const std::string& id) {
  for (const auto& entry : catalog) {
    if (entry.info.id == id) return &entry;
  }
  return nullptr;
}

std::unique_ptr<Method> CreateMethod(const MethodCatalog& catalog, const std::string& id,
                                     const ParamValues& values, const std::string& key_prefix) {
  const MethodEntry* entry = FindMethod(catalog, id);
  if (entry == nullptr) {
    std::string known;
    for (const auto& e : catalog) known += (known.empty() ? "" : ", ") + e.info.id;
    throw InputError("unknown method '" + id + "'", key_prefix, "known: " + known);
  }
  if (!entry->available) {
    throw InputError("method '" + id + "' is not available in this build", key_prefix,
                     entry->unavailable_reason);
  }
  return entry->create(values, key_prefix);
}

const SceneEntry* FindScene(const SceneCatalog& catalog, const std::string& id) {
  for (const auto& entry : catalog) {
    if (entry.info.id == id) return &entry;
  }
  return nullptr;
}

const char* RowKindName(RowKind kind) {
  switch (kind) {
    case RowKind::kTruthFormula:
      return "truth formula";
    case RowKind::kTruthDefinition:
      return "truth definition";
    case RowKind::kReferenceFormula:
      return "reference formula";
  }
  return "?";
}

const RowRelation* FindRowRelation(const SceneInfo& info, const std::string& scenario,
                                   const std::string& method,
                                   const std::map<std::string, std::string>* params) {
  for (const auto& r : info.relations) {
    if (r.method != method || !(r.scenario.empty() || r.scenario == scenario)) continue;
    if (!r.param.empty()) {
      if (params == nullptr) continue;
      const auto it = params->find(r.param);
      if (it == params->end() || it->second != r.value) continue;
    }
    return &r;
  }
  return nullptr;
}

}  // namespace wb
