// Fuzz target: the YAML config loaders over the full config schema, each
// through its production file entry point on the same input file:
//  * yaml::ReadPlannerConfigFile (`gads plan --config`; PlannerConfig at the
//    top level or under `planner:`),
//  * config::ReadConfigFile + yaml::ValidGadsdConfigOf (gadsd --config; the
//    one config file of gads::config, using `planner:` + `daemon:`),
//  * sim::ReadSimConfigFile (gads-sim / gads-bench --config; the same file,
//    using `planner:` + `sim:`; its config part only, built here without
//    MuJoCo).
// yaml-cpp's parser, every Serialize() field list, type conversions, enum
// names, unknown-key detection, and every IsValid() bound.
//
// Property besides "no crash, no exception but InputError": a gadsd or sim
// config that loads dumps to YAML that loads again to the same config
// (equal dumps), which is what `gadsd --print-config` and the config digest
// rely on. (Both dumps hold the planner's; its own loader is only loaded:
// the round trips are most of the cost of an input.)
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <unordered_set>

#include "fuzz_util.h"
#include "gads/core/check.h"
#include "gads/yaml/config_yaml.h"
#ifdef GADS_FUZZ_HAVE_DAEMON_CONFIG
#include "gads/daemon/daemon_config.h"
#endif
#ifdef GADS_FUZZ_HAVE_SIM_CONFIG
#include "gads/sim/sim_yaml.h"
#endif

namespace {

gads::fuzz::TempFile& File() {
  static gads::fuzz::TempFile file(".yaml");
  return file;
}

const std::string& WriteText(const std::string& text) {
  return File().Write(reinterpret_cast<const std::uint8_t*>(text.data()), text.size());
}

// Loads `input` with `read` (InputError ignored).
template <typename Read>
void Load(const std::string& input, Read read) {
  try {
    read(WriteText(input));
  } catch (const gads::InputError&) {
  }
}

// Loads `input` with `read`; when it loads, dumps, reloads the dump and
// compares the dumps. A dump already checked is not checked again: most
// inputs load to a config seen before, and the reload is most of
// the cost of an input.
template <typename Read, typename Dump>
void LoadAndRoundTrip(const std::string& input, Read read, Dump dump, const char* what) {
  static std::unordered_set<std::size_t> checked;  // hashes of checked dumps
  std::string first;
  try {
    first = dump(read(WriteText(input)));
  } catch (const gads::InputError&) {
    return;
  }
  const std::size_t hash = std::hash<std::string>()(first);
  if (checked.count(hash)) return;
  if (checked.size() >= 100000) checked.clear();
  checked.insert(hash);
  std::string second;
  try {
    second = dump(read(WriteText(first)));
  } catch (const gads::InputError& e) {
    std::fprintf(stderr, "fuzz: %s: the dump of a loaded config does not load: %s\n%s", what,
                 e.what(), first.c_str());
    FUZZ_EXPECT(false, "a dumped config loads again");
  }
  if (first != second) {
    std::fprintf(stderr, "fuzz: %s: dump 1:\n%s\ndump 2:\n%s", what, first.c_str(),
                 second.c_str());
  }
  FUZZ_EXPECT(first == second, "dump -> load -> dump gives the same config");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string input = gads::fuzz::Bytes(data, size);
  Load(input, [](const std::string& p) { return gads::yaml::ReadPlannerConfigFile(p); });
#ifdef GADS_FUZZ_HAVE_DAEMON_CONFIG
  LoadAndRoundTrip(
      input, [](const std::string& p) {
        return gads::yaml::ValidGadsdConfigOf(gads::config::ReadConfigFile(p), p);
      },
      [](const gads::GadsdConfig& c) { return gads::yaml::DumpGadsdConfig(c); }, "gadsd");
#endif
#ifdef GADS_FUZZ_HAVE_SIM_CONFIG
  LoadAndRoundTrip(
      input, [](const std::string& p) { return gads::sim::ReadSimConfigFile(p); },
      [](const gads::sim::SimFileConfig& c) { return gads::sim::DumpSimConfig(c); }, "sim");
#endif
  return 0;
}
