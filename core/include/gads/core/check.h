#pragma once
/// @file
/// Precondition checks that throw with the failed condition and the values
/// involved (in the spirit of Drake's DRAKE_THROW_UNLESS).

#include <sstream>
#include <stdexcept>
#include <string>

namespace gads {

/// Thrown on setup errors and on bad input (a file, a config value, a frame).
/// The message names the offending field and the limit it broke.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

namespace internal {
[[noreturn]] void ThrowCheckFailure(const char* condition, const char* file,
                                    int line, const std::string& details);
}  // namespace internal
}  // namespace gads

/// Throws gads::InputError unless `cond` holds. `details` is a stream
/// expression that prints the values, e.g.
///   GADS_THROW_UNLESS(fx > 0, "fx = " << fx << " must be > 0");
#define GADS_THROW_UNLESS(cond, details)                                   \
  do {                                                                     \
    if (!(cond)) {                                                         \
      std::ostringstream gads_check_stream_;                               \
      gads_check_stream_ << details;                                       \
      ::gads::internal::ThrowCheckFailure(#cond, __FILE__, __LINE__,       \
                                          gads_check_stream_.str());       \
    }                                                                      \
  } while (0)

/// Throws gads::InputError with a message built from a stream expression.
#define GADS_THROW(details)                               \
  do {                                                    \
    std::ostringstream gads_check_stream_;                \
    gads_check_stream_ << details;                        \
    throw ::gads::InputError(gads_check_stream_.str());   \
  } while (0)
