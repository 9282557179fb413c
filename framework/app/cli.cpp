#include "framework/app/cli.hpp"

#include <iostream>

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
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  } catch (const InputError& e) {
    std::cerr << "error: " << e.what() << '\n';
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << '\n';
    return 2;
  }
  return state.exit_code;
}

}  // namespace wb
