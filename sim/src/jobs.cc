#include "jobs.h"

#include <algorithm>

namespace gads::sim {

std::vector<std::unique_ptr<Planner>> MakeJobPlanners(const PlannerConfig& planner_config,
                                                      int jobs) {
  PlannerConfig per_job = planner_config;
  if (per_job.num_workers == 0) {
    const int hw = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    per_job.num_workers = std::max(1, hw / jobs);
  }
  std::vector<std::unique_ptr<Planner>> planners;
  for (int j = 0; j < jobs; ++j) planners.push_back(std::make_unique<Planner>(per_job));
  return planners;
}

}  // namespace gads::sim
