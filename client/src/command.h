#pragma once
/// @file
/// Subcommands of the `gads` program. Each module registers its subcommands
/// on the CLI11 app; main() runs the one the user picked. Flags live only
/// here and in main(); the commands turn them into config structs.

#include <functional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "gads/core/check.h"

namespace gads::cli {

/// Exit codes of every gads program (README "Exit codes").
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;   ///< runtime failure (e.g. timeout)
inline constexpr int kExitBadInput = gads::kExitBadInput;  ///< bad input (InputError):
                                                           ///< one line on stderr
/// An internal error (InvariantError: a bug, not the input): one line on
/// stderr, "internal error (a bug): ...".
inline constexpr int kExitInternalError = gads::kExitInternalError;

/// A registered subcommand: the CLI11 subcommand (owned by the app) and the
/// function that runs it, returning the process exit code.
struct Command {
  CLI::App* app = nullptr;
  std::function<int()> run;
};

/// view, seeds, plan, config (client/src/offline_commands.cc).
void RegisterOfflineCommands(CLI::App* app, std::vector<Command>* commands);

/// send, watch, status over LCM (client/src/lcm_commands.cc).
void RegisterLcmCommands(CLI::App* app, std::vector<Command>* commands);

}  // namespace gads::cli
