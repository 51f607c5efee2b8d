// SPDX-License-Identifier: BSD-3-Clause
// Links the installed gads::config: writes a GADS config file with all three
// sections, reads it with config::ReadConfigFile and sim::ReadSimConfigFile
// (declared in the installed gads/sim/sim_yaml.h), validates it, prints it
// with config::DumpConfig and reads that back. A declaration without its
// definition in the installed library fails to link. Prints "config ok ..."
// (exit 1 otherwise).
#include <fstream>
#include <iostream>
#include <string>

#include "gads/config/file_config.h"
#include "gads/sim/sim_yaml.h"

int main() {
  const std::string path = "consumer_config.yaml";
  std::ofstream(path) << "planner:\n  k: 3\ndaemon:\n  max_robots: 4\nsim:\n  attempt: {lift_height: 0.25}\n";
  const gads::config::FileConfig config = gads::config::ReadConfigFile(path);
  std::string error;
  if (config.planner.k != 3 || config.daemon.max_robots != 4 || config.sim.attempt.lift_height != 0.25 ||
      !config.IsValid(&error)) {
    std::cerr << "ReadConfigFile read the wrong values: " << error << "\n";
    return 1;
  }
  const std::string text = gads::config::DumpConfig(config);
  std::ofstream(path) << text;
  const gads::sim::SimFileConfig sim = gads::sim::ReadSimConfigFile(path);
  if (sim.planner.k != 3 || sim.sim.attempt.lift_height != 0.25 || gads::sim::DumpSimConfig(sim) != text) {
    std::cerr << "the printed config does not read back\n";
    return 1;
  }
  gads::config::FileConfig bad = config;
  bad.daemon.max_robots = 0;
  if (bad.IsValid(&error)) {
    std::cerr << "daemon.max_robots = 0 passed validation\n";
    return 1;
  }
  std::cout << "config ok: " << text.size() << " bytes, " << error << "\n";
  return 0;
}
