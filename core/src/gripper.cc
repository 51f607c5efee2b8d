#include "gads/core/gripper.h"

#include <cmath>
#include <sstream>

namespace gads {

bool GripperConfig::IsValid(std::string* error) const {
  std::ostringstream why;
  auto positive = [&](const char* name, double value) {
    if (!(std::isfinite(value) && value > 0)) {
      why << name << " = " << value << ": must be finite and > 0";
      return false;
    }
    return true;
  };
  if (!(std::isfinite(min_opening) && min_opening >= 0)) {
    why << "min_opening = " << min_opening << ": must be finite and >= 0";
  } else if (!(std::isfinite(max_opening) && max_opening > min_opening)) {
    why << "max_opening = " << max_opening << ": must be > min_opening = " << min_opening;
  } else if (!positive("finger_width", finger_width) ||
             !positive("finger_thickness", finger_thickness) ||
             !positive("finger_length", finger_length) ||
             !positive("palm_depth", palm_depth) ||
             !positive("palm_height", palm_height) ||
             !positive("max_force", max_force)) {
  } else if (!(std::isfinite(palm_width) && palm_width >= max_opening)) {
    why << "palm_width = " << palm_width << ": must be >= max_opening = " << max_opening;
  } else {
    return true;
  }
  if (error) *error = why.str();
  return false;
}

}  // namespace gads
