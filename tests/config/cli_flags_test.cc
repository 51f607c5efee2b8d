// SPDX-License-Identifier: BSD-3-Clause
// The shared flag helpers of gads/config/cli_flags.h (docs/cli.md): a
// deprecated alias sets the same target as its new flag and prints one
// warning line; when both are given, the last one on the command line wins.
#include "gads/config/cli_flags.h"

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

namespace gads::cli {
namespace {

// Parses `args` (without the program name) on `app`; returns stderr.
std::string Parse(CLI::App* app, std::vector<std::string> args) {
  std::vector<const char*> argv{"prog"};
  for (const auto& a : args) argv.push_back(a.c_str());
  testing::internal::CaptureStderr();
  app->parse(static_cast<int>(argv.size()), argv.data());
  return testing::internal::GetCapturedStderr();
}

struct Flags {
  CLI::App app{"test"};
  int count = 1;
  bool print = false;
  Flags() {
    app.add_option("--new", count, "the new option");
    AddDeprecatedOption(&app, "--old", "--new", &count);
    app.add_flag("--print-config", print, "the new switch");
    AddDeprecatedFlag(&app, "--dump-config", "--print-config", &print);
  }
};

TEST(CliFlags, DeprecatedOptionSetsTheTargetWithOneWarning) {
  Flags f;
  const std::string err = Parse(&f.app, {"--old", "5"});
  EXPECT_EQ(f.count, 5);
  EXPECT_EQ(err, "warning: --old is deprecated; use --new\n");
}

TEST(CliFlags, DeprecatedSwitchSetsTheTargetWithOneWarning) {
  Flags f;
  const std::string err = Parse(&f.app, {"--dump-config"});
  EXPECT_TRUE(f.print);
  EXPECT_EQ(err, "warning: --dump-config is deprecated; use --print-config\n");
}

TEST(CliFlags, TheNewFlagsWarnNothing) {
  Flags f;
  EXPECT_EQ(Parse(&f.app, {"--new", "7", "--print-config"}), "");
  EXPECT_EQ(f.count, 7);
  EXPECT_TRUE(f.print);
}

TEST(CliFlags, TheLastOfTheOldAndTheNewOptionWins) {
  {
    Flags f;
    Parse(&f.app, {"--old", "5", "--new", "7"});
    EXPECT_EQ(f.count, 7);
  }
  {
    Flags f;
    Parse(&f.app, {"--new", "7", "--old", "5"});
    EXPECT_EQ(f.count, 5);
  }
}

TEST(CliFlags, ParseCommandLineGoesOnOrGivesTheExitStatus) {
  const auto parse = [](std::vector<std::string> args, bool* verbose) {
    CLI::App app{"test"};
    AddVerboseFlag(&app, verbose);
    std::vector<const char*> argv{"prog"};
    for (const auto& a : args) argv.push_back(a.c_str());
    testing::internal::CaptureStdout();
    testing::internal::CaptureStderr();
    const std::optional<int> code = ParseCommandLine(&app, static_cast<int>(argv.size()), argv.data());
    testing::internal::GetCapturedStdout();
    const std::string err = testing::internal::GetCapturedStderr();
    return std::make_pair(code, err);
  };
  bool verbose = false;
  EXPECT_EQ(parse({"--verbose"}, &verbose).first, std::nullopt);
  EXPECT_TRUE(verbose);
  EXPECT_EQ(parse({"--help"}, &verbose).first, std::optional<int>(0));
  const auto bad = parse({"--no-such-flag"}, &verbose);
  EXPECT_EQ(bad.first, std::optional<int>(kExitBadInput));
  EXPECT_NE(bad.second.find("--no-such-flag"), std::string::npos) << bad.second;
}

TEST(CliFlags, VersionLineNamesTheProgramAndTheVersion) {
  EXPECT_EQ(VersionLine("gads"),
            std::string("gads ") + kGadsVersion + " (git " + kGadsGitDescribe + ")");
}

}  // namespace
}  // namespace gads::cli
