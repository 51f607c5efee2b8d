// SPDX-License-Identifier: BSD-3-Clause
#pragma once
/// @file
/// Flags every GADS program shares (docs/cli.md): `--version`, `--verbose`,
/// renamed flags kept as deprecated aliases that print one warning line on
/// stderr, and the parse step with its exit statuses.
/// Header-only (CLI11); the programs link gads::cli_common.

#include <iostream>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

#include "gads/config/version.h"
#include "gads/core/check.h"

namespace gads::cli {

/// "<program> 0.1.0 (git d2ada1d)": the project version of the top-level
/// CMakeLists.txt and `git describe` at configure time ("unknown" outside a
/// git checkout).
inline std::string VersionLine(const std::string& program) {
  return program + " " + kGadsVersion + " (git " + kGadsGitDescribe + ")";
}

/// Adds `--version` (prints VersionLine(program), exit status 0).
inline void AddVersionFlag(CLI::App* app, const std::string& program) {
  app->set_version_flag("--version", VersionLine(program), "print the version and exit");
}

/// Adds `--verbose` (errors also name the failed check's source location),
/// which sets `*verbose` (borrowed for the app's life).
inline CLI::Option* AddVerboseFlag(CLI::App* app, bool* verbose) {
  return app->add_flag("--verbose", *verbose,
                       "errors also name the failed check's source location");
}

/// Parses the command line into `app`. Returns nothing when the program
/// goes on, else its exit status: 0 after --help or --version, kExitBadInput
/// (2) after a bad flag (CLI11 has printed the help or the error).
inline std::optional<int> ParseCommandLine(CLI::App* app, int argc, const char* const* argv) {
  try {
    app->parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app->exit(e) == 0 ? 0 : kExitBadInput;
  }
  return std::nullopt;
}

/// The one line a deprecated alias prints on stderr.
inline void WarnDeprecated(const std::string& old_name, const std::string& new_name) {
  std::cerr << "warning: " << old_name << " is deprecated; use " << new_name << "\n";
}

/// `old_name` as a deprecated alias of the option `new_name` that writes
/// `*target`: same value, one warning line when used; listed under
/// "Deprecated" in --help. When both are given, the last one on the command
/// line wins: both take their value as they are parsed (CLI11's
/// trigger_on_parse; `new_name`, when already on `app`, is switched to it).
template <typename T>
CLI::Option* AddDeprecatedOption(CLI::App* app, const std::string& old_name,
                                 const std::string& new_name, T* target) {
  if (CLI::Option* current = app->get_option_no_throw(new_name)) current->trigger_on_parse();
  return app
      ->add_option_function<T>(
          old_name,
          [=](const T& value) {
            WarnDeprecated(old_name, new_name);
            *target = value;
          },
          "deprecated alias of " + new_name)
      ->trigger_on_parse()
      ->group("Deprecated");
}

/// `old_name` as a deprecated alias of the switch `new_name` (sets
/// `*target` to true, one warning line).
inline CLI::Option* AddDeprecatedFlag(CLI::App* app, const std::string& old_name,
                                      const std::string& new_name, bool* target) {
  return app
      ->add_flag_callback(
          old_name,
          [=] {
            WarnDeprecated(old_name, new_name);
            *target = true;
          },
          "deprecated alias of " + new_name)
      ->group("Deprecated");
}

}  // namespace gads::cli
