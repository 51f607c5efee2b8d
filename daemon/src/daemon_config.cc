#include "gads/daemon/daemon_config.h"

#include <string>

#include "gads/core/validate.h"

namespace gads {
bool GadsdConfig::IsValid(std::string* error) const {
  Checker c(error);
  c.Nested("planner.", planner);
  c.Nested("daemon.", daemon);
  return c.ok();
}

namespace yaml {

GadsdConfig GadsdConfigOf(const config::FileConfig& file) {
  GadsdConfig config;
  config.planner = file.planner;
  config.daemon = DaemonConfig(file.daemon);
  return config;
}

GadsdConfig ValidGadsdConfigOf(const config::FileConfig& file, const std::string& path) {
  const GadsdConfig config = GadsdConfigOf(file);
  ThrowIfInvalid(config, path + ": invalid config");
  return config;
}

std::string DumpGadsdConfig(const GadsdConfig& config) {
  return gads::yaml::Dump(SaveToNode(config));
}

}  // namespace yaml

std::string ConfigDigest(const GadsdConfig& config) {
  const std::string text = yaml::DumpGadsdConfig(config);
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char c : text) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

}  // namespace gads
