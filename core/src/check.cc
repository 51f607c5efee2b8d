#include "gads/core/check.h"

#include <cstring>
#include <iostream>

namespace gads::internal {
namespace {

// "<label>: <condition> at <file base name>:<line>".
std::string Location(const char* label, const char* condition, const char* file, int line) {
  const char* base = std::strrchr(file, '/');
  std::ostringstream where;
  where << label << ": " << condition << " at " << (base ? base + 1 : file) << ":" << line;
  return where.str();
}

}  // namespace

void ThrowCheckFailure(const char* condition, const char* file, int line,
                       const std::string& details) {
  throw InputError(details, Location("failed", condition, file, line));
}

void ThrowInvariantFailure(const char* condition, const char* file, int line,
                           const std::string& details) {
  throw InvariantError(details + " [" + Location("invariant failed", condition, file, line) + "]");
}

}  // namespace gads::internal

namespace gads {

std::string InputError::Describe(bool verbose) const {
  if (!verbose || where_.empty()) return what();
  return std::string(what()) + " [" + where_ + "]";
}

int RunWithExitCodes(const std::string& program, const std::function<int()>& body,
                     bool verbose) {
  try {
    return body();
  } catch (const InvariantError& e) {
    std::cerr << program << ": internal error (a bug): " << e.what() << "\n";
    return kExitInternalError;
  } catch (const InputError& e) {
    std::cerr << program << ": " << e.Describe(verbose) << "\n";
    return kExitBadInput;
  }
}

}  // namespace gads
