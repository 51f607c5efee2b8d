#include "gads/core/gripper.h"

#include <cmath>
#include <sstream>
#include <string>

#include "gads/core/validate.h"

namespace gads {

bool GripperConfig::IsValid(std::string* error) const {
  Checker c(error);
  c.NonNegative("min_opening", min_opening);
  const bool max_opening_ok = std::isfinite(max_opening) && max_opening > min_opening;
  std::string max_opening_what;  // built only on failure (IsValid must not allocate)
  if (!max_opening_ok) max_opening_what = "must be > min_opening = " + FormatNumber(min_opening);
  c.Require(max_opening_ok, "max_opening", max_opening, max_opening_what.c_str());
  c.Positive("finger_width", finger_width);
  c.Positive("finger_thickness", finger_thickness);
  c.Positive("finger_length", finger_length);
  c.Positive("palm_depth", palm_depth);
  c.Positive("palm_height", palm_height);
  c.Positive("max_force", max_force);
  c.Positive("pregrasp_distance", pregrasp_distance);
  const bool palm_width_ok = std::isfinite(palm_width) && palm_width >= max_opening;
  std::string palm_width_what;
  if (!palm_width_ok) palm_width_what = "must be >= max_opening = " + FormatNumber(max_opening);
  c.Require(palm_width_ok, "palm_width", palm_width, palm_width_what.c_str());
  return c.ok();
}

}  // namespace gads
