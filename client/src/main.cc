// gads: the command-line front end of the GADS grasp planner. Process-wide
// settings (PCL's verbosity) are made here only. Exit status: 0 done, 1
// runtime failure, 2 bad input (InputError), 3 internal error (InvariantError).
#include <iostream>
#include <vector>

#include "command.h"
#include "gads/config/cli_flags.h"
#include "gads/core/check.h"
#include "gads/core/scene.h"

int main(int argc, char** argv) {
  CLI::App app{"gads: hierarchical 6-DoF grasp planning with approach direction selection"};
  app.require_subcommand(1);
  gads::cli::AddVersionFlag(&app, "gads");
  bool verbose = false;
  gads::cli::AddVerboseFlag(&app, &verbose)
      ->configurable(false);
  app.fallthrough();  // --verbose may follow the subcommand
  std::vector<gads::cli::Command> commands;
  gads::cli::RegisterOfflineCommands(&app, &commands);
  gads::cli::RegisterLcmCommands(&app, &commands);
  if (const auto exit_code = gads::cli::ParseCommandLine(&app, argc, argv)) return *exit_code;
  gads::QuietPclConsole();
  for (const auto& command : commands) {
    if (command.app->parsed()) {
      try {
        return gads::RunWithExitCodes("gads " + command.app->get_name(), command.run, verbose);
      } catch (const std::exception& e) {
        std::cerr << "gads " << command.app->get_name() << ": internal error: " << e.what() << "\n";
        return gads::cli::kExitFailure;
      }
    }
  }
  return gads::cli::kExitBadInput;
}
