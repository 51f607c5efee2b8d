#pragma once
/// @file
/// The validator convention shared by every config struct: a member
/// `bool IsValid(std::string* error) const` (as Ceres' Solver::Options) that
/// names the violated constraint, and ThrowIfInvalid() for setup code.

#include <string>

#include "gads/core/check.h"

namespace gads {

/// Throws InputError with `what`'s error message unless `config.IsValid()`.
/// `what` names the component (e.g. "planner") and prefixes the message.
template <typename Config>
void ThrowIfInvalid(const Config& config, const std::string& what) {
  std::string error;
  if (!config.IsValid(&error)) throw InputError(what + ": " + error);
}

}  // namespace gads
