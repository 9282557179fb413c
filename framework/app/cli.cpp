#include "framework/app/cli.hpp"

#include <filesystem>
#include <iostream>
#include <memory>
#include <new>
#include <string>
#include <vector>

#include "framework/core/error.hpp"

#ifndef WB_VERSION
#define WB_VERSION "0.0.0"
#endif
#ifndef WB_GIT_COMMIT
#define WB_GIT_COMMIT "unknown"
#endif

namespace wb {

int RunCli(int argc, char** argv) {
  CLI::App app{"WrenchBench: benchmark wrench decompositions for multi-effector manipulation"};
  app.set_version_flag("--version",
                       std::string("bench ") + WB_VERSION + " (" + WB_GIT_COMMIT + ")");
  app.require_subcommand(1);
  CliState state;
  AddListCommand(app, state);
  AddDecomposeCommand(app, state);
  AddRunCommand(app, state);
  AddReportCommand(app, state);
  AddQueryCommand(app, state);
  AddMergeCommand(app, state);
  AddTimingCommand(app, state);
  AddAnalyzeCommand(app, state);
  AddExportCommand(app, state);
  AddCompareCommand(app, state);
  // `bench help [COMMAND]`: the same text as `bench [COMMAND] --help`.
  auto* help = app.add_subcommand("help", "Print this help, or a command's: bench help COMMAND");
  auto help_topic = std::make_shared<std::string>();
  help->add_option("command", *help_topic, "command to describe");
  help->callback([&app, help_topic, &state] {
    if (help_topic->empty()) {
      // app.help() would describe the selected subcommand, `help` itself.
      std::cout << app.get_formatter()->make_help(&app, app.get_name(), CLI::AppFormatMode::Normal);
      return;
    }
    CLI::App* sub = nullptr;
    try {
      sub = app.get_subcommand(*help_topic);
    } catch (const CLI::OptionNotFound&) {
    }
    if (sub == nullptr || *help_topic == "help") {
      std::vector<std::string> names;
      for (const auto* s : app.get_subcommands({})) names.push_back(s->get_name());
      throw InputError("unknown command '" + *help_topic + "'", "",
                       UnknownNameHint(*help_topic, names));
    }
    std::cout << sub->help(app.get_name());
    state.exit_code = 0;
  });
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? kExitOk : kExitInput;
  } catch (const InputError& e) {
    std::cerr << "error: " << e.what() << '\n';
    return kExitInput;
  } catch (const EnvironmentError& e) {
    std::cerr << "error: " << e.what() << '\n';
    return kExitEnvironment;
  } catch (const std::filesystem::filesystem_error& e) {
    std::cerr << "error: " << e.what() << '\n';
    return kExitEnvironment;
  } catch (const LimitError& e) {
    std::cerr << "error: " << e.what() << '\n';
    return kExitEnvironment;
  } catch (const std::bad_alloc&) {
    // Every database write is one transaction that rolls back when an exception leaves it, so
    // what was committed before stays intact.
    std::string command = "bench";
    for (const auto* sub : app.get_subcommands()) command += " " + sub->get_name();
    std::cerr << "error: out of memory while running '" << command
              << "' (the input asks for more memory than the process may use; results committed "
                 "before are intact)\n";
    return kExitEnvironment;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << '\n';
    return kExitInput;
  }
  return state.exit_code;
}

}  // namespace wb
