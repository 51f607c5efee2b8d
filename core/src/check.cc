#include "gads/core/check.h"

#include <cstring>
#include <iostream>

namespace gads::internal {
namespace {

std::string Describe(const std::string& details, const char* label, const char* condition,
                     const char* file, int line) {
  const char* base = std::strrchr(file, '/');
  std::ostringstream message;
  message << details << " [" << label << ": " << condition << " at "
          << (base ? base + 1 : file) << ":" << line << "]";
  return message.str();
}

}  // namespace

void ThrowCheckFailure(const char* condition, const char* file, int line,
                       const std::string& details) {
  throw InputError(Describe(details, "failed", condition, file, line));
}

void ThrowInvariantFailure(const char* condition, const char* file, int line,
                           const std::string& details) {
  throw InvariantError(Describe(details, "invariant failed", condition, file, line));
}

}  // namespace gads::internal

namespace gads {

int RunWithExitCodes(const std::string& program, const std::function<int()>& body) {
  try {
    return body();
  } catch (const InvariantError& e) {
    std::cerr << program << ": internal error (a bug): " << e.what() << "\n";
    return kExitInternalError;
  } catch (const InputError& e) {
    std::cerr << program << ": " << e.what() << "\n";
    return kExitBadInput;
  }
}

}  // namespace gads
