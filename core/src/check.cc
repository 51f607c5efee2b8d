#include "gads/core/check.h"

#include <cstring>

namespace gads::internal {

void ThrowCheckFailure(const char* condition, const char* file, int line,
                       const std::string& details) {
  const char* base = std::strrchr(file, '/');
  std::ostringstream message;
  message << details << " [failed: " << condition << " at "
          << (base ? base + 1 : file) << ":" << line << "]";
  throw InputError(message.str());
}

}  // namespace gads::internal
