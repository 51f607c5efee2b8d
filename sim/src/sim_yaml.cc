#include "gads/sim/sim_yaml.h"

#include "gads/core/validate.h"

namespace gads::sim {

SimFileConfig ReadSimConfigFile(const std::string& path) {
  const YAML::Node root = yaml::LoadFile(path);
  GADS_THROW_UNLESS(root.IsMap() || root.IsNull(), path << ": expected a mapping at the top level");
  SimFileConfig out;
  if (root.IsMap() && root["planner"])
    out.planner = yaml::PlannerConfigFromNode(root["planner"], path + ": planner");
  if (root.IsMap() && root["sim"]) yaml::LoadFromNode(root["sim"], path + ": sim", &out.sim);
  ThrowIfInvalid(out.sim, path + ": sim");
  return out;
}

std::string DumpSimConfig(const SimFileConfig& config) {
  YAML::Node root(YAML::NodeType::Map);
  root["planner"] = yaml::SaveToNode(config.planner);
  root["sim"] = yaml::SaveToNode(config.sim);
  return yaml::Dump(root);
}

}  // namespace gads::sim
