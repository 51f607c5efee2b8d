// The `gads` program built without LCM (LCM was not found when configured):
// send, watch and status exist, so that `gads send --help` and scripts still
// find them, and stop with one line saying why (exit 2).
#include <string>
#include <vector>

#include "command.h"
#include "gads/core/check.h"

namespace gads::cli {

void RegisterLcmCommands(CLI::App* app, std::vector<Command>* commands) {
  for (const char* name : {"send", "watch", "status"}) {
    CLI::App* sub = app->add_subcommand(
        name, std::string("(not available: gads was built without LCM) ") + name);
    sub->allow_extras();
    commands->push_back({sub, [] () -> int {
                           GADS_THROW("gads was built without LCM (install liblcm-dev and "
                                      "lcm-gen, then re-run cmake)");
                           return kExitBadInput;  // not reached
                         }});
  }
}

}  // namespace gads::cli
