// gadsd: the GADS planner daemon. Serves depth frames arriving over LCM with
// plans (docs/protocol.md). Flags and process-wide settings (log level, PCL
// verbosity, signals) live here only; everything else is in the gads_daemon
// library. Exit status: 0 after SIGINT/SIGTERM, 1 when LCM cannot start,
// 2 on bad flags or config (InputError), 3 on an internal error (a bug:
// InvariantError).
#include <csignal>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <string>

#include <CLI/CLI.hpp>
#include <lcm/lcm-cpp.hpp>
#include <pthread.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include "gads/config/cli_flags.h"
#include "gads/config/file_config.h"
#include "gads/core/check.h"
#include "gads/core/scene.h"
#include "gads/core/validate.h"
#include "gads/daemon/daemon.h"
#include "gads/daemon/daemon_config.h"

int main(int argc, char** argv) {
  CLI::App app{"gadsd: the GADS grasp-planner daemon (LCM)"};
  std::string config_path, lcm_url, log_level;
  bool print_config = false;
  app.add_option("--config", config_path,
                 "GADS config file (uses planner: and daemon:, checks sim:; docs/configuration.md)")
      ->check(CLI::ExistingFile);
  app.add_option("--lcm-url", lcm_url, "LCM URL (overrides daemon.lcm_url)");
  app.add_option("--log-level", log_level,
                 "trace, debug, info, warn, error or off (overrides daemon.log_level)");
  app.add_flag("--print-config", print_config,
               "print the effective config file (all sections) as YAML and exit");
  gads::cli::AddDeprecatedFlag(&app, "--dump-config", "--print-config", &print_config);
  gads::cli::AddVersionFlag(&app, "gadsd");
  bool verbose = false;
  gads::cli::AddVerboseFlag(&app, &verbose);
  if (const auto exit_code = gads::cli::ParseCommandLine(&app, argc, argv)) return *exit_code;

  // Logs go to stderr so that stdout stays free for --print-config.
  spdlog::set_default_logger(spdlog::stderr_color_mt("gadsd"));
  spdlog::set_pattern("%Y-%m-%d %H:%M:%S.%e %^%l%$ %v");
  gads::QuietPclConsole();

  gads::config::FileConfig file;  // the whole file, for --print-config
  gads::GadsdConfig config;
  const int setup = gads::RunWithExitCodes("gadsd", [&] {
    if (!config_path.empty()) {
      file = gads::config::ReadConfigFile(config_path);
      config = gads::yaml::ValidGadsdConfigOf(file, config_path);  // names the file
    } else {
      config = gads::yaml::GadsdConfigOf(file);
    }
    if (!lcm_url.empty()) config.daemon.lcm_url = lcm_url;
    if (!log_level.empty()) config.daemon.log_level = log_level;
    gads::ThrowIfInvalid(config, "config");
    return 0;
  }, verbose);
  if (setup != 0) return setup;
  if (print_config) {
    file.daemon = config.daemon;
    std::cout << gads::config::DumpConfig(file);
    return 0;
  }
  gads::SetDaemonLogLevel(config.daemon.log_level);

  // SIGINT / SIGTERM are taken by sigwait() below: block them in every
  // thread (the daemon's threads inherit this mask).
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  spdlog::info("gadsd {}: effective config (digest {}):\n{}", gads::DaemonVersion(),
               gads::ConfigDigest(config), gads::yaml::DumpGadsdConfig(config));
  lcm::LCM bus(config.daemon.lcm_url);
  if (!bus.good()) {
    std::cerr << "gadsd: cannot open LCM URL '" << config.daemon.lcm_url
              << "' (daemon.lcm_url / --lcm-url; udpm:// needs a multicast route)\n";
    return 1;
  }
  std::unique_ptr<gads::Daemon> daemon;
  try {
    const int started = gads::RunWithExitCodes("gadsd", [&] {
      daemon = std::make_unique<gads::Daemon>(config, &bus);
      daemon->Start();
      return 0;
    }, verbose);
    if (started != 0) return started;
  } catch (const std::exception& e) {
    std::cerr << "gadsd: internal error: " << e.what() << "\n";
    return 1;
  }

  int signal_number = 0;
  sigwait(&signals, &signal_number);
  spdlog::info("gadsd: {} received, shutting down", signal_number == SIGINT ? "SIGINT" : "SIGTERM");
  const bool finished = daemon->Stop();
  spdlog::default_logger()->flush();
  if (!finished) {
    // A plan is still running on the workers and was answered SHUTTING_DOWN:
    // leave without waiting for it (and without running destructors that
    // would).
    std::cout.flush();
    std::cerr.flush();
    std::_Exit(0);
  }
  daemon.reset();
  return 0;
}
