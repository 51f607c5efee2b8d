#pragma once
/// @file
/// The validator convention shared by every config struct: a member
/// `bool IsValid(std::string* error) const` (as Ceres' Solver::Options) that
/// names the violated constraint, and ThrowIfInvalid() for setup code.

#include <cmath>
#include <initializer_list>
#include <sstream>
#include <string>

#include "gads/core/check.h"

namespace gads {

/// A number as the validators' messages print it (an ostream's default
/// format, e.g. "0.085"), for limits quoted in a message.
inline std::string FormatNumber(double value) {
  std::ostringstream s;
  s << value;
  return s.str();
}

/// Collects the first violated constraint of a config's IsValid() as
/// "name = value: what" (later checks are skipped once one failed):
///
///     bool FooConfig::IsValid(std::string* error) const {
///       Checker c(error);
///       c.Positive("timestep", timestep);
///       c.InRange("k", k, 1, kMaxTopK);
///       c.Nested("camera.", camera);
///       return c.ok();
///     }
///
/// `error` may be null (borrowed; must outlive the Checker).
class Checker {
 public:
  /// Reports into `*error` (may be null) when a check fails.
  explicit Checker(std::string* error) : error_(error) {}
  /// True while no check failed.
  bool ok() const { return ok_; }
  /// Fails with "name = value: what" unless `cond`.
  void Require(bool cond, const char* name, double value, const char* what) {
    if (!ok_ || cond) return;
    std::ostringstream s;
    s << name << " = " << value << ": " << what;
    Fail(s.str());
  }
  /// `value` finite and > 0.
  void Positive(const char* name, double value) {
    Require(std::isfinite(value) && value > 0, name, value, "must be finite and > 0");
  }
  /// `value` finite and >= 0.
  void NonNegative(const char* name, double value) {
    Require(std::isfinite(value) && value >= 0, name, value, "must be finite and >= 0");
  }
  /// `value` in [0, 1].
  void Probability(const char* name, double value) {
    Require(std::isfinite(value) && value >= 0 && value <= 1, name, value, "must be in [0, 1]");
  }
  /// `value` in [lo, hi] (inclusive).
  void InRange(const char* name, double value, double lo, double hi) {
    if (!ok_ || (std::isfinite(value) && value >= lo && value <= hi)) return;
    std::ostringstream s;
    s << name << " = " << value << ": must be in [" << lo << ", " << hi << "]";
    Fail(s.str());
  }
  /// `value` is one of `choices`.
  void OneOf(const char* name, const std::string& value,
             std::initializer_list<const char*> choices) {
    if (!ok_) return;
    std::string list;
    for (const char* c : choices) {
      if (value == c) return;
      list += (list.empty() ? "" : ", ") + std::string(c);
    }
    Fail(std::string(name) + " = '" + value + "': expected one of " + list);
  }
  /// A nested config's verdict, its message prefixed (e.g. "camera.").
  void Nested(const char* prefix, bool valid, const std::string& why) {
    if (!ok_ || valid) return;
    Fail(std::string(prefix) + why);
  }
  /// Checks a nested config with its own IsValid().
  template <typename Config>
  void Nested(const char* prefix, const Config& config) {
    if (!ok_) return;
    std::string why;
    Nested(prefix, config.IsValid(&why), why);
  }

 private:
  void Fail(const std::string& message) {
    ok_ = false;
    if (error_) *error_ = message;
  }

  std::string* error_;
  bool ok_ = true;
};

/// Throws InputError with `what`'s error message unless `config.IsValid()`.
/// `what` names the component (e.g. "planner") and prefixes the message.
template <typename Config>
void ThrowIfInvalid(const Config& config, const std::string& what) {
  std::string error;
  if (!config.IsValid(&error)) throw InputError(what + ": " + error);
}

}  // namespace gads
