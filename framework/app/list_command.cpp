/// \file
/// `bench list methods|scenes [--verbose]`: the catalogues with references and parameters.

#include <climits>
#include <iostream>
#include <string>

#include "framework/app/cli.hpp"
#include "framework/catalog.hpp"
#include "framework/scene.hpp"

namespace wb {

void AddListCommand(CLI::App& app, CliState& state) {
  auto* list = app.add_subcommand("list", "List the catalogued methods or scenes");
  auto what = std::make_shared<std::string>();
  auto verbose = std::make_shared<bool>(false);
  list->add_option("what", *what, "methods or scenes")
      ->required()
      ->check(CLI::IsMember({"methods", "scenes"}));
  list->add_flag("--verbose,-v", *verbose, "also list parameters with defaults and docs");
  list->callback([what, verbose, &state] {
    if (*what == "methods") {
      for (const auto& m : BuiltinMethods()) {
        std::cout << m.info.id << (m.available ? "" : " (unavailable)") << "  "
                  << m.info.display_name << "  [" << m.info.citation << "]\n";
        // The cost in n and the largest n, with what that limit rests on.
        const Capabilities& caps = m.info.capabilities;
        std::cout << "    n = " << caps.min_effectors << ".."
                  << (caps.max_effectors == INT_MAX ? std::string("any")
                                                    : std::to_string(caps.max_effectors));
        if (!caps.limit_note.empty()) std::cout << " (limit: " << caps.limit_note << ")";
        if (!caps.cost.empty()) std::cout << "; cost " << caps.cost;
        std::cout << '\n';
        if (!*verbose) continue;
        std::cout << "    " << m.info.summary << '\n';
        if (!m.available) std::cout << "    unavailable: " << m.unavailable_reason << '\n';
        if (!m.info.invariance_note.empty()) {
          std::cout << "    invariance: " << m.info.invariance_note << '\n';
        }
        for (const auto& p : m.describe()) {
          std::cout << "    --param " << p.name << "=" << p.default_value << "  (" << p.type;
          if (!p.unit.empty()) std::cout << ", " << p.unit;
          if (!p.range.empty()) std::cout << ", " << p.range;
          std::cout << ")  " << p.doc << '\n';
        }
      }
    } else {
      for (const auto& sc : BuiltinScenes()) {
        std::cout << sc.info.id << "  " << sc.info.display_name << "  [" << sc.info.citation << "]";
        if (!sc.info.scenarios.empty()) {
          std::cout << "  scenarios:";
          for (const auto& s : sc.info.scenarios) std::cout << ' ' << s;
        }
        std::cout << '\n';
        if (!*verbose) continue;
        std::cout << "    " << sc.info.summary << '\n';
        std::cout << "    truth: " << sc.info.truth << '\n';
        if (!sc.info.reference.empty()) {
          std::cout << "    reference (not a truth): " << sc.info.reference << '\n';
        }
        for (const auto& r : sc.info.relations) {
          std::cout << "    not a fair contest: " << r.method << " in "
                    << (r.scenario.empty() ? std::string("every scenario") : r.scenario) << " ("
                    << RowKindName(r.kind) << "): " << r.reason << '\n';
        }
        for (const auto& p : sc.describe()) {
          std::cout << "    --set scenes[0].params." << p.name << "=" << p.default_value << "  ("
                    << p.type;
          if (!p.unit.empty()) std::cout << ", " << p.unit;
          if (!p.range.empty()) std::cout << ", " << p.range;
          std::cout << ")  " << p.doc << '\n';
        }
      }
    }
    state.exit_code = 0;
  });
}

}  // namespace wb
