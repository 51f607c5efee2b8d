#pragma once
/// @file
/// The two kinds of error GADS throws, and the macros that throw them:
///
/// * gads::InputError: what the caller sent is wrong (a file, a config
///   value, a frame, a flag). Thrown by GADS_THROW_UNLESS / GADS_THROW (in
///   the spirit of Drake's DRAKE_THROW_UNLESS). Programs exit 2
///   (kExitBadInput); gadsd answers STATUS_INVALID_FRAME.
/// * gads::InvariantError: the program broke its own invariant: a bug, not
///   bad input (a null or mismatched scratch, buffers of inconsistent sizes
///   between internal components, a null pointer the program passed
///   itself). Thrown by GADS_INVARIANT; always checked, in every build
///   type. Programs exit 3 (kExitInternalError) with "internal error (a
///   bug)"; gadsd answers STATUS_INTERNAL_ERROR.
///
/// An InputError's message (what()) is for the user: the file, the field,
/// what was expected and a hint. The developer location of a failed
/// GADS_THROW_UNLESS ("failed: <condition> at <file>:<line>") is kept apart
/// in InputError::where(); programs print it only with --verbose. An
/// InvariantError's message ends with its condition and file:line (a bug
/// report needs them).

#include <functional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

namespace gads {

/// Thrown on setup errors and on bad input (a file, a config value, a frame).
/// The message names the offending field and the limit it broke.
class InputError : public std::runtime_error {
 public:
  /// `message`: the user-facing text; `where`: the developer location
  /// ("failed: <condition> at <file>:<line>"), or "" when there is none.
  explicit InputError(const std::string& message, std::string where = "")
      : std::runtime_error(message), where_(std::move(where)) {}

  /// The developer location of the check that failed ("" when unknown).
  const std::string& where() const { return where_; }

  /// what(), followed by " [<where()>]" when `verbose` and where() is not
  /// empty: the text a program prints.
  std::string Describe(bool verbose) const;

 private:
  std::string where_;
};

/// Thrown when an internal invariant does not hold: a bug in the program
/// (or in a caller of the library), never a consequence of bad input. Not
/// an InputError: code that catches InputError to report bad input does not
/// catch this.
class InvariantError : public std::logic_error {
 public:
  using std::logic_error::logic_error;
};

/// Exit status of a GADS program that stopped on an InputError.
inline constexpr int kExitBadInput = 2;
/// Exit status of a GADS program that stopped on an InvariantError.
inline constexpr int kExitInternalError = 3;

/// Runs `body` (a program's work after its flags are parsed) and maps the two
/// error kinds to exit statuses, one line on stderr each: an InputError
/// prints "<program>: <message>" (with its where() location appended when
/// `verbose`, the programs' --verbose) and returns kExitBadInput; an
/// InvariantError prints "<program>: internal error (a bug): <message>" and
/// returns kExitInternalError. Anything else propagates. Otherwise returns
/// what `body` returns.
int RunWithExitCodes(const std::string& program, const std::function<int()>& body,
                     bool verbose = false);

namespace internal {
/// Throws InputError(<details>) with where() = "failed: <condition> at
/// <file>:<line>".
[[noreturn]] void ThrowCheckFailure(const char* condition, const char* file,
                                    int line, const std::string& details);
/// Throws InvariantError("<details> [invariant failed: <condition> at
/// <file>:<line>]").
[[noreturn]] void ThrowInvariantFailure(const char* condition, const char* file,
                                        int line, const std::string& details);
}  // namespace internal
}  // namespace gads

/// Throws gads::InputError unless `cond` holds. `details` is a stream
/// expression that prints the values, e.g.
///   GADS_THROW_UNLESS(fx > 0, "fx = " << fx << " must be > 0");
/// Use it for what the caller sent; use GADS_INVARIANT for bugs.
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

/// Throws gads::InvariantError unless `cond` holds: for conditions that only
/// a bug can break (never for input). Checked in every build type;
/// `details` is a stream expression as in GADS_THROW_UNLESS, evaluated only
/// when the check fails, e.g.
///   GADS_INVARIANT(scratch != nullptr, "Render: scratch must not be null");
#define GADS_INVARIANT(cond, details)                                      \
  do {                                                                     \
    if (!(cond)) {                                                         \
      std::ostringstream gads_check_stream_;                               \
      gads_check_stream_ << details;                                       \
      ::gads::internal::ThrowInvariantFailure(#cond, __FILE__, __LINE__,   \
                                              gads_check_stream_.str());   \
    }                                                                      \
  } while (0)
